// SPDX-License-Identifier: BSD-2-Clause
// cloud.cpp — `lmscal cloud` (recordings -> one PLY in the vehicle frame)
// and `lmscal ground` (the parked-van ground consistency check), plus the
// streaming recording reader and the fused beam tables they share.
//
// Recordings are read with a fixed buffer and decoded with the project's
// own CoLa-B deframer and LMDscandata decoder (proto/); memory use does not
// grow with a recording's length (ground keeps a bounded reservoir).
#include "cloud.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <fcntl.h>
#include <random>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "export.hpp"
#include "frames.hpp"
#include "ground.hpp"
#include "ground_report.hpp"
#include "ply.hpp"
#include "store.hpp"
#include "surfaces.hpp"

#ifndef LMSCAL_VERSION
#define LMSCAL_VERSION "0"
#endif

namespace lmscal {

// ---- poses ------------------------------------------------------------------

int pose_parse(const std::string &text, Pose *p, std::string *err)
{
	double v[6];
	const char *s = text.c_str();
	for (int i = 0; i < 6; ++i) {
		char *end = nullptr;
		errno = 0;
		v[i] = std::strtod(s, &end);
		if (end == s || errno != 0 || !std::isfinite(v[i])) {
			*err = "pose '" + text + "': value " + std::to_string(i + 1) +
			       " is not a number (want x,y,z,alpha,beta,gamma in m and deg)";
			return -1;
		}
		s = end;
		if (i < 5) {
			if (*s != ',') {
				*err = "pose '" + text + "': want 6 comma-separated values x,y,z,alpha,beta,gamma";
				return -1;
			}
			++s;
		}
	}
	if (*s != '\0') {
		*err = "pose '" + text + "': trailing characters after 6 values";
		return -1;
	}
	p->x_m = v[0];
	p->y_m = v[1];
	p->z_m = v[2];
	p->alpha_deg = v[3];
	p->beta_deg = v[4];
	p->gamma_deg = v[5];
	return 0;
}

int pose_from_store(const std::string &dir, const std::string &scanner, int version, Pose *p,
                    std::string *err)
{
	try {
		int v = version;
		if (v == 0) {
			v = store_current(dir, scanner);
			if (v == 0) {
				*err = store_scanner_dir(dir, scanner) +
				       ": no accepted version (no 'current'); name one as " + scanner + "@V";
				return -1;
			}
		}
		SolveResult r = store_load(dir, scanner, v);
		*p = r.extrinsics.value;
		return 0;
	} catch (const std::exception &e) {
		*err = e.what();
		return -1;
	}
}

// ---- recording reader -------------------------------------------------------

RecordingReader::RecordingReader()
    : deframer_(new cola_deframer), scan_(new lmd_scan), chunk_(kReadChunk)
{
	cola_deframer_init(deframer_.get());
	std::memset(scan_.get(), 0, sizeof(lmd_scan));
}

RecordingReader::~RecordingReader()
{
	if (fd_ >= 0)
		::close(fd_);
}

int RecordingReader::open(const std::string &path, std::string *err)
{
	int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		*err = path + ": " + std::strerror(errno);
		return -1;
	}
	if (fd_ >= 0)
		::close(fd_);
	fd_ = fd;
	path_ = path;
	eof_ = false;
	chunk_len_ = chunk_pos_ = 0;
	have_counter_ = false;
	scan_ext_ = 0;
	stats_ = RecordingStats{};
	cola_deframer_init(deframer_.get());
	return 0;
}

int RecordingReader::fill(std::string *err)
{
	for (;;) {
		ssize_t k = ::read(fd_, chunk_.data(), chunk_.size());
		if (k < 0) {
			if (errno == EINTR)
				continue;
			*err = path_ + ": read: " + std::strerror(errno);
			return -1;
		}
		chunk_len_ = std::size_t(k);
		chunk_pos_ = 0;
		stats_.bytes += std::uint64_t(k);
		if (k == 0)
			eof_ = true;
		return 0;
	}
}

