// SPDX-License-Identifier: BSD-2-Clause
// test_solver_plan_survey.cpp — the plan of the field day (plan_survey.hpp,
// plan.hpp, `lmscal plan` with a site and a survey): the per-point parts of
// the network covariance against the whole network, the predicted sigmas
// against Monte-Carlo calibrations from noisy simulated raw surveys (three
// geometries on two grounds; tolerance from the sample size), the target
// search's answer against the next cheaper procedure, the site block's
// errors by FILE:LINE and the refusal without a ground, the recommendation
// against an exhaustive search on a grid for three scenes, and the heading
// bias of `heading: horizontal` against its small-angle formula.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cmd_plan.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "network.hpp"
#include "plan.hpp"
#include "plan_survey.hpp"
#include "run_command.hpp"
#include "solve.hpp"
#include "vehicle_read.hpp"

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


}  // namespace

// The parts of SurveyBlocks add up to the network of all the points.
static void test_blocks_equal_network(void **state)
{
	(void)state;
	for (int faces = 1; faces <= 2; ++faces) {
		PlanSetup s = demo_plan_setup();
		s.survey.faces = faces;
		s.survey.setups = faces == 1 ? 1 : 3;
		const auto sp = demo_plan_spheres();
		std::vector<std::string> ids = s.veh.roof_ids();
		std::vector<Eigen::Vector3d> xyz(s.roof_T, s.roof_T + 6);
		ids.push_back("201");
		xyz.push_back(plan_scanner_to_ts(s, s.sc.feature_xyz_m));
		SurveyBlocks b(plan_stations(s), ids, xyz, s.survey.faces, s.survey.rounds, s.survey.inst);
		std::vector<int> idx;
		for (const auto &p : sp) {
			idx.push_back(b.add(plan_scanner_to_ts(s, p.p_S)));
			assert_true(idx.back() >= 0);
			ids.push_back(p.id);
			xyz.push_back(plan_scanner_to_ts(s, p.p_S));
		}
		const Eigen::MatrixXd whole =
			plan_survey_covariance(plan_stations(s), ids, xyz, s.survey.faces, s.survey.rounds, s.survey.inst);
		const Eigen::MatrixXd parts = b.joint(idx);
		print_message("faces %d: |parts - network| %.3g of %.3g\n", faces, (parts - whole).norm(), whole.norm());
		assert_true((parts - whole).norm() <= 1e-6 * whole.norm());
	}
}


// Predicted σ against the spread of simulated raw-survey calibrations for
// three geometries (the demo's spheres on the demo's ground with two
// set-ups in two faces; the recommendation there; the recommendation on a
// ground 1.67 m below the scanner with three set-ups, one face, two rounds).
// M runs give the RMS a relative standard error of 1/sqrt(2M): 4 of those
// per geometry and 3 pooled over the three, plus 3 % for the linearisation.
static void test_prediction_matches_raw_surveys(void **state)
{
	(void)state;
	const int M = 200;
	struct Geo {
		const char *name;
		PlanSetup s;
		std::vector<PlannedSphere> sp;
	};
	std::vector<Geo> geos;
	geos.push_back({"demo spheres, 2 set-ups, 2 faces", demo_plan_setup(), demo_plan_spheres()});
	{
		PlanSetup s = demo_plan_setup();
		geos.push_back({"recommended, ground -1.74", s, plan_recommend(s, 3, PlanReach())});
	}
	{
		PlanSetup s = demo_plan_setup(-2.35);
		s.survey.setups = 3;
		s.survey.faces = 1;
		s.survey.rounds = 2;
		PlanReach reach;
		reach.stand_min_m = 0.5;
		reach.stand_max_m = 1.5;
		geos.push_back({"recommended, ground -2.35, 3 set-ups, face I, 2 rounds", s, plan_recommend(s, 4, reach)});
	}
	double pooled_ratio2[6] = {0};
	for (size_t gi = 0; gi < geos.size(); ++gi) {
		const Geo &g = geos[gi];
		const PlanPrediction pr = plan_predict(g.s, g.sp);
		double rms[6];
		assert_true(plan_monte_carlo(g.s, g.sp, M, 1000 + 17 * gi, rms));
		print_message("%s:\n", g.name);
		const double tol = 4.0 / std::sqrt(2.0 * M) + 0.03;
		for (int k = 0; k < 6; ++k) {
			const double p = pose_param(pr.sigma, k);
			print_message("  %-5s predicted %.5f measured %.5f %s  ratio %.3f\n", kPlanParamNames[k],
				      k < 3 ? p * 1e3 : p, k < 3 ? rms[k] * 1e3 : rms[k], k < 3 ? "mm " : "deg",
				      p / rms[k]);
			assert_rel(rms[k], p, tol, kPlanParamNames[k]);
			pooled_ratio2[k] += rms[k] * rms[k] / (p * p) / (double)geos.size();
		}
	}
	const double tol = 3.0 / std::sqrt(2.0 * M * (double)geos.size()) + 0.03;
	for (int k = 0; k < 6; ++k) {
		print_message("pooled %-5s measured/predicted %.3f\n", kPlanParamNames[k], std::sqrt(pooled_ratio2[k]));
		assert_rel(std::sqrt(pooled_ratio2[k]), 1.0, tol, kPlanParamNames[k]);
	}
}

