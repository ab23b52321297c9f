// SPDX-License-Identifier: BSD-2-Clause
// test_solver_solve.cpp — the solve pipeline: the worked example of
// docs/method.md §9 from the committed files for both headings (tolerances as
// stated there), exact recovery of random vehicle and scanner poses through
// the forward model, and the covariance test: with noise on the roof and the
// common points, the truth lies inside the reported 3σ in ≥ 99 % of 1000
// runs for every extrinsic parameter; and the invariance property: the TS
// frame translated by up to 1e7 m and rotated about the vertical leaves the
// extrinsics and their sigmas where they were.  Each input is hashed from
// the bytes that were parsed (a results log served by a FIFO).
#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "error.hpp"
#include "frames.hpp"
#include "rigid.hpp"
#include "sha256.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"
#include "survey.hpp"
#include "survey_read.hpp"
#include "vehicle.hpp"
#include "vehicle_read.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

static void assert_near_msg(double a, double b, double tol, const char *what)
{
	if (!(std::fabs(a - b) <= tol)) {
		print_error("%s: %.10g != %.10g (tol %g)\n", what, a, b, tol);
		fail();
	}
}

static void assert_angle_near(double a_deg, double b_deg, double tol, const char *what)
{
	assert_near_msg(wrap180(a_deg - b_deg), 0, tol, what);
}

static void assert_pose(const Pose &p, const double e[6], double tol_m, double tol_deg, const char *what)
{
	assert_near_msg(p.x_m, e[0], tol_m, what);
	assert_near_msg(p.y_m, e[1], tol_m, what);
	assert_near_msg(p.z_m, e[2], tol_m, what);
	assert_angle_near(p.alpha_deg, e[3], tol_deg, what);
	assert_angle_near(p.beta_deg, e[4], tol_deg, what);
	assert_angle_near(p.gamma_deg, e[5], tol_deg, what);
}

static SolveOptions paper_options(const std::string &vehicle)
{
	SolveOptions o;
	o.vehicle_path = vehicle;
	o.scanner = "rear";
	o.survey_paths = {"tests/data/solver/paper_survey.csv"};
	o.points_path = "tests/data/solver/paper_points.csv";
	return o;
}