int RecordingReader::next(std::string *err)
{
	if (fd_ < 0) {
		*err = "recording not open";
		return -1;
	}
	cola_deframer *d = deframer_.get();
	for (;;) {
		const std::uint8_t *payload;
		std::size_t len;
		while (cola_deframer_next(d, &payload, &len) == 1) {
			++stats_.frames;
			cola_msg m;
			if (cola_parse(payload, len, &m) != 0 ||
			    (m.kind != COLA_SSN && m.kind != COLA_SRA) ||
			    std::strcmp(m.name, "LMDscandata") != 0) {
				++stats_.other_frames;
				continue;
			}
			const char *why = nullptr;
			if (lmd_decode(payload, len, scan_.get(), &why) != 0) {
				++stats_.bad_scans;
				stats_.last_bad_reason = why ? why : "refused";
				continue;
			}
			std::uint16_t c = scan_->scan_counter;
			if (!have_counter_) {
				scan_ext_ = c;
				have_counter_ = true;
			} else {
				scan_ext_ += std::uint16_t(c - last_counter_);
			}
			last_counter_ = c;
			++stats_.scans;
			stats_.skipped_bytes = d->skipped_bytes;
			return 1;
		}
		if (chunk_pos_ < chunk_len_) {
			chunk_pos_ += cola_deframer_feed(d, chunk_.data() + chunk_pos_,
			                                 chunk_len_ - chunk_pos_);
			continue;
		}
		if (eof_) {
			stats_.skipped_bytes = d->skipped_bytes;
			stats_.trailing_bytes = cola_deframer_pending(d);
			return 0;
		}
		if (fill(err) != 0)
			return -1;
	}
}

// ---- beam tables ------------------------------------------------------------

BeamTable::BeamTable(const Pose &p)
{
	R_ = rotation_from_angles(deg2rad(p.alpha_deg), deg2rad(p.beta_deg), deg2rad(p.gamma_deg));
	t_d_ = Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
	for (int i = 0; i < 3; ++i)
		t_[i] = float(t_d_(i));
}

const float *BeamTable::directions(std::int32_t start, std::uint16_t step, std::uint16_t count)
{
	for (auto &l : cache_)
		if (!l.dir.empty() && l.start == start && l.step == step && l.count == count)
			return l.dir.data();
	Layout &l = cache_[next_slot_];
	next_slot_ = (next_slot_ + 1) % kLayouts;
	l.start = start;
	l.step = step;
	l.count = count;
	l.dir.resize(std::size_t(count) * 3 + 3);   // +3: never empty, even for count 0
	for (unsigned i = 0; i < count; ++i) {
		double angle_deg = (double(start) + double(i) * double(step)) * 1e-4;
		Eigen::Vector3d d = R_ * scanner_point_from_polar(1.0, angle_deg);
		l.dir[3 * i + 0] = float(d.x());
		l.dir[3 * i + 1] = float(d.y());
		l.dir[3 * i + 2] = float(d.z());
	}
	return l.dir.data();
}

// ---- one scan -> points -----------------------------------------------------

namespace {

// Echo number of a DISTk channel, 0 when the channel is not a distance.
int dist_echo(const struct lmd_channel &c)
{
	if (std::strncmp(c.content, "DIST", 4) == 0 && c.content[4] >= '1' && c.content[4] <= '5' &&
	    c.content[5] == '\0')
		return c.content[4] - '0';
	return 0;
}

const struct lmd_channel *rssi_for_echo(const lmd_scan &s, int echo)
{
	char name[6] = {'R', 'S', 'S', 'I', char('0' + echo), '\0'};
	return lmd_channel(&s, name);
}

}  // namespace

std::size_t cloud_max_records(const lmd_scan &s)
{
	std::size_t n = 0;
	for (unsigned k = 0; k < s.n_ch16 && k < LMD_MAX_CH16; ++k)
		if (dist_echo(s.ch16[k]))
			n += s.ch16[k].count;
	return n;
}