// The raw survey beats coordinates at 1 mm per axis on the floor, and the
// floor is what the vehicle frame alone gives.
static void test_floor(void **state)
{
	(void)state;
	PlanSetup raw = demo_plan_setup(), coord = demo_plan_setup();
	coord.survey.raw = false;
	const PlanPrediction a = plan_predict(raw, demo_plan_spheres()), b = plan_predict(coord, demo_plan_spheres());
	print_message("floor alpha/beta/gamma: raw %.4f/%.4f/%.4f, coordinates %.4f/%.4f/%.4f deg\n",
		      a.floor.alpha_deg, a.floor.beta_deg, a.floor.gamma_deg, b.floor.alpha_deg, b.floor.beta_deg,
		      b.floor.gamma_deg);
	assert_true(plan_worst_angle(a.floor) < 0.5 * plan_worst_angle(b.floor));
	for (int k = 0; k < 6; ++k) {
		assert_true(pose_param(a.floor, k) <= pose_param(a.sigma, k) * (1 + 1e-9));
		assert_true(pose_param(b.floor, k) <= pose_param(b.sigma, k) * (1 + 1e-9));
	}
	assert_non_null(std::strstr(a.why.c_str(), "raw readings from 2 set-ups"));
}

// The target search: the procedure found reaches the target, the one
// tried before it (the next cheaper) does not, and the costs go up.
static void test_target_search(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup();
	PlanTarget t;
	// Reachable with the fix sigmas of the profile's beams (the best
	// procedure of the search gives 0.053°), and not by the cheapest.
	t.deg = 0.06;
	const PlanSearch r = plan_cheapest(s, PlanReach(), t);
	for (const PlanTried &x : r.tried)
		print_message("  %d spheres %d set-ups %d faces %d rounds: %.1f min, worst %.4f deg%s\n", x.proc.spheres,
			      x.proc.setups, x.proc.faces, x.proc.rounds, x.cost_min, plan_worst_angle(x.sigma),
			      x.met ? " (met)" : "");
	assert_true(r.met);
	assert_true(t.met_by(r.pred.sigma));
	assert_true(r.tried.size() >= 2);
	for (size_t i = 1; i < r.tried.size(); ++i)
		assert_true(r.tried[i].cost_min >= r.tried[i - 1].cost_min);
	const PlanTried &prev = r.tried[r.tried.size() - 2];
	assert_false(prev.met);
	print_message("target %.3f deg: %d spheres, %d set-ups, %d faces, %d rounds, %.0f min (worst %.4f deg); "
		      "the next cheaper (%d/%d/%d/%d, %.0f min) %.4f deg\n",
		      t.deg, r.proc.spheres, r.proc.setups, r.proc.faces, r.proc.rounds, plan_cost_min(r.proc),
		      plan_worst_angle(r.pred.sigma), prev.proc.spheres, prev.proc.setups, prev.proc.faces, prev.proc.rounds,
		      prev.cost_min, plan_worst_angle(prev.sigma));
	// The same procedure predicted on its own gives the same sigmas.
	PlanSetup s2 = s;
	s2.survey.setups = r.proc.setups;
	s2.survey.faces = r.proc.faces;
	s2.survey.rounds = r.proc.rounds;
	const PlanPrediction again = plan_predict(s2, r.spheres);
	assert_rel(plan_worst_angle(again.sigma), plan_worst_angle(r.pred.sigma), 1e-9, "found procedure again");
	// A target no procedure reaches: the best tried, not met.
	PlanTarget hard;
	hard.mm = 0.01;
	const PlanSearch h = plan_cheapest(s, PlanReach(), hard, 3);
	assert_false(h.met);
	assert_true(h.pred.ok);
}