// etc/vehicle.yaml has heading: horizontal: the paper's printed values.
static void test_paper_horizontal(void **state)
{
	(void)state;
	std::vector<std::string> warn;
	SolveResult r = solve_from_files(paper_options("etc/vehicle.yaml"), &warn);
	const double v_paper[6] = {1.6900, 1.3770, 0, -0.4139, 1.5694, 0.3851};
	const double v_this[6] = {1.6987, 1.3792, 0.0001, -0.4158, 1.5698, 0.3845};
	const double s_paper[6] = {4.2047, 1.3638, -0.6145, 0.0014, 0.8924, 269.2598};
	const double s_rigid[6] = {4.2048, 1.3627, -0.6133, 0.0010, 0.8925, 269.2601};
	const double e_paper[6] = {2.4883, -0.0041, -0.6816, 358.4242, 0.5091, 268.8997};
	const double e_this[6] = {2.4884, -0.0047, -0.6818, 358.4233, 0.5072, 268.9005};
	// The paper's vehicle angles to 0.005°; its origin is (C3.x, C3.y, 0), not O.
	assert_angle_near(r.vehicle_to_ts.value.alpha_deg, v_paper[3], 0.005, "paper vehicle alpha");
	assert_angle_near(r.vehicle_to_ts.value.beta_deg, v_paper[4], 0.005, "paper vehicle beta");
	assert_angle_near(r.vehicle_to_ts.value.gamma_deg, v_paper[5], 0.005, "paper vehicle gamma");
	assert_pose(r.vehicle_to_ts.value, v_this, 0.00006, 0.00006, "vehicle -> TS, this method");
	assert_pose(r.scanner_to_ts.value, s_paper, 0.0015, 0.002, "scanner -> TS vs paper");
	assert_pose(r.scanner_to_ts.value, s_rigid, 0.00006, 0.00006, "scanner -> TS rigid");
	assert_pose(r.extrinsics.value, e_paper, 0.002, 0.005, "extrinsics vs paper");
	assert_pose(r.extrinsics.value, e_this, 0.00006, 0.00006, "extrinsics, this method");
	const double res_mm[4] = {5.5, 7.0, 10.3, 11.5};
	const char *ids[4] = {"201", "202", "203", "204"};
	assert_int_equal(r.residuals.size(), 4);
	for (int i = 0; i < 4; ++i) {
		assert_string_equal(r.residuals[i].id.c_str(), ids[i]);
		assert_near_msg(r.residuals[i].norm_mm, res_mm[i], 0.05, ids[i]);
	}
	assert_near_msg(r.rms_mm, 8.9, 0.05, "rms");
	assert_int_equal(r.redundancy, 6);
	assert_false(r.flagged);
	assert_near_msg(r.scale, 1.0, 0, "scale");
	assert_int_equal(r.inputs.size(), 3);
	// The paper's bearing against the platform's heading on its roof: 0.103°
	// (docs/method.md §6), inside the default 0.2° limit.
	const Check *hb = nullptr;
	for (const Check &c : r.checks)
		if (c.name == "heading_bias")
			hb = &c;
	assert_non_null(hb);
	assert_true(hb->ok);
	assert_near_msg(hb->items[0].value, -0.103, 0.001, "heading bias");
	// The same van 2° more out of level, rolled about its long axis: the
	// bias grows past the limit and the result is flagged.
	VehicleConfig veh = vehicle_load("etc/vehicle.yaml");
	Eigen::Vector3d roof[6];
	const auto ids6 = veh.roof_ids();
	const auto pts = survey_read("tests/data/solver/paper_survey.csv", 0.075);
	const Eigen::Matrix3d tilt = rotation_from_angles(deg2rad(2.0), 0, 0);
	for (int i = 0; i < 6; ++i)
		for (const SurveyPoint &p : pts)
			if (p.id == ids6[i])
				roof[i] = tilt * p.xyz_m;
	std::vector<CommonObs> obs;
	for (const CommonPoint &c : r.points) {
		CommonObs o;
		o.id = c.id;
		o.p_S = Eigen::Vector3d(c.scanner[0], c.scanner[1], c.scanner[2]);
		o.p_T = tilt * Eigen::Vector3d(c.ts[0], c.ts[1], c.ts[2]);
		o.cov_S = o.cov_T = 1e-6 * Eigen::Matrix3d::Identity();
		obs.push_back(o);
	}
	const SolveResult t = solve_compute(veh, *veh.scanner("rear"), roof, obs, false);
	for (const Check &c : t.checks)
		if (c.name == "heading_bias") {
			print_message("tilted 2 deg: %s\n", c.message.c_str());
			assert_false(c.ok);
			assert_true(std::fabs(c.items[0].value) > 0.2);
		}
	assert_true(t.flagged);
}

static void test_paper_scale(void **state)
{
	(void)state;
	std::vector<std::string> warn;
	SolveOptions o = paper_options("etc/vehicle.yaml");
	o.estimate_scale = true;
	SolveResult r = solve_from_files(o, &warn);
	const double s_paper[6] = {4.2047, 1.3638, -0.6145, 0.0014, 0.8924, 269.2598};
	assert_pose(r.scanner_to_ts.value, s_paper, 0.00015, 0.002, "scanner -> TS free scale vs paper");
	assert_near_msg(r.scale, 0.99792, 0.000005, "scale");
	assert_true(r.scale_estimated);
	assert_int_equal(r.redundancy, 5);
}

static std::string write_platform_vehicle(void)
{
	std::ifstream in("etc/vehicle.yaml");
	std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	size_t p = text.find("heading: horizontal");
	assert_true(p != std::string::npos);
	text.replace(p, 19, "heading: platform");
	char path[] = "/tmp/test_solver_solve_XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	FILE *f = fdopen(fd, "w");
	std::fputs(text.c_str(), f);
	std::fclose(f);
	return path;
}

static void test_paper_platform(void **state)
{
	(void)state;
	std::string veh = write_platform_vehicle();
	std::vector<std::string> warn;
	SolveResult r = solve_from_files(paper_options(veh), &warn);
	std::remove(veh.c_str());
	const double v_this[6] = {1.6987, 1.3791, 0.0001, -0.3991, 1.5726, 0.4874};
	const double e_this[6] = {2.4883, 0.0001, -0.6820, 358.4202, 0.5268, 268.7977};
	assert_pose(r.vehicle_to_ts.value, v_this, 0.00006, 0.00006, "vehicle -> TS, platform");
	assert_pose(r.extrinsics.value, e_this, 0.00006, 0.00006, "extrinsics, platform");
	// docs/method.md §6: the platform's heading is 0.103° above the horizontal bearing.
	assert_near_msg(r.vehicle_to_ts.value.gamma_deg - 0.3845, 0.103, 0.001, "heading difference");
}

