// SPDX-License-Identifier: BSD-2-Clause
// test_solver_cloud.cpp — `lmscal cloud`: the polar mapping of docs/method.md §2,
// the fused beam tables against the plain double computation, the
// streaming reader on the real recordings (point counts equal to the valid
// returns), the PLY header and byte size read back, scan-counter extension,
// scale/offset and echo selection on synthetic telegrams, damaged input,
// and the command line's errors.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <random>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "commands.hpp"
#include "frames.hpp"
#include "ply.hpp"
#include "recording.hpp"
#include "rigid.hpp"
#include "run_command.hpp"
#include "solver_fixture.hpp"
#include "store.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

// ---- helpers -------------------------------------------------------------

static std::string captures(const char *file)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	return std::string(d && *d ? d : "tests/data/captures") + "/" + file;
}

static std::string tmpdir()
{
	static std::string dir;
	if (dir.empty()) {
		char tmpl[] = "/tmp/test_solver_cloud.XXXXXX";
		assert_non_null(mkdtemp(tmpl));
		dir = tmpl;
	}
	return dir;
}

static std::vector<uint8_t> read_file(const std::string &path)
{
	std::vector<uint8_t> v;
	FILE *f = fopen(path.c_str(), "rb");
	if (!f)
		return v;
	uint8_t buf[65536];
	size_t n;
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		v.insert(v.end(), buf, buf + n);
	fclose(f);
	return v;
}

