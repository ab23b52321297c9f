// SPDX-License-Identifier: BSD-2-Clause
// plan_fixture.hpp — the demo van as lmscal plan sees it (etc/demo: the
// vehicle file's precisions and instrument, the scene's pose) and the
// Monte Carlo that checks a plan: M calibrations from noisy raw surveys
// (readings, centring) and noisy fixes, each adjusted as the solver adjusts
// a real one.  Shared by test_solver_plan_survey and bench_plan_survey.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "frames.hpp"
#include "network.hpp"
#include "plan.hpp"
#include "plan_survey.hpp"
#include "solve.hpp"

// The demo van, its ground ground_z_m in the vehicle frame (the demo's
// 1.06 m below the scanner by default); raw: surveyed as raw readings with
// the demo's instrument, else as coordinates (ts_sigma_m).
static inline lmscal::PlanSetup demo_plan_setup(double ground_z_m = -1.74, bool raw = true)
{
	using namespace lmscal;
	PlanSetup s;
	s.veh.ts_sigma_m = 0.001;
	s.veh.sphere_sigma_floor_m = 0.0005;
	s.veh.feature_sigma_m = 0.001;
	ScannerConfig sc;
	sc.name = "rear";
	sc.feature_id = "201";
	sc.feature_xyz_m = Eigen::Vector3d(0, -0.063, 0);
	s.veh.scanners.push_back(sc);
	s.sc = sc;
	s.extrinsics = Pose{2.4884, 0.0, -0.6819, 358.4226, 0.5101, 268.7934};
	Eigen::Vector3d rv[6];
	plan_default_roof_vehicle(rv);
	for (int i = 0; i < 6; ++i)
		s.roof_T[i] = rv[i] - Eigen::Vector3d(0, -6, 0);
	s.sensor.dwell_s = 12;
	s.ground_z_m = ground_z_m;
	if (!raw)
		return s;
	InstrumentModel &im = s.survey.inst;
	im.from_instrument = true;
	im.sigma_hz_rad = im.sigma_v_rad = deg2rad(1.0 / 3600);
	im.sigma_d_m = 0.001;
	im.sigma_d_ppm = 1.5;
	im.centring_m = 0.0005;
	s.survey.raw = true;
	return s;
}

// The demo scene's three spheres, scanner frame.
static inline std::vector<lmscal::PlannedSphere> demo_plan_spheres()
{
	return {{"202", Eigen::Vector3d(-1.65, 0.033, -0.78)},
		{"203", Eigen::Vector3d(1.54, 0.029, -0.84)},
		{"204", Eigen::Vector3d(2.24, 0.021, -0.85)}};
}

static inline double plan_worst_angle(const lmscal::Pose &p)
{
	return std::max(p.alpha_deg, std::max(p.beta_deg, p.gamma_deg));
}

// One calibration's common points drawn from an adjusted survey: each
// point's TS side as the network gives it (coordinates, covariance), its
// scanner side with noise of its own covariance (g: N(0, 1), shared so
// that a run's draws follow one sequence).
static inline std::vector<lmscal::CommonObs> plan_noisy_obs(const std::vector<lmscal::CommonObs> &obs,
							    const lmscal::NetworkResult &net, std::mt19937_64 &rng,
							    std::normal_distribution<double> &g)
{
	std::vector<lmscal::CommonObs> noisy = obs;
	for (auto &o : noisy) {
		const lmscal::NetPoint &p = net.points[(size_t)net.point_index(o.id)];
		o.p_T = p.xyz_m;
		o.cov_T = p.cov;
		for (int a = 0; a < 3; ++a)
			o.p_S(a) += std::sqrt(o.cov_S(a, a)) * g(rng);
	}
	return noisy;
}

// The RMS error per parameter of M such calibrations (m, degrees); false
// when the plan cannot predict the geometry.
static inline bool plan_monte_carlo(const lmscal::PlanSetup &s, const std::vector<lmscal::PlannedSphere> &sp, int M,
				    uint64_t seed, double rms[6])
{
	using namespace lmscal;
	const PlanPrediction pr = plan_predict(s, sp);
	if (!pr.ok)
		return false;
	const std::vector<CommonObs> obs = plan_observations(s, sp, pr.fixes);
	std::vector<std::string> ids = s.veh.roof_ids();
	std::vector<Eigen::Vector3d> xyz(s.roof_T, s.roof_T + 6);
	for (const auto &o : obs) {
		ids.push_back(o.id);
		xyz.push_back(o.p_T);
	}
	const std::vector<Eigen::Vector3d> st = plan_stations(s);
	std::mt19937_64 rng(seed);
	std::normal_distribution<double> g(0, 1);
	double ss[6] = {0};
	for (int m = 0; m < M; ++m) {
		const RawSurvey sv = plan_survey_readings(st, ids, xyz, s.survey.faces, s.survey.rounds, s.survey.inst,
							  &rng);
		const NetworkResult net = network_adjust(sv, s.survey.inst, {}, plan_network_options());
		Eigen::Vector3d roof[6];
		for (int i = 0; i < 6; ++i)
			roof[i] = net.points[(size_t)net.point_index(ids[(size_t)i])].xyz_m;
		const std::vector<CommonObs> noisy = plan_noisy_obs(obs, net, rng, g);
		const Eigen::MatrixXd joint = net.covariance(ids);
		const SolveResult r = solve_compute(s.veh, s.sc, roof, noisy, false, nullptr, &joint);
		for (int k = 0; k < 6; ++k) {
			double d = pose_param(r.extrinsics.value, k) - pose_param(s.extrinsics, k);
			if (k >= 3)
				d = wrap180(d);
			ss[k] += d * d;
		}
	}
	for (int k = 0; k < 6; ++k)
		rms[k] = std::sqrt(ss[k] / M);
	return true;
}