// ---- forward model: truth -> roof points and common points -> solve.

struct Truth {
	Eigen::Matrix3d R_TC;   // vehicle -> TS
	Eigen::Vector3d O;
	Eigen::Matrix3d R_CS;   // scanner -> vehicle
	Eigen::Vector3d t_CS;
};

// Roof points in the vehicle frame for which §6 is exact: a rectangle in the
// platform z = 0 with its long edges along X and short edges along Y, the
// antennas on the X axis; order a0 a1 b0 b1 front rear.
static const double kRoofV[6][3] = {{-0.02, -0.49, 0}, {0.96, -0.49, 0}, {-0.02, 0.48, 0},
				    {0.96, 0.48, 0}, {0, 0, 0.317}, {2.235, 0, -0.198}};

static Truth random_truth(std::mt19937 &rng)
{
	std::uniform_real_distribution<double> tilt(-0.05, 0.05), head(-kPi, kPi), pos(-20, 20);
	std::uniform_real_distribution<double> d(-0.02, 0.02), da(-0.02, 0.02);
	Truth t;
	t.R_TC = rotation_from_angles(tilt(rng), tilt(rng), head(rng));
	t.O = Eigen::Vector3d(pos(rng), pos(rng), tilt(rng));
	t.R_CS = rotation_from_angles(deg2rad(358.42) + da(rng), deg2rad(0.51) + da(rng),
				      deg2rad(268.9) + da(rng));
	t.t_CS = Eigen::Vector3d(2.49 + d(rng), d(rng), -0.68 + d(rng));
	return t;
}

struct Problem {
	Eigen::Vector3d roof[6];
	std::vector<CommonObs> obs;
};

static Problem forward(const Truth &t, std::mt19937 &rng, int nspheres, double sigma_T,
		       double sigma_S, bool noise)
{
	std::normal_distribution<double> g(0, 1);
	std::uniform_real_distribution<double> ux(-3, 3), uz(-1.8, -0.5), us(0.015, 0.055);
	auto nz = [&](double s) {
		return noise ? Eigen::Vector3d(s * g(rng), s * g(rng), s * g(rng)) : Eigen::Vector3d::Zero();
	};
	Problem p;
	for (int i = 0; i < 6; ++i)
		p.roof[i] = t.O + t.R_TC * Eigen::Vector3d(kRoofV[i][0], kRoofV[i][1], kRoofV[i][2]) + nz(sigma_T);
	std::vector<Eigen::Vector3d> pS{Eigen::Vector3d(0, -0.063, 0)};
	// Spheres spread across the scan line, left and right of the scanner.
	for (int i = 1; i <= nspheres; ++i) {
		double x = (i % 2 ? -1 : 1) * (0.8 + 2.2 * (double)i / nspheres) + 0.2 * ux(rng) / 3;
		pS.emplace_back(x, us(rng), uz(rng));
	}
	for (size_t i = 0; i < pS.size(); ++i) {
		CommonObs o;
		o.id = std::to_string(201 + i);
		const Eigen::Vector3d pT = t.O + t.R_TC * (t.t_CS + t.R_CS * pS[i]);
		o.p_S = pS[i] + nz(sigma_S);
		o.p_T = pT + nz(sigma_T);
		o.cov_S = sigma_S * sigma_S * Eigen::Matrix3d::Identity();
		o.cov_T = sigma_T * sigma_T * Eigen::Matrix3d::Identity();
		p.obs.push_back(o);
	}
	return p;
}

static Pose truth_pose(const Eigen::Vector3d &t, const Eigen::Matrix3d &R)
{
	return Rigid3d(R, t).pose();
}

static VehicleConfig platform_vehicle(double ts_sigma)
{
	VehicleConfig v;
	v.heading = Heading::Platform;
	v.ts_sigma_m = ts_sigma;
	return v;
}