static void write_file(const std::string &path, const std::vector<uint8_t> &v)
{
	FILE *f = fopen(path.c_str(), "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(v.data(), 1, v.size(), f), v.size());
	fclose(f);
}

static bool exists(const std::string &path)
{
	struct stat st;
	return stat(path.c_str(), &st) == 0;
}

struct Vertex {
	float x, y, z, intensity;
	uint8_t scanner;
	uint32_t scan;
	uint8_t echo;
};

static Vertex vertex_at(const std::vector<uint8_t> &f, size_t header, size_t i)
{
	const uint8_t *p = f.data() + header + i * kPlyRecordBytes;
	Vertex v;
	memcpy(&v.x, p + 0, 4);
	memcpy(&v.y, p + 4, 4);
	memcpy(&v.z, p + 8, 4);
	memcpy(&v.intensity, p + 12, 4);
	v.scanner = p[16];
	memcpy(&v.scan, p + 17, 4);
	v.echo = p[21];
	return v;
}

// Runs cmd_cloud with a NULL-free argv built from words; stdout goes to
// /dev/null so the summary line does not clutter the test output.
static int run_cloud(std::vector<std::string> words)
{
	return run_command(cmd_cloud, std::move(words), nullptr);
}

// Parses a PLY of ours and checks the layout; returns the header size.
static size_t check_ply(const std::vector<uint8_t> &f, uint64_t expect_count)
{
	PlyHeader h;
	std::string err;
	assert_int_equal(ply_parse_header(f.data(), f.size(), &h, &err), 0);
	assert_string_equal(h.format.c_str(), "binary_little_endian 1.0");
	const char *props[] = {"float x", "float y", "float z", "float intensity",
	                       "uchar scanner", "uint scan", "uchar echo"};
	assert_int_equal(h.properties.size(), 7);
	for (int i = 0; i < 7; ++i)
		assert_string_equal(h.properties[i].c_str(), props[i]);
	assert_int_equal(h.vertex_count, expect_count);
	// Exactly the header plus 22 bytes per vertex, nothing more.
	assert_int_equal(f.size(), h.header_bytes + expect_count * kPlyRecordBytes);
	return h.header_bytes;
}

// A synthetic scan: DIST1 with the given raw values, optional RSSI1 (8 bit).
static void make_scan(lmd_scan *s, uint16_t scan_counter, const std::vector<uint16_t> &dist,
                      float scale, float offset, bool rssi)
{
	memset(s, 0, sizeof *s);
	s->device_number = 1;
	s->scan_counter = scan_counter;
	s->telegram_counter = scan_counter;
	s->scan_freq_hz100 = 2500;
	s->meas_freq_100hz = 540;
	s->n_ch16 = 1;
	struct lmd_channel &c = s->ch16[0];
	memcpy(c.content, "DIST1", 6);
	c.scale = scale;
	c.offset = offset;
	c.start_1e4deg = -50000;
	c.step_1e4deg = 1667;
	c.count = uint16_t(dist.size());
	for (size_t i = 0; i < dist.size(); ++i)
		c.data[i] = dist[i];
	if (rssi) {
		s->n_ch8 = 1;
		struct lmd_channel &r = s->ch8[0];
		r = c;
		memcpy(r.content, "RSSI1", 6);
		r.scale = 1;
		r.offset = 0;
		for (size_t i = 0; i < dist.size(); ++i)
			r.data[i] = uint16_t(100 + i % 100);
	}
}

static void append_frame(std::vector<uint8_t> *out, const lmd_scan &s)
{
	static uint8_t payload[COLA_MAX_PAYLOAD];
	static uint8_t frame[COLA_MAX_FRAME];
	ssize_t n = lmd_encode(&s, payload, sizeof payload);
	assert_true(n > 0);
	ssize_t f = cola_frame_encode(frame, sizeof frame, payload, size_t(n));
	assert_true(f > 0);
	out->insert(out->end(), frame, frame + f);
}

// ---- the mapping -----------------------------------------------------------

static void test_polar_mapping(void **)
{
	// docs/method.md §2: (−r cos θ, 0, −r sin θ).  90° is straight ahead = −z.
	Eigen::Vector3d a = scanner_point_from_polar(2.0, 90.0);
	assert_true(std::fabs(a.x()) < 1e-12 && a.y() == 0 && std::fabs(a.z() + 2.0) < 1e-12);
	Eigen::Vector3d b = scanner_point_from_polar(3.0, 0.0);
	assert_true(std::fabs(b.x() + 3.0) < 1e-12 && std::fabs(b.z()) < 1e-12);
	Eigen::Vector3d c = scanner_point_from_polar(1.0, -5.0);
	assert_true(std::fabs(c.x() + std::cos(deg2rad(-5))) < 1e-12);
	assert_true(std::fabs(c.z() - std::sin(deg2rad(5))) < 1e-12);
}

static void test_pose_parse(void **)
{
	Pose p;
	std::string err;
	assert_int_equal(pose_parse("2.4884,0,-0.6819,358.4226,0.5101,268.7934", &p, &err), 0);
	assert_true(p.x_m == 2.4884 && p.z_m == -0.6819 && p.gamma_deg == 268.7934);
	const char *bad[] = {"", "1,2,3,4,5", "1,2,3,4,5,6,7", "1,2,x,4,5,6", "1,2,3,4,5,6 ",
	                     "1;2;3;4;5;6", "1,2,3,4,5,nan", "1,2,3,4,5,inf"};
	for (const char *b : bad) {
		err.clear();
		assert_int_equal(pose_parse(b, &p, &err), -1);
		assert_false(err.empty());
	}
}

// Fused float tables against the double path (Rigid3d of the pose + the
// polar mapping) on the worked example's extrinsics: float rounding at
// ranges up to 80 m stays below 0.1 mm.
static void test_fused_tables_match_double(void **)
{
	Pose p;
	p.x_m = 2.4884;
	p.y_m = 0.0;
	p.z_m = -0.6819;
	p.alpha_deg = 358.4226;
	p.beta_deg = 0.5101;
	p.gamma_deg = 268.7934;
	static lmd_scan s;
	std::vector<uint16_t> dist(1141);
	for (size_t i = 0; i < dist.size(); ++i)
		dist[i] = uint16_t(16 + (i * 7919) % 64000);
	make_scan(&s, 7, dist, 1.25f, 3.0f, true);
	BeamTable beams(p);
	std::vector<uint8_t> rec(cloud_max_records(s) * kPlyRecordBytes);
	size_t n = cloud_scan_records(s, beams, kEchoAll, 2, 77, rec.data());
	assert_int_equal(n, 1141);
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(p);
	const Eigen::Vector3d &t = vehicle_T_scanner.translation();
	std::vector<Eigen::Vector3d> pts;
	cloud_scan_points(s, beams, kEchoAll, &pts);
	assert_int_equal(pts.size(), 1141);
	double worst = 0;
	for (size_t i = 0; i < n; ++i) {
		Vertex v = vertex_at(rec, 0, i);
		double r_m = (dist[i] * 1.25 + 3.0) * 1e-3;
		Eigen::Vector3d want = vehicle_T_scanner * scanner_point_from_polar(r_m, (-50000 + 1667.0 * i) * 1e-4);
		worst = std::max(worst, (Eigen::Vector3d(v.x, v.y, v.z) - want).norm());
		worst = std::max(worst, (pts[i] - want).norm());
		assert_int_equal(v.scanner, 2);
		assert_int_equal(v.scan, 77);
		assert_int_equal(v.echo, 1);
		assert_true(v.intensity == float(100 + i % 100));
	}
	assert_true(worst < 1e-4);
	// The vehicle-frame point keeps the range: |p − t| = r.
	Vertex v0 = vertex_at(rec, 0, 0);
	double r0 = (Eigen::Vector3d(v0.x, v0.y, v0.z) - t).norm();
	assert_true(std::fabs(r0 - (16 * 1.25 + 3.0) * 1e-3) < 1e-5);
}

// Scale and offset decide validity: DIST >= 16 mm after them.
static void test_validity_after_scale(void **)
{
	static lmd_scan s;
	Pose id;
	BeamTable beams(id);
	std::vector<uint8_t> rec(16 * kPlyRecordBytes);
	// scale 2: raw 7 -> 14 mm invalid, raw 8 -> 16 mm valid.
	make_scan(&s, 0, {0, 1, 7, 8, 15, 16, 1000}, 2.0f, 0.0f, false);
	assert_int_equal(cloud_scan_records(s, beams, kEchoAll, 0, 0, rec.data()), 4);
	assert_true(vertex_at(rec, 0, 0).intensity == 0.0f);   // no RSSI channel
	// scale 1, offset -10 mm: raw 25 -> 15 invalid, raw 26 -> 16 valid.
	make_scan(&s, 0, {25, 26, 16}, 1.0f, -10.0f, false);
	assert_int_equal(cloud_scan_records(s, beams, kEchoAll, 0, 0, rec.data()), 1);
	// A damaged (NaN) scale factor gives no points, not garbage ones.
	make_scan(&s, 0, {100, 200}, NAN, 0.0f, false);
	assert_int_equal(cloud_scan_records(s, beams, kEchoAll, 0, 0, rec.data()), 0);
}

// Echo selection: DIST1 and DIST2 in one scan; RSSI2 goes with DIST2.
static void test_echo_selection(void **)
{
	static lmd_scan s;
	make_scan(&s, 0, {1000, 2000, 0}, 1.0f, 0.0f, false);
	s.n_ch16 = 3;
	s.ch16[1] = s.ch16[0];
	memcpy(s.ch16[1].content, "DIST2", 6);
	s.ch16[1].data[0] = 0;
	s.ch16[1].data[2] = 3000;
	s.ch16[2] = s.ch16[0];
	memcpy(s.ch16[2].content, "RSSI2", 6);
	s.ch16[2].data[2] = 4242;
	Pose id;
	BeamTable beams(id);
	std::vector<uint8_t> rec(cloud_max_records(s) * kPlyRecordBytes);
	assert_int_equal(cloud_max_records(s), 6);
	assert_int_equal(cloud_scan_records(s, beams, kEchoAll, 0, 0, rec.data()), 4);
	assert_int_equal(cloud_scan_records(s, beams, 1u << 0, 0, 0, rec.data()), 2);
	assert_int_equal(cloud_scan_records(s, beams, 1u << 1, 0, 0, rec.data()), 2);
	Vertex v = vertex_at(rec, 0, 1);
	assert_int_equal(v.echo, 2);
	assert_true(v.intensity == 4242.0f);
	assert_true(std::fabs(std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z) - 3.0) < 1e-5);
	assert_int_equal(cloud_scan_records(s, beams, 1u << 2, 0, 0, rec.data()), 0);
}