std::size_t cloud_scan_records(const lmd_scan &s, BeamTable &beams, unsigned echo_mask,
                               std::uint8_t scanner_index, std::uint32_t scan_ext,
                               std::uint8_t *out)
{
	std::size_t written = 0;
	const float *t = beams.translation();
	const float tx = t[0], ty = t[1], tz = t[2];
	for (unsigned k = 0; k < s.n_ch16 && k < LMD_MAX_CH16; ++k) {
		const struct lmd_channel &c = s.ch16[k];
		int echo = dist_echo(c);
		if (!echo || !(echo_mask & (1u << (echo - 1))))
			continue;
		const unsigned n = std::min<unsigned>(c.count, LMD_MAX_POINTS);
		const float *dir = beams.directions(c.start_1e4deg, c.step_1e4deg, std::uint16_t(n));
		const struct lmd_channel *rc = rssi_for_echo(s, echo);
		const unsigned n_rssi = rc ? std::min<unsigned>(rc->count, LMD_MAX_POINTS) : 0;
		const float rscale = rc ? rc->scale : 0.0f, roffset = rc ? rc->offset : 0.0f;
		const float scale = c.scale, offset = c.offset;
		std::uint8_t *o = out + written * kPlyRecordBytes;
		for (unsigned i = 0; i < n; ++i) {
			const float range_mm = float(c.data[i]) * scale + offset;
			if (!(range_mm >= float(kMinValidRangeMm)))
				continue;   // also drops NaN from a damaged scale factor
			const float r_m = range_mm * 0.001f;
			const float *d = dir + 3 * i;
			const float intensity = i < n_rssi ? float(rc->data[i]) * rscale + roffset : 0.0f;
			ply_encode_record(o, tx + r_m * d[0], ty + r_m * d[1], tz + r_m * d[2], intensity,
			                  scanner_index, scan_ext, std::uint8_t(echo));
			o += kPlyRecordBytes;
		}
		written = std::size_t(o - out) / kPlyRecordBytes;
	}
	return written;
}

void cloud_scan_points(const lmd_scan &s, BeamTable &beams, unsigned echo_mask,
                       std::vector<Eigen::Vector3d> *out)
{
	const Eigen::Matrix3d &R = beams.rotation();
	const Eigen::Vector3d &t = beams.translation_d();
	for (unsigned k = 0; k < s.n_ch16 && k < LMD_MAX_CH16; ++k) {
		const struct lmd_channel &c = s.ch16[k];
		int echo = dist_echo(c);
		if (!echo || !(echo_mask & (1u << (echo - 1))))
			continue;
		const unsigned n = std::min<unsigned>(c.count, LMD_MAX_POINTS);
		for (unsigned i = 0; i < n; ++i) {
			const double range_mm = double(c.data[i]) * double(c.scale) + double(c.offset);
			if (!(range_mm >= kMinValidRangeMm))
				continue;
			out->push_back(t + R * scanner_point_from_polar(range_mm * 1e-3, lmd_angle_deg(&c, i)));
		}
	}
}

// ---- command-line pieces shared by cloud and ground -------------------------