// The site block and the site file: every error names FILE:LINE.
static void test_site_errors(void **state)
{
	(void)state;
	const std::string base = "scanners:\n  - name: rear\n    feature_id: \"201\"\n";
	VehicleConfig c = vehicle_parse("v.yaml", "site:\n  ground_z_m: -2.1\n  stand_height_m: [0.4, 1.6]\n" + base);
	assert_true(c.site.ground_set);
	assert_rel(c.site.ground_z_m, -2.1, 1e-12, "ground");
	assert_rel(c.site.stand_lo_m, 0.4, 1e-12, "lo");
	assert_rel(c.site.stand_hi_m, 1.6, 1e-12, "hi");
	c = vehicle_parse("v.yaml", base);
	assert_false(c.site.ground_set);
	assert_rel(c.site.stand_lo_m, 0.3, 1e-12, "default lo");
	assert_rel(c.site.stand_hi_m, 1.85, 1e-12, "default hi");
	assert_contains(error_of([&] { vehicle_parse("v.yaml", "site:\n  ground: -2\n" + base); }),
			"v.yaml:2:3: site.ground: unknown key");
	assert_contains(error_of([&] { vehicle_parse("v.yaml", "site:\n  stand_height_m: [1.6, 0.4]\n" + base); }),
			"v.yaml:2");
	assert_contains(error_of([&] { vehicle_parse("v.yaml", "site:\n  ground_z_m: low\n" + base); }),
			"v.yaml:2");
	assert_contains(error_of([&] { vehicle_parse("v.yaml", "site:\n  ground_z_m: -2\n  stand_height_m: [0.3]\n" + base); }),
			"v.yaml:3");
	const SiteConfig f = site_parse("s.yaml", "# the yard\nground_z_m: -1.67\n");
	assert_true(f.ground_set);
	assert_rel(f.ground_z_m, -1.67, 1e-12, "site file ground");
	assert_contains(error_of([&] { site_parse("s.yaml", "ground_z_m: -1.67\nsite:\n  x: 1\n"); }),
			"s.yaml:2:1: site: unknown key");
	assert_contains(error_of([&] { site_parse("s.yaml", "stand_height_m: [0.01, 1]\n"); }), "s.yaml:1");
}

