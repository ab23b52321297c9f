// SPDX-License-Identifier: BSD-2-Clause
// test_solver_checks.cpp — the solve's checks as a surveyor reads them:
// the empirical range holds the method's own repeatability on the reference
// van (etc/vehicle.yaml) over seeded simulated calibrations; the window from
// the store's history; the roof geometry check; every check carries its
// value and limits; every common point keeps its evidence from the results
// log or the points file; and the report's verdict on the ground tilt.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "adjust.hpp"
#include "cloud_args.hpp"
#include "commands.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "ground_report.hpp"
#include "report_text.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"
#include "store.hpp"
#include "vehicle.hpp"
#include "vehicle_read.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

namespace {

// The paper's van (docs/method.md §9) as the truth of the simulation: its roof
// points in the TS frame, its rear scanner's extrinsics as this method
// computes them with `heading: horizontal` (the reference file's), and the
// scanner-frame common points of its table.
const double kRoofT[6][3] = {{1.658, 0.882, 0.045},   {2.642, 0.867, 0.071},  {1.6755, 1.8603, 0.0511},
			     {2.6616, 1.8455, 0.0791}, {1.690, 1.377, 0.317}, {3.9251, 1.3620, -0.1980}};
const double kTruthExt[6] = {2.4884, -0.0047, -0.6818, 358.4233, 0.5072, 268.9005};
const char *const kIds[4] = {"201", "202", "203", "204"};
const double kPointsS[4][3] = {{0, -0.0630, 0}, {-1.6536, 0.0329, -0.7833}, {1.5443, 0.0289, -0.8418},
			       {2.2372, 0.0213, -0.8509}};

Pose truth_pose()
{
	Pose p;
	p.x_m = kTruthExt[0];
	p.y_m = kTruthExt[1];
	p.z_m = kTruthExt[2];
	p.alpha_deg = kTruthExt[3];
	p.beta_deg = kTruthExt[4];
	p.gamma_deg = kTruthExt[5];
	return p;
}

// One simulated calibration: TS coordinates of roof and common points with
// N(0, ts_sigma) per axis, scanner-frame points with N(0, sigma_S) (the
// feature point with feature_sigma when the scanner side is a sphere log),
// all of them stated to the fit as exactly these precisions.
SolveResult simulate(const VehicleConfig &veh, const ScannerConfig &sc, std::mt19937_64 &rng, bool points_path,
		     const EmpiricalWindow *window = nullptr, double bump_y_m = 0)
{
	std::normal_distribution<double> n01(0.0, 1.0);
	auto noise = [&](double s) { return Eigen::Vector3d(s * n01(rng), s * n01(rng), s * n01(rng)); };
	Eigen::Vector3d roof_true[6], roof[6];
	for (int i = 0; i < 6; ++i) {
		roof_true[i] = Eigen::Vector3d(kRoofT[i][0], kRoofT[i][1], kRoofT[i][2]);
		roof[i] = roof_true[i] + noise(veh.ts_sigma_m);
	}
	const VehicleFrame vf = vehicle_frame_from_roof(roof_true, veh.antenna_height_m, veh.heading);
	const Eigen::Matrix3d R_CS =
		rotation_from_angles(deg2rad(kTruthExt[3]), deg2rad(kTruthExt[4]), deg2rad(kTruthExt[5]));
	const Eigen::Vector3d t_CS(kTruthExt[0], kTruthExt[1] + bump_y_m, kTruthExt[2]);
	std::vector<CommonObs> obs;
	for (int i = 0; i < 4; ++i) {
		CommonObs o;
		o.id = kIds[i];
		const Eigen::Vector3d p_S(kPointsS[i][0], kPointsS[i][1], kPointsS[i][2]);
		const double s_S = points_path ? veh.points_sigma_m : i == 0 ? veh.feature_sigma_m : veh.sphere_sigma_floor_m;
		o.p_S = p_S + noise(s_S);
		o.p_T = vf.O + vf.R_TC * (t_CS + R_CS * p_S) + noise(veh.ts_sigma_m);
		o.cov_S = s_S * s_S * Eigen::Matrix3d::Identity();
		o.cov_T = veh.ts_sigma_m * veh.ts_sigma_m * Eigen::Matrix3d::Identity();
		obs.push_back(o);
	}
	return solve_compute(veh, sc, roof, obs, false, window);
}

// Every parameter within k of its own reported sigmas of the truth.
bool within_sigmas(const SolveResult &r, double k)
{
	const Pose t = truth_pose();
	for (int i = 0; i < 6; ++i) {
		double d = pose_param(r.extrinsics.value, i) - pose_param(t, i);
		if (i >= 3)
			d = wrap180(d);
		if (std::fabs(d) > k * pose_param(r.extrinsics.sigma, i))
			return false;
	}
	return true;
}

const Check &check_named(const SolveResult &r, const std::string &name)
{
	for (const Check &c : r.checks)
		if (c.name == name)
			return c;
	std::fprintf(stderr, "no check %s\n", name.c_str());
	fail();
	return r.checks.front();
}

}  // namespace

