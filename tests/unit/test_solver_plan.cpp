// SPDX-License-Identifier: BSD-2-Clause
// test_solver_plan.cpp — the pre-analysis (plan.hpp, `lmscal plan`):
// the predicted sigmas against a Monte-Carlo over the solver's own model
// (noisy observations drawn with the covariances the plan assumes, solved by
// solve_compute; tolerance from the sample size), the same sigmas as a solve
// of a noisy realisation reports, the fix model's scaling laws and beam
// count, the lock criterion, the weakest parameter of the demo geometry, a
// recommendation inside the reachable set that beats hand placements, and
// the command line (contract JSON keys, the polar sphere file, errors
// naming file and line).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "cmd_plan.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "plan.hpp"
#include "run_command.hpp"
#include "solve.hpp"

#include "plan_fixture.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

#include "solver_asserts.hpp"

using namespace lmscal;

namespace {

double pose_get(const Pose &p, int k)
{
	const double v[6] = {p.x_m, p.y_m, p.z_m, p.alpha_deg, p.beta_deg, p.gamma_deg};
	return v[k];
}

}  // namespace

// The prediction is the spread of solve_compute over observations drawn with
// the plan's covariances: M runs give the sample σ a relative standard error
// of 1/sqrt(2(M−1)); 4 of those plus 2 % for the linearisation.
static void test_prediction_matches_monte_carlo(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup(-1.74, false);
	const auto sp = demo_plan_spheres();
	const PlanPrediction pr = plan_predict(s, sp);
	assert_true(pr.ok);
	const auto obs = plan_observations(s, sp, pr.fixes);
	assert_int_equal(obs.size(), 4);
	std::mt19937_64 rng(20261217);
	std::normal_distribution<double> g(0, 1);
	const int M = 600;
	double ss[6] = {0};
	const double ts = s.veh.ts_sigma_m;
	for (int m = 0; m < M; ++m) {
		Eigen::Vector3d roof[6];
		for (int i = 0; i < 6; ++i)
			roof[i] = s.roof_T[i] + ts * Eigen::Vector3d(g(rng), g(rng), g(rng));
		std::vector<CommonObs> noisy = obs;
		for (auto &o : noisy) {
			for (int a = 0; a < 3; ++a) {
				o.p_S(a) += std::sqrt(o.cov_S(a, a)) * g(rng);
				o.p_T(a) += std::sqrt(o.cov_T(a, a)) * g(rng);
			}
		}
		const SolveResult r = solve_compute(s.veh, s.sc, roof, noisy, false);
		for (int k = 0; k < 6; ++k) {
			double d = pose_get(r.extrinsics.value, k) - pose_get(s.extrinsics, k);
			if (k >= 3)
				d = wrap180(d);
			ss[k] += d * d;
		}
	}
	const double tol = 4.0 / std::sqrt(2.0 * (M - 1)) + 0.02;
	for (int k = 0; k < 6; ++k)
		assert_rel(std::sqrt(ss[k] / M), pose_get(pr.sigma, k), tol, kPlanParamNames[k]);
}

// A solve of one noisy realisation reports (a priori) the plan's sigmas:
// one code path, evaluated a few millimetres apart.
static void test_same_sigmas_as_solve(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup(-1.74, false);
	const auto sp = demo_plan_spheres();
	const PlanPrediction pr = plan_predict(s, sp);
	auto obs = plan_observations(s, sp, pr.fixes);
	std::mt19937_64 rng(7);
	std::normal_distribution<double> g(0, 0.001);
	for (auto &o : obs)
		for (int a = 0; a < 3; ++a)
			o.p_T(a) += g(rng);
	const SolveResult r = solve_compute(s.veh, s.sc, s.roof_T, obs, false);
	for (int k = 0; k < 6; ++k)
		assert_rel(pose_get(r.extrinsics.sigma, k), pose_get(pr.sigma, k), 0.01, kPlanParamNames[k]);
}