// The command: no recommendation without a ground, the ground stated and
// where it comes from, the site file winning over the vehicle file, and the
// JSON's floor and procedure.
static void test_command_site(void **state)
{
	(void)state;
	const std::string dir = "/tmp/lmscal_test_plan_site_" + std::to_string(getpid());
	const std::string mk = "mkdir -p " + dir;
	assert_int_equal(std::system(mk.c_str()), 0);
	const std::string scn =
		"scanners:\n  - name: rear\n    feature_id: \"201\"\n    feature_xyz_m: [0, -0.063, 0]\n"
		"    empirical_range:\n      x_m: [2.4884, 0.01]\n      y_m: [0, 0.01]\n"
		"      z_m: [-0.6819, 0.01]\n      alpha_deg: [358.4226, 1]\n"
		"      beta_deg: [0.5101, 1]\n      gamma_deg: [268.7934, 1]\n";
	{
		std::ofstream v(dir + "/nosite.yaml");
		v << "precision:\n  ts_sigma_m: 0.001\n  sphere_sigma_floor_m: 0.0005\n" << scn;
		std::ofstream w(dir + "/site.yaml");
		w << "heading: horizontal\nprecision:\n  ts_sigma_m: 0.001\n  sphere_sigma_floor_m: 0.0005\n"
		     "instrument:\n  sigma_hz_arcsec: 1\n  sigma_d_mm: 1\n  sigma_d_ppm: 1.5\n  centring_mm: 0.5\n"
		     "site:\n  ground_z_m: -1.74\n"
		  << scn;
		std::ofstream f(dir + "/yard.yaml");
		f << "ground_z_m: -2.35\nstand_height_m: [0.5, 1.5]\n";
		std::ofstream p(dir + "/spheres.csv");
		p << "id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n";
	}
	std::string out;
	int rc = run_command(cmd_plan, {"--vehicle", dir + "/nosite.yaml", "--scanner", "rear"}, &out);
	assert_int_equal(rc, 1);
	assert_contains(error_of([] { plan_recommend(demo_plan_setup(NAN), 3, PlanReach()); }), "depends on the ground");
	rc = run_command(cmd_plan, {"--vehicle", dir + "/nosite.yaml", "--scanner", "rear", "--spheres",
				    dir + "/spheres.csv"}, &out);
	assert_int_equal(rc, 0);
	assert_contains(out, "ground: not known");
	rc = run_command(cmd_plan, {"--vehicle", dir + "/site.yaml", "--scanner", "rear", "--seconds", "12", "--json"},
			 &out);
	assert_int_equal(rc, 0);
	nlohmann::json j = nlohmann::json::parse(out);
	assert_rel(j["settings"]["ground_z_m"].get<double>(), -1.74, 1e-12, "ground from the vehicle file");
	assert_contains(j["settings"]["ground_from"].get<std::string>(), "site.yaml:");
	assert_string_equal(j["procedure"]["survey"].get<std::string>().c_str(), "coordinates");
	for (const char *k : {"x", "y", "z", "alpha", "beta", "gamma"})
		assert_true(j["floor"][k].is_number());
	assert_true(j["heading_bias"]["rms_deg"].get<double>() > 0.1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/site.yaml", "--scanner", "rear", "--seconds", "12", "--site",
				    dir + "/yard.yaml", "--setups", "2", "--faces", "2", "--json"}, &out);
	assert_int_equal(rc, 0);
	j = nlohmann::json::parse(out);
	assert_rel(j["settings"]["ground_z_m"].get<double>(), -2.35, 1e-12, "the site file wins");
	assert_rel(j["settings"]["stand_height_m"][1].get<double>(), 1.5, 1e-12, "stands from the site file");
	for (const auto &sj : j["spheres"])
		assert_true(sj["height_m"].get<double>() >= 0.5 - 1e-9 && sj["height_m"].get<double>() <= 1.5 + 1e-9);
	assert_string_equal(j["procedure"]["survey"].get<std::string>().c_str(), "raw");
	assert_int_equal(j["procedure"]["setups"].size(), 2);
	assert_int_equal(j["procedure"]["faces"].get<int>(), 2);
	assert_rel(j["procedure"]["instrument"]["sigma_d_ppm"].get<double>(), 1.5, 1e-12, "instrument block");
	rc = run_command(cmd_plan, {"--vehicle", dir + "/site.yaml", "--scanner", "rear", "--site", dir + "/nope.yaml"},
			 &out);
	assert_int_equal(rc, 1);
	rc = run_command(cmd_plan, {"--vehicle", dir + "/site.yaml", "--scanner", "rear", "--setups", "1,2;3"},
			 &out);
	assert_int_equal(rc, 1);
	const std::string rm = "rm -rf " + dir;
	assert_int_equal(std::system(rm.c_str()), 0);
}

// The recommendation against an exhaustive search over a grid of
// reachable positions (every set of `count` of them, under the same
// limits: good fixes locking within half the dwell, both sides of the
// scanner, apart and out of each other's beams) on three scenes: its worst
// σ within 10 % of the grid's best.
static bool grid_compatible(const FixPrediction &a, const Eigen::Vector3d &pa, const FixPrediction &b,
			    const Eigen::Vector3d &pb)
{
	if ((pa - pb).norm() < 0.3)
		return false;
	const double ha = rad2deg(std::asin(a.r_cut_m / a.range_m)), hb = rad2deg(std::asin(b.r_cut_m / b.range_m));
	return std::fabs(a.angle_deg - b.angle_deg) > ha + hb + 1.0;
}

