// SPDX-License-Identifier: BSD-2-Clause
// cmd_cloud.cpp — `lmscal cloud`: raw recordings of one or more scanners
// into one binary PLY point cloud in the vehicle frame (docs/cloud.md).
#include "commands.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cloud_args.hpp"
#include "ply.hpp"
#include "recording.hpp"

#ifndef LMSCAL_VERSION
#define LMSCAL_VERSION "0"
#endif

namespace lmscal {

int cmd_cloud(int argc, char **argv)
{
	Common c;
	CliArgs a;
	if (cloud_parse_args(argc, argv, "cloud", {"--out", "--decimate"}, {}, &a) != 0) {
		std::fputs(kCloudUsage, stderr);
		return kExitUsage;
	}
	if (a.has("--help")) {
		std::fputs(kCloudUsage, stdout);
		return kExitOk;
	}
	const std::string out = a.get("--out");
	if (a.has("--decimate")) {
		std::uint64_t n;
		if (parse_uint(a.get("--decimate"), 1000000, &n) != 0 || n < 1) {
			fail_msg("cloud", "--decimate: want a whole number >= 1 (keep one scan in N)");
			std::fputs(kCloudUsage, stderr);
			return kExitUsage;
		}
		c.decimate = unsigned(n);
	}
	if (parse_common(a, "cloud", &c) != 0) {
		std::fputs(kCloudUsage, stderr);
		return kExitUsage;
	}
	if (out.empty()) {
		fail_msg("cloud", "--out FILE.ply is required");
		std::fputs(kCloudUsage, stderr);
		return kExitUsage;
	}
	// Open every recording before creating the output: a typo in a path
	// must not leave a half-written cloud behind.
	std::vector<std::unique_ptr<RecordingReader>> readers;
	std::string err;
	for (const auto &s : c.sources) {
		readers.emplace_back(new RecordingReader);
		if (readers.back()->open(s.path, &err) != 0) {
			fail_msg("cloud", err);
			return kExitError;
		}
	}
	std::vector<std::string> comments;
	comments.push_back(std::string("lmscal cloud ") + LMSCAL_VERSION);
	comments.push_back("frame vehicle (docs/method.md 2): x to the rear, z up, metres");
	comments.push_back("scan = the telegram's scan counter extended over 16-bit wraps; "
	                   "echo = k of DISTk; intensity = RSSIk, 0 when absent");
	for (std::size_t i = 0; i < c.sources.size(); ++i) {
		const Source &s = c.sources[i];
		comments.push_back("scanner " + std::to_string(i) + " " + s.name + " pose " +
		                   pose_text(s.pose) + " (" + s.pose_from + ") recording " +
		                   printable(s.path));
	}
	PlyWriter ply;
	if (ply.open(out, comments, &err) != 0) {
		fail_msg("cloud", err);
		return kExitError;
	}
	Progress progress("cloud");
	nlohmann::json summary = nlohmann::json::array();
	bool failed = false;
	for (std::size_t i = 0; i < c.sources.size() && !failed; ++i) {
		const Source &s = c.sources[i];
		RecordingReader &rd = *readers[i];
		BeamTable beams(s.pose);
		const std::uint64_t total = file_size(s.path);
		std::uint64_t points = 0, kept = 0, selected = 0;
		int r;
		while ((r = rd.next(&err)) == 1) {
			const std::uint32_t scan = rd.scan_counter_ext();
			if (scan < c.first || scan > c.last)
				continue;
			if (selected++ % c.decimate != 0)
				continue;
			++kept;
			std::size_t room = cloud_max_records(rd.scan());
			std::uint8_t *dst = ply.reserve(room, &err);
			if (!dst) {
				failed = true;
				break;
			}
			std::size_t n = cloud_scan_records(rd.scan(), beams, c.echo_mask, std::uint8_t(i),
			                                   scan, dst);
			ply.commit(n);
			points += n;
			progress.update(s.name, kept, points, rd.stats().bytes, total);
		}
		if (r < 0)
			failed = true;
		if (failed)
			break;
		progress.update(s.name, kept, points, rd.stats().bytes, total, true);
		progress.done();
		const RecordingStats &st = rd.stats();
		warn_stats("cloud", s, st);
		if (st.scans == 0) {
			fail_msg("cloud", s.path + ": no LMDscandata telegram in the recording");
			failed = true;
			err.clear();
			break;
		}
		nlohmann::json j = stats_json(s, st);
		j["scans_used"] = kept;
		j["points"] = points;
		summary.push_back(j);
	}
	if (failed) {
		if (!err.empty())
			fail_msg("cloud", err);
		std::string e2;
		ply.finish(&e2);
		::unlink(out.c_str());
		return kExitError;
	}
	if (ply.finish(&err) != 0) {
		fail_msg("cloud", err);
		return kExitError;
	}
	nlohmann::json j{{"out", out}, {"points", ply.count()}, {"scanners", summary}};
	std::printf("%s\n", j.dump().c_str());
	return kExitOk;
}


}  // namespace lmscal