static void test_exact_forward(void **state)
{
	(void)state;
	std::mt19937 rng(21);
	VehicleConfig veh = platform_vehicle(0.002);
	ScannerConfig sc;
	sc.name = "rear";
	for (int run = 0; run < 300; ++run) {
		Truth t = random_truth(rng);
		Problem p = forward(t, rng, 2 + run % 5, 0.002, 0.002, false);
		SolveResult r = solve_compute(veh, sc, p.roof, p.obs, run % 2 == 1);
		Pose ext = truth_pose(t.t_CS, t.R_CS), veh_p = truth_pose(t.O, t.R_TC);
		Pose s2t = truth_pose(t.O + t.R_TC * t.t_CS, t.R_TC * t.R_CS);
		for (int k = 0; k < 6; ++k) {
			const double tol = k < 3 ? 1e-9 : 1e-7;   // m, degrees (1e-9 rad)
			assert_near_msg(wrap180(pose_param(r.extrinsics.value, k) - pose_param(ext, k)), 0, tol, "extrinsics");
			assert_near_msg(wrap180(pose_param(r.vehicle_to_ts.value, k) - pose_param(veh_p, k)), 0, tol, "vehicle");
			assert_near_msg(wrap180(pose_param(r.scanner_to_ts.value, k) - pose_param(s2t, k)), 0, tol, "scanner->TS");
		}
		assert_true(r.rms_mm < 1e-6);
	}
}

// Marks off square, as painted by hand (the simulated vans' roof,
// tests/data/system/rear.yaml: short edges 1.2° and 0.9° off the normal to
// the long ones), and the rear antenna lower: `heading: platform` gives the
// platform's frame exactly at any tilt and heading; the paper's slopes leak
// the pitch into the roll (docs/method.md §6: 0.028° at 1.6° of pitch).
static void test_platform_off_square(void **state)
{
	(void)state;
	static const double roof_V[6][3] = {{-0.030, -0.490, 0}, {0.950, -0.500, 0}, {-0.015, 0.480, 0},
					    {0.970, 0.470, 0}, {0, 0, 0.317}, {2.235, 0, -0.260}};
	std::mt19937 rng(5);
	std::uniform_real_distribution<double> tilt(deg2rad(-3), deg2rad(3)), head(-kPi, kPi), pos(-20, 20);
	double worst_slopes_roll_deg = 0;
	for (int run = 0; run < 200; ++run) {
		const Eigen::Matrix3d R = rotation_from_angles(tilt(rng), tilt(rng), head(rng));
		const Eigen::Vector3d O(pos(rng), pos(rng), pos(rng) / 20);
		Eigen::Vector3d roof_T[6];
		for (int i = 0; i < 6; ++i)
			roof_T[i] = O + R * Eigen::Vector3d(roof_V[i][0], roof_V[i][1], roof_V[i][2]);
		const VehicleFrame f = vehicle_frame_from_roof(roof_T, 0.317, Heading::Platform);
		const Eigen::AngleAxisd err(R.transpose() * f.R_TC);
		assert_near_msg(err.angle(), 0, 1e-12, "platform frame, rotation (rad)");
		assert_near_msg((f.O - O).norm(), 0, 1e-12, "platform frame, origin (m)");
		assert_near_msg((rotation_from_angles(f.angles_rad(0), f.angles_rad(1), f.angles_rad(2)) -
				 f.R_TC).norm(), 0, 1e-12, "angles of the platform frame");
		const VehicleFrame h = vehicle_frame_from_roof(roof_T, 0.317, Heading::Horizontal);
		const Eigen::Vector3d truth = angles_from_rotation(R);
		worst_slopes_roll_deg = std::max(worst_slopes_roll_deg,
						 std::fabs(wrap180(rad2deg(h.angles_rad(0) - truth(0)))));
	}
	// The leak is about skew × pitch, 1.0° (the mean skew) × 3° at most: 0.054°.
	print_message("slopes' worst roll error over the tilts: %.4f deg\n", worst_slopes_roll_deg);
	assert_true(worst_slopes_roll_deg > 0.02 && worst_slopes_roll_deg < 0.1);
}

