// SPDX-License-Identifier: BSD-2-Clause
// repeat.cpp — repeatability statistics (docs/method.md §8), the runs CSV reader
// and the `repeat` subcommand.
#include "repeat.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include "commands.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "report_html.hpp"
#include "store.hpp"

namespace lmscal {

namespace {

const char *const kParam[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
const char *const kParamUnit[6] = {"x_mm", "y_mm", "z_mm", "alpha_deg", "beta_deg", "gamma_deg"};

Params6 params_of(const Pose &p)
{
	return {p.x_m, p.y_m, p.z_m, p.alpha_deg, p.beta_deg, p.gamma_deg};
}

std::string trim(const std::string &s)
{
	size_t a = 0, b = s.size();
	while (a < b && (s[a] == ' ' || s[a] == '\t'))
		a++;
	while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r'))
		b--;
	return s.substr(a, b - a);
}

std::vector<std::string> split_commas(const std::string &line)
{
	std::vector<std::string> out;
	size_t start = 0;
	for (;;) {
		const size_t c = line.find(',', start);
		out.push_back(trim(line.substr(start, c == std::string::npos ? std::string::npos : c - start)));
		if (c == std::string::npos)
			break;
		start = c + 1;
	}
	return out;
}

std::string fixed(double v, int decimals, bool sign = false)
{
	if (!std::isfinite(v))
		return "-";
	char b[64];
	std::snprintf(b, sizeof b, sign ? "%+.*f" : "%.*f", decimals, v);
	return b;
}

}  // namespace

RepeatSummary repeat_compute(const std::vector<RepeatRun> &runs)
{
	if (runs.size() < 2)
		throw std::invalid_argument("repeatability needs at least 2 runs, got " +
					    std::to_string(runs.size()));
	RepeatSummary s;
	s.runs = runs;
	const size_t n = runs.size();
	const Params6 first = params_of(runs[0].pose);
	// Each parameter on one branch: translations in mm, angles continued
	// from the first run's value so that 359.55° and 0.51° are 0.96° apart.
	std::vector<Params6> cont(n);
	for (size_t i = 0; i < n; i++) {
		const Params6 p = params_of(runs[i].pose);
		Params6 d{};
		for (int k = 0; k < 6; k++) {
			if (k < 3) {
				d[k] = (p[k] - first[k]) * 1000.0;
				cont[i][k] = p[k] * 1000.0;
			} else {
				d[k] = wrap180(p[k] - first[k]);
				cont[i][k] = first[k] + d[k];
			}
		}
		s.differences.push_back(d);
	}
	Params6 mean{};
	for (int k = 0; k < 6; k++) {
		double sum = 0;
		for (size_t i = 0; i < n; i++)
			sum += cont[i][k];
		mean[k] = sum / (double)n;
		double ss = 0;   // two passes: the values are large next to their spread
		for (size_t i = 0; i < n; i++)
			ss += (cont[i][k] - mean[k]) * (cont[i][k] - mean[k]);
		s.std_dev[k] = std::sqrt(ss / (double)(n - 1));
	}
	s.mean.x_m = mean[0] / 1000.0;
	s.mean.y_m = mean[1] / 1000.0;
	s.mean.z_m = mean[2] / 1000.0;
	s.mean.alpha_deg = wrap360(mean[3]);
	s.mean.beta_deg = wrap360(mean[4]);
	s.mean.gamma_deg = wrap360(mean[5]);
	return s;
}

std::vector<RepeatRun> repeat_read_csv(const std::string &path)
{
	errno = 0;
	std::ifstream in(path, std::ios::binary);
	if (!in)
		input_fail(path, 0, "", errno ? std::strerror(errno) : "cannot open");
	std::string line;
	long lineno = 0;
	std::map<std::string, size_t> col;   // column name -> index
	size_t ncols = 0;
	std::vector<RepeatRun> runs;
	std::set<std::string> names;
	while (std::getline(in, line)) {
		lineno++;
		if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
			line.erase(0, 3);   // UTF-8 byte order mark from spreadsheet exports
		const std::string t = trim(line);
		if (t.empty() || t[0] == '#')
			continue;
		const std::vector<std::string> f = split_commas(t);
		if (col.empty()) {
			for (size_t i = 0; i < f.size(); i++) {
				std::string name = f[i];
				for (char &c : name)
					c = (char)std::tolower((unsigned char)c);
				static const std::set<std::string> known = {"run", "x", "y", "z",
									    "alpha", "beta", "gamma"};
				if (!known.count(name))
					input_fail(path, lineno, "header",
						   "unknown column '" + f[i] + "' (want run,x,y,z,alpha,beta,gamma)");
				if (col.count(name))
					input_fail(path, lineno, "header", "column '" + name + "' twice");
				col[name] = i;
			}
			for (const char *need : {"run", "x", "y", "z", "alpha", "beta", "gamma"})
				if (!col.count(need))
					input_fail(path, lineno, "header",
						   std::string("missing column '") + need +
							   "' (header run,x,y,z,alpha,beta,gamma required)");
			ncols = f.size();
			continue;
		}
		if (f.size() != ncols)
			input_fail(path, lineno, "", std::to_string(f.size()) + " fields, header has " +
							     std::to_string(ncols));
		RepeatRun r;
		r.name = f[col["run"]];
		if (r.name.empty())
			input_fail(path, lineno, "run", "empty");
		if (!names.insert(r.name).second)
			input_fail(path, lineno, "run", "'" + r.name + "' appears twice");
		double v[6];
		for (int k = 0; k < 6; k++) {
			const std::string &s = f[col[kParam[k]]];
			char *end = nullptr;
			errno = 0;
			v[k] = std::strtod(s.c_str(), &end);
			if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v[k]))
				input_fail(path, lineno, kParam[k], "'" + s + "' is not a number");
		}
		r.pose.x_m = v[0];
		r.pose.y_m = v[1];
		r.pose.z_m = v[2];
		r.pose.alpha_deg = v[3];
		r.pose.beta_deg = v[4];
		r.pose.gamma_deg = v[5];
		runs.push_back(r);
	}
	if (in.bad())
		input_fail(path, lineno, "", "read error");
	if (col.empty())
		input_fail(path, lineno, "header", "no header run,x,y,z,alpha,beta,gamma");
	return runs;
}