// The fix model: beams = the grid beams inside the cut's angular width less
// the trimmed ends with a thin beam, and with the 5 mrad spot up to the
// footprint's reach more at each end (its edge beams return from the sphere
// while their axes miss it: 0.86 beams in the plane, and the nearer cut
// the footprint meets); σ ∝ σ_r and ∝ 1/sqrt(dwell); σ_y = r'/S·σ_r'
// shows in the ratio of two S; no cut at |y| >= R; outside the fan nothing.
static void test_fix_model(void **state)
{
	(void)state;
	PlanSensor sn;
	const Eigen::Vector3d p(-2.0 * std::cos(deg2rad(30)), 0.030, -2.0 * std::sin(deg2rad(30)));
	const FixPrediction f = plan_fix(sn, p);
	assert_true(f.cut && f.detected && f.locks);
	assert_rel(f.range_m, 2.0, 1e-12, "range");
	assert_rel(f.angle_deg, 30.0, 1e-9, "angle");
	const double r_cut = std::sqrt(0.075 * 0.075 - 0.03 * 0.03);
	const double width = 2 * rad2deg(std::asin(r_cut / 2.0)) / sn.resolution_deg;
	PlanSensor thin = sn;
	thin.spot_mrad = 0;
	const FixPrediction f0 = plan_fix(thin, p);
	assert_true(std::fabs(f0.beams - (width - 2 * sn.trim_end_beams)) <= 1.0);
	assert_true(f.beams >= f0.beams && f.beams <= f0.beams + 4);
	assert_int_equal(f.scans, 250);   // 10 s at 25 Hz
	assert_string_equal(f.quality.c_str(), "good");

	// The statistical part scales with σ_r and over sqrt(scans); the
	// footprint term (spot_mrad) does neither, and without a spot the
	// sigmas are the statistical part alone.
	PlanSensor s2 = sn;
	s2.sigma_r_m *= 2;
	const FixPrediction f2 = plan_fix(s2, p);
	for (int a = 0; a < 3; ++a)
		assert_rel(f2.sigma_stat_m(a), 2 * f.sigma_stat_m(a), 1e-9, "sigma scales with sigma_r");
	PlanSensor s4 = sn;
	s4.dwell_s *= 4;
	const FixPrediction f4 = plan_fix(s4, p);
	assert_rel(f4.sigma_stat_m(0), f.sigma_stat_m(0) / 2, 1e-9, "sigma_x over sqrt(scans)");
	assert_rel(f4.sigma_stat_m(2), f.sigma_stat_m(2) / 2, 1e-9, "sigma_z over sqrt(scans)");
	for (int a = 0; a < 3; ++a) {
		assert_true(f0.sigma_m(a) == f0.sigma_stat_m(a));
		assert_true(f.sigma_m(a) >= f.sigma_stat_m(a));
	}
	// The footprint term stays when the dwell is long: at 1.4 m and S = 55 mm
	// (short arc, its silhouettes weigh) it is 0.2 mm in x, z and r', and
	// the same at 16 times the dwell, where it is most of the sigma.
	const Eigen::Vector3d ps(-1.0, 0.055, -1.0);
	const FixPrediction g1 = plan_fix(sn, ps);
	PlanSensor s16 = sn;
	s16.dwell_s *= 16;
	const FixPrediction g16 = plan_fix(s16, ps);
	for (int a : {0, 2}) {
		const double t1 = std::sqrt(g1.sigma_m(a) * g1.sigma_m(a) - g1.sigma_stat_m(a) * g1.sigma_stat_m(a));
		const double t16 = std::sqrt(g16.sigma_m(a) * g16.sigma_m(a) - g16.sigma_stat_m(a) * g16.sigma_stat_m(a));
		assert_true(t1 > 1e-4);
		assert_rel(t16, t1, 1e-9, "footprint term independent of the dwell");
		assert_true(g16.sigma_m(a) > 2 * g16.sigma_stat_m(a));
	}

	// In-plane sigmas of the fit: a priori 0.1–1 mm for a 2 m sphere after
	// 300 scans at σ_r = 7 mm (lmscald(8) measured 0.15–0.5 mm at 2–3 m).
	assert_true(f.sigma_stat_m(0) > 1e-4 && f.sigma_stat_m(0) < 1e-3);
	assert_true(f.sigma_stat_m(2) > 1e-4 && f.sigma_stat_m(2) < 1e-3);

	Eigen::Vector3d q = p;
	q(1) = 0.075;
	assert_false(plan_fix(sn, q).cut);
	q = Eigen::Vector3d(-2.0 * std::cos(deg2rad(-30)), 0.03, -2.0 * std::sin(deg2rad(-30)));
	assert_false(plan_fix(sn, q).detected);
	assert_string_equal(plan_fix(sn, q).quality.c_str(), "outside the scan fan");
	q = p;
	q(1) = 0.070;   // S beyond s_max_lock: the tracker never locks
	assert_false(plan_fix(sn, q).locks);
}

