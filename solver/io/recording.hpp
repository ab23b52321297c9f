// SPDX-License-Identifier: BSD-2-Clause
// recording.hpp — the scanner's raw device->host CoLa-B recordings read as
// decoded scans, and what `lmscal cloud`, `lmscal ground` and the solve
// report build on them: the streaming recording reader, the fused beam
// tables, the polar mapping of docs/method.md §2, the bounded point sample,
// and the poses they map with (from the command line or the version store).
// The telegram decoding is proto/lmd.c's; nothing here knows byte offsets.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "result.hpp"
#include "rigid.hpp"

// lmd.h declares a function lmd_channel() beside struct lmd_channel; in C++
// the function hides the struct's name (write `struct lmd_channel`), which
// -Wshadow reports inside the C header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
extern "C" {
#include "cola.h"
#include "lmd.h"
}
#pragma GCC diagnostic pop

namespace lmscal {

// docs/method.md §2: a beam with telegram angle θ and range r is the scanner-frame
// point (−r·cos θ, 0, −r·sin θ).  The one place this mapping is written.
inline Eigen::Vector3d scanner_point_from_polar(double range_m, double angle_deg)
{
	const double th = angle_deg * (3.14159265358979323846 / 180.0);
	return Eigen::Vector3d(-range_m * std::cos(th), 0.0, -range_m * std::sin(th));
}

// Smallest range the device reports as a real echo (docs/cola-b.md §3: DIST 0 no
// echo, 1 dazzled, 4…15 reserved), in mm after scale and offset.
constexpr double kMinValidRangeMm = 16.0;

// "x,y,z,alpha,beta,gamma" (metres, degrees) into p.  0 / -1 with *err.
int pose_parse(const std::string &text, Pose *p, std::string *err);

// The extrinsics of scanner in the version store dir: version > 0, or the
// accepted (`current`) one when version == 0.  0 / -1 with *err.
int pose_from_store(const std::string &dir, const std::string &scanner, int version, Pose *p,
                    std::string *err);

// Counters of one recording (what was read, what was skipped and why).
struct RecordingStats {
	std::uint64_t bytes = 0;          // bytes read from the file
	std::uint64_t frames = 0;         // verified CoLa-B frames
	std::uint64_t scans = 0;          // LMDscandata decoded
	std::uint64_t other_frames = 0;   // good frames that are not scans (answers, events)
	std::uint64_t bad_scans = 0;      // LMDscandata frames the decoder refused
	std::uint64_t skipped_bytes = 0;  // resynchronisation (garbage, bad XOR, bad LEN)
	std::uint64_t trailing_bytes = 0; // an incomplete frame at the end of the file
	std::string last_bad_reason;      // the decoder's reason for the last refusal
};

// Reads one recording with a fixed buffer and yields its decoded scans in
// file order.  Memory does not depend on the file's length.
class RecordingReader {
public:
	RecordingReader();
	~RecordingReader();
	RecordingReader(const RecordingReader &) = delete;
	RecordingReader &operator=(const RecordingReader &) = delete;

	int open(const std::string &path, std::string *err);   // 0 / -1
	// 1: a scan is in scan(); 0: end of file; -1: read error (*err).
	int next(std::string *err);
	const lmd_scan &scan() const { return *scan_; }
	// The telegram's 16-bit scan counter extended over wraps: the first
	// scan keeps its value, each later one adds its step modulo 2^16.
	std::uint32_t scan_counter_ext() const { return scan_ext_; }
	const RecordingStats &stats() const { return stats_; }
	const std::string &path() const { return path_; }

private:
	int fill(std::string *err);

	static constexpr std::size_t kReadChunk = 65536;
	int fd_ = -1;
	bool eof_ = false;
	std::string path_;
	std::unique_ptr<cola_deframer> deframer_;
	std::unique_ptr<lmd_scan> scan_;
	std::vector<std::uint8_t> chunk_;
	std::size_t chunk_len_ = 0, chunk_pos_ = 0;
	bool have_counter_ = false;
	std::uint16_t last_counter_ = 0;
	std::uint32_t scan_ext_ = 0;
	RecordingStats stats_;
};

// Scanner -> vehicle mapping of every beam of a channel layout, fused: the
// vehicle-frame point of beam i at range r is t + r·dir_i with
// dir_i = R·(−cos θ_i, 0, −sin θ_i).  Tables are cached per layout (start,
// step, count); interlaced modes alternate a few layouts.
class BeamTable {
public:
	explicit BeamTable(const Pose &vehicle_T_scanner);
	// 3 floats per beam, valid until the next call.
	const float *directions(std::int32_t start_1e4deg, std::uint16_t step_1e4deg,
	                        std::uint16_t count);
	const float *translation() const { return t_; }
	const Eigen::Matrix3d &rotation() const { return vehicle_T_scanner_.rotation(); }
	const Eigen::Vector3d &translation_d() const { return vehicle_T_scanner_.translation(); }

private:
	struct Layout {
		std::int32_t start = 0;
		std::uint16_t step = 0, count = 0;
		std::vector<float> dir;
	};
	static constexpr std::size_t kLayouts = 4;   // interlaced: up to 4 per sequence
	Rigid3d vehicle_T_scanner_;
	float t_[3];
	Layout cache_[kLayouts];
	std::size_t next_slot_ = 0;
};

// Which echoes to take: bit k-1 for echo k (DISTk).
constexpr unsigned kEchoAll = 0x1f;

// Writes the PLY records of one decoded scan into out (room for
// cloud_max_records(s) records); returns the number written.
std::size_t cloud_scan_records(const lmd_scan &s, BeamTable &beams, unsigned echo_mask,
                               std::uint8_t scanner_index, std::uint32_t scan_ext,
                               std::uint8_t *out);
std::size_t cloud_max_records(const lmd_scan &s);

// Vehicle-frame points (double) of one scan's selected echoes, appended.
void cloud_scan_points(const lmd_scan &s, BeamTable &beams, unsigned echo_mask,
                       std::vector<Eigen::Vector3d> *out);

// Points kept per scanner for the ground fit: 2·10^5 (4.8 MB) is 175 full
// LMS511 scans, far more than the line fit needs for sub-millimetre height.
constexpr std::size_t kGroundMaxPoints = 200000;

// Vehicle-frame points of every scan of a recording (all echoes): a uniform
// sample of at most max_points, the same reservoir `lmscal ground` keeps.
// Memory is bounded by max_points.  0, or -1 with *err (unreadable file, no
// scan telegram); *stats gets the reader's counters either way.
int cloud_sample_recording(const std::string &path, const Pose &vehicle_T_scanner,
                           std::size_t max_points, std::vector<Eigen::Vector3d> *points,
                           RecordingStats *stats, std::string *err);

// Uniform sample of at most cap points of an unbounded stream (reservoir).
class Reservoir {
public:
	explicit Reservoir(std::size_t cap) : cap_(cap), rng_(0x67726f756e64ull) {}
	void add(const Eigen::Vector3d &p)
	{
		++seen_;
		if (pts_.size() < cap_) {
			pts_.push_back(p);
			return;
		}
		std::uniform_int_distribution<std::uint64_t> u(0, seen_ - 1);
		std::uint64_t k = u(rng_);
		if (k < cap_)
			pts_[std::size_t(k)] = p;
	}
	std::vector<Eigen::Vector3d> &points() { return pts_; }
	std::uint64_t seen() const { return seen_; }

private:
	std::size_t cap_;
	std::mt19937_64 rng_;
	std::uint64_t seen_ = 0;
	std::vector<Eigen::Vector3d> pts_;
};

}  // namespace lmscal