// ---- the recordings ----------------------------------------------------------

static void test_reader_lms511(void **)
{
	RecordingReader rd;
	std::string err;
	assert_int_equal(rd.open(captures("lms511-20210302-device.bin"), &err), 0);
	Pose id;
	BeamTable beams(id);
	std::vector<uint8_t> rec(LMD_MAX_POINTS * 5 * kPlyRecordBytes);
	uint64_t points = 0, scans = 0;
	uint32_t first = 0, last = 0;
	int r;
	while ((r = rd.next(&err)) == 1) {
		if (scans == 0)
			first = rd.scan_counter_ext();
		last = rd.scan_counter_ext();
		++scans;
		points += cloud_scan_records(rd.scan(), beams, kEchoAll, 0, last, rec.data());
	}
	assert_int_equal(r, 0);
	// README: 174 scans × 1141 − 15 zeros; 228 frames, 54 of them not scans.
	assert_int_equal(scans, 174);
	assert_int_equal(points, 198519);
	assert_int_equal(first, 54484);
	assert_int_equal(last, 54657);
	const RecordingStats &st = rd.stats();
	assert_int_equal(st.frames, 228);
	assert_int_equal(st.other_frames, 54);
	assert_int_equal(st.bad_scans, 0);
	assert_int_equal(st.skipped_bytes, 0);
	assert_int_equal(st.trailing_bytes, 0);
	assert_int_equal(st.bytes, 620641);
}

