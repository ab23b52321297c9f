// SPDX-License-Identifier: BSD-2-Clause
// test_solver_plan_van.cpp — the field day of a whole van (plan_van.hpp,
// `lmscal plan` without --scanner): one scanner planned as a van is the
// one-scanner plan to 1e-9; in a van of three, the other scanners' readings
// can only strengthen a scanner's part of the network; the predicted sigmas
// against Monte-Carlo calibrations of all three scanners from noisy raw
// surveys of the one network (tolerance from the sample size); the target
// search's answer met by every scanner and not by the next cheaper
// procedure; the van's cost model against the one-scanner model.
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "error.hpp"
#include "frames.hpp"
#include "network.hpp"
#include "plan.hpp"
#include "plan_survey.hpp"
#include "plan_van.hpp"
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

// The demo van's rear scanner and the two side scanners of the example
// vehicle file (etc/vehicle.yaml: the centres of their empirical ranges),
// all on the demo's ground, surveyed raw with the demo's instrument.
std::vector<PlanSetup> three_scanners()
{
	const PlanSetup rear = demo_plan_setup();
	std::vector<PlanSetup> v{rear, rear, rear};
	const char *names[3] = {"rear", "left", "right"};
	const char *features[3] = {"201", "101", "301"};
	const Pose poses[3] = {rear.extrinsics, Pose{1.0, -0.7, 0.1, 0, 30, 90}, Pose{1.0, 0.7, 0.1, 0, 330, 90}};
	for (int i = 0; i < 3; ++i) {
		v[i].sc.name = names[i];
		v[i].sc.feature_id = features[i];
		v[i].extrinsics = poses[i];
	}
	return v;
}

// Their recommendation under the shared set-ups, searched once for the
// tests that use it (three placement searches take seconds).
const std::vector<PlanVanScanner> &recommended_three()
{
	static const std::vector<PlanVanScanner> rec =
		plan_van_recommend(plan_van_share_stations(three_scanners()), 3, PlanReach());
	return rec;
}

}  // namespace

// A van of one scanner is the one-scanner plan, set-ups included.
static void test_one_scanner_is_the_plan(void **state)
{
	(void)state;
	const PlanSetup s = demo_plan_setup();
	const std::vector<PlanSetup> van = plan_van_share_stations({s});
	const auto st = plan_stations(s), st_van = plan_stations(van[0]);
	assert_int_equal(st.size(), st_van.size());
	for (size_t i = 0; i < st.size(); ++i)
		assert_true((st[i] - st_van[i]).norm() < 1e-9);
	const PlanPrediction one = plan_predict(s, demo_plan_spheres());
	const auto v = plan_van_predict(van, {demo_plan_spheres()});
	assert_int_equal(v.size(), 1);
	assert_true(v[0].pred.ok);
	for (int k = 0; k < 6; ++k)
		assert_rel(pose_param(v[0].pred.sigma, k), pose_param(one.sigma, k), 1e-9, kPlanParamNames[k]);
	std::vector<int> n{3};
	PlanProcedure p;
	p.spheres = 3;
	for (int su = 1; su <= 4; ++su)
		for (int f = 1; f <= 2; ++f)
			for (int r = 1; r <= 3; ++r) {
				p.setups = su;
				p.faces = f;
				p.rounds = r;
				assert_rel(plan_van_cost_min(su, f, r, n), plan_cost_min(p), 1e-12, "cost");
			}
}