// Lock time: a near sphere locks at lock_min_scans; a far
// one needs (σ_1scan / lock_sigma)² scans, so later; beyond the dwell none.
// plan_fix is the fix model's prediction (fixmodel.h, fm_predict), with the
// daemon's defaults: PlanSensor's are the model's, and a changed criterion
// in PlanSensor changes the prediction as it changes fm_predict's
// (tests/unit/test_lockmodel.c holds fm_predict to the tracker).
static void test_fix_is_the_model(void **state)
{
	(void)state;
	const PlanSensor sn;
	fm_params d;
	fm_params_default(&d);
	const fm_params m = sn.fm_params_of();
	assert_true(m.radius_m == d.radius_m && m.lock_min_scans == d.lock_min_scans &&
		    m.lock_sigma_m == d.lock_sigma_m && m.s_max_lock_m == d.s_max_lock_m &&
		    m.s_min_good_m == d.s_min_good_m && m.s_max_good_m == d.s_max_good_m &&
		    m.min_points_good == d.min_points_good && m.spot_mrad == d.spot_mrad);
	assert_int_equal(sn.trim_end_beams, FM_TRIM_END_BEAMS);
	assert_int_equal(sn.min_points, FM_MIN_POINTS);
	const Eigen::Vector3d pts[] = {{-1.65, 0.033, -0.78}, {0.5, 0.03, -2.0}, {-3.5, 0.04, -0.8},
				       {-1.0, 0.012, -0.5}, {-2.0, 0.07, -1.0}, {1.0, 0.02, 0.3}};
	PlanSensor tight = sn;
	tight.lock_sigma_m = 0.0007;
	tight.lock_min_scans = 40;
	for (const PlanSensor *ps : std::initializer_list<const PlanSensor *>{&sn, &tight}) {
		const fm_sensor fs = ps->fm_sensor_of();
		const fm_params fp = ps->fm_params_of();
		for (const auto &p : pts) {
			const FixPrediction f = plan_fix(*ps, p);
			fm_prediction m2;
			const double q[3] = {p(0), p(1), p(2)};
			fm_predict(&fs, &fp, q, &m2);
			assert_int_equal(f.locks, m2.outcome == FM_LOCKED);
			assert_int_equal(f.beams, m2.beams);
			if (f.locks)
				assert_true(f.lock_s == m2.lock_scans / ps->frequency_hz);
			if (f.detected)
				for (int a = 0; a < 3; ++a)
					assert_true(f.sigma_m(a) == m2.sigma_m[a]);
		}
	}
	// The tighter criterion: later locks at 2.1 m (1/0.7² of the scans;
	// thin beams, as with the spot's beams beyond the tangents the fit
	// reaches 1 mm by lock_min_scans) and at least lock_min_scans near.
	PlanSensor thin = sn, thin_tight = tight;
	thin.spot_mrad = thin_tight.spot_mrad = 0;
	const FixPrediction a = plan_fix(thin, pts[1]), b = plan_fix(thin_tight, pts[1]);
	assert_true(a.locks && b.locks && b.lock_s > 1.8 * a.lock_s);
	assert_true(plan_fix(tight, pts[3]).lock_s >= 40 / sn.frequency_hz);
}