static void test_cloud_lms511_ply(void **)
{
	std::string out = tmpdir() + "/lms511.ply";
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0",
	                            "rear=" + captures("lms511-20210302-device.bin")}),
	                 0);
	std::vector<uint8_t> f = read_file(out);
	size_t h = check_ply(f, 198519);
	PlyHeader ph;
	std::string err;
	assert_int_equal(ply_parse_header(f.data(), f.size(), &ph, &err), 0);
	bool named = false;
	for (const auto &c : ph.comments)
		named = named || c.compare(0, 15, "scanner 0 rear ") == 0;
	assert_true(named);
	// Identity extrinsics: every point's distance from the origin is its
	// range, 0.016 … 2.919 m (README: DIST1 max 2919 mm); all in y = 0.
	uint32_t smin = UINT32_MAX, smax = 0;
	for (size_t i = 0; i < 198519; ++i) {
		Vertex v = vertex_at(f, h, i);
		double r = std::sqrt(double(v.x) * v.x + double(v.z) * v.z);
		assert_true(r >= 0.016 - 1e-6 && r <= 2.919 + 1e-4);
		assert_true(v.y == 0.0f);
		assert_int_equal(v.scanner, 0);
		assert_int_equal(v.echo, 1);
		assert_true(v.intensity >= 0 && v.intensity <= 254);
		smin = std::min(smin, v.scan);
		smax = std::max(smax, v.scan);
	}
	assert_int_equal(smin, 54484);
	assert_int_equal(smax, 54657);
}

static void test_cloud_tim_and_two_scanners(void **)
{
	std::string out = tmpdir() + "/tim.ply";
	assert_int_equal(run_cloud({"--out", out, "--pose", "tim=1,2,3,0,0,90",
	                            "tim=" + captures("tim7xx-device.bin")}),
	                 0);
	std::vector<uint8_t> f = read_file(out);
	check_ply(f, 12798);   // README: 16 × 811 − 178 invalid
	// Two scanners in one cloud: counts add, indices follow the argument order.
	out = tmpdir() + "/both.ply";
	assert_int_equal(run_cloud({"--out", out, "--pose", "tim=1,2,3,0,0,90", "--pose",
	                            "rear=0,0,0,0,0,0", "rear=" + captures("lms511-20210302-device.bin"),
	                            "tim=" + captures("tim7xx-device.bin")}),
	                 0);
	f = read_file(out);
	size_t h = check_ply(f, 198519 + 12798);
	assert_int_equal(vertex_at(f, h, 0).scanner, 0);
	Vertex v = vertex_at(f, h, 198519);
	assert_int_equal(v.scanner, 1);
	assert_int_equal(v.scan, 44981);
	// TiM intensities are 16-bit RSSI1 (README: up to 39169).
	float imax = 0;
	for (size_t i = 198519; i < 198519 + 12798; ++i)
		imax = std::max(imax, vertex_at(f, h, i).intensity);
	assert_true(imax == 39169.0f);
}