static void test_recommendation_near_grid(void **state)
{
	(void)state;
	struct Scene {
		double ground, lo, hi;
		int count;
	};
	const Scene scenes[3] = {{-1.74, 0.3, 1.85, 3}, {-2.35, 0.5, 1.5, 3}, {-1.40, 0.3, 1.2, 2}};
	for (const Scene &sc : scenes) {
		PlanSetup s = demo_plan_setup(sc.ground);
		s.survey.raw = false;
		PlanReach reach;
		reach.stand_min_m = sc.lo;
		reach.stand_max_m = sc.hi;
		const double rec = plan_predict(s, plan_recommend(s, sc.count, reach)).worst;
		std::vector<PlannedSphere> cand;
		std::vector<FixPrediction> fx;
		for (double d = 1.0; d <= 4.0 + 1e-9; d += 0.5)
			for (double a = 0; a <= 180; a += 7.5) {
				const Eigen::Vector3d p(-d * std::cos(deg2rad(a)), 0.03, -d * std::sin(deg2rad(a)));
				const double h = plan_height_above_ground(s, p);
				if (h < sc.lo || h > sc.hi)
					continue;
				const FixPrediction f = plan_fix(s.sensor, p);
				if (!f.locks || f.quality != "good" || f.lock_s > reach.lock_fraction * s.sensor.dwell_s ||
				    a < s.sensor.start_deg + reach.fan_margin_deg ||
				    a > s.sensor.stop_deg - reach.fan_margin_deg)
					continue;
				cand.push_back({"g" + std::to_string(cand.size()), p, 0});
				fx.push_back(f);
			}
		double best = INFINITY;
		const size_t n = cand.size();
		std::vector<size_t> idx(sc.count);
		std::function<void(size_t, size_t)> walk = [&](size_t depth, size_t from) {
			if (depth == (size_t)sc.count) {
				bool lo = false, hi = false;
				std::vector<PlannedSphere> sp;
				for (size_t i : idx) {
					lo = lo || fx[i].angle_deg < 90;
					hi = hi || fx[i].angle_deg > 90;
					sp.push_back(cand[i]);
				}
				if (!lo || !hi)
					return;
				const PlanPrediction p = plan_predict(s, sp);
				if (p.ok)
					best = std::min(best, p.worst);
				return;
			}
			for (size_t i = from; i < n; ++i) {
				bool ok = true;
				for (size_t k = 0; k < depth && ok; ++k)
					ok = grid_compatible(fx[idx[k]], cand[idx[k]].p_S, fx[i], cand[i].p_S);
				if (!ok)
					continue;
				idx[depth] = i;
				walk(depth + 1, i + 1);
			}
		};
		walk(0, 0);
		print_message("ground %.2f, stands %.2f-%.2f, %d spheres: recommended %.2f mm at 10 m, grid best "
			      "%.2f mm (%zu positions)\n",
			      sc.ground, sc.lo, sc.hi, sc.count, rec * 1e3, best * 1e3, n);
		assert_true(std::isfinite(best));
		assert_true(rec <= 1.10 * best);
	}
}

// heading: horizontal on the reference roof (rear antenna 0.577 m below
// the front one over 2.235 m): a roll ρ tilts the antenna line across by
// Δh·ρ, so the bearing is off by (Δh/L)·ρ; over every tilt direction of a
// tilt τ, RMS (Δh/L)·τ/√2.  The level roof has none.
static void test_heading_bias(void **state)
{
	(void)state;
	PlanSetup s = demo_plan_setup();
	s.veh.heading = Heading::Horizontal;
	const HeadingBias hb = plan_heading_bias(s.veh, s.roof_T, 2.0);
	assert_true(std::fabs(hb.measured_deg) < 1e-9);
	const double k = 0.577 / 2.235;
	print_message("2 deg out of level: %.3f deg RMS, up to %.3f (formula %.3f RMS)\n", hb.rms_deg, hb.max_deg,
		      k * 2.0 / std::sqrt(2.0));
	assert_rel(hb.rms_deg, k * 2.0 / std::sqrt(2.0), 0.05, "RMS");
	assert_rel(hb.max_deg, k * 2.0, 0.05, "max");
	// A roof surveyed 1.5° out of level in roll: that bias, measured.
	Eigen::Vector3d t[6];
	for (int i = 0; i < 6; ++i)
		t[i] = R1(deg2rad(1.5)) * s.roof_T[i];
	const HeadingBias m = plan_heading_bias(s.veh, t, 2.0);
	assert_rel(std::fabs(m.measured_deg), k * 1.5, 0.05, "measured");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_blocks_equal_network),
		cmocka_unit_test(test_prediction_matches_raw_surveys),
		cmocka_unit_test(test_floor),
		cmocka_unit_test(test_target_search),
		cmocka_unit_test(test_site_errors),
		cmocka_unit_test(test_command_site),
		cmocka_unit_test(test_recommendation_near_grid),
		cmocka_unit_test(test_heading_bias),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