static void test_lock_time(void **state)
{
	(void)state;
	PlanSensor sn;
	const FixPrediction near = plan_fix(sn, Eigen::Vector3d(-1.0, 0.04, -0.5));
	assert_true(near.locks);
	assert_rel(near.lock_s, sn.lock_min_scans / sn.frequency_hz, 1e-12, "near lock");
	const FixPrediction far = plan_fix(sn, Eigen::Vector3d(-3.5, 0.04, -0.8));
	assert_true(far.locks);
	assert_true(far.lock_s > near.lock_s);
	PlanSensor shortd = sn;
	shortd.dwell_s = far.lock_s * 0.5;
	assert_false(plan_fix(shortd, Eigen::Vector3d(-3.5, 0.04, -0.8)).locks);
}

// The demo geometry: alpha weakest, because the common points lie at about
// one height in the scan plane; a sphere that does not lock is left out.
static void test_weakest_demo(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup(-1.74, false);
	auto sp = demo_plan_spheres();
	PlanPrediction pr = plan_predict(s, sp);
	assert_int_equal(pr.weakest, 3);
	assert_non_null(std::strstr(pr.why.c_str(), "x axis"));
	assert_non_null(std::strstr(pr.why.c_str(), "heights"));
	sp.push_back({"far", Eigen::Vector3d(-30.0, 0.03, -0.8)});
	pr = plan_predict(s, sp);
	assert_true(pr.ok);
	assert_false(pr.used.back());
	// Two spheres in one line with the feature point: refused as solve refuses it.
	const std::vector<PlannedSphere> line = {{"a", Eigen::Vector3d(-1.0, -0.063, 0)},
						 {"b", Eigen::Vector3d(1.0, -0.063, 0)}};
	pr = plan_predict(s, line);
	assert_false(pr.ok);
	assert_non_null(std::strstr(pr.error.c_str(), "collinear"));
}

// With angles weighed at a 0 m lever a translation is the weakest, and the
// reason gives the total station's share of its variance.
static void test_weakest_translation(void **state)
{
	(void)state;
	PlanSetup s = demo_plan_setup(-1.74, false);
	s.lever_m = 0;
	const PlanPrediction pr = plan_predict(s, demo_plan_spheres());
	assert_true(pr.weakest >= 0 && pr.weakest < 3);
	assert_int_equal(pr.weakest, 2);   // z: 2.8 mm against 2.0 and 1.3
	assert_non_null(std::strstr(pr.why.c_str(), "total station"));
}

// Per-axis TS noise: where the station stands does not change the sigmas.
static void test_station_invariance(void **state)
{
	(void)state;
	PlanSetup a = demo_plan_setup(-1.74, false), b = demo_plan_setup(-1.74, false);
	Eigen::Vector3d rv[6];
	plan_default_roof_vehicle(rv);
	for (int i = 0; i < 6; ++i)
		b.roof_T[i] = rv[i] - Eigen::Vector3d(12, 3, -1);
	const PlanPrediction pa = plan_predict(a, demo_plan_spheres()), pb = plan_predict(b, demo_plan_spheres());
	for (int k = 0; k < 6; ++k)
		assert_rel(pose_get(pb.sigma, k), pose_get(pa.sigma, k), 1e-4, kPlanParamNames[k]);
}