// --scans selects by the extended scan counter, --decimate keeps one in N.
static void test_cloud_range_and_decimate(void **)
{
	const std::string rec = "rear=" + captures("lms511-20210302-device.bin");
	// Count the valid returns of scans 54484..54493 directly.
	RecordingReader rd;
	std::string err;
	assert_int_equal(rd.open(captures("lms511-20210302-device.bin"), &err), 0);
	Pose id;
	BeamTable beams(id);
	std::vector<uint8_t> buf(LMD_MAX_POINTS * 5 * kPlyRecordBytes);
	uint64_t want_range = 0, want_dec = 0, want_last = 0, idx = 0;
	while (rd.next(&err) == 1) {
		uint32_t c = rd.scan_counter_ext();
		size_t n = cloud_scan_records(rd.scan(), beams, kEchoAll, 0, c, buf.data());
		if (c >= 54484 && c <= 54493)
			want_range += n;
		if (idx++ % 7 == 0)
			want_dec += n;
		if (c == 54657)
			want_last = n;
	}
	std::string out = tmpdir() + "/range.ply";
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--scans",
	                            "54484:54493", rec}),
	                 0);
	std::vector<uint8_t> f = read_file(out);
	size_t h = check_ply(f, want_range);
	assert_true(want_range > 10 * 1141 - 15 && want_range <= 10 * 1141);
	assert_true(want_last > 1141 - 15 && want_last <= 1141);
	assert_int_equal(vertex_at(f, h, want_range - 1).scan, 54493);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--decimate", "7",
	                            rec}),
	                 0);
	f = read_file(out);
	check_ply(f, want_dec);
	// Open-ended ranges and an empty selection (a valid, empty cloud).
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--scans",
	                            "54657:", rec}),
	                 0);
	check_ply(read_file(out), want_last);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--scans",
	                            "70000:80000", rec}),
	                 0);
	check_ply(read_file(out), 0);
}

// The 16-bit scan counter is extended over its wrap.
static void test_counter_extension(void **)
{
	std::vector<uint8_t> stream;
	static lmd_scan s;
	const uint16_t counters[] = {65534, 65535, 0, 1, 1, 5};
	for (uint16_t c : counters) {
		make_scan(&s, c, {1000, 2000}, 1.0f, 0.0f, true);
		append_frame(&stream, s);
	}
	std::string path = tmpdir() + "/wrap.bin";
	write_file(path, stream);
	RecordingReader rd;
	std::string err;
	assert_int_equal(rd.open(path, &err), 0);
	const uint32_t want[] = {65534, 65535, 65536, 65537, 65537, 65541};
	for (uint32_t w : want) {
		assert_int_equal(rd.next(&err), 1);
		assert_int_equal(rd.scan_counter_ext(), w);
	}
	assert_int_equal(rd.next(&err), 0);
}

// Damage: a flipped byte in one scan (bad XOR), garbage with a false
// 02 02 02 02 and a cut tail; every other scan still comes out and the
// damage is counted.
static void test_damaged_recording(void **)
{
	std::vector<uint8_t> f = read_file(captures("lms511-20210302-device.bin"));
	assert_int_equal(f.size(), 620641);
	// README: the first scan starts at byte offset 1961, frames are 3553 bytes.
	f[1961 + 500] ^= 0x40;   // the first scan (all 1141 valid) fails its XOR
	const uint8_t garbage[] = {0x02, 0x02, 0x02, 0x02, 0x00, 0x00, 0x00, 0x10, 0x55, 0xaa};
	// Between two frames: walk the clean file's frames (README: each is
	// 02 02 02 02, uint32 BE LEN, payload, XOR) to the start of frame 60.
	size_t at = 0;
	for (int k = 0; k < 60; ++k)
		at += 9 + (size_t(f[at + 4]) << 24 | size_t(f[at + 5]) << 16 | size_t(f[at + 6]) << 8 |
		           size_t(f[at + 7]));
	assert_true(f[at] == 0x02 && f[at + 3] == 0x02);
	f.insert(f.begin() + long(at), garbage, garbage + sizeof garbage);
	f.resize(f.size() - 100);   // the last scan is cut
	std::string path = tmpdir() + "/damaged.bin";
	write_file(path, f);
	std::string out = tmpdir() + "/damaged.ply";
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "rear=" + path}), 0);
	RecordingReader rd;
	std::string err;
	assert_int_equal(rd.open(path, &err), 0);
	uint64_t scans = 0;
	while (rd.next(&err) == 1)
		++scans;
	assert_int_equal(scans, 172);
	assert_int_equal(rd.stats().skipped_bytes, 3553 + sizeof garbage);
	assert_int_equal(rd.stats().trailing_bytes, 3553 - 100);
	// The lost scans: the first (1141 valid) and the last; the last scan's
	// valid count is 1141 minus its zeros, so bound it from the total.
	PlyHeader h;
	std::vector<uint8_t> ply = read_file(out);
	assert_int_equal(ply_parse_header(ply.data(), ply.size(), &h, &err), 0);
	assert_true(h.vertex_count <= 198519 - 1141 && h.vertex_count >= 198519 - 1141 - 1141);
	check_ply(ply, h.vertex_count);
}