// 40 seeded calibrations of the reference van with the file's stated
// precisions, on both scanner-side paths: none that is within its own 3σ of
// the truth may be flagged by the empirical range.  The paper's window
// (x ± 10 mm, γ 268 ± 1°) is also counted, to show what the file fixes.
static void test_reference_van_range_holds_repeatability(void **state)
{
	(void)state;
	const VehicleConfig veh = vehicle_load("etc/vehicle.yaml");
	const ScannerConfig *sc = veh.scanner("rear");
	assert_non_null(sc);
	ScannerConfig paper = *sc;
	const double paper_window[6][2] = {{2.49, 0.01}, {0, 0.01}, {-0.68, 0.01}, {358, 1}, {360, 1}, {268, 1}};
	for (int k = 0; k < 6; ++k) {
		paper.range[k].centre = paper_window[k][0];
		paper.range[k].tolerance = paper_window[k][1];
	}
	for (int path = 0; path < 2; ++path) {
		int accepted3 = 0, flagged = 0, flagged_paper = 0, flagged_any = 0;
		double worst_frac = 0;   // largest |value − centre| / half-width seen
		for (int seed = 1; seed <= 40; ++seed) {
			std::mt19937_64 rng(1000 * (path + 1) + seed);
			const SolveResult r = simulate(veh, *sc, rng, path == 0);
			if (seed == 1)
				std::printf("reported sigmas: %.1f %.1f %.1f mm, %.3f %.3f %.3f deg\n", r.extrinsics.sigma.x_m * 1e3,
					    r.extrinsics.sigma.y_m * 1e3, r.extrinsics.sigma.z_m * 1e3, r.extrinsics.sigma.alpha_deg,
					    r.extrinsics.sigma.beta_deg, r.extrinsics.sigma.gamma_deg);
			std::mt19937_64 rng2(1000 * (path + 1) + seed);
			const SolveResult rp = simulate(veh, paper, rng2, path == 0);
			const bool in3 = within_sigmas(r, 3);
			const Check &c = check_named(r, "empirical_range");
			assert_int_equal(c.items.size(), 6);
			for (const CheckItem &it : c.items)
				worst_frac = std::max(worst_frac, std::fabs(it.value - (it.lo + it.hi) / 2) / ((it.hi - it.lo) / 2));
			accepted3 += in3;
			flagged_any += !c.ok;
			if (in3 && !c.ok) {
				flagged++;
				std::fprintf(stderr, "seed %d: within 3 sigma yet %s\n", seed, c.message.c_str());
			}
			if (in3 && !check_named(rp, "empirical_range").ok)
				flagged_paper++;
		}
		std::printf("%s path: %d of 40 within 3 sigma of the truth; flagged by the file's range: %d of those "
			    "(%d in all, largest |value - centre| %.0f%% of the half-width); by the paper's window: %d\n",
			    path == 0 ? "--points (5 mm)" : "sphere log (1 mm)", accepted3, flagged, flagged_any,
			    100 * worst_frac, flagged_paper);
		assert_true(accepted3 >= 36);
		assert_int_equal(flagged, 0);
	}
}

