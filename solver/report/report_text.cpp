// SPDX-License-Identifier: BSD-2-Clause
// report_text.cpp — fixed-width text tables of a SolveResult.
#include "report_text.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "report_network.hpp"

namespace lmscal {

std::string fixed_text(double v, int decimals, bool sign, const char *missing)
{
	if (!std::isfinite(v))
		return missing;
	char b[64];
	std::snprintf(b, sizeof b, sign ? "%+.*f" : "%.*f", decimals, v);
	return b;
}

namespace {

std::string fmt(const char *f, double a, double b)
{
	char buf[64];
	std::snprintf(buf, sizeof buf, f, a, b);
	return buf;
}

}  // namespace

std::string evidence_time_span(const PointEvidence &e)
{
	if (e.first_time.empty() || e.first_time == e.time)
		return e.time;
	return e.first_time + " to " + e.time;
}

std::string report_text_evidence(const SolveResult &r)
{
	std::ostringstream out;
	if (!r.points.empty()) {
		out << "common points, where each came from\n";
		for (const auto &c : r.points) {
			const PointEvidence &e = c.evidence;
			char buf[400];
			std::string merged;
			if (e.merged_ids.size() > 1) {
				merged = " merged from";
				for (const auto &m : e.merged_ids)
					merged += " #" + m;
			}
			if (e.kind == "sphere") {
				const std::string when = evidence_time_span(e);
				std::snprintf(buf, sizeof buf,
					      "%-12s fix %s #%s%s (%s), %ld scans (%ld-%ld), %.1f points/scan, RMS %.1f mm, "
					      "sigma %.2f %.2f %.2f mm, %s, %s\n",
					      c.id.c_str(), e.scanner.c_str(), e.fix_id.c_str(), merged.c_str(), e.source.c_str(), e.scans,
					      e.first_scan, e.last_scan, e.points_per_scan, e.rms_m * 1e3, e.sigma_m[0] * 1e3,
					      e.sigma_m[1] * 1e3, e.sigma_m[2] * 1e3, e.quality.c_str(), when.c_str());
			} else if (!e.kind.empty())
				std::snprintf(buf, sizeof buf, "%-12s %s %s, sigma %.1f mm\n", c.id.c_str(),
					      e.kind == "points" ? "points file" : "vehicle file", e.source.c_str(),
					      e.sigma_used_m[0] * 1e3);
			else
				std::snprintf(buf, sizeof buf, "%-12s (not recorded)\n", c.id.c_str());
			out << buf;
		}
	}
	return out.str();
}

std::string report_text_checks(const SolveResult &r)
{
	std::ostringstream out;
	for (const auto &c : r.checks) {
		out << (c.ok ? "  ok    " : "  FAIL  ") << c.name << ": " << c.message << "\n";
		if (!c.basis.empty())
			out << "          limits: " << c.basis << "\n";
		for (const auto &it : c.items) {
			char buf[200];
			const bool lo = std::isfinite(it.lo), hi = std::isfinite(it.hi);
			const char *u = it.unit.c_str();
			if (lo && hi)
				std::snprintf(buf, sizeof buf, "          %-26s %12.4f %-3s in [%.4f, %.4f]  %s\n", it.name.c_str(),
					      it.value, u, it.lo, it.hi, it.ok ? "ok" : "FAIL");
			else if (hi)
				std::snprintf(buf, sizeof buf, "          %-26s %12.4f %-3s <= %.4f  %s\n", it.name.c_str(), it.value,
					      u, it.hi, it.ok ? "ok" : "FAIL");
			else
				std::snprintf(buf, sizeof buf, "          %-26s %12.4f %-3s (not checked)\n", it.name.c_str(),
					      it.value, u);
			out << buf;
		}
	}
	return out.str();
}

std::string report_text_input_notes(const SolveResult &r)
{
	if (r.input_notes.empty())
		return "";
	std::string s = "notes on the inputs:\n";
	for (const auto &n : r.input_notes)
		s += "  " + n + "\n";
	return s;
}

void report_text_write(std::ostream &out, const SolveResult &r)
{
	out << "lmscal solve: scanner " << r.scanner;
	if (!r.software_version.empty())
		out << " (lmscal " << r.software_version << ")";
	if (!r.time_utc.empty())
		out << " " << r.time_utc;
	out << "\n\n";
	out << "                  vehicle -> TS           scanner -> TS           scanner -> vehicle\n";
	out << "                  value       sigma       value       sigma       value       sigma\n";
	const PoseEstimate *pe[3] = {&r.vehicle_to_ts, &r.scanner_to_ts, &r.extrinsics};
	static const char *const names[6] = {"x (m)", "y (m)", "z (m)", "alpha (deg)", "beta (deg)",
					     "gamma (deg)"};
	for (int k = 0; k < 6; ++k) {
		char buf[32];
		std::snprintf(buf, sizeof buf, "%-14s", names[k]);
		out << buf;
		for (int c = 0; c < 3; ++c) {
			const Pose &v = pe[c]->value, &s = pe[c]->sigma;
			double val = 0, sig = 0;
			switch (k) {
			case 0: val = v.x_m; sig = s.x_m; break;
			case 1: val = v.y_m; sig = s.y_m; break;
			case 2: val = v.z_m; sig = s.z_m; break;
			case 3: val = v.alpha_deg; sig = s.alpha_deg; break;
			case 4: val = v.beta_deg; sig = s.beta_deg; break;
			default: val = v.gamma_deg; sig = s.gamma_deg; break;
			}
			out << fmt(k < 3 ? " %10.4f  %10.4f" : " %10.4f  %10.4f", val, sig);
		}
		out << "\n";
	}
	if (r.scale_estimated) {
		auto it = r.settings.find("scale_sigma");
		double ss = it == r.settings.end() ? 0 : it->second;
		char buf[120];
		std::snprintf(buf, sizeof buf, "scale (scanner -> TS, estimated): %.6f ± %.6f\n", r.scale, ss);
		out << buf;
	} else {
		out << "scale: 1 (rigid fit)\n";
	}
	{
		auto it = r.settings.find("covariance_a_posteriori");
		const bool post = it != r.settings.end() && it->second != 0;
		out << "sigmas: " << (post ? "a posteriori (sigma0^2 N^-1)" : "a priori (N^-1, the stated precisions)")
		    << ", propagated to the extrinsics from the roof points and the scanner -> TS fit\n";
	}
	out << "\nresiduals, observed - fitted in the TS frame (mm)\n";
	out << "id              dx       dy       dz      |v|        w\n";
	for (const auto &res : r.residuals) {
		char buf[160];
		std::snprintf(buf, sizeof buf, "%-12s %7.1f  %7.1f  %7.1f  %7.1f  %7.2f\n", res.id.c_str(),
			      res.dx_mm, res.dy_mm, res.dz_mm, res.norm_mm, res.standardised);
		out << buf;
	}
	{
		char buf[160];
		std::snprintf(buf, sizeof buf, "RMS %.1f mm (3D), sigma0 %.3f, redundancy %d\n", r.rms_mm,
			      r.sigma0, r.redundancy);
		out << buf;
	}
	const std::string network = report_network_text(r.network);
	if (!network.empty())
		out << "\n" << network;
	const std::string notes = report_text_input_notes(r);
	if (!notes.empty())
		out << "\n" << notes;
	out << "\n" << report_text_evidence(r);
	out << "\nchecks\n" << report_text_checks(r);
	out << "\nresult: " << (r.flagged ? "FLAGGED (exit 3)" : "accepted") << "\n";
	if (r.version > 0) {
		out << "stored as version " << r.version;
		if (r.supersedes > 0)
			out << ", superseding version " << r.supersedes;
		out << (r.flagged ? " (flagged: not made current)" : "") << "\n";
	}
}

}  // namespace lmscal
