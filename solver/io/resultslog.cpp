// SPDX-License-Identifier: BSD-2-Clause
// resultslog.cpp — results log reader (nlohmann-json per line) and the merge of
// duplicate fixes.
#include "resultslog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

#include "error.hpp"
#include "survey.hpp"
#include "survey_read.hpp"

namespace lmscal {

namespace {

constexpr double kMergeSlack_m = 0.002;   // placement repeatability on top of the sigmas

// A field the daemon wrote as null (a value it could not compute): that
// fix cannot be used, the rest of the log can.
struct NullField {
	const char *key;
};

double num_field(const std::string &file, long line, const nlohmann::json &j, const char *key)
{
	auto it = j.find(key);
	if (it == j.end())
		input_fail(file, line, key, "missing in sphere record");
	if (it->is_null())
		throw NullField{key};
	if (!it->is_number())
		input_fail(file, line, key, "not a number");
	double v = it->get<double>();
	if (!std::isfinite(v))
		input_fail(file, line, key, "not finite");
	return v;
}

// Counters are integers that a 64-bit long holds exactly.
long int_field(const std::string &file, long line, const nlohmann::json &j, const char *key)
{
	const double v = num_field(file, line, j, key);
	if (v < 0 || v > 9.0e15 || v != std::floor(v))
		input_fail(file, line, key, "not a non-negative integer");
	return (long)v;
}

std::string str_field(const std::string &file, long line, const nlohmann::json &j, const char *key)
{
	auto it = j.find(key);
	if (it == j.end())
		input_fail(file, line, key, "missing in sphere record");
	if (it->is_null())
		throw NullField{key};
	if (!it->is_string())
		input_fail(file, line, key, "not a string");
	return it->get<std::string>();
}

}  // namespace

std::vector<SphereFix> spheres_parse(const std::string &name, const std::string &text,
				     const std::string &scanner, std::vector<std::string> *warnings)
{
	std::vector<std::string> lines;
	size_t pos = 0;
	while (pos < text.size()) {
		size_t nl = text.find('\n', pos);
		if (nl == std::string::npos) {
			lines.push_back(text.substr(pos));
			break;
		}
		lines.push_back(text.substr(pos, nl - pos));
		pos = nl + 1;
	}
	// A torn write (a crash mid-record) leaves a line that is a prefix of a
	// record.  It is the last line, or, once the daemon has restarted and
	// fenced it off with a newline, any line; either way it does not end
	// with '}'.  A line that does end with '}' and still does not parse is
	// damage, not a torn write, and is an error.
	long last = (long)lines.size() - 1;
	while (last >= 0 && lines[last].find_first_not_of(" \t\r") == std::string::npos)
		--last;
	std::map<std::string, SphereFix> by_id;
	std::vector<std::string> order;
	for (long i = 0; i <= last; ++i) {
		const long ln = i + 1;
		const std::string &l = lines[i];
		if (l.find_first_not_of(" \t\r") == std::string::npos)
			continue;
		nlohmann::json j = nlohmann::json::parse(l, nullptr, false);
		if (j.is_discarded() || !j.is_object()) {
			const size_t end = l.find_last_not_of(" \t\r");
			const bool torn = j.is_discarded() && l[end] != '}';
			if (i == last || torn) {
				if (warnings)
					warnings->push_back(input_where(name, ln, "",
						i == last ? "torn or unparseable last line skipped"
							  : "torn line (an interrupted write) skipped"));
				continue;
			}
			input_fail(name, ln, "", "not a JSON object");
		}
		auto ev = j.find("event");
		if (ev == j.end() || !ev->is_string())
			input_fail(name, ln, "event", "missing or not a string");
		if (*ev != "sphere")
			continue;
		auto sc = j.find("scanner");
		if (sc == j.end() || !sc->is_string())
			input_fail(name, ln, "scanner", "missing or not a string");
		if (*sc != scanner)
			continue;
		SphereFix f;
		f.line = ln;
		auto idit = j.find("id");
		if (idit == j.end())
			input_fail(name, ln, "id", "missing in sphere record");
		if (idit->is_null()) {
			if (warnings)
				warnings->push_back(input_where(name, ln, "id", "null; sphere record skipped"));
			continue;
		}
		if (idit->is_number_integer())
			f.id = std::to_string(idit->get<long long>());
		else if (idit->is_string() && !idit->get<std::string>().empty())
			f.id = idit->get<std::string>();
		else
			input_fail(name, ln, "id", "not an integer or string");
		f.ids = {f.id};
		try {
			// In order, so that a message names the first bad field.
			const double x = num_field(name, ln, j, "x"), y = num_field(name, ln, j, "y"),
				     z = num_field(name, ln, j, "z");
			f.xyz_m = Eigen::Vector3d(x, y, z);
			const double sx = num_field(name, ln, j, "sigma_x"), sy = num_field(name, ln, j, "sigma_y"),
				     sz = num_field(name, ln, j, "sigma_z");
			f.sigma_m = Eigen::Vector3d(sx, sy, sz);
			if (f.sigma_m.minCoeff() < 0)
				input_fail(name, ln, "sigma_x/y/z", "negative standard error");
			f.r_m = num_field(name, ln, j, "r");
			f.s_m = num_field(name, ln, j, "s");
			f.scans = int_field(name, ln, j, "scans");
			f.points = num_field(name, ln, j, "points");
			f.rms_m = num_field(name, ln, j, "rms");
			f.first_scan = int_field(name, ln, j, "first_scan");
			f.last_scan = int_field(name, ln, j, "last_scan");
			f.quality = str_field(name, ln, j, "quality");
			f.state = str_field(name, ln, j, "state");
			f.time = str_field(name, ln, j, "time");
			// Only in final records; readers ignore values they do not know.
			auto e = j.find("end");
			if (e != j.end() && e->is_string())
				f.end = e->get<std::string>();
		} catch (const NullField &nf) {
			f.null_field = nf.key;
		}
		auto known = by_id.find(f.id);
		if (known == by_id.end()) {
			order.push_back(f.id);
			f.first_time = f.time;
		} else {
			f.first_time = known->second.first_time;
		}
		by_id[f.id] = f;   // the last record per id is the answer
	}
	std::vector<SphereFix> out;
	for (const auto &id : order) {
		const SphereFix &f = by_id[id];
		if (!f.null_field.empty()) {
			if (warnings)
				warnings->push_back(input_where(name, f.line, f.null_field,
					"null; sphere " + id + " not usable, skipped"));
			continue;
		}
		if (f.state != "locked" && f.state != "update" && f.state != "final") {
			if (warnings)
				warnings->push_back(input_where(name, f.line, "state",
					"sphere " + id + " skipped, state '" + f.state + "'"));
			continue;
		}
		if (f.quality == "poor" && warnings)
			warnings->push_back(input_where(name, f.line, "quality",
				"sphere " + id + " has quality 'poor'; used"));
		out.push_back(f);
	}
	return out;
}

std::vector<SphereFix> spheres_read(const std::string &path, const std::string &scanner,
				    std::vector<std::string> *warnings)
{
	return spheres_parse(path, read_text_file(path), scanner, warnings);
}

static std::string fmt_mm(double d_m)
{
	char buf[32];
	std::snprintf(buf, sizeof buf, "%.1f mm", d_m * 1e3);
	return buf;
}

std::vector<SphereFix> spheres_merge(const std::vector<SphereFix> &fixes,
				     std::vector<std::string> *warnings)
{
	auto same_place = [](const SphereFix &a, const SphereFix &b) {
		const double tol = 3 * std::sqrt(a.sigma_m.squaredNorm() + b.sigma_m.squaredNorm()) + kMergeSlack_m;
		return (a.xyz_m - b.xyz_m).norm() < tol;
	};
	std::vector<SphereFix> out;
	std::vector<Eigen::Vector3d> wsum, wx;   // Σ 1/σ², Σ x/σ² per axis
	for (size_t i = 0; i < fixes.size(); ++i) {
		const SphereFix &f = fixes[i];
		if (f.end == "moved") {
			// A sphere nudged by millimetres: its new place, fused from
			// its own scans, is the one the survey measured afterwards.
			size_t later = i + 1;
			while (later < fixes.size() && !same_place(f, fixes[later]))
				++later;
			if (later < fixes.size()) {
				if (warnings)
					warnings->push_back("spheres: fix " + f.id + " ended 'moved' and fix " +
							    fixes[later].id + " is its new place " +
							    fmt_mm((f.xyz_m - fixes[later].xyz_m).norm()) +
							    " away; fix " + f.id + " not used");
				continue;
			}
		}
		bool merged = false;
		for (size_t k = 0; k < out.size() && !merged; ++k) {
			if (out[k].end == "moved" || f.end == "moved" || !same_place(out[k], f))
				continue;
			for (int a = 0; a < 3; ++a) {
				// A zero sigma would be infinite weight: floor at 1 µm.
				const double s = std::max(f.sigma_m(a), 1e-6);
				wsum[k](a) += 1 / (s * s);
				wx[k](a) += f.xyz_m(a) / (s * s);
				out[k].xyz_m(a) = wx[k](a) / wsum[k](a);
				out[k].sigma_m(a) = 1 / std::sqrt(wsum[k](a));
			}
			out[k].ids.push_back(f.id);
			out[k].scans += f.scans;
			if (f.quality == "poor")
				out[k].quality = "poor";
			if (warnings)
				warnings->push_back("spheres: fixes " + out[k].ids.front() + " and " + f.id +
						    " are the same sphere; merged");
			merged = true;
		}
		if (merged)
			continue;
		out.push_back(f);
		Eigen::Vector3d ws, xs;
		for (int a = 0; a < 3; ++a) {
			const double s = std::max(f.sigma_m(a), 1e-6);
			ws(a) = 1 / (s * s);
			xs(a) = f.xyz_m(a) / (s * s);
		}
		wsum.push_back(ws);
		wx.push_back(xs);
	}
	return out;
}

}  // namespace lmscal
