// SPDX-License-Identifier: BSD-2-Clause
// test_solver_ground.cpp — the ground consistency check on ray-cast scans
// of a parked van: a rear scanner looking down behind it and two roof-side
// scanners whose planes cut the ground obliquely beside it, flat ground
// slightly tilted in the vehicle frame, a wall on one side, σ_r = 7 mm.
// With the true extrinsics the ground points lie on the true plane within
// the noise and nobody is flagged; 0.5° of roll or 10 mm of height on one
// scanner flags that scanner by name.  Also the whole command (telegrams
// written with the project's encoder, read back by cmd_ground).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "frames.hpp"
#include "ground.hpp"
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

// ---- the scene -------------------------------------------------------------

static const double kSigmaR = 0.007;

struct PlaneDef {
	Eigen::Vector3d point, normal;
};

static std::vector<PlaneDef> scene_planes()
{
	// Ground 2.4 m below the roof, tilted 0.26° (the van is not level):
	// the check must not rely on the vehicle's Z being the ground normal.
	PlaneDef ground{Eigen::Vector3d(0, 0, -2.4), Eigen::Vector3d(0.004, -0.002, 1).normalized()};
	PlaneDef wall{Eigen::Vector3d(0, 8, 0), Eigen::Vector3d(0, 1, 0)};
	return {ground, wall};
}

static Pose pose(double x, double y, double z, double a, double b, double g)
{
	Pose p;
	p.x_m = x;
	p.y_m = y;
	p.z_m = z;
	p.alpha_deg = a;
	p.beta_deg = b;
	p.gamma_deg = g;
	return p;
}

// The same poses as tests/data/scenes/ground_*.yaml.
static Pose true_pose(const std::string &name)
{
	if (name == "rear")
		return pose(2.6, 0.0, -0.3, 30, 0, 270);
	if (name == "left")
		return pose(1.0, 0.9, 0.2, 20, 0, 225);
	return pose(1.0, -0.9, 0.2, 20, 0, 315);
}

// The scanner rolled by deg about the vehicle's X axis (through its own
// origin): its ground line across the van tilts by about that much.
static Pose rolled(Pose p, double deg)
{
	const Eigen::Matrix3d &R = Rigid3d::from_pose(p).rotation();
	Eigen::Matrix3d Rr = Eigen::AngleAxisd(deg2rad(deg), Eigen::Vector3d::UnitX()).toRotationMatrix() * R;
	Eigen::Vector3d a = angles_from_rotation(Rr);
	p.alpha_deg = rad2deg(a(0));
	p.beta_deg = rad2deg(a(1));
	p.gamma_deg = rad2deg(a(2));
	Eigen::Matrix3d back = rotation_from_angles(a(0), a(1), a(2));
	assert_true((back - Rr).norm() < 1e-12);
	return p;
}

// Ranges (m) of one scan, 1141 beams from −5° in 0.1667° steps; 0 = no echo.
static std::vector<double> cast_scan(const Pose &truth, std::mt19937_64 &rng)
{
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(truth);
	const Eigen::Matrix3d &R = vehicle_T_scanner.rotation();
	const Eigen::Vector3d &t = vehicle_T_scanner.translation();
	std::normal_distribution<double> noise(0.0, kSigmaR);
	std::vector<double> r(1141, 0.0);
	auto planes = scene_planes();
	for (int i = 0; i < 1141; ++i) {
		double th = (-50000 + 1667.0 * i) * 1e-4;
		Eigen::Vector3d d = R * scanner_point_from_polar(1.0, th);
		double best = 1e30;
		for (const auto &pl : planes) {
			double nd = pl.normal.dot(d);
			if (std::fabs(nd) < 1e-9)
				continue;
			double rr = pl.normal.dot(pl.point - t) / nd;
			if (rr > 0 && rr < best)
				best = rr;
		}
		if (best < 40.0)
			r[i] = best + noise(rng);
	}
	return r;
}

// Vehicle-frame points of n scans cast with `truth`, mapped with `used`.
static std::vector<Eigen::Vector3d> points(const Pose &truth, const Pose &used, int n, uint64_t seed)
{
	std::mt19937_64 rng(seed);
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(used);
	std::vector<Eigen::Vector3d> out;
	for (int s = 0; s < n; ++s) {
		std::vector<double> r = cast_scan(truth, rng);
		for (int i = 0; i < 1141; ++i)
			if (r[i] > 0)
				out.push_back(vehicle_T_scanner * scanner_point_from_polar(r[i], (-50000 + 1667.0 * i) * 1e-4));
	}
	return out;
}