// Three scanners, one network: every scanner's sigmas at most those of its
// own network from the same set-ups, and the sharing visible somewhere.
static void test_shared_network_only_helps(void **state)
{
	(void)state;
	const auto &rec = recommended_three();
	assert_int_equal(rec.size(), 3);
	double most = 0;
	for (const auto &v : rec) {
		assert_true(v.pred.ok);
		assert_int_equal(v.spheres.size(), 3);
		for (const auto &p : v.spheres)
			assert_int_equal(p.id.rfind(v.setup.sc.name + "-R", 0), 0);
		const PlanPrediction alone = plan_predict(v.setup, v.spheres);
		for (int k = 0; k < 6; ++k) {
			const double a = pose_param(alone.sigma, k), b = pose_param(v.pred.sigma, k);
			assert_true(b <= a * (1 + 1e-9));
			most = std::max(most, 1 - b / a);
		}
		print_message("%s: worst angle %.4f deg in the van's network, %.4f deg in its own\n",
			      v.setup.sc.name.c_str(), plan_worst_angle(v.pred.sigma), plan_worst_angle(alone.sigma));
	}
	print_message("largest gain from the other scanners' readings: %.2f %%\n", most * 100);
	assert_true(most > 1e-4);
	// Every set-up is the van's: the same instrument centres for all.
	const auto st0 = plan_stations(rec[0].setup);
	for (const auto &v : rec) {
		const auto st = plan_stations(v.setup);
		assert_int_equal(st.size(), st0.size());
		for (size_t i = 0; i < st.size(); ++i)
			assert_true((st[i] - st0[i]).norm() < 1e-9);
	}
}

// M calibrations of the three scanners from one noisy raw survey each
// (every set-up reading every scanner's points, adjusted as one network)
// against the van's prediction: each parameter's RMS error within the
// sampling tolerance of its predicted sigma.
static void test_prediction_matches_van_surveys(void **state)
{
	(void)state;
	const int M = 100;
	const std::vector<PlanSetup> van = plan_van_share_stations(three_scanners());
	const auto &rec = recommended_three();
	std::vector<std::string> ids = van[0].veh.roof_ids();
	std::vector<Eigen::Vector3d> xyz(van[0].roof_T, van[0].roof_T + 6);
	std::vector<std::vector<CommonObs>> obs;
	for (const auto &v : rec) {
		obs.push_back(plan_observations(v.setup, v.spheres, v.pred.fixes));
		for (const auto &o : obs.back()) {
			ids.push_back(o.id);
			xyz.push_back(o.p_T);
		}
	}
	const PlanSurvey &sv = van[0].survey;
	const std::vector<Eigen::Vector3d> st = plan_stations(van[0]);
	std::mt19937_64 rng(20261225);
	std::normal_distribution<double> g(0, 1);
	std::vector<std::array<double, 6>> ss(rec.size(), std::array<double, 6>{});
	for (int m = 0; m < M; ++m) {
		const RawSurvey raw = plan_survey_readings(st, ids, xyz, sv.faces, sv.rounds, sv.inst, &rng);
		const NetworkResult net = network_adjust(raw, sv.inst, {}, plan_network_options());
		Eigen::Vector3d roof[6];
		for (int i = 0; i < 6; ++i)
			roof[i] = net.points[(size_t)net.point_index(ids[(size_t)i])].xyz_m;
		for (size_t s = 0; s < rec.size(); ++s) {
			const std::vector<CommonObs> noisy = plan_noisy_obs(obs[s], net, rng, g);
			std::vector<std::string> part = van[0].veh.roof_ids();
			for (const auto &o : noisy)
				part.push_back(o.id);
			const Eigen::MatrixXd joint = net.covariance(part);
			const PlanSetup &su = rec[s].setup;
			const SolveResult r = solve_compute(su.veh, su.sc, roof, noisy, false, nullptr, &joint);
			for (int k = 0; k < 6; ++k) {
				double d = pose_param(r.extrinsics.value, k) - pose_param(su.extrinsics, k);
				if (k >= 3)
					d = wrap180(d);
				ss[s][(size_t)k] += d * d;
			}
		}
	}
	// RMS over M runs of a normal error: relative standard error 1/sqrt(2M);
	// 4 of them, and 3 % for the linearisation, per parameter.
	const double tol = 4.0 / std::sqrt(2.0 * M) + 0.03;
	double pooled = 0;
	for (size_t s = 0; s < rec.size(); ++s) {
		for (int k = 0; k < 6; ++k) {
			const double rms = std::sqrt(ss[s][(size_t)k] / M), p = pose_param(rec[s].pred.sigma, k);
			print_message("  %-5s %-5s predicted %.5f measured %.5f %s ratio %.3f\n",
				      rec[s].setup.sc.name.c_str(), kPlanParamNames[k], k < 3 ? p * 1e3 : p,
				      k < 3 ? rms * 1e3 : rms, k < 3 ? "mm " : "deg", rms / p);
			assert_rel(rms, p, tol, kPlanParamNames[k]);
			pooled += rms * rms / (p * p) / (6.0 * (double)rec.size());
		}
	}
	print_message("pooled measured/predicted %.3f\n", std::sqrt(pooled));
	assert_rel(std::sqrt(pooled), 1.0, 3.0 / std::sqrt(2.0 * M * 6 * (double)rec.size()) + 0.03, "pooled");
}

