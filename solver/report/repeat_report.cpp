// SPDX-License-Identifier: BSD-2-Clause
// repeat_report.cpp — a repeatability study as JSON and as a text table.
#include "repeat_report.hpp"

#include <cmath>
#include <cstdio>

#include "frames.hpp"
#include "report_text.hpp"

namespace lmscal {

namespace {

const char *const kParam[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
const char *const kParamUnit[6] = {"x_mm", "y_mm", "z_mm", "alpha_deg", "beta_deg", "gamma_deg"};

}  // namespace

nlohmann::json repeat_json(const RepeatSummary &s)
{
	nlohmann::json j;
	nlohmann::json runs = nlohmann::json::array(), diffs = nlohmann::json::array();
	for (size_t i = 0; i < s.runs.size(); i++) {
		const Params6 p = repeat_params(s.runs[i].pose);
		nlohmann::json r, d;
		r["run"] = s.runs[i].name;
		d["run"] = s.runs[i].name;
		for (int k = 0; k < 6; k++) {
			r[kParam[k]] = k < 3 ? p[k] : wrap360(p[k]);
			d[kParamUnit[k]] = s.differences[i][k];
		}
		runs.push_back(r);
		diffs.push_back(d);
	}
	j["runs"] = runs;
	j["differences"] = diffs;
	nlohmann::json sd, mean;
	const Params6 m = repeat_params(s.mean);
	for (int k = 0; k < 6; k++) {
		sd[kParamUnit[k]] = s.std_dev[k];
		mean[kParam[k]] = m[k];
	}
	j["std"] = sd;
	j["mean"] = mean;
	j["n"] = s.runs.size();
	return j;
}

std::string repeat_text(const RepeatSummary &s)
{
	std::string out;
	char b[256];
	std::snprintf(b, sizeof b, "%zu runs (scanner -> vehicle; differences from run %s)\n",
		      s.runs.size(), s.runs[0].name.c_str());
	out += b;
	std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s\n", "run", "x_m", "y_m",
		      "z_m", "alpha_deg", "beta_deg", "gamma_deg");
	out += b;
	for (const RepeatRun &r : s.runs) {
		const Params6 p = repeat_params(r.pose);
		std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s\n", r.name.c_str(),
			      fixed_text(p[0], 4).c_str(), fixed_text(p[1], 4).c_str(), fixed_text(p[2], 4).c_str(),
			      fixed_text(wrap360(p[3]), 4).c_str(), fixed_text(wrap360(p[4]), 4).c_str(),
			      fixed_text(wrap360(p[5]), 4).c_str());
		out += b;
	}
	std::snprintf(b, sizeof b, "\n%-12s %10s %10s %10s %10s %10s %10s\n", "difference", "dx_mm",
		      "dy_mm", "dz_mm", "dalpha_deg", "dbeta_deg", "dgamma_deg");
	out += b;
	for (size_t i = 0; i < s.runs.size(); i++) {
		const Params6 &d = s.differences[i];
		std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s\n", s.runs[i].name.c_str(),
			      fixed_text(d[0], 2, true).c_str(), fixed_text(d[1], 2, true).c_str(),
			      fixed_text(d[2], 2, true).c_str(), fixed_text(d[3], 4, true).c_str(),
			      fixed_text(d[4], 4, true).c_str(), fixed_text(d[5], 4, true).c_str());
		out += b;
	}
	const Params6 &sd = s.std_dev;
	std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s   (mm, deg; n - 1)\n", "std",
		      fixed_text(sd[0], 2).c_str(), fixed_text(sd[1], 2).c_str(), fixed_text(sd[2], 2).c_str(),
		      fixed_text(sd[3], 4).c_str(), fixed_text(sd[4], 4).c_str(), fixed_text(sd[5], 4).c_str());
	out += "\n";
	out += b;
	const Params6 m = repeat_params(s.mean);
	std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s   (m, deg)\n", "mean",
		      fixed_text(m[0], 4).c_str(), fixed_text(m[1], 4).c_str(), fixed_text(m[2], 4).c_str(),
		      fixed_text(m[3], 4).c_str(), fixed_text(m[4], 4).c_str(), fixed_text(m[5], 4).c_str());
	out += b;
	return out;
}

}  // namespace lmscal