// The covariance test of docs/design.md's solver target.
static void test_coverage_3sigma(void **state)
{
	(void)state;
	std::mt19937 rng(22);
	const double sigma_T = 0.002, sigma_S = 0.003;
	VehicleConfig veh = platform_vehicle(sigma_T);
	ScannerConfig sc;
	sc.name = "rear";
	const int runs = 1000;
	int inside_ext[6] = {0}, inside_s2t[6] = {0}, inside_veh[6] = {0};
	double z2[6] = {0};
	for (int run = 0; run < runs; ++run) {
		Truth t = random_truth(rng);
		Problem p = forward(t, rng, 3 + run % 3, sigma_T, sigma_S, true);
		SolveResult r = solve_compute(veh, sc, p.roof, p.obs, false);
		Pose ext = truth_pose(t.t_CS, t.R_CS), veh_p = truth_pose(t.O, t.R_TC);
		Pose s2t = truth_pose(t.O + t.R_TC * t.t_CS, t.R_TC * t.R_CS);
		for (int k = 0; k < 6; ++k) {
			double e = pose_param(r.extrinsics.value, k) - pose_param(ext, k);
			if (k >= 3)
				e = wrap180(e);
			const double s = pose_param(r.extrinsics.sigma, k);
			inside_ext[k] += std::fabs(e) <= 3 * s;
			z2[k] += (e / s) * (e / s);
			double es = pose_param(r.scanner_to_ts.value, k) - pose_param(s2t, k);
			if (k >= 3)
				es = wrap180(es);
			inside_s2t[k] += std::fabs(es) <= 3 * pose_param(r.scanner_to_ts.sigma, k);
			double ev = pose_param(r.vehicle_to_ts.value, k) - pose_param(veh_p, k);
			if (k >= 3)
				ev = wrap180(ev);
			inside_veh[k] += std::fabs(ev) <= 3 * pose_param(r.vehicle_to_ts.sigma, k);
		}
	}
	for (int k = 0; k < 6; ++k) {
		print_message("param %d: extrinsics inside 3σ %d/%d, mean z² %.3f; scanner->TS %d; vehicle %d\n",
			      k, inside_ext[k], runs, z2[k] / runs, inside_s2t[k], inside_veh[k]);
		assert_true(inside_ext[k] >= 990);
		assert_true(inside_s2t[k] >= 990);
		assert_true(inside_veh[k] >= 990);
		// Not just wide: the sigmas must not be inflated either (mean z² ≈ 1, se ≈ 0.045).
		assert_near_msg(z2[k] / runs, 1.0, 0.2, "mean squared z");
	}
}

// ---- the TS frame's origin and heading are arbitrary (a national grid,
// a site grid, a station-centred frame): the extrinsics must not move.

static Eigen::Vector3d move_T(const Eigen::Matrix3d &Rz, const Eigen::Vector3d &d, const Eigen::Vector3d &p)
{
	return Rz * p + d;
}

static double g_max_dev_m = 0, g_max_dev_deg = 0;   // printed by the invariance tests

static void assert_same_extrinsics(const SolveResult &a, const SolveResult &b, const char *what)
{
	for (int k = 0; k < 6; ++k) {
		const double d = std::fabs(wrap180(pose_param(a.extrinsics.value, k) - pose_param(b.extrinsics.value, k)));
		double &m = k < 3 ? g_max_dev_m : g_max_dev_deg;
		m = std::max(m, d);
	}
	// 1e-6 m and 1e-6°: far below any survey, far above the rounding of
	// coordinates of 1e7 m (2e-9 m).
	for (int k = 0; k < 6; ++k) {
		const double tol = 1e-6;   // m, degrees
		assert_near_msg(wrap180(pose_param(a.extrinsics.value, k) - pose_param(b.extrinsics.value, k)), 0,
				tol, what);
		const double sa = pose_param(a.extrinsics.sigma, k), sb = pose_param(b.extrinsics.sigma, k);
		assert_near_msg(sa, sb, 1e-6 * sb + 1e-12, what);
	}
	assert_near_msg(a.sigma0, b.sigma0, 1e-6 * b.sigma0 + 1e-12, what);
	assert_near_msg(a.rms_mm, b.rms_mm, 1e-6, what);
}

