// SPDX-License-Identifier: BSD-2-Clause
// recording.cpp — the streaming recording reader, the fused beam tables and
// the bounded point sample of a recording.
//
// Recordings are read with a fixed buffer and decoded with the project's
// own CoLa-B deframer and LMDscandata decoder (proto/); memory use does not
// grow with a recording's length.
#include "recording.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fcntl.h>
#include <unistd.h>

#include "ply.hpp"
#include "store.hpp"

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

BeamTable::BeamTable(const Pose &p) : vehicle_T_scanner_(Rigid3d::from_pose(p))
{
	for (int i = 0; i < 3; ++i)
		t_[i] = float(vehicle_T_scanner_.translation()(i));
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
		Eigen::Vector3d d = vehicle_T_scanner_.rotation() * scanner_point_from_polar(1.0, angle_deg);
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

// Echo number of a DISTk channel that echo_mask selects, else 0.
int selected_echo(const struct lmd_channel &c, unsigned echo_mask)
{
	const int echo = dist_echo(c);
	return echo && (echo_mask & (1u << (echo - 1))) ? echo : 0;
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
		const int echo = selected_echo(c, echo_mask);
		if (!echo)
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
		const int echo = selected_echo(c, echo_mask);
		if (!echo)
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

}  // namespace lmscal