static GroundScanner fit(const std::string &name, const Pose &used, uint64_t seed)
{
	GroundScanner g;
	g.name = name;
	GroundFitOptions opt;
	std::string err;
	std::vector<Eigen::Vector3d> pts = points(true_pose(name), used, 10, seed);
	assert_int_equal(ground_fit_line(pts, opt, &g.line, &g.points, &err), 0);
	return g;
}

static const GroundVerdict &verdict(const GroundReport &r, const std::string &name)
{
	for (const auto &v : r.scanners)
		if (v.name == name)
			return v;
	fail_msg("no verdict for %s", name.c_str());
	return r.scanners.front();
}

// ---- line fit ----------------------------------------------------------------

// The left scanner sees the wall at y = 8 as well as the ground: the line
// found is the ground (the lowest surface), none of its inliers are on the
// wall, and it lies on the true ground within the noise.
static void test_line_is_the_ground_not_the_wall(void **)
{
	Pose p = true_pose("left");
	std::vector<Eigen::Vector3d> pts = points(p, p, 10, 1);
	size_t on_wall = 0;
	for (const auto &q : pts)
		on_wall += std::fabs(q.y() - 8.0) < 0.05;
	assert_true(on_wall > 500);   // the scene really has a wall in view
	// A few strays far below the ground (multipath) must not become "the lowest".
	for (int i = 0; i < 20; ++i)
		pts.push_back(Eigen::Vector3d(2.0 + 0.1 * i, 3.0, -4.0));
	GroundLine line;
	std::vector<Eigen::Vector3d> ground;
	std::string err;
	assert_int_equal(ground_fit_line(pts, GroundFitOptions{}, &line, &ground, &err), 0);
	const PlaneDef g = scene_planes()[0];
	double ss = 0;
	for (const auto &q : ground) {
		// Only the wall's foot (within the 3σ_r band of the ground) may be
		// among the inliers: nothing higher up the wall.
		double d = g.normal.dot(q - g.point);
		assert_true(std::fabs(d) < 3 * kSigmaR + 1e-9 || std::fabs(q.y() - 8.0) > 0.05);
		assert_true(std::fabs(d) < 0.05);
		ss += d * d;
	}
	double rms = std::sqrt(ss / double(ground.size()));
	// Perpendicular scatter is σ_r·sin(incidence) <= σ_r; well below 3σ_r.
	assert_true(rms < 3 * kSigmaR);
	assert_true(rms > 0.05 * kSigmaR);   // and the noise is really there
	assert_true(std::fabs(g.normal.dot(line.direction)) < std::sin(deg2rad(0.02)));
	assert_true(line.length_m > 10.0);
	assert_true(ground.size() > 5000);
}

static void test_line_fit_refuses_bad_input(void **)
{
	GroundLine line;
	std::vector<Eigen::Vector3d> ground;
	std::string err;
	std::vector<Eigen::Vector3d> few(10, Eigen::Vector3d(1, 2, 3));
	assert_int_equal(ground_fit_line(few, GroundFitOptions{}, &line, &ground, &err), -1);
	assert_false(err.empty());
	// Only a vertical wall: no level line among the lowest points.
	std::vector<Eigen::Vector3d> wall;
	for (int i = 0; i < 500; ++i)
		wall.push_back(Eigen::Vector3d(1.0, 5.0, -2.4 + 0.004 * i));
	err.clear();
	assert_int_equal(ground_fit_line(wall, GroundFitOptions{}, &line, &ground, &err), -1);
	assert_false(err.empty());
}

// ---- the check -----------------------------------------------------------------