// The recommendation: every position reachable, and its worst σ no worse
// than reachable hand placements of the same count.
static void test_recommendation(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup(-1.74, false);
	const PlanReach reach;
	const auto rec = plan_recommend(s, 3, reach);
	assert_int_equal(rec.size(), 3);
	bool lo = false, hi = false;
	for (const auto &r : rec) {
		const double h = plan_height_above_ground(s, r.p_S);
		assert_true(h >= reach.stand_min_m - 1e-9 && h <= reach.stand_max_m + 1e-9);
		const FixPrediction f = plan_fix(s.sensor, r.p_S);
		assert_true(f.range_m >= reach.range_min_m - 1e-9 && f.range_m <= reach.range_max_m + 1e-9);
		assert_true(f.s_m >= reach.s_min_m - 1e-9 && f.s_m <= reach.s_max_m + 1e-9);
		assert_true(f.locks && f.lock_s <= reach.lock_fraction * s.sensor.dwell_s);
		assert_string_equal(f.quality.c_str(), "good");
		lo = lo || f.angle_deg < 90;
		hi = hi || f.angle_deg > 90;
	}
	assert_true(lo && hi);   // both sides of the scanner
	const double best = plan_predict(s, rec).worst;
	// Hand placements on 0.5 m and 1.0 m stands, both sides of the van.
	const std::vector<std::vector<PlannedSphere>> hand = {
		{{"a", Eigen::Vector3d(-1.5, 0.035, -0.56)}, {"b", Eigen::Vector3d(1.5, 0.035, -0.56)},
		 {"c", Eigen::Vector3d(2.5, 0.035, -0.56)}},
		{{"a", Eigen::Vector3d(-2.0, 0.035, -0.06)}, {"b", Eigen::Vector3d(1.2, 0.035, -0.56)},
		 {"c", Eigen::Vector3d(3.0, 0.035, -0.06)}},
	};
	for (const auto &h : hand) {
		const PlanPrediction p = plan_predict(s, h);
		assert_true(p.ok);
		assert_true(best <= p.worst);
	}
}

// The command: the contract's JSON keys; errors name the file and line.
static void test_command(void **state)
{
	(void)state;
	const std::string dir = "/tmp/lmscal_test_plan_" + std::to_string(getpid());
	const std::string mk = "mkdir -p " + dir;
	assert_int_equal(std::system(mk.c_str()), 0);
	{
		std::ofstream v(dir + "/vehicle.yaml");
		v << "precision:\n  ts_sigma_m: 0.001\n  sphere_sigma_floor_m: 0.0005\n"
		     "scanners:\n  - name: rear\n    feature_id: \"201\"\n    feature_xyz_m: [0, -0.063, 0]\n"
		     "    empirical_range:\n      x_m: [2.4884, 0.01]\n      y_m: [0, 0.01]\n"
		     "      z_m: [-0.6819, 0.01]\n      alpha_deg: [358.4226, 1]\n"
		     "      beta_deg: [0.5101, 1]\n      gamma_deg: [268.7934, 1]\n";
		std::ofstream p(dir + "/spheres.csv");
		p << "id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n";
		// The same centres in the polar form (range, telegram angle, S).
		std::ofstream q(dir + "/polar.csv");
		q.precision(12);
		q << "id,range_m,angle_deg,s_m\n";
		for (const auto &sp : demo_plan_spheres()) {
			const double d = std::hypot(sp.p_S(0), sp.p_S(2));
			q << sp.id << "," << d << "," << rad2deg(std::atan2(-sp.p_S(2), -sp.p_S(0))) << ","
			  << sp.p_S(1) << "\n";
		}
		std::ofstream qb(dir + "/polar_bad.csv");
		qb << "id,range_m,angle_deg,s_m\n1,2.0,30,0.03\n2,2.0,150,-0.03\n";
		std::ofstream b(dir + "/bad.csv");
		b << "id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,zero,-0.84\n";
	}
	std::string out;
	int rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--spheres",
					dir + "/spheres.csv", "--seconds", "12", "--json"}, &out);
	assert_int_equal(rc, 0);
	const nlohmann::json j = nlohmann::json::parse(out);
	for (const char *k : {"x", "y", "z", "alpha", "beta", "gamma"})
		assert_true(j["predicted_sigma"][k].is_number());
	assert_int_equal(j["spheres"].size(), 3);
	for (const auto &sj : j["spheres"]) {
		for (const char *k : {"id", "x", "y", "z", "lock_s", "sigma"})
			assert_true(sj.contains(k));
		assert_true(sj["sigma"]["y"].is_number());
	}
	assert_string_equal(j["weakest"].get<std::string>().c_str(), "alpha");
	assert_true(j["recommended"].is_null());
	// Same as the library with the demo setup (the empirical range's centre
	// as pose), the ground unknown as the vehicle file leaves it.
	const PlanPrediction pr = plan_predict(demo_plan_setup(NAN, false), demo_plan_spheres());
	assert_rel(j["predicted_sigma"]["alpha"].get<double>(), pr.sigma.alpha_deg, 1e-6, "alpha via command");

	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--spheres",
				    dir + "/polar.csv", "--seconds", "12", "--json"}, &out);
	assert_int_equal(rc, 0);
	const nlohmann::json jp = nlohmann::json::parse(out);
	for (const char *k : {"x", "y", "z", "alpha", "beta", "gamma"})
		assert_rel(jp["predicted_sigma"][k].get<double>(), j["predicted_sigma"][k].get<double>(), 1e-6, k);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--spheres",
				    dir + "/polar_bad.csv"}, nullptr);
	assert_int_equal(rc, 1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--spheres",
				    dir + "/bad.csv"}, nullptr);
	assert_int_equal(rc, 1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "front"}, nullptr);
	assert_int_equal(rc, 1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--pose", "1,2,3"},
			 nullptr);
	assert_int_equal(rc, 1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/vehicle.yaml", "--scanner", "rear", "--bogus"}, nullptr);
	assert_int_equal(rc, 1);
	const std::string rm = "rm -rf " + dir;
	assert_int_equal(std::system(rm.c_str()), 0);
}