// The target search of the van: met by every scanner, not by the procedure
// tried before it, in order of cost.  (A target the fourth procedure meets:
// the search over set-ups is test_solver_plan_survey's; each procedure
// tried here plans three scanners.)
static void test_van_target_search(void **state)
{
	(void)state;
	PlanTarget t;
	t.deg = 0.085;
	const PlanVanSearch r = plan_van_cheapest(three_scanners(), PlanReach(), t);
	for (const PlanVanTried &x : r.tried) {
		double worst = 0;
		for (const Pose &p : x.sigma)
			worst = std::max(worst, plan_worst_angle(p));
		print_message("  %d spheres each, %d set-ups %d faces %d rounds: %.1f min, worst %.4f deg%s\n",
			      x.proc.spheres, x.proc.setups, x.proc.faces, x.proc.rounds, x.cost_min, worst,
			      x.met ? " (met)" : "");
	}
	assert_true(r.met);
	assert_int_equal(r.scanners.size(), 3);
	for (const auto &v : r.scanners)
		assert_true(t.met_by(v.pred.sigma));
	assert_true(r.tried.size() >= 2);
	for (size_t i = 1; i < r.tried.size(); ++i)
		assert_true(r.tried[i].cost_min >= r.tried[i - 1].cost_min);
	assert_false(r.tried[r.tried.size() - 2].met);
	// The found procedure predicted again on its own gives the same sigmas.
	std::vector<PlanSetup> s2 = three_scanners();
	for (auto &s : s2) {
		s.survey.setups = r.proc.setups;
		s.survey.faces = r.proc.faces;
		s.survey.rounds = r.proc.rounds;
	}
	std::vector<std::vector<PlannedSphere>> sp;
	for (const auto &v : r.scanners)
		sp.push_back(v.spheres);
	const auto again = plan_van_predict(plan_van_share_stations(s2), sp);
	for (size_t i = 0; i < again.size(); ++i)
		assert_rel(plan_worst_angle(again[i].pred.sigma), plan_worst_angle(r.scanners[i].pred.sigma), 1e-9,
			   "found procedure again");
}

// Two scanners planning the same point id: refused, naming it.
static void test_duplicate_ids_refused(void **state)
{
	(void)state;
	std::vector<PlanSetup> van = plan_van_share_stations(three_scanners());
	van.resize(2);
	bool thrown = false;
	try {
		(void)plan_van_predict(van, {demo_plan_spheres(), demo_plan_spheres()});
	} catch (const InputError &e) {
		thrown = std::string(e.what()).find("'202'") != std::string::npos;
	}
	assert_true(thrown);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_one_scanner_is_the_plan),
		cmocka_unit_test(test_shared_network_only_helps),
		cmocka_unit_test(test_prediction_matches_van_surveys),
		cmocka_unit_test(test_van_target_search),
		cmocka_unit_test(test_duplicate_ids_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