static void test_invariant_to_ts_frame(void **state)
{
	(void)state;
	g_max_dev_m = g_max_dev_deg = 0;
	std::mt19937 rng(23);
	std::uniform_real_distribution<double> turn(-kPi, kPi), far(-1e7, 1e7), unit(0, 1);
	VehicleConfig veh = platform_vehicle(0.002);
	ScannerConfig sc;
	sc.name = "rear";
	for (int run = 0; run < 200; ++run) {
		Truth t = random_truth(rng);
		Problem p = forward(t, rng, 2 + run % 5, 0.002, 0.003, true);
		const bool scale = run % 3 == 2;
		const SolveResult r0 = solve_compute(veh, sc, p.roof, p.obs, scale);
		// Half the runs on the largest offsets, the others anywhere below.
		const double mag = run % 2 ? 1e7 : 1e7 * unit(rng);
		Eigen::Vector3d d(far(rng), far(rng), far(rng));
		d *= mag / d.norm();
		const Eigen::Matrix3d Rz = R3(turn(rng));
		Problem q = p;
		for (int i = 0; i < 6; ++i)
			q.roof[i] = move_T(Rz, d, p.roof[i]);
		for (auto &o : q.obs)
			o.p_T = move_T(Rz, d, o.p_T);
		const SolveResult r1 = solve_compute(veh, sc, q.roof, q.obs, scale);
		assert_same_extrinsics(r1, r0, "moved TS frame");
		// The TS-side poses move with the frame.
		const Eigen::Vector3d o0(r0.vehicle_to_ts.value.x_m, r0.vehicle_to_ts.value.y_m, r0.vehicle_to_ts.value.z_m);
		const Eigen::Vector3d o1(r1.vehicle_to_ts.value.x_m, r1.vehicle_to_ts.value.y_m, r1.vehicle_to_ts.value.z_m);
		assert_near_msg((move_T(Rz, d, o0) - o1).norm(), 0, 1e-6, "vehicle origin moved with the frame");
	}
	print_message("largest change of the extrinsics: %.2g m, %.2g deg\n", g_max_dev_m, g_max_dev_deg);
}

// The same through the files: the paper's survey written on a national
// grid (E 500 000, N 5 400 000) and on it turned about the vertical.
static void test_paper_on_grid(void **state)
{
	(void)state;
	g_max_dev_m = g_max_dev_deg = 0;
	std::vector<std::string> warn;
	const SolveResult r0 = solve_from_files(paper_options("etc/vehicle.yaml"), &warn);
	const auto pts = survey_read("tests/data/solver/paper_survey.csv", 0.075);
	std::mt19937 rng(24);
	std::uniform_real_distribution<double> turn(-kPi, kPi);
	for (int run = 0; run < 20; ++run) {
		const Eigen::Matrix3d Rz = run == 0 ? Eigen::Matrix3d::Identity() : R3(turn(rng));
		const Eigen::Vector3d d(5400000.0 + run * 12345.678, 500000.0 - run * 2345.6, 100.0 * run);
		char path[] = "/tmp/test_solver_solve_grid_XXXXXX";
		int fd = mkstemp(path);
		assert_true(fd >= 0);
		FILE *f = fdopen(fd, "w");
		std::fputs("id,x,y,z\n", f);
		for (const auto &p : pts) {
			const Eigen::Vector3d q = move_T(Rz, d, p.xyz_m);
			std::fprintf(f, "%s,%.17g,%.17g,%.17g\n", p.id.c_str(), q.x(), q.y(), q.z());
		}
		std::fclose(f);
		SolveOptions o = paper_options("etc/vehicle.yaml");
		o.survey_paths = {path};
		const SolveResult r1 = solve_from_files(o, &warn);
		std::remove(path);
		assert_same_extrinsics(r1, r0, "paper survey on a grid");
	}
	print_message("largest change of the extrinsics: %.2g m, %.2g deg\n", g_max_dev_m, g_max_dev_deg);
}