// The window from history: fewer than kWindowMinVersions -> the file's;
// enough -> mean ± k·s with the minimum width; angles across 0/360.
static void test_window_from_history(void **state)
{
	(void)state;
	ScannerConfig sc;
	sc.name = "rear";
	for (int k = 0; k < 6; ++k) {
		sc.range[k].centre = k == 4 ? 0 : 1;
		sc.range[k].tolerance = 0.5;
		sc.range[k].set = true;
	}
	std::vector<Pose> h;
	std::mt19937_64 rng(5);
	std::normal_distribution<double> n01(0.0, 1.0);
	for (int i = 0; i < kWindowMinVersions - 1; ++i) {
		Pose p = truth_pose();
		p.x_m += 0.004 * n01(rng);
		p.beta_deg = wrap360(0.2 * n01(rng));   // around 0°, both sides of 360
		h.push_back(p);
	}
	EmpiricalWindow w = empirical_window(sc, h);
	assert_true(w.set);
	assert_string_equal(w.source.c_str(), "vehicle file");
	assert_true(w.centre[0] == 1 && w.half_width[0] == 0.5);
	h.push_back(truth_pose());
	w = empirical_window(sc, h);
	assert_string_equal(w.source.c_str(), "store history");
	assert_int_equal(w.versions, kWindowMinVersions);
	double mx = 0, sx = 0;
	for (const Pose &p : h)
		mx += p.x_m / h.size();
	for (const Pose &p : h)
		sx += (p.x_m - mx) * (p.x_m - mx) / (h.size() - 1);
	sx = std::sqrt(sx);
	assert_true(std::fabs(w.centre[0] - mx) < 1e-12);
	assert_true(std::fabs(w.half_width[0] - std::max(kWindowK * sx, kWindowMinHalfWidth[0])) < 1e-12);
	// β around 0: the mean is near 0 (or 360), not 180.
	assert_true(std::fabs(wrap180(w.centre[4])) < 0.3);
	assert_true(w.half_width[4] > 0.2 && w.half_width[4] < 2.5);
	// Identical versions (one data set solved again and again): the minimum width.
	std::vector<Pose> same(12, truth_pose());
	w = empirical_window(sc, same);
	for (int k = 0; k < 6; ++k)
		assert_true(w.half_width[k] == kWindowMinHalfWidth[k]);
	// At most the last kWindowMaxVersions count.
	std::vector<Pose> old(kWindowMaxVersions + 5, truth_pose());
	for (int i = 0; i < 5; ++i)
		old[i].x_m = 10;
	w = empirical_window(sc, old);
	assert_int_equal(w.versions, kWindowMaxVersions);
	assert_true(std::fabs(w.centre[0] - kTruthExt[0]) < 1e-12);
	// No range in the file and no history: no window.
	ScannerConfig none;
	assert_false(empirical_window(none, {}).set);
}

