// SPDX-License-Identifier: BSD-2-Clause
// cloud_args.hpp — what `lmscal cloud` and `lmscal ground` share: their
// usage, the options both take (--store, --pose, --scans, --echo and the
// NAME[@V]=RECORDING words), the poses of the named recordings, a progress
// line, the per-recording counters, and the ground section of the solve
// report from a recording.
#pragma once

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "recording.hpp"
#include "result.hpp"

namespace lmscal {

extern const char kCloudUsage[];
extern const char kGroundUsage[];

struct Source {
	std::string name;
	int version = 0;          // store version, 0 = current
	std::string path;
	Pose pose;
	std::string pose_from;    // "pose" or "store vNNNN"
};

struct Common {
	std::string store;
	std::vector<std::pair<std::string, std::string>> poses;   // name, text
	std::vector<Source> sources;
	bool have_range = false;
	std::uint64_t first = 0, last = UINT64_MAX;   // inclusive, extended scan counter
	unsigned echo_mask = kEchoAll;
	unsigned decimate = 1;
};

// "lmscal CMD: MSG" on stderr.
void fail_msg(const char *cmd, const std::string &msg);
// Decimal digits only, at most max: 0, else -1.
int parse_uint(const std::string &s, std::uint64_t max, std::uint64_t *out);
// A finite number: 0, else -1.
int parse_double(const std::string &s, double *out);

// The command line of cloud or ground through the subcommands' parser
// (cli.hpp): the shared options, the command's own (value_opts,
// flag_opts), --help and -h.  0, or -1 after printing why.
int cloud_parse_args(int argc, char **argv, const char *cmd, const std::set<std::string> &value_opts,
                     const std::set<std::string> &flag_opts, CliArgs *a);
// The options both commands share, from the parsed line, and every
// source's pose.  0, or -1 after printing why.
int parse_common(const CliArgs &a, const char *cmd, Common *c);

// A progress line on a terminal, redrawn at most 5 times a second.
class Progress {
public:
	explicit Progress(const char *cmd) : cmd_(cmd), tty_(isatty(STDERR_FILENO) == 1) {}
	~Progress() { done(); }
	// force: draw even within 0.2 s of the last line (the final figures).
	void update(const std::string &name, std::uint64_t scans, std::uint64_t points,
	            std::uint64_t bytes, std::uint64_t total, bool force = false)
	{
		if (!tty_)
			return;
		timespec now;
		clock_gettime(CLOCK_MONOTONIC, &now);
		double t = double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
		if (shown_ && !force && t - last_ < 0.2)
			return;
		last_ = t;
		shown_ = true;
		int pct = total ? int(100.0 * double(bytes) / double(total)) : 0;
		std::fprintf(stderr, "\rlmscal %s: %s %3d%%  %" PRIu64 " scans  %" PRIu64 " points\x1b[K",
		             cmd_, name.c_str(), pct, scans, points);
		std::fflush(stderr);
	}
	void done()
	{
		if (tty_ && shown_) {
			std::fputc('\n', stderr);
			shown_ = false;
		}
	}

private:
	const char *cmd_;
	bool tty_;
	bool shown_ = false;
	double last_ = 0;
};

// Bytes in the file, 0 when unknown (the progress line's 100 %).
std::uint64_t file_size(const std::string &path);
// Keeps only printable ASCII so a file name cannot break a PLY header line.
std::string printable(const std::string &s);
// "x,y,z,alpha,beta,gamma" with 6 decimals.
std::string pose_text(const Pose &p);
// Warnings for what the reader skipped in s's recording.
void warn_stats(const char *cmd, const Source &s, const RecordingStats &st);
// The counters of one recording for the JSON output.
nlohmann::json stats_json(const Source &s, const RecordingStats &st);

// The ground section of the solve report (ground_report.hpp) from a
// recording: its bounded vehicle-frame sample, fitted and drawn.  0, or -1
// with *err naming the recording (unreadable, no scans, no ground).
int ground_profile_section_from_recording(const std::string &recording, const std::string &name,
                                          const Pose &vehicle_T_scanner, double range_noise_mm,
                                          std::string *html, std::string *err,
                                          const Pose *vehicle_to_ts = nullptr, double max_tilt_deg = 0.2);

}  // namespace lmscal