static void test_truth_passes(void **)
{
	std::vector<GroundScanner> sc = {fit("rear", true_pose("rear"), 11),
	                                 fit("left", true_pose("left"), 12),
	                                 fit("right", true_pose("right"), 13)};
	GroundReport rep;
	std::string err;
	assert_int_equal(ground_check(sc, GroundLimits{}, &rep, &err), 0);
	assert_true(rep.ok());
	assert_false(rep.ambiguous);
	const PlaneDef g = scene_planes()[0];
	// The common plane is the true ground: normal within 0.01°, offset 1 mm.
	assert_true(std::acos(std::min(1.0, rep.plane.normal.dot(g.normal))) < deg2rad(0.01));
	assert_true(std::fabs(rep.plane.d_m - g.normal.dot(g.point)) < 0.001);
	// Ground points against the true plane: a range error e along the unit
	// beam d moves a point e·(n·d) off the plane, so the RMS is
	// σ_r·sqrt(mean((n·d)²)); within 5 % (>= 5000 points: 1 % statistical).
	for (const auto &gs : sc) {
		Pose p = true_pose(gs.name);
		Eigen::Vector3d o(p.x_m, p.y_m, p.z_m);
		double ss = 0, ee = 0;
		size_t n = 0;
		for (const auto &q : gs.points) {
			if (std::fabs(q.y() - 8.0) < 0.05)
				continue;   // the wall's foot
			double d = g.normal.dot(q - g.point);
			double nd = g.normal.dot((q - o).normalized());
			ss += d * d;
			ee += nd * nd;
			++n;
		}
		double rms = std::sqrt(ss / double(n)), want = kSigmaR * std::sqrt(ee / double(n));
		assert_true(n > 5000);
		assert_true(rms > 0.95 * want && rms < 1.05 * want);
		assert_true(rms < 3 * kSigmaR);
	}
	for (const auto &v : rep.scanners) {
		assert_true(v.ok && v.in_reference);
		// Statistical error of a mean over >1000 points of σ <= 7 mm: < 1 mm.
		assert_true(std::fabs(v.height_offset_mm) < 1.0);
		assert_true(v.tilt_deg < 0.02);
		assert_true(v.rms_mm < 3 * kSigmaR * 1000);
	}
}

static void test_roll_flagged_by_name(void **)
{
	Pose bad = rolled(true_pose("left"), 0.5);
	std::vector<GroundScanner> sc = {fit("rear", true_pose("rear"), 21), fit("left", bad, 22),
	                                 fit("right", true_pose("right"), 23)};
	GroundReport rep;
	std::string err;
	assert_int_equal(ground_check(sc, GroundLimits{}, &rep, &err), 0);
	assert_int_equal(rep.flagged.size(), 1);
	assert_string_equal(rep.flagged[0].c_str(), "left");
	assert_false(rep.ambiguous);
	assert_false(verdict(rep, "left").in_reference);
	assert_true(verdict(rep, "left").tilt_deg > 0.2);
	assert_true(verdict(rep, "rear").ok && verdict(rep, "right").ok);
	assert_true(std::fabs(verdict(rep, "rear").height_offset_mm) < 1.0);
}

static void test_height_flagged_by_name(void **)
{
	// 0.5° of roll and 10 mm of height on the right scanner.
	Pose bad = rolled(true_pose("right"), -0.5);
	bad.z_m += 0.010;
	std::vector<GroundScanner> sc = {fit("rear", true_pose("rear"), 31),
	                                 fit("left", true_pose("left"), 32), fit("right", bad, 33)};
	GroundReport rep;
	std::string err;
	assert_int_equal(ground_check(sc, GroundLimits{}, &rep, &err), 0);
	assert_int_equal(rep.flagged.size(), 1);
	assert_string_equal(rep.flagged[0].c_str(), "right");
	// Height alone: 10 mm up shows as +10 mm at the footprint (statistical
	// error well under 1 mm); over a 5 mm limit it is flagged.
	Pose up = true_pose("rear");
	up.z_m += 0.010;
	sc = {fit("rear", up, 41), fit("left", true_pose("left"), 42),
	      fit("right", true_pose("right"), 43)};
	GroundLimits lim;
	lim.max_height_mm = 5.0;
	assert_int_equal(ground_check(sc, lim, &rep, &err), 0);
	assert_int_equal(rep.flagged.size(), 1);
	assert_string_equal(rep.flagged[0].c_str(), "rear");
	assert_true(std::fabs(verdict(rep, "rear").height_offset_mm - 10.0) < 1.0);
	assert_true(verdict(rep, "rear").tilt_deg < 0.02);   // pure translation: no tilt
}

// Two scanners: their ground lines cross, and two crossing lines are always
// coplanar, so a rotation that keeps them crossing is invisible; what two
// scanners can see is a height step (the lines pass each other).  When they
// disagree nobody can be singled out: both are flagged, ambiguous.
static void test_two_scanners_ambiguous(void **)
{
	Pose bad = true_pose("left");
	bad.z_m += 0.030;
	std::vector<GroundScanner> sc = {fit("rear", true_pose("rear"), 51), fit("left", bad, 52)};
	GroundReport rep;
	std::string err;
	assert_int_equal(ground_check(sc, GroundLimits{}, &rep, &err), 0);
	assert_true(rep.ambiguous);
	assert_int_equal(rep.flagged.size(), 2);
	// The 30 mm step is split between the two: about 15 mm each.
	assert_true(std::fabs(std::fabs(rep.scanners[0].height_offset_mm) - 15.0) < 3.0);
	assert_true(std::fabs(std::fabs(rep.scanners[1].height_offset_mm) - 15.0) < 3.0);
	// Two consistent scanners pass.
	sc = {fit("rear", true_pose("rear"), 53), fit("right", true_pose("right"), 54)};
	assert_int_equal(ground_check(sc, GroundLimits{}, &rep, &err), 0);
	assert_true(rep.ok());
	assert_false(rep.ambiguous);
}