nlohmann::json repeat_json(const RepeatSummary &s)
{
	nlohmann::json j;
	nlohmann::json runs = nlohmann::json::array(), diffs = nlohmann::json::array();
	for (size_t i = 0; i < s.runs.size(); i++) {
		const Params6 p = params_of(s.runs[i].pose);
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
	const Params6 m = params_of(s.mean);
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
		const Params6 p = params_of(r.pose);
		std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s\n", r.name.c_str(),
			      fixed(p[0], 4).c_str(), fixed(p[1], 4).c_str(), fixed(p[2], 4).c_str(),
			      fixed(wrap360(p[3]), 4).c_str(), fixed(wrap360(p[4]), 4).c_str(),
			      fixed(wrap360(p[5]), 4).c_str());
		out += b;
	}
	std::snprintf(b, sizeof b, "\n%-12s %10s %10s %10s %10s %10s %10s\n", "difference", "dx_mm",
		      "dy_mm", "dz_mm", "dalpha_deg", "dbeta_deg", "dgamma_deg");
	out += b;
	for (size_t i = 0; i < s.runs.size(); i++) {
		const Params6 &d = s.differences[i];
		std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s\n", s.runs[i].name.c_str(),
			      fixed(d[0], 2, true).c_str(), fixed(d[1], 2, true).c_str(),
			      fixed(d[2], 2, true).c_str(), fixed(d[3], 4, true).c_str(),
			      fixed(d[4], 4, true).c_str(), fixed(d[5], 4, true).c_str());
		out += b;
	}
	const Params6 &sd = s.std_dev;
	std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s   (mm, deg; n - 1)\n", "std",
		      fixed(sd[0], 2).c_str(), fixed(sd[1], 2).c_str(), fixed(sd[2], 2).c_str(),
		      fixed(sd[3], 4).c_str(), fixed(sd[4], 4).c_str(), fixed(sd[5], 4).c_str());
	out += "\n";
	out += b;
	const Params6 m = params_of(s.mean);
	std::snprintf(b, sizeof b, "%-12s %10s %10s %10s %10s %10s %10s   (m, deg)\n", "mean",
		      fixed(m[0], 4).c_str(), fixed(m[1], 4).c_str(), fixed(m[2], 4).c_str(),
		      fixed(m[3], 4).c_str(), fixed(m[4], 4).c_str(), fixed(m[5], 4).c_str());
	out += b;
	return out;
}