// The paper's survey written in the dialects instruments and office
// packages export (tests/data/solver, docs/survey-formats.md) solves to the
// extrinsics of the plain CSV of the coordinates each one encodes: the
// paper's own for the cartesian ones, the reduction of the rounded
// observations for the polar ones, on a national grid for the *_grid_* files.
static void test_dialects_solve_alike(void **state)
{
	(void)state;
	const std::string D = "tests/data/solver/";
	const struct {
		const char *file, *reference;
	} cases[] = {
		{"paper_survey_gsi8.gsi", "paper_survey.csv"},            // GSI-8, CR
		{"paper_survey_gsi16.gsi", "paper_survey.csv"},           // GSI-16, CRLF, BOM, units 6 and 8
		{"paper_survey.gsi", "paper_survey.csv"},
		{"paper_survey_polar16.gsi", "paper_survey_polar16.csv"}, // polar, DDDMMSSs
		{"paper_survey_polar8.gsi", "paper_survey_polar8.csv"},   // polar, gon, station block
		{"paper_survey_semicolon.csv", "paper_survey.csv"},       // ';', decimal comma, quotes
		{"paper_survey.xml", "paper_survey.csv"},                 // LandXML CgPoint
		{"paper_survey_grid.csv", "paper_survey.csv"},
		{"paper_survey_grid_gsi16.gsi", "paper_survey_grid.csv"},
		{"paper_survey_grid_polar16.gsi", "paper_survey_grid_polar16.csv"},
		{"paper_survey_grid_semicolon.csv", "paper_survey_grid.csv"},
		{"paper_survey_grid.xml", "paper_survey_grid.csv"},
	};
	std::vector<std::string> warn;
	const SolveResult paper = solve_from_files(paper_options("etc/vehicle.yaml"), &warn);
	for (const auto &c : cases) {
		SolveOptions o = paper_options("etc/vehicle.yaml");
		o.survey_paths = {D + c.file};
		std::vector<std::string> w;
		const SolveResult r = solve_from_files(o, &w);
		o.survey_paths = {D + c.reference};
		const SolveResult ref = solve_from_files(o, &warn);
		for (int k = 0; k < 6; ++k) {
			const double tol = k < 3 ? 1e-5 : 1e-4;   // m, degrees
			assert_near_msg(wrap180(pose_param(r.extrinsics.value, k) - pose_param(ref.extrinsics.value, k)), 0,
					tol, c.file);
			// Each encodes the paper's survey: the polar files to their
			// rounding (0.1", 1e-5 gon, 1e-5 m: a few µm on 5 m).
			assert_near_msg(wrap180(pose_param(r.extrinsics.value, k) - pose_param(paper.extrinsics.value, k)), 0,
					k < 3 ? 5e-5 : 5e-4, c.file);
		}
		double dm = 0, dd = 0;
		for (int k = 0; k < 6; ++k) {
			const double d = std::fabs(wrap180(pose_param(r.extrinsics.value, k) - pose_param(ref.extrinsics.value, k)));
			(k < 3 ? dm : dd) = std::max(k < 3 ? dm : dd, d);
		}
		print_message("%-32s %zu warning(s), vs its reference %.1g m %.1g deg\n", c.file, w.size(), dm, dd);
		if (std::string(c.file).find("gsi16") != std::string::npos) {
			// The unused point without height and the unused id measured at
			// two places 350 mm apart are reported, not fatal.
			assert_int_equal(w.size(), 2);
			bool mh1 = false, bm7 = false;
			for (const auto &m : w) {
				mh1 = mh1 || (m.find("height (WI 83): not measured (dashes) (point not used)") != std::string::npos);
				bm7 = bm7 || (m.find("point 'BM7' measured at") != std::string::npos &&
					      m.find("350.0 mm apart") != std::string::npos);
			}
			assert_true(mh1 && bm7);
		}
	}
}

// A point the calibration needs and the file cannot give is an error naming
// where it is; the same on an unused point a warning.
static void test_unusable_points(void **state)
{
	(void)state;
	const std::string gsi = read_text_file("tests/data/solver/paper_survey_gsi16.gsi");
	auto write_tmp = [](const std::string &text) {
		char path[] = "/tmp/test_solver_solve_gsi_XXXXXX";
		int fd = mkstemp(path);
		assert_true(fd >= 0);
		FILE *f = fdopen(fd, "w");
		std::fwrite(text.data(), 1, text.size(), f);
		std::fclose(f);
		return std::string(path);
	};
	// C3's height dashed (line 4 of the file).
	std::string t = gsi;
	const size_t at = t.find("83..16+0000000000003170");
	assert_true(at != std::string::npos);
	t.replace(at, 23, "83..16+000000000000----");
	const std::string p = write_tmp(t);
	SolveOptions o = paper_options("etc/vehicle.yaml");
	o.survey_paths = {p};
	std::vector<std::string> w;
	std::string err;
	try {
		solve_from_files(o, &w);
	} catch (const InputError &e) {
		err = e.what();
	}
	std::remove(p.c_str());
	if (err.find(p + ":4: height (WI 83): not measured (dashes) (needed as the roof point front_antenna)") ==
	    std::string::npos) {
		print_error("message: %s\n", err.c_str());
		fail();
	}
}