// Through the store: the history window of seeded calibrations holds the
// next ones; a bumped mounting is caught by the history once it exists;
// editing the file's window restarts the history.
static void test_window_through_store(void **state)
{
	(void)state;
	char tmpl[] = "/tmp/test_solver_checks_XXXXXX";
	const std::string dir = mkdtemp(tmpl);
	const VehicleConfig veh = vehicle_load("etc/vehicle.yaml");
	ScannerConfig sc = *veh.scanner("rear");
	int saved = 0;
	for (int seed = 1; saved < kWindowMinVersions + 10 && seed < 200; ++seed) {
		std::mt19937_64 rng(77 + seed);
		const std::vector<Pose> hist = store_history(dir, sc, nullptr);
		const EmpiricalWindow w = empirical_window(sc, hist);
		SolveResult r = simulate(veh, sc, rng, false, &w);
		r.time_utc = "2026-12-17T10:00:00Z";
		if (saved >= kWindowMinVersions) {
			assert_string_equal(w.source.c_str(), "store history");
			if (within_sigmas(r, 3) && !check_named(r, "empirical_range").ok) {
				std::fprintf(stderr, "%s\n", check_named(r, "empirical_range").message.c_str());
				fail();
			}
		}
		if (!r.flagged) {
			store_save(dir, r);
			saved++;
		}
	}
	assert_int_equal(saved, kWindowMinVersions + 10);
	const EmpiricalWindow w = empirical_window(sc, store_history(dir, sc, nullptr));
	assert_string_equal(w.source.c_str(), "store history");
	std::printf("history window over %d versions: y %.4f ± %.4f m, gamma %.3f ± %.3f deg (file: ± %.3f m, ± %.2f deg)\n",
		    w.versions, w.centre[1], w.half_width[1], w.centre[5], w.half_width[5], sc.range[1].tolerance,
		    sc.range[5].tolerance);
	// A mounting bumped in y by 1.5 half-widths of the history window is
	// caught by it; the same calibration without the bump is not.
	const double bump = w.half_width[1] * 1.5;
	std::mt19937_64 rng(4242);
	const SolveResult rh = simulate(veh, sc, rng, false, &w, bump);
	rng.seed(4242);
	const SolveResult r0 = simulate(veh, sc, rng, false, &w, 0);
	std::printf("bumped %.1f mm: %s\n", bump * 1e3, check_named(rh, "empirical_range").message.c_str());
	assert_false(check_named(rh, "empirical_range").ok);
	assert_true(rh.flagged);
	assert_true(check_named(r0, "empirical_range").ok);
	// Another file window: no history belongs to it.
	ScannerConfig edited = sc;
	edited.range[1].tolerance = 0.02;
	assert_int_equal(store_history(dir, edited, nullptr).size(), 0);
	assert_int_equal(store_history(dir, sc, nullptr).size(), saved);
	const std::string cmd = "rm -rf '" + dir + "'";
	assert_int_equal(std::system(cmd.c_str()), 0);
}

// Each check has its value and its limits; sigma0 and outlier agree with
// their messages; the file window is recorded in the settings.
static void test_checks_carry_limits(void **state)
{
	(void)state;
	const VehicleConfig veh = vehicle_load("etc/vehicle.yaml");
	std::mt19937_64 rng(3);
	const SolveResult r = simulate(veh, *veh.scanner("rear"), rng, true);
	for (const char *n : {"empirical_range", "sigma0", "outlier", "roof_geometry"}) {
		const Check &c = check_named(r, n);
		assert_false(c.items.empty());
		assert_false(c.basis.empty());
		for (const CheckItem &it : c.items) {
			if (std::isfinite(it.lo) || std::isfinite(it.hi))
				assert_int_equal(it.ok, it.value >= it.lo && it.value <= it.hi);
		}
	}
	const Check &s0 = check_named(r, "sigma0");
	assert_true(s0.items[0].value == r.sigma0);
	assert_true(check_named(r, "outlier").items[0].hi == kBaardaCritical);
	assert_true(r.settings.count("empirical_range.gamma_deg.centre") == 1);
}