namespace {

const char *kCloudUsage =
    "usage: lmscal cloud --out FILE.ply (--store DIR | --pose NAME=x,y,z,a,b,g ...)\n"
    "                    NAME[@V]=RECORDING ... [--scans FIRST:LAST] [--echo K|all] [--decimate N]\n";
const char *kGroundUsage =
    "usage: lmscal ground (--store DIR | --pose NAME=x,y,z,a,b,g ...) NAME[@V]=RECORDING ...\n"
    "                     [--max-height-mm 10] [--max-tilt-deg 0.2] [--max-surface-mm 10]\n"
    "                     [--range-noise-mm 7]\n"
    "                     [--scans FIRST:LAST] [--echo K|all] [--json] [--report FILE.html]\n";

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

void fail_msg(const char *cmd, const std::string &msg)
{
	std::fprintf(stderr, "lmscal %s: %s\n", cmd, msg.c_str());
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

// Parses the options both commands share; unknown words are errors.  The
// command-specific options are handed to extra(opt, value) which returns 1
// when it took the option (value consumed), 2 for a flag, 0 when unknown,
// -1 on a bad value.
template <class Extra>
int parse_common(int argc, char **argv, const char *cmd, Common *c, Extra extra)
{
	std::string err;
	for (int i = 0; i < argc; ++i) {
		std::string a = argv[i];
		auto value = [&](std::string *v) {
			if (i + 1 >= argc) {
				fail_msg(cmd, a + ": missing value");
				return -1;
			}
			*v = argv[++i];
			return 0;
		};
		std::string v;
		if (a == "--store") {
			if (!c->store.empty()) {
				fail_msg(cmd, "--store given twice");
				return -1;
			}
			if (value(&v) != 0)
				return -1;
			c->store = v;
		} else if (a == "--pose") {
			if (value(&v) != 0)
				return -1;
			std::size_t eq = v.find('=');
			if (eq == std::string::npos || eq == 0) {
				fail_msg(cmd, "--pose '" + v + "': want NAME=x,y,z,alpha,beta,gamma");
				return -1;
			}
			c->poses.emplace_back(v.substr(0, eq), v.substr(eq + 1));
		} else if (a == "--scans") {
			if (value(&v) != 0 || parse_range(v, c, &err) != 0) {
				if (!err.empty())
					fail_msg(cmd, err);
				return -1;
			}
		} else if (a == "--echo") {
			if (value(&v) != 0 || parse_echo(v, &c->echo_mask, &err) != 0) {
				if (!err.empty())
					fail_msg(cmd, err);
				return -1;
			}
		} else if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
			int r = extra(a, i + 1 < argc ? argv[i + 1] : nullptr);
			if (r == 1)
				++i;
			else if (r == 0) {
				fail_msg(cmd, "unknown option " + a);
				return -1;
			} else if (r < 0)
				return -1;
		} else {
			std::size_t eq = a.find('=');
			if (eq == std::string::npos || eq == 0 || eq + 1 == a.size()) {
				fail_msg(cmd, "'" + a + "': want NAME=RECORDING");
				return -1;
			}
			Source s;
			s.name = a.substr(0, eq);
			s.path = a.substr(eq + 1);
			std::size_t at = s.name.find('@');
			if (at != std::string::npos) {
				try {
					s.version = store_parse_version(s.name.substr(at + 1));
				} catch (const std::exception &e) {
					fail_msg(cmd, "'" + a + "': bad version: " + e.what());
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

// Keeps only printable ASCII so a file name cannot break a PLY header line.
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

}  // namespace

// ---- lmscal cloud -----------------------------------------------------------

int cmd_cloud(int argc, char **argv)
{
	Common c;
	std::string out;
	auto extra = [&](const std::string &opt, const char *val) -> int {
		if (opt == "--help" || opt == "-h") {
			std::fputs(kCloudUsage, stdout);
			std::exit(0);
		}
		if (opt == "--out") {
			if (!val) {
				fail_msg("cloud", "--out: missing value");
				return -1;
			}
			out = val;
			return 1;
		}
		if (opt == "--decimate") {
			std::uint64_t n;
			if (!val || parse_uint(val, 1000000, &n) != 0 || n < 1) {
				fail_msg("cloud", "--decimate: want a whole number >= 1 (keep one scan in N)");
				return -1;
			}
			c.decimate = unsigned(n);
			return 1;
		}
		return 0;
	};
	if (parse_common(argc, argv, "cloud", &c, extra) != 0) {
		std::fputs(kCloudUsage, stderr);
		return 1;
	}
	if (out.empty()) {
		fail_msg("cloud", "--out FILE.ply is required");
		std::fputs(kCloudUsage, stderr);
		return 1;
	}
	// Open every recording before creating the output: a typo in a path
	// must not leave a half-written cloud behind.
	std::vector<std::unique_ptr<RecordingReader>> readers;
	std::string err;
	for (const auto &s : c.sources) {
		readers.emplace_back(new RecordingReader);
		if (readers.back()->open(s.path, &err) != 0) {
			fail_msg("cloud", err);
			return 1;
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
		return 1;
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
		return 1;
	}
	if (ply.finish(&err) != 0) {
		fail_msg("cloud", err);
		return 1;
	}
	nlohmann::json j{{"out", out}, {"points", ply.count()}, {"scanners", summary}};
	std::printf("%s\n", j.dump().c_str());
	return 0;
}

// ---- lmscal ground ----------------------------------------------------------

namespace {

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

}  // namespace

int cloud_sample_recording(const std::string &path, const Pose &vehicle_T_scanner,
                           std::size_t max_points, std::vector<Eigen::Vector3d> *points,
                           RecordingStats *stats, std::string *err)
{
	points->clear();
	RecordingReader rd;
	if (rd.open(path, err) != 0)
		return -1;
	BeamTable beams(vehicle_T_scanner);
	Reservoir res(max_points);
	std::vector<Eigen::Vector3d> scan_pts;
	scan_pts.reserve(LMD_MAX_POINTS * 5);
	int r;
	while ((r = rd.next(err)) == 1) {
		scan_pts.clear();
		cloud_scan_points(rd.scan(), beams, kEchoAll, &scan_pts);
		for (const auto &p : scan_pts)
			res.add(p);
	}
	*stats = rd.stats();
	if (r < 0)
		return -1;
	if (stats->scans == 0) {
		*err = path + ": no LMDscandata telegram in the recording";
		return -1;
	}
	*points = std::move(res.points());
	return 0;
}

int cmd_ground(int argc, char **argv)
{
	Common c;
	bool json = false;
	std::string report_path;
	GroundLimits lim;
	SurfaceOptions surf;
	double noise_mm = 7.0;
	auto number = [&](const std::string &opt, const char *val, double lo, double *out) -> int {
		double v;
		if (!val || parse_double(val, &v) != 0 || !(v > lo)) {
			fail_msg("ground", opt + ": want a number above " + std::string(lo == 0 ? "0" : std::to_string(lo)));
			return -1;
		}
		*out = v;
		return 1;
	};
	auto extra = [&](const std::string &opt, const char *val) -> int {
		if (opt == "--help" || opt == "-h") {
			std::fputs(kGroundUsage, stdout);
			std::exit(0);
		}
		if (opt == "--json") {
			json = true;
			return 2;
		}
		if (opt == "--report") {
			if (!val || !*val) {
				fail_msg("ground", "--report: missing value (FILE.html)");
				return -1;
			}
			report_path = val;
			return 1;
		}
		if (opt == "--max-height-mm")
			return number(opt, val, 0, &lim.max_height_mm);
		if (opt == "--max-tilt-deg")
			return number(opt, val, 0, &lim.max_tilt_deg);
		if (opt == "--range-noise-mm")
			return number(opt, val, 0, &noise_mm);
		if (opt == "--max-surface-mm")
			return number(opt, val, 0, &surf.max_surface_mm);
		return 0;
	};
	if (parse_common(argc, argv, "ground", &c, extra) != 0) {
		std::fputs(kGroundUsage, stderr);
		return 1;
	}
	GroundFitOptions fit;
	fit.inlier_m = 3.0 * noise_mm * 1e-3;
	surf.inlier_m = fit.inlier_m;
	std::vector<GroundScanner> scanners;
	// Every scanner's reservoir is kept for the shared surfaces (at most
	// kGroundMaxPoints each, so bounded whatever the recordings' length).
	std::vector<std::vector<Eigen::Vector3d>> all_points;
	nlohmann::json inputs = nlohmann::json::array();
	std::string err;
	Progress progress("ground");
	std::vector<Eigen::Vector3d> scan_pts;
	scan_pts.reserve(LMD_MAX_POINTS * 5);
	for (const auto &s : c.sources) {
		RecordingReader rd;
		if (rd.open(s.path, &err) != 0) {
			fail_msg("ground", err);
			return 1;
		}
		BeamTable beams(s.pose);
		Reservoir res(kGroundMaxPoints);
		const std::uint64_t total = file_size(s.path);
		std::uint64_t kept = 0;
		int r;
		while ((r = rd.next(&err)) == 1) {
			const std::uint32_t scan = rd.scan_counter_ext();
			if (scan < c.first || scan > c.last)
				continue;
			++kept;
			scan_pts.clear();
			cloud_scan_points(rd.scan(), beams, c.echo_mask, &scan_pts);
			for (const auto &p : scan_pts)
				res.add(p);
			progress.update(s.name, kept, res.seen(), rd.stats().bytes, total);
		}
		progress.update(s.name, kept, res.seen(), rd.stats().bytes, total, true);
		progress.done();
		if (r < 0) {
			fail_msg("ground", err);
			return 1;
		}
		warn_stats("ground", s, rd.stats());
		if (kept == 0) {
			fail_msg("ground", s.path + ": no LMDscandata telegram" +
			                       std::string(c.have_range ? " in the --scans range" : ""));
			return 1;
		}
		GroundScanner g;
		g.name = s.name;
		if (ground_fit_line(res.points(), fit, &g.line, &g.points, &err) != 0) {
			fail_msg("ground", s.name + " (" + s.path + "): no ground found: " + err);
			return 1;
		}
		nlohmann::json j = stats_json(s, rd.stats());
		j["scans_used"] = kept;
		j["points"] = res.seen();
		inputs.push_back(j);
		scanners.push_back(std::move(g));
		all_points.push_back(std::move(res.points()));
	}
	GroundReport rep;
	if (ground_check(scanners, lim, &rep, &err) != 0) {
		fail_msg("ground", err);
		return 1;
	}
	std::vector<SurfaceScanner> surf_in;
	for (std::size_t i = 0; i < scanners.size(); ++i) {
		const Pose &pose = c.sources[i].pose;
		SurfaceScanner s;
		s.name = scanners[i].name;
		s.points_vehicle = &all_points[i];
		s.origin_vehicle = Eigen::Vector3d(pose.x_m, pose.y_m, pose.z_m);
		s.scan_normal = pose_rotation(pose) * Eigen::Vector3d::UnitY();   // the beams lie in scanner y = 0
		surf_in.push_back(s);
	}
	SurfaceReport srep;
	surfaces_check(surf_in, rep.plane, surf, &srep);
	const bool all_ok = rep.ok() && srep.ok();
	if (!report_path.empty()) {
		std::vector<GroundProfile> profiles;
		std::vector<GroundReportInput> report_inputs;
		for (std::size_t i = 0; i < scanners.size(); ++i) {
			GroundProfile p = ground_profile_make(scanners[i], rep.scanners[i].ok);
			const Pose &pose = c.sources[i].pose;
			p.have_origin = true;
			p.origin_vehicle = Eigen::Vector3d(pose.x_m, pose.y_m, pose.z_m);
			profiles.push_back(std::move(p));
			report_inputs.push_back({c.sources[i].name, c.sources[i].path, c.sources[i].pose_from,
			                         inputs[i]["scans_used"].get<std::uint64_t>(),
			                         inputs[i]["points"].get<std::uint64_t>()});
		}
		try {
			report_html_ground_write(report_path, rep, lim, profiles, report_inputs, &srep,
			                         surf.max_surface_mm);
		} catch (const std::exception &e) {
			fail_msg("ground", e.what());
			return 1;
		}
	}
	if (json) {
		nlohmann::json js = nlohmann::json::array();
		for (std::size_t i = 0; i < rep.scanners.size(); ++i) {
			const GroundVerdict &v = rep.scanners[i];
			const GroundLine &l = scanners[i].line;
			js.push_back({{"name", v.name},
			              {"ground_points", v.points},
			              {"height_offset_mm", v.height_offset_mm},
			              {"tilt_deg", v.tilt_deg},
			              {"rms_mm", v.rms_mm},
			              {"line_length_m", l.length_m},
			              {"centroid", {l.centroid.x(), l.centroid.y(), l.centroid.z()}},
			              {"in_reference", v.in_reference},
			              {"ok", v.ok}});
		}
		nlohmann::json jsurf = nlohmann::json::array();
		for (const SharedSurface &s : srep.surfaces)
			jsurf.push_back({{"scanners", {s.name_a, s.name_b}},
			                 {"points", {s.seg_a.points, s.seg_b.points}},
			                 {"offset_mm", s.offset_mm},
			                 {"angle_deg", s.angle_deg},
			                 {"noise_mm", s.noise_mm},
			                 {"normal", {s.pair.normal.x(), s.pair.normal.y(), s.pair.normal.z()}},
			                 {"point", {s.pair.point.x(), s.pair.point.y(), s.pair.point.z()}},
			                 {"ok", s.ok}});
		nlohmann::json jseg = nlohmann::json::object();
		for (std::size_t i = 0; i < scanners.size(); ++i)
			jseg[scanners[i].name] = srep.segments[i];
		const GroundPlane &p = rep.plane;
		nlohmann::json j{{"ok", all_ok},
		                 {"flagged", rep.flagged},
		                 {"surfaces_flagged", srep.flagged},
		                 {"ambiguous", rep.ambiguous},
		                 {"limits", {{"max_height_mm", lim.max_height_mm},
		                             {"max_tilt_deg", lim.max_tilt_deg},
		                             {"max_surface_mm", surf.max_surface_mm}}},
		                 {"plane", {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
		                            {"d_m", p.d_m}}},
		                 {"scanners", js},
		                 {"surfaces", jsurf},
		                 {"segments", jseg},
		                 {"inputs", inputs}};
		if (!rep.note.empty())
			j["note"] = rep.note;
		std::printf("%s\n", j.dump().c_str());
	} else {
		const GroundPlane &p = rep.plane;
		double tilt = std::acos(std::min(1.0, p.normal.z())) * 180.0 / kPi;
		std::printf("common ground plane: normal (%.5f, %.5f, %.5f), %.4f m below the origin, "
		            "%.3f deg from the vehicle XY plane\n",
		            p.normal.x(), p.normal.y(), p.normal.z(), -p.d_m, tilt);
		std::printf("%-12s %8s %10s %9s %8s  %s\n", "scanner", "points", "height_mm", "tilt_deg",
		            "rms_mm", "verdict");
		for (const auto &v : rep.scanners)
			std::printf("%-12s %8zu %+10.2f %9.3f %8.2f  %s%s\n", v.name.c_str(), v.points,
			            v.height_offset_mm, v.tilt_deg, v.rms_mm, v.ok ? "ok" : "FLAGGED",
			            v.in_reference ? "" : " (not in the reference plane)");
		std::printf("limits: |height| <= %.2f mm, tilt <= %.3f deg\n", lim.max_height_mm,
		            lim.max_tilt_deg);
		if (!rep.note.empty())
			std::printf("note: %s\n", rep.note.c_str());
		if (srep.surfaces.empty()) {
			std::string segs;
			for (std::size_t i = 0; i < scanners.size(); ++i)
				segs += (i ? ", " : "") + scanners[i].name + " " + std::to_string(srep.segments[i]);
			std::printf("shared surfaces: none found (segments off the ground: %s)\n", segs.c_str());
		} else {
			std::printf("%-24s %9s %9s %10s %9s %8s  %s\n", "shared surface", "points_a", "points_b",
			            "offset_mm", "angle_deg", "noise_mm", "verdict");
			for (const SharedSurface &s : srep.surfaces)
				std::printf("%-24s %9zu %9zu %+10.2f %9.1f %8.2f  %s\n", (s.name_a + "+" + s.name_b).c_str(),
				            s.seg_a.points, s.seg_b.points, s.offset_mm, s.angle_deg, s.noise_mm,
				            s.ok ? "ok" : "FLAGGED");
		}
		std::printf("limit: |surface offset| <= %.2f mm\n", surf.max_surface_mm);
	}
	if (!rep.ok()) {
		std::string names;
		for (const auto &f : rep.flagged)
			names += (names.empty() ? "" : ", ") + f;
		fail_msg("ground", "flagged: " + names);
	}
	if (!srep.ok()) {
		std::string names;
		for (const auto &f : srep.flagged)
			names += (names.empty() ? "" : ", ") + f;
		fail_msg("ground", "flagged surface: " + names);
	}
	if (!all_ok)
		return 3;
	return 0;
}

}  // namespace lmscal