// Random bytes (with many 02 bytes to tempt the deframer) interleaved with
// real scan frames: every real frame comes out, everything else is skipped
// and counted, nothing is invented.
static void test_garbage_between_frames(void **)
{
	std::vector<uint8_t> tim = read_file(captures("tim7xx-device.bin"));
	assert_int_equal(tim.size(), 53984);   // 16 frames of 3374 bytes (README)
	std::mt19937_64 rng(5);
	std::vector<uint8_t> f;
	uint64_t garbage = 0;
	for (int k = 0; k < 16; ++k) {
		size_t n = size_t(rng() % 5000);
		for (size_t i = 0; i < n; ++i) {
			uint8_t b = uint8_t(rng());
			f.push_back((b & 3) == 0 ? 0x02 : b);
		}
		garbage += n;
		f.insert(f.end(), tim.begin() + 3374 * k, tim.begin() + 3374 * (k + 1));
	}
	std::string path = tmpdir() + "/garbage.bin";
	write_file(path, f);
	RecordingReader rd;
	std::string err;
	assert_int_equal(rd.open(path, &err), 0);
	Pose id;
	BeamTable beams(id);
	std::vector<uint8_t> rec(LMD_MAX_POINTS * 5 * kPlyRecordBytes);
	uint64_t points = 0, scans = 0;
	while (rd.next(&err) == 1) {
		++scans;
		points += cloud_scan_records(rd.scan(), beams, kEchoAll, 0, 0, rec.data());
	}
	assert_int_equal(scans, 16);
	assert_int_equal(points, 12798);
	assert_int_equal(rd.stats().skipped_bytes, garbage);
	// Garbage alone: no scan, and the command refuses it.
	std::vector<uint8_t> g(f.begin(), f.begin() + 1000);
	for (auto &b : g)
		b = uint8_t(rng()) | 0x02;
	write_file(path, g);
	assert_int_equal(run_cloud({"--out", tmpdir() + "/g.ply", "--pose", "rear=0,0,0,0,0,0",
	                            "rear=" + path}),
	                 1);
}

// Bad command lines and inputs: exit 1, and no output left behind when a
// recording cannot be read.
static void test_cloud_errors(void **)
{
	const std::string rec = "rear=" + captures("lms511-20210302-device.bin");
	const std::string out = tmpdir() + "/err.ply";
	unlink(out.c_str());
	assert_int_equal(run_cloud({"--out", out, "rear=/nonexistent/rec.bin", "--pose",
	                            "rear=0,0,0,0,0,0"}),
	                 1);
	assert_false(exists(out));
	assert_int_equal(run_cloud({"--out", out, rec}), 1);                       // no extrinsics
	assert_int_equal(run_cloud({"--pose", "rear=0,0,0,0,0,0", rec}), 1);       // no --out
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0", rec}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "left=0,0,0,0,0,0", "--pose",
	                            "rear=0,0,0,0,0,0", rec}),
	                 1);   // --pose for a scanner without a recording
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", rec, rec}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "Rear=0,0,0,0,0,0",
	                            "Rear=" + captures("tim7xx-device.bin")}),
	                 1);   // scanner names are lower case
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--echo", "6", rec}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--scans", "9:3", rec}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--decimate", "0", rec}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--bogus", rec}), 1);
	// The subcommands' one parser: a single option given twice, an option
	// without its value, a flag given a value.
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--scans", "1:2", "--scans",
	                            "3:4", rec}),
	                 1);
	assert_int_equal(run_cloud({"--pose", "rear=0,0,0,0,0,0", rec, "--out"}), 1);
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0", "--help=yes", rec}), 1);
	assert_int_equal(run_cloud({"--out", "/nonexistent/dir/x.ply", "--pose", "rear=0,0,0,0,0,0", rec}), 1);
	assert_int_equal(run_cloud({"--out", "/dev/null", "--pose", "rear=0,0,0,0,0,0", rec}), 1);
	// A file without a single scan (the host side of the recording) is refused.
	assert_int_equal(run_cloud({"--out", out, "--pose", "rear=0,0,0,0,0,0",
	                            "rear=" + captures("lms511-20210302-host.bin")}),
	                 1);
	assert_false(exists(out));
	// "--name=value" as everywhere else, --pose repeatable that way too.
	assert_int_equal(run_cloud({"--out=" + out, "--pose=rear=0,0,0,0,0,0", "--decimate=50", rec}), 0);
	assert_true(exists(out));
	unlink(out.c_str());
}