int cmd_repeat(int argc, char **argv)
{
	static const char kUsage[] =
		"usage: lmscal repeat (--store DIR --scanner NAME V1 V2 ... | --runs FILE.csv)\n"
		"                     [--json] [--report FILE.html]\n";
	CliArgs a;
	try {
		a = cli_parse(argc, argv, {"--store", "--scanner", "--runs", "--report"}, {"--json"});
		const bool from_store = a.has("--store") || a.has("--scanner");
		if (from_store == a.has("--runs"))
			throw std::invalid_argument("give either --store DIR --scanner NAME V1 V2 ... or --runs FILE.csv");
		if (from_store) {
			if (!a.has("--store") || !a.has("--scanner"))
				throw std::invalid_argument("--store DIR and --scanner NAME go together");
			if (!store_scanner_name_ok(a.get("--scanner")))
				throw std::invalid_argument("--scanner '" + a.get("--scanner") + "': not of [a-z0-9_-]+");
			if (a.positional.size() < 2)
				throw std::invalid_argument("name at least two versions");
			for (const std::string &v : a.positional)
				store_parse_version(v);
		} else if (!a.positional.empty()) {
			throw std::invalid_argument("unexpected argument '" + a.positional[0] + "'");
		}
	} catch (const std::invalid_argument &e) {
		std::fprintf(stderr, "lmscal repeat: %s\n%s", e.what(), kUsage);
		return kExitUsage;
	}
	try {
		std::vector<RepeatRun> runs;
		std::string title;
		if (a.has("--runs")) {
			runs = repeat_read_csv(a.get("--runs"));
			title = a.get("--runs");
		} else {
			const std::string dir = a.get("--store"), scanner = a.get("--scanner");
			title = "scanner " + scanner;
			std::set<int> seen;
			for (const std::string &vs : a.positional) {
				const int v = store_parse_version(vs);
				if (!seen.insert(v).second)
					throw std::runtime_error(store_version_label(v) + " named twice");
				const SolveResult r = store_load(dir, scanner, v);
				if (r.flagged)
					std::fprintf(stderr, "lmscal repeat: warning: %s is flagged (failed checks)\n",
						     store_version_label(v).c_str());
				runs.push_back({store_version_label(v), r.extrinsics.value});
			}
		}
		if (runs.size() < 2)
			throw std::runtime_error((a.has("--runs") ? a.get("--runs") + ": " : std::string()) +
						 "repeatability needs at least 2 runs, got " +
						 std::to_string(runs.size()));
		const RepeatSummary s = repeat_compute(runs);
		if (a.has("--report"))
			report_html_repeat_write(a.get("--report"), s, title);
		if (a.has("--json"))
			std::printf("%s\n", repeat_json(s).dump().c_str());
		else
			std::fputs(repeat_text(s).c_str(), stdout);
	} catch (const std::runtime_error &e) {
		std::fprintf(stderr, "lmscal repeat: %s\n", e.what());
		return kExitError;
	} catch (const std::invalid_argument &e) {
		std::fprintf(stderr, "lmscal repeat: %s\n", e.what());
		return kExitError;
	}
	return 0;
}

}  // namespace lmscal