// The stored hash of an input is of the bytes the solve parsed.  While the
// daemon appends to the day's log, reading the file a second time to hash it
// would describe records the solve never saw.  The log here is a FIFO: a
// writer hands over the whole log once; should the solve open it again, the
// writer answers that open with a single further record, whose hash is not
// the log's.  The writer gives the solve up to 10 s to finish before it
// looks for a second reader; the test takes that long only when it fails.
static void test_log_hashed_as_parsed(void **state)
{
	(void)state;
	std::ifstream in("tests/data/solver/paper_spheres.jsonl", std::ios::binary);
	std::ostringstream ss;
	ss << in.rdbuf();
	const std::string log = ss.str();
	assert_true(log.size() > 100);
	const std::string later = log.substr(0, log.find('\n') + 1);
	char dir[] = "/tmp/lmscal-solve-fifo.XXXXXX";
	assert_non_null(mkdtemp(dir));
	const std::string fifo = std::string(dir) + "/lmscald-2026-01-01.jsonl";
	assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);

	std::mutex mu;
	std::condition_variable cv;
	bool solved = false;
	bool second_open = false;
	std::thread writer([&] {
		const int fd = open(fifo.c_str(), O_WRONLY | O_CLOEXEC);   // until the solve opens it
		if (fd >= 0) {
			size_t off = 0;
			while (off < log.size()) {
				const ssize_t n = write(fd, log.data() + off, log.size() - off);
				if (n <= 0)
					break;
				off += (size_t)n;
			}
			close(fd);
		}
		std::unique_lock<std::mutex> lk(mu);
		if (cv.wait_for(lk, std::chrono::seconds(10), [&] { return solved; }))
			return;
		// Not finished: the solve may be blocked opening the log once more.
		const int fd2 = open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
		if (fd2 >= 0) {
			second_open = true;
			if (write(fd2, later.data(), later.size()) < 0)
				std::fprintf(stderr, "write to the FIFO: %s\n", std::strerror(errno));
			close(fd2);
		}
	});
	SolveOptions o = paper_options("etc/vehicle.yaml");
	o.points_path.clear();
	o.spheres_path = fifo;
	std::vector<std::string> warn;
	SolveResult r;
	std::string err;
	try {
		r = solve_from_files(o, &warn);
	} catch (const std::exception &e) {
		err = e.what();
	}
	{
		std::lock_guard<std::mutex> lk(mu);
		solved = true;
	}
	cv.notify_all();
	writer.join();
	unlink(fifo.c_str());
	rmdir(dir);
	if (!err.empty()) {
		print_error("solve: %s\n", err.c_str());
		fail();
	}
	int logs = 0;
	for (const InputFile &f : r.inputs)
		if (f.role == "spheres") {
			logs++;
			assert_string_equal(f.path.c_str(), fifo.c_str());
			assert_string_equal(f.sha256.c_str(), sha256_hex(log).c_str());
		}
	assert_int_equal(logs, 1);
	assert_false(second_open);
	// The fixes of the log were used: the three spheres and the feature point.
	assert_true(r.points.size() >= 4);
}

// Every input's hash is that of its file's bytes.
static void test_inputs_hashed(void **state)
{
	(void)state;
	std::vector<std::string> warn;
	const SolveResult r = solve_from_files(paper_options("etc/vehicle.yaml"), &warn);
	assert_int_equal(r.inputs.size(), 3);
	const char *const roles[3] = {"vehicle", "survey", "points"};
	for (size_t i = 0; i < 3; i++) {
		assert_string_equal(r.inputs[i].role.c_str(), roles[i]);
		assert_string_equal(r.inputs[i].sha256.c_str(), sha256_file_hex(r.inputs[i].path).c_str());
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_paper_horizontal),
		cmocka_unit_test(test_paper_scale),
		cmocka_unit_test(test_paper_platform),
		cmocka_unit_test(test_exact_forward),
		cmocka_unit_test(test_platform_off_square),
		cmocka_unit_test(test_coverage_3sigma),
		cmocka_unit_test(test_invariant_to_ts_frame),
		cmocka_unit_test(test_paper_on_grid),
		cmocka_unit_test(test_dialects_solve_alike),
		cmocka_unit_test(test_unusable_points),
		cmocka_unit_test(test_log_hashed_as_parsed),
		cmocka_unit_test(test_inputs_hashed),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