// The roof against the vehicle file: the reference file's nominal roof
// accepts the paper's survey; a roof point 2 cm off (a prism on the wrong
// mark) is flagged with the quantities it breaks.
static void test_roof_geometry(void **state)
{
	(void)state;
	const VehicleConfig veh = vehicle_load("etc/vehicle.yaml");
	assert_true(veh.roof_geometry.set);
	Eigen::Vector3d roof[6];
	for (int i = 0; i < 6; ++i)
		roof[i] = Eigen::Vector3d(kRoofT[i][0], kRoofT[i][1], kRoofT[i][2]);
	const RoofMeasured m = roof_measure(roof);
	std::printf("paper roof: edges %.4f %.4f, widths %.4f %.4f m, corners %.2f %.2f %.2f %.2f deg, "
		    "antennas %.4f %.4f m above the corners\n", m.edge_a_m, m.edge_b_m, m.front_width_m,
		    m.rear_width_m, m.corner_angle_deg[0], m.corner_angle_deg[1], m.corner_angle_deg[2],
		    m.corner_angle_deg[3], m.front_antenna_above_m, m.rear_antenna_above_m);
	double sum = 0;
	for (double a : m.corner_angle_deg)
		sum += a;
	assert_true(std::fabs(sum - 360) < 0.5);   // nearly planar quadrilateral
	std::mt19937_64 rng(9);
	SolveResult r = simulate(veh, *veh.scanner("rear"), rng, true);
	assert_true(check_named(r, "roof_geometry").ok);

	// C1 (edge_a[1]) moved 2 cm to the rear: edge a and the rear corner
	// angles change, the check fails and the result is flagged.
	std::vector<CommonObs> obs;
	for (int i = 0; i < 4; ++i) {
		CommonObs o;
		o.id = kIds[i];
		o.p_S = Eigen::Vector3d(kPointsS[i][0], kPointsS[i][1], kPointsS[i][2]);
		o.cov_S = 0.005 * 0.005 * Eigen::Matrix3d::Identity();
		o.cov_T = o.cov_S;
		obs.push_back(o);
	}
	const VehicleFrame vf = vehicle_frame_from_roof(roof, veh.antenna_height_m, veh.heading);
	const Eigen::Matrix3d R_CS =
		rotation_from_angles(deg2rad(kTruthExt[3]), deg2rad(kTruthExt[4]), deg2rad(kTruthExt[5]));
	for (auto &o : obs)
		o.p_T = vf.O + vf.R_TC * (Eigen::Vector3d(kTruthExt[0], kTruthExt[1], kTruthExt[2]) + R_CS * o.p_S);
	Eigen::Vector3d bad[6];
	for (int i = 0; i < 6; ++i)
		bad[i] = roof[i];
	bad[1] += Eigen::Vector3d(0.02, 0, 0);
	const SolveResult rb = solve_compute(veh, *veh.scanner("rear"), bad, obs, false);
	const Check &c = check_named(rb, "roof_geometry");
	std::printf("%s\n", c.message.c_str());
	assert_false(c.ok);
	assert_true(rb.flagged);
	assert_true(c.message.find("edge C2-C1") != std::string::npos);
	// Without a roof_geometry block: measured, nothing to fail.
	VehicleConfig bare = veh;
	bare.roof_geometry = RoofGeometry();
	const SolveResult rbare = solve_compute(bare, *bare.scanner("rear"), bad, obs, false);
	const Check &cb = check_named(rbare, "roof_geometry");
	assert_true(cb.ok);
	assert_int_equal(cb.items.size(), 10);
}

// Evidence from files: the sphere log's fixes (merged ids included) and the
// points file's rows are traced to FILE:LINE with the fix's figures.
static void test_evidence_from_files(void **state)
{
	(void)state;
	SolveOptions o;
	o.vehicle_path = "etc/vehicle.yaml";
	o.scanner = "rear";
	o.survey_paths = {"tests/data/solver/paper_survey.csv"};
	o.spheres_path = "tests/data/solver/paper_spheres.jsonl";
	std::vector<std::string> warn;
	const SolveResult r = solve_from_files(o, &warn);
	assert_int_equal(r.points.size(), 4);
	assert_string_equal(r.points[0].evidence.kind.c_str(), "feature");
	assert_true(r.points[0].evidence.source.find("etc/vehicle.yaml:") == 0);
	assert_true(r.points[0].evidence.sigma_used_m[0] == 0.001);
	int merged = 0;
	bool saw_first = false;
	for (size_t i = 1; i < r.points.size(); ++i) {
		const PointEvidence &e = r.points[i].evidence;
		assert_string_equal(e.kind.c_str(), "sphere");
		assert_true(e.source.find("tests/data/solver/paper_spheres.jsonl:") == 0);
		assert_string_equal(e.scanner.c_str(), "rear");
		assert_true(e.scans > 0 && e.last_scan >= e.first_scan);
		assert_true(e.rms_m > 0 && e.points_per_scan > 0 && e.sigma_m[0] > 0);
		assert_false(e.quality.empty() || e.time.empty() || e.state.empty());
		assert_true(e.sigma_used_m[0] >= 0.001);
		assert_string_equal(e.merged_ids.front().c_str(), e.fix_id.c_str());
		merged += e.merged_ids.size() > 1;
		// Sphere 1 locked at 09:01:00, its last record (final) is of 09:01:30;
		// the others have one record each.
		if (e.fix_id == "1") {
			assert_string_equal(e.first_time.c_str(), "2026-12-14T09:01:00.000000Z");
			assert_string_equal(e.time.c_str(), "2026-12-14T09:01:30.000000Z");
			assert_string_equal(evidence_time_span(e).c_str(),
					    "2026-12-14T09:01:00.000000Z to 2026-12-14T09:01:30.000000Z");
			saw_first = true;
		} else {
			assert_string_equal(e.first_time.c_str(), e.time.c_str());
			assert_string_equal(evidence_time_span(e).c_str(), e.time.c_str());
		}
	}
	assert_int_equal(merged, 1);   // ids 2 and 3 are one sphere (a reconnection)
	assert_true(saw_first);

	SolveOptions p = o;
	p.spheres_path.clear();
	p.points_path = "tests/data/solver/paper_points.csv";
	const SolveResult q = solve_from_files(p, &warn);
	for (const CommonPoint &c : q.points) {
		assert_string_equal(c.evidence.kind.c_str(), "points");
		assert_true(c.evidence.source.find("tests/data/solver/paper_points.csv:") == 0);
		assert_true(c.evidence.sigma_used_m[1] == 0.005);
	}
	assert_string_equal(q.points[1].evidence.source.c_str(), "tests/data/solver/paper_points.csv:5");
}