static void test_check_refuses_bad_input(void **)
{
	GroundReport rep;
	std::string err;
	std::vector<GroundScanner> one = {fit("rear", true_pose("rear"), 61)};
	assert_int_equal(ground_check(one, GroundLimits{}, &rep, &err), -1);
	assert_false(err.empty());
	// Two scanners on the same line span no plane.
	std::vector<GroundScanner> same = {fit("rear", true_pose("rear"), 62),
	                                   fit("rear2", true_pose("rear"), 63)};
	err.clear();
	assert_int_equal(ground_check(same, GroundLimits{}, &rep, &err), -1);
	assert_false(err.empty());
}

// ---- the whole command ------------------------------------------------------------

static std::string tmpdir()
{
	static std::string dir;
	if (dir.empty()) {
		char tmpl[] = "/tmp/test_solver_ground.XXXXXX";
		assert_non_null(mkdtemp(tmpl));
		dir = tmpl;
	}
	return dir;
}

// A recording of n scans of the scene by the named scanner, as the device sends it.
static std::string record(const std::string &name, int n, uint64_t seed)
{
	std::mt19937_64 rng(seed);
	static lmd_scan s;
	static uint8_t payload[COLA_MAX_PAYLOAD], frame[COLA_MAX_FRAME];
	std::string path = tmpdir() + "/" + name + ".bin";
	FILE *f = fopen(path.c_str(), "wb");
	assert_non_null(f);
	for (int k = 0; k < n; ++k) {
		memset(&s, 0, sizeof s);
		s.device_number = 1;
		s.scan_counter = uint16_t(65530 + k);   // wraps inside the recording
		s.telegram_counter = uint16_t(k);
		s.scan_freq_hz100 = 2500;
		s.meas_freq_100hz = 540;
		s.n_ch16 = 1;
		struct lmd_channel &c = s.ch16[0];
		memcpy(c.content, "DIST1", 6);
		c.scale = 1.0f;
		c.start_1e4deg = -50000;
		c.step_1e4deg = 1667;
		c.count = 1141;
		std::vector<double> r = cast_scan(true_pose(name), rng);
		for (int i = 0; i < 1141; ++i)
			c.data[i] = uint16_t(std::lround(r[i] * 1000.0));
		ssize_t len = lmd_encode(&s, payload, sizeof payload);
		assert_true(len > 0);
		ssize_t fl = cola_frame_encode(frame, sizeof frame, payload, size_t(len));
		assert_true(fl > 0);
		assert_int_equal(fwrite(frame, 1, size_t(fl), f), size_t(fl));
	}
	fclose(f);
	return path;
}

static std::string pose_arg(const std::string &name, const Pose &p)
{
	char b[200];
	snprintf(b, sizeof b, "%s=%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", name.c_str(), p.x_m, p.y_m, p.z_m,
	         p.alpha_deg, p.beta_deg, p.gamma_deg);
	return b;
}

// Runs cmd_ground, stdout captured into *out.
static int run_ground(std::vector<std::string> words, std::string *out)
{
	return run_command(cmd_ground, std::move(words), out);
}