// The PLY writer on its own: header count patched, size exact, buffer
// flushes across the chunk boundary.
static void test_ply_writer(void **)
{
	std::string path = tmpdir() + "/w.ply";
	PlyWriter w;
	std::string err;
	assert_int_equal(w.open(path, {"hello", "scanner 0 a"}, &err), 0);
	const size_t total = PlyWriter::kBufferRecords * 2 + 123;
	size_t done = 0;
	while (done < total) {
		size_t n = std::min<size_t>(1000, total - done);
		uint8_t *p = w.reserve(n, &err);
		assert_non_null(p);
		for (size_t i = 0; i < n; ++i)
			ply_encode_record(p + i * kPlyRecordBytes, float(done + i), 1.5f, -2.0f, 7.0f, 3,
			                  uint32_t(done + i) * 3u, 2);
		w.commit(n);
		done += n;
	}
	assert_int_equal(w.finish(&err), 0);
	std::vector<uint8_t> f = read_file(path);
	size_t h = check_ply(f, total);
	for (size_t i : {size_t(0), size_t(65535), size_t(65536), total - 1}) {
		Vertex v = vertex_at(f, h, i);
		assert_true(v.x == float(i) && v.y == 1.5f && v.z == -2.0f && v.intensity == 7.0f);
		assert_int_equal(v.scanner, 3);
		assert_int_equal(v.scan, uint32_t(i) * 3u);
		assert_int_equal(v.echo, 2);
	}
	// Comments with line breaks would corrupt the header.
	PlyWriter w2;
	assert_int_equal(w2.open(path, {"a\nb"}, &err), -1);
}

// --store gives the same points as --pose with the stored extrinsics.
static void test_cloud_from_store(void **)
{
	const std::string store = tmpdir() + "/store";
	SolveResult r = fixture_result();   // the worked example's rear scanner
	store_save(store, r);
	assert_int_equal(r.version, 1);
	Pose p;
	std::string err;
	assert_int_equal(pose_from_store(store, "rear", 0, &p, &err), 0);
	assert_true(std::fabs(p.x_m - 2.4884) < 1e-9 && std::fabs(p.gamma_deg - 268.7934) < 1e-9);
	char pose[256];
	snprintf(pose, sizeof pose, "rear=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", p.x_m, p.y_m, p.z_m,
	         p.alpha_deg, p.beta_deg, p.gamma_deg);
	const std::string rec = captures("tim7xx-device.bin");
	const std::string a = tmpdir() + "/store.ply", b = tmpdir() + "/pose.ply";
	assert_int_equal(run_cloud({"--out", a, "--store", store, "rear=" + rec}), 0);
	assert_int_equal(run_cloud({"--out", b, "--pose", pose, "rear=" + rec}), 0);
	std::vector<uint8_t> fa = read_file(a), fb = read_file(b);
	size_t ha = check_ply(fa, 12798), hb = check_ply(fb, 12798);
	assert_int_equal(fa.size() - ha, fb.size() - hb);
	assert_int_equal(memcmp(fa.data() + ha, fb.data() + hb, fa.size() - ha), 0);
	// rear@1 is the same version; rear@2 does not exist.
	assert_int_equal(run_cloud({"--out", a, "--store", store, "rear@1=" + rec}), 0);
	assert_int_equal(run_cloud({"--out", a, "--store", store, "rear@2=" + rec}), 1);
	assert_int_equal(run_cloud({"--out", a, "--store", store, "left=" + rec}), 1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_polar_mapping),
		cmocka_unit_test(test_pose_parse),
		cmocka_unit_test(test_fused_tables_match_double),
		cmocka_unit_test(test_validity_after_scale),
		cmocka_unit_test(test_echo_selection),
		cmocka_unit_test(test_reader_lms511),
		cmocka_unit_test(test_cloud_lms511_ply),
		cmocka_unit_test(test_cloud_tim_and_two_scanners),
		cmocka_unit_test(test_cloud_range_and_decimate),
		cmocka_unit_test(test_counter_extension),
		cmocka_unit_test(test_damaged_recording),
		cmocka_unit_test(test_garbage_between_frames),
		cmocka_unit_test(test_cloud_errors),
		cmocka_unit_test(test_ply_writer),
		cmocka_unit_test(test_cloud_from_store),
	};
	return cmocka_run_group_tests(tests, nullptr, nullptr);
}