// The solve report's section: the plan for the solve's own spheres, the
// dwell from the log (300 scans: 12 s), beside the achieved sigmas; here the
// solve is of the plan's own noiseless observations, so the ratio is 1.
static void test_report_section(void **state)
{
	(void)state;
	const std::string dir = "/tmp/lmscal_test_plan_rep_" + std::to_string(getpid());
	const std::string mk = "mkdir -p " + dir;
	assert_int_equal(std::system(mk.c_str()), 0);
	PlanSetup s = demo_plan_setup(NAN, false);   // the vehicle file below has no site: block
	{
		std::ofstream v(dir + "/vehicle.yaml");
		v << "precision:\n  ts_sigma_m: 0.001\n  sphere_sigma_floor_m: 0.0005\n"
		     "scanners:\n  - name: rear\n    feature_id: \"201\"\n    feature_xyz_m: [0, -0.063, 0]\n";
		std::ofstream l(dir + "/results.jsonl");
		int id = 1;
		for (const auto &sp : demo_plan_spheres()) {
			char line[600];
			std::snprintf(line, sizeof line,
				      "{\"event\":\"sphere\",\"time\":\"2026-12-17T17:43:00.042071Z\",\"scanner\":\"rear\","
				      "\"id\":%d,\"state\":\"final\",\"x\":%.7f,\"y\":%.7f,\"z\":%.7f,\"r\":0.067,"
				      "\"s\":%.7f,\"sigma_x\":0.0003,\"sigma_y\":0.0006,\"sigma_z\":0.0002,\"scans\":300,"
				      "\"points\":23.0,\"rms\":0.0055,\"first_scan\":%d,\"last_scan\":%d,"
				      "\"quality\":\"good\",\"end\":\"absent\"}\n",
				      id, sp.p_S(0), sp.p_S(1), sp.p_S(2), sp.p_S(1), 1000 * id, 1000 * id + 299);
			l << line;
			++id;
		}
	}
	const PlanPrediction pr = plan_predict(s, demo_plan_spheres());
	const SolveResult r = solve_compute(s.veh, s.sc, s.roof_T, plan_observations(s, demo_plan_spheres(), pr.fixes),
					    false);
	std::string h = plan_report_section(dir + "/vehicle.yaml", dir + "/results.jsonl", r);
	assert_non_null(std::strstr(h.c_str(), "Pre-analysis"));
	assert_non_null(std::strstr(h.c_str(), "12.0 s per sphere"));
	assert_null(std::strstr(h.c_str(), "No prediction"));
	// Every row's ratio is 1.00.
	const std::string one = "<td>1.00</td></tr>";
	size_t n = 0;
	for (size_t at = h.find(one); at != std::string::npos; at = h.find(one, at + 1))
		++n;
	assert_int_equal(n, 6);
	assert_null(std::strstr(h.c_str(), "Heading bias"));   // heading: platform has none
	h = plan_report_section(dir + "/missing.yaml", dir + "/results.jsonl", r);
	assert_non_null(std::strstr(h.c_str(), "No prediction"));
	// heading: horizontal: the bias stated at the surveyed roof's tilt, flagged
	// beyond the limit; the roof rolled 2° about the vehicle's x (the paper's
	// antennas 0.58 m apart in height: the bias is about 0.4°, see
	// test_solver_plan_survey's heading test).
	{
		std::ofstream v(dir + "/vehicle.yaml");
		v << "heading: horizontal\nprecision:\n  ts_sigma_m: 0.001\n  sphere_sigma_floor_m: 0.0005\n"
		     "scanners:\n  - name: rear\n    feature_id: \"201\"\n    feature_xyz_m: [0, -0.063, 0]\n";
	}
	SolveResult tilted = r;
	const auto ids = s.veh.roof_ids();
	const Eigen::Matrix3d roll = R1(deg2rad(2.0));
	for (int i = 0; i < 6; ++i) {
		const Eigen::Vector3d p = roll * s.roof_T[i];
		tilted.roof_ts[ids[(size_t)i]] = {p(0), p(1), p(2)};
	}
	VehicleConfig hv = s.veh;
	hv.heading = Heading::Horizontal;
	Eigen::Vector3d roof_tilted[6];
	for (int i = 0; i < 6; ++i)
		roof_tilted[i] = roll * s.roof_T[i];
	const HeadingBias hb = plan_heading_bias(hv, roof_tilted, 2.0);
	assert_true(std::fabs(hb.measured_deg) > hv.heading_bias_limit_deg);
	h = plan_report_section(dir + "/vehicle.yaml", dir + "/results.jsonl", tilted);
	char want[200];
	std::snprintf(want, sizeof want, "<p class=\"fail\">Heading bias (<code>heading: horizontal</code>, not in any "
		      "sigma): %.3f° at the roof's tilt", hb.measured_deg);
	assert_non_null(std::strstr(h.c_str(), want));
	assert_non_null(std::strstr(h.c_str(), "beyond the limit of 0.20°"));
	// The level roof: stated, within the limit, not flagged.
	h = plan_report_section(dir + "/vehicle.yaml", dir + "/results.jsonl", r);
	assert_non_null(std::strstr(h.c_str(), "<p>Heading bias"));
	assert_non_null(std::strstr(h.c_str(), "within the limit"));
	const std::string rm = "rm -rf " + dir;
	assert_int_equal(std::system(rm.c_str()), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_prediction_matches_monte_carlo),
		cmocka_unit_test(test_same_sigmas_as_solve),
		cmocka_unit_test(test_fix_model),
		cmocka_unit_test(test_fix_is_the_model),
		cmocka_unit_test(test_lock_time),
		cmocka_unit_test(test_weakest_demo),
		cmocka_unit_test(test_weakest_translation),
		cmocka_unit_test(test_station_invariance),
		cmocka_unit_test(test_recommendation),
		cmocka_unit_test(test_command),
		cmocka_unit_test(test_report_section),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