static void test_cmd_ground(void **)
{
	const std::string rear = record("rear", 8, 71), left = record("left", 8, 72),
	                  right = record("right", 8, 73);
	std::vector<std::string> args = {"--json", "rear=" + rear, "left=" + left, "right=" + right};
	std::string out;
	// Truth: exit 0, nobody flagged.
	std::vector<std::string> a = args;
	for (const char *n : {"rear", "left", "right"}) {
		a.push_back("--pose");
		a.push_back(pose_arg(n, true_pose(n)));
	}
	assert_int_equal(run_ground(a, &out), 0);
	nlohmann::json j = nlohmann::json::parse(out);
	assert_true(j["ok"].get<bool>());
	assert_int_equal(j["scanners"].size(), 3);
	for (const auto &s : j["scanners"]) {
		assert_true(std::fabs(s["height_offset_mm"].get<double>()) < 1.5);
		assert_true(s["tilt_deg"].get<double>() < 0.03);
	}
	assert_int_equal(j["inputs"][0]["scans"].get<int>(), 8);
	// 0.5° of roll on the rear scanner: exit 3, "rear" flagged.
	a = args;
	Pose bad = rolled(true_pose("rear"), 0.5);
	a.push_back("--pose");
	a.push_back(pose_arg("rear", bad));
	for (const char *n : {"left", "right"}) {
		a.push_back("--pose");
		a.push_back(pose_arg(n, true_pose(n)));
	}
	assert_int_equal(run_ground(a, &out), 3);
	j = nlohmann::json::parse(out);
	assert_false(j["ok"].get<bool>());
	assert_int_equal(j["flagged"].size(), 1);
	assert_string_equal(j["flagged"][0].get<std::string>().c_str(), "rear");
	// Bad input: one scanner only, a missing recording, a bad limit.
	assert_int_equal(run_ground({"rear=" + rear, "--pose", pose_arg("rear", true_pose("rear"))}, &out), 1);
	assert_int_equal(run_ground({"rear=/nonexistent", "left=" + left, "--pose",
	                             pose_arg("rear", true_pose("rear")), "--pose",
	                             pose_arg("left", true_pose("left"))},
	                            &out),
	                 1);
	assert_int_equal(run_ground({"rear=" + rear, "left=" + left, "--max-tilt-deg", "-1", "--pose",
	                             pose_arg("rear", true_pose("rear")), "--pose",
	                             pose_arg("left", true_pose("left"))},
	                            &out),
	                 1);
}

// Extrinsics from the version store: `current` by default, NAME@V for
// another version; a flagged store version is never `current`.
static void test_cmd_ground_store(void **)
{
	const std::string rear = record("rear", 6, 81), left = record("left", 6, 82),
	                  right = record("right", 6, 83);
	const std::string store = tmpdir() + "/store";
	for (const char *n : {"rear", "left", "right"}) {
		SolveResult r = fixture_result();
		r.scanner = n;
		r.extrinsics.value = true_pose(n);
		store_save(store, r);
		assert_int_equal(r.version, 1);
	}
	// Version 2 of left: rolled 0.5° in the vehicle frame, accepted.
	SolveResult r2 = fixture_result();
	r2.scanner = "left";
	r2.extrinsics.value = rolled(true_pose("left"), 0.5);
	store_save(store, r2);
	assert_int_equal(r2.version, 2);
	std::string out;
	assert_int_equal(run_ground({"--json", "--store", store, "rear=" + rear, "left=" + left,
	                             "right=" + right},
	                            &out),
	                 3);
	nlohmann::json j = nlohmann::json::parse(out);
	assert_int_equal(j["flagged"].size(), 1);
	assert_string_equal(j["flagged"][0].get<std::string>().c_str(), "left");
	assert_string_equal(j["inputs"][1]["extrinsics"].get<std::string>().c_str(), "store v0002");
	// left@1 is the truth again.
	assert_int_equal(run_ground({"--json", "--store", store, "rear=" + rear, "left@1=" + left,
	                             "right=" + right},
	                            &out),
	                 0);
	j = nlohmann::json::parse(out);
	assert_string_equal(j["inputs"][1]["extrinsics"].get<std::string>().c_str(), "store v0001");
	// --pose overrides the store for one scanner.
	assert_int_equal(run_ground({"--json", "--store", store, "--pose",
	                             pose_arg("left", true_pose("left")), "rear=" + rear,
	                             "left=" + left, "right=" + right},
	                            &out),
	                 0);
	// Missing versions and scanners the store does not know: exit 1.
	assert_int_equal(run_ground({"--store", store, "rear@7=" + rear, "left=" + left}, &out), 1);
	assert_int_equal(run_ground({"--store", store, "rear=" + rear, "front=" + left}, &out), 1);
	assert_int_equal(run_ground({"--store", tmpdir() + "/nostore", "rear=" + rear, "left=" + left},
	                            &out),
	                 1);
	assert_int_equal(run_ground({"--pose", pose_arg("rear", true_pose("rear")), "rear@1=" + rear,
	                             "--store", store, "left=" + left},
	                            &out),
	                 1);   // both --pose and @V for one scanner
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_line_is_the_ground_not_the_wall),
		cmocka_unit_test(test_line_fit_refuses_bad_input),
		cmocka_unit_test(test_truth_passes),
		cmocka_unit_test(test_roll_flagged_by_name),
		cmocka_unit_test(test_height_flagged_by_name),
		cmocka_unit_test(test_two_scanners_ambiguous),
		cmocka_unit_test(test_check_refuses_bad_input),
		cmocka_unit_test(test_cmd_ground),
		cmocka_unit_test(test_cmd_ground_store),
	};
	return cmocka_run_group_tests(tests, nullptr, nullptr);
}