// The ground tilt verdict of the solve report: the demo scene's road is
// level in the TS frame, so with the scene's true poses the rear scanner's
// ground line is level within the limit; half a degree more of β (about
// the scanner's y axis, across its ground line) tilts it beyond.
static void test_ground_tilt_verdict(void **state)
{
	(void)state;
	const char *b = std::getenv("BUILDDIR");
	const std::string sim = std::string(b ? b : "build") + "/lms511-sim";
	if (access(sim.c_str(), X_OK) != 0) {
		std::printf("SKIP: %s not built\n", sim.c_str());
		skip();
	}
	char tmpl[] = "/tmp/test_solver_checks_cap_XXXXXX";
	const std::string dir = mkdtemp(tmpl);
	const std::string cap = dir + "/rear.bin";
	const std::string cmd = sim + " --scene etc/demo/scene.yaml --capture " + cap + " --scans 50 >/dev/null 2>&1";
	assert_int_equal(std::system(cmd.c_str()), 0);
	Pose ext;   // etc/demo/scene.yaml
	ext.x_m = 2.4884;
	ext.z_m = -0.6819;
	ext.alpha_deg = 358.4226;
	ext.beta_deg = 0.5101;
	ext.gamma_deg = 268.7934;
	Pose v2t;
	v2t.x_m = 1.6987;
	v2t.y_m = 1.3792;
	v2t.z_m = 0.0001;
	v2t.alpha_deg = 359.5842;
	v2t.beta_deg = 1.5698;
	v2t.gamma_deg = 0.4917;
	std::string html, err;
	assert_int_equal(ground_profile_section_from_recording(cap, "rear", ext, 7.0, &html, &err, &v2t, 0.2), 0);
	const size_t a = html.find("ground-verdict");
	assert_true(a != std::string::npos);
	std::printf("%s\n", html.substr(a, html.find("</p>", a) - a).c_str());
	assert_true(html.find("class=\"ok\">consistent", a) != std::string::npos);
	Pose tilted = ext;
	tilted.beta_deg += 0.5;
	assert_int_equal(ground_profile_section_from_recording(cap, "rear", tilted, 7.0, &html, &err, &v2t, 0.2), 0);
	assert_true(html.find("class=\"fail\">not consistent") != std::string::npos);
	// Without vehicle -> TS there is nothing to judge against.
	assert_int_equal(ground_profile_section_from_recording(cap, "rear", ext, 7.0, &html, &err), 0);
	assert_true(html.find("ground-verdict") == std::string::npos);
	assert_int_equal(std::system(("rm -rf '" + dir + "'").c_str()), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reference_van_range_holds_repeatability),
		cmocka_unit_test(test_window_from_history),
		cmocka_unit_test(test_window_through_store),
		cmocka_unit_test(test_checks_carry_limits),
		cmocka_unit_test(test_roof_geometry),
		cmocka_unit_test(test_evidence_from_files),
		cmocka_unit_test(test_ground_tilt_verdict),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
