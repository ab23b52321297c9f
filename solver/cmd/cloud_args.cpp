// SPDX-License-Identifier: BSD-2-Clause
// cloud_args.cpp — what `lmscal cloud` and `lmscal ground` share: their
// common options, the poses of the named recordings, progress and counters.
#include "cloud_args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "ground_report.hpp"
#include "store.hpp"

namespace lmscal {

namespace {

int parse_range(const std::string &s, Common *c, std::string *err)
{
	std::size_t colon = s.find(':');
	std::string a = colon == std::string::npos ? s : s.substr(0, colon);
	std::string b = colon == std::string::npos ? s : s.substr(colon + 1);
	c->first = 0;
	c->last = UINT64_MAX;
	if ((!a.empty() && parse_uint(a, UINT32_MAX, &c->first) != 0) ||
	    (!b.empty() && parse_uint(b, UINT32_MAX, &c->last) != 0) || c->first > c->last) {
		*err = "--scans '" + s + "': want FIRST:LAST (scan counters, either may be empty, FIRST <= LAST)";
		return -1;
	}
	c->have_range = true;
	return 0;
}

int parse_echo(const std::string &s, unsigned *mask, std::string *err)
{
	if (s == "all") {
		*mask = kEchoAll;
		return 0;
	}
	std::uint64_t k;
	if (parse_uint(s, 5, &k) != 0 || k < 1) {
		*err = "--echo '" + s + "': want 1..5 or all";
		return -1;
	}
	*mask = 1u << (k - 1);
	return 0;
}

}  // namespace

const char kCloudUsage[] =
    "usage: lmscal cloud --out FILE.ply (--store DIR | --pose NAME=x,y,z,a,b,g ...)\n"
    "                    NAME[@V]=RECORDING ... [--scans FIRST:LAST] [--echo K|all] [--decimate N]\n";
const char kGroundUsage[] =
    "usage: lmscal ground (--store DIR | --pose NAME=x,y,z,a,b,g ...) NAME[@V]=RECORDING ...\n"
    "                     [--max-height-mm 10] [--max-tilt-deg 0.2] [--max-surface-mm 10]\n"
    "                     [--range-noise-mm 7]\n"
    "                     [--scans FIRST:LAST] [--echo K|all] [--json] [--report FILE.html]\n";

void fail_msg(const char *cmd, const std::string &msg)
{
	cli_fail(cmd, msg.c_str(), 0);
}

int parse_uint(const std::string &s, std::uint64_t max, std::uint64_t *out)
{
	if (s.empty() || s.size() > 20)
		return -1;
	for (char ch : s)
		if (ch < '0' || ch > '9')
			return -1;
	errno = 0;
	unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
	if (errno != 0 || v > max)
		return -1;
	*out = v;
	return 0;
}

int parse_double(const std::string &s, double *out)
{
	char *end = nullptr;
	errno = 0;
	double v = std::strtod(s.c_str(), &end);
	if (s.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
		return -1;
	*out = v;
	return 0;
}

const std::set<std::string> kCloudCommonValues = {"--store", "--scans", "--echo"};
const std::set<std::string> kCloudCommonMulti = {"--pose"};

int cloud_parse_args(int argc, char **argv, const char *cmd, const std::set<std::string> &value_opts,
                     const std::set<std::string> &flag_opts, CliArgs *a)
{
	std::set<std::string> values = kCloudCommonValues, flags = flag_opts;
	values.insert(value_opts.begin(), value_opts.end());
	flags.insert("--help");
	try {
		*a = cli_parse(argc, argv, values, flags, kCloudCommonMulti);
	} catch (const CliError &e) {
		fail_msg(cmd, e.what());
		return -1;
	}
	for (const auto &w : a->positional)
		if (w == "-h")
			a->flags.insert("--help");
	return 0;
}

int parse_common(const CliArgs &a, const char *cmd, Common *c)
{
	std::string err;
	c->store = a.get("--store");
	for (const auto &v : a.all("--pose")) {
		std::size_t eq = v.find('=');
		if (eq == std::string::npos || eq == 0) {
			fail_msg(cmd, "--pose '" + v + "': want NAME=x,y,z,alpha,beta,gamma");
			return -1;
		}
		c->poses.emplace_back(v.substr(0, eq), v.substr(eq + 1));
	}
	if (a.opts.count("--scans") && parse_range(a.get("--scans"), c, &err) != 0) {
		fail_msg(cmd, err);
		return -1;
	}
	if (a.opts.count("--echo") && parse_echo(a.get("--echo"), &c->echo_mask, &err) != 0) {
		fail_msg(cmd, err);
		return -1;
	}
	for (const auto &w : a.positional) {
		std::size_t eq = w.find('=');
		if (eq == std::string::npos || eq == 0 || eq + 1 == w.size()) {
			fail_msg(cmd, "'" + w + "': want NAME=RECORDING");
			return -1;
		}
		Source s;
		s.name = w.substr(0, eq);
		s.path = w.substr(eq + 1);
		std::size_t at = s.name.find('@');
		if (at != std::string::npos) {
			try {
				s.version = store_parse_version(s.name.substr(at + 1));
			} catch (const std::exception &e) {
				fail_msg(cmd, "'" + w + "': bad version: " + e.what());
				return -1;
			}
			s.name = s.name.substr(0, at);
		}
		if (!store_scanner_name_ok(s.name)) {
			fail_msg(cmd, "'" + s.name + "': scanner names are [a-z0-9_-]+");
			return -1;
		}
		c->sources.push_back(s);
	}
	if (c->sources.empty()) {
		fail_msg(cmd, "no NAME=RECORDING given");
		return -1;
	}
	if (c->sources.size() > 256) {
		fail_msg(cmd, "at most 256 scanners (the PLY scanner index is a uchar)");
		return -1;
	}
	for (std::size_t i = 0; i < c->sources.size(); ++i)
		for (std::size_t j = 0; j < i; ++j)
			if (c->sources[i].name == c->sources[j].name) {
				fail_msg(cmd, "scanner '" + c->sources[i].name + "' given twice");
				return -1;
			}
	// Extrinsics: --pose wins; otherwise the store; otherwise an error.
	for (const auto &p : c->poses) {
		auto it = std::find_if(c->sources.begin(), c->sources.end(),
		                       [&](const Source &s) { return s.name == p.first; });
		if (it == c->sources.end()) {
			fail_msg(cmd, "--pose " + p.first + ": no recording given for that scanner");
			return -1;
		}
		if (!it->pose_from.empty()) {
			fail_msg(cmd, "--pose " + p.first + " given twice");
			return -1;
		}
		if (it->version != 0) {
			fail_msg(cmd, p.first + ": both --pose and a store version @" +
			                  std::to_string(it->version));
			return -1;
		}
		if (pose_parse(p.second, &it->pose, &err) != 0) {
			fail_msg(cmd, "--pose " + p.first + ": " + err);
			return -1;
		}
		it->pose_from = "pose";
	}
	for (auto &s : c->sources) {
		if (!s.pose_from.empty())
			continue;
		if (c->store.empty()) {
			fail_msg(cmd, s.name + ": no extrinsics (give --pose " + s.name +
			                  "=x,y,z,alpha,beta,gamma or --store DIR)");
			return -1;
		}
		if (pose_from_store(c->store, s.name, s.version, &s.pose, &err) != 0) {
			fail_msg(cmd, s.name + ": " + err);
			return -1;
		}
		int v = s.version ? s.version : store_current(c->store, s.name);
		s.pose_from = "store " + store_version_label(v);
	}
	return 0;
}

std::uint64_t file_size(const std::string &path)
{
	FILE *f = std::fopen(path.c_str(), "rb");
	if (!f)
		return 0;
	std::fseek(f, 0, SEEK_END);
	long n = std::ftell(f);
	std::fclose(f);
	return n > 0 ? std::uint64_t(n) : 0;
}


std::string printable(const std::string &s)
{
	std::string o;
	for (char ch : s)
		o += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
	return o;
}

std::string pose_text(const Pose &p)
{
	char b[160];
	std::snprintf(b, sizeof b, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", p.x_m, p.y_m, p.z_m,
	              p.alpha_deg, p.beta_deg, p.gamma_deg);
	return b;
}

void warn_stats(const char *cmd, const Source &s, const RecordingStats &st)
{
	if (st.bad_scans)
		fail_msg(cmd, "warning: " + s.path + ": " + std::to_string(st.bad_scans) +
		                  " scan telegrams refused by the decoder (last: " + st.last_bad_reason + ")");
	if (st.skipped_bytes)
		fail_msg(cmd, "warning: " + s.path + ": " + std::to_string(st.skipped_bytes) +
		                  " bytes skipped while resynchronising (garbage or damaged frames)");
	if (st.trailing_bytes)
		fail_msg(cmd, "warning: " + s.path + ": " + std::to_string(st.trailing_bytes) +
		                  " bytes of an incomplete frame at the end");
}

nlohmann::json stats_json(const Source &s, const RecordingStats &st)
{
	return nlohmann::json{{"name", s.name},
	                      {"recording", s.path},
	                      {"extrinsics", s.pose_from},
	                      {"bytes", st.bytes},
	                      {"frames", st.frames},
	                      {"scans", st.scans},
	                      {"other_frames", st.other_frames},
	                      {"bad_scans", st.bad_scans},
	                      {"skipped_bytes", st.skipped_bytes},
	                      {"trailing_bytes", st.trailing_bytes}};
}

int ground_profile_section_from_recording(const std::string &recording, const std::string &name,
                                          const Pose &vehicle_T_scanner, double range_noise_mm,
                                          std::string *html, std::string *err,
                                          const Pose *vehicle_to_ts, double max_tilt_deg)
{
	std::vector<Eigen::Vector3d> pts;
	RecordingStats st;
	if (cloud_sample_recording(recording, vehicle_T_scanner, kGroundMaxPoints, &pts, &st, err) != 0)
		return -1;
	return ground_profile_section(pts, recording, st.scans, name, vehicle_T_scanner, range_noise_mm, html,
	                              err, vehicle_to_ts, max_tilt_deg);
}

}  // namespace lmscal
