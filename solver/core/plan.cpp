// SPDX-License-Identifier: BSD-2-Clause
// plan.cpp — the pre-analysis model (plan.hpp): the daemon's fix model at a
// planned sphere position, the solver's covariance for a planned set, the
// weakest parameter explained, and the placement search.
#include "plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include "error.hpp"
#include "frames.hpp"
#include "rigid.hpp"

namespace lmscal {

const char *const kPlanParamNames[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

namespace {

// Candidate grid of the placement search.
constexpr double kGridRange_m = 0.25;
constexpr double kGridAngle_deg = 2.0;
constexpr int kGridS = 3;
// Two spheres of one placement: apart by more than the stands need, and
// not in each other's beams (angular half-widths plus this margin).
constexpr double kMinSeparation_m = 0.3;
constexpr double kShadowMargin_deg = 1.0;
constexpr int kStarts = 3;
constexpr int kMaxPasses = 8;

// σ in metres: translations as they are, angles as the shift at lever_m.
double weighed(const Pose &sigma, int k, double lever_m)
{
	return k < 3 ? pose_param(sigma, k) : deg2rad(pose_param(sigma, k)) * lever_m;
}

const char *axis_name(int i)
{
	static const char *const n[3] = {"x", "y", "z"};
	return n[i];
}

}  // namespace

fm_sensor PlanSensor::fm_sensor_of() const
{
	fm_sensor m = *this;
	m.ground = 0;
	m.ground_n_S[0] = m.ground_n_S[1] = m.ground_n_S[2] = 0.0;
	m.ground_d_m = 0.0;
	return m;
}

fm_params PlanSensor::fm_params_of() const
{
	return *this;
}

namespace {

// The quality as cmd_plan prints it: "good", or why the daemon would not
// lock or would grade the fix poor (lmscald(8)'s words).
const char *outcome_words(const fm_prediction &p)
{
	switch (p.outcome) {
	case FM_NOT_CUT: return "not cut: |y| is not less than the sphere radius";
	case FM_TOO_NEAR: return "too near the scanner";
	case FM_OUTSIDE_FAN: return "outside the scan fan";
	case FM_TOO_FEW_BEAMS: return "too few beams on the arc for a fit";
	case FM_NO_FIT: return "the beams on the arc do not give a circle fit";
	case FM_NO_LOCK_SHORT_ARC: return "no lock: arc too short (S too near R)";
	case FM_NO_LOCK_DWELL: return "no lock within the dwell: too far or too short an arc";
	case FM_LOCKED: break;
	}
	switch (p.grade) {
	case FM_POOR_NEAR_DIAMETER: return "poor: scan plane near the sphere's diameter (S too small)";
	case FM_POOR_SHORT_ARC: return "poor: arc too short (S too near R)";
	case FM_POOR_FEW_POINTS: return "poor: too few points on the arc";
	case FM_GOOD: break;
	}
	return "good";
}

}  // namespace

namespace {

// fm_predict is a pure function of these: the sensor, the criterion and
// the place.  A plan asks it for the same candidate grid once per procedure
// it tries (plan_cheapest, the van's scanners), and the footprint term is
// most of a plan's time, so the answers are kept, up to kFixMemoMax of
// them.  The solver is single threaded.
constexpr size_t kFixMemoMax = 1 << 16;
using FixKey = std::array<double, 25>;
// fix_key names every member of fm_sensor and fm_params: a member added to
// either and not to the key would return another sensor's answers.  These
// sizes (the LP64 layouts of x86-64 and AArch64) change with such a member.
#if defined(__LP64__)
static_assert(sizeof(fm_sensor) == 104, "fm_sensor changed: add the new member to fix_key");
static_assert(sizeof(fm_params) == 64, "fm_params changed: add the new member to fix_key");
#endif

FixKey fix_key(const fm_sensor &sn, const fm_params &pa, const Eigen::Vector3d &p_S)
{
	return {sn.frequency_hz, sn.resolution_deg, sn.start_deg, sn.stop_deg, sn.sigma_r_m, sn.dwell_s,
		(double)sn.trim_end_beams, (double)sn.min_points, sn.min_range_m, (double)sn.ground,
		sn.ground_n_S[0], sn.ground_n_S[1], sn.ground_n_S[2], sn.ground_d_m, pa.radius_m,
		(double)pa.lock_min_scans, pa.lock_sigma_m, pa.s_max_lock_m, pa.s_min_good_m, pa.s_max_good_m,
		(double)pa.min_points_good, pa.spot_mrad, p_S(0), p_S(1), p_S(2)};
}

}  // namespace

namespace {

FixPrediction fix_of(const PlanSensor &s, const fm_sensor &sn, const Eigen::Vector3d &p_S)
{
	const fm_params pa = s.fm_params_of();
	static std::map<FixKey, FixPrediction> memo;
	const FixKey key = fix_key(sn, pa, p_S);
	const auto hit = memo.find(key);
	if (hit != memo.end())
		return hit->second;
	if (memo.size() >= kFixMemoMax)
		memo.clear();
	const double p[3] = {p_S(0), p_S(1), p_S(2)};
	fm_prediction m;
	fm_predict(&sn, &pa, p, &m);
	FixPrediction f;
	f.cut = m.outcome != FM_NOT_CUT;
	f.detected = m.outcome > FM_NO_FIT;
	f.locks = m.outcome == FM_LOCKED;
	f.beams = m.beams;
	f.scans = m.scans;
	f.range_m = m.range_m;
	f.angle_deg = m.angle_deg;
	f.s_m = m.s_m;
	f.r_cut_m = m.r_cut_m;
	f.lock_s = f.locks ? m.lock_scans / s.frequency_hz : -1;
	if (f.detected) {
		f.sigma_m = Eigen::Vector3d(m.sigma_m[0], m.sigma_m[1], m.sigma_m[2]);
		f.sigma_stat_m = Eigen::Vector3d(m.sigma_stat_m[0], m.sigma_stat_m[1], m.sigma_stat_m[2]);
	}
	f.quality = outcome_words(m);
	memo.emplace(key, f);
	return f;
}

}  // namespace

FixPrediction plan_fix(const PlanSensor &s, const Eigen::Vector3d &p_S)
{
	return fix_of(s, s.fm_sensor_of(), p_S);
}

FixPrediction plan_fix(const PlanSetup &setup, const Eigen::Vector3d &p_S)
{
	fm_sensor sn = setup.sensor.fm_sensor_of();
	if (std::isfinite(setup.ground_z_m)) {
		// The vehicle frame's z = ground_z_m, in the scanner frame: its
		// normal is the third row of the scanner's rotation.
		const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(setup.extrinsics);
		const Eigen::Vector3d n_S = vehicle_T_scanner.rotation().transpose() * Eigen::Vector3d::UnitZ();
		sn.ground = 1;
		for (int k = 0; k < 3; ++k)
			sn.ground_n_S[k] = n_S(k);
		sn.ground_d_m = setup.ground_z_m - vehicle_T_scanner.translation()(2);
	}
	return fix_of(setup.sensor, sn, p_S);
}

void plan_default_roof_vehicle(Eigen::Vector3d roof_V[6])
{
	// a0 = C2, a1 = C1, b0 = C4, b1 = C5, front = C3, rear = C6 (the
	// reference van: a 1 m platform, the rear antenna below the front one).
	roof_V[0] = Eigen::Vector3d(-0.030, -0.490, 0.000);
	roof_V[1] = Eigen::Vector3d(0.950, -0.500, 0.000);
	roof_V[2] = Eigen::Vector3d(-0.015, 0.480, 0.000);
	roof_V[3] = Eigen::Vector3d(0.970, 0.470, 0.000);
	roof_V[4] = Eigen::Vector3d(0.000, 0.000, 0.317);
	roof_V[5] = Eigen::Vector3d(2.235, 0.000, -0.260);
}

Eigen::Vector3d plan_scanner_to_ts(const PlanSetup &setup, const Eigen::Vector3d &p_S)
{
	const VehicleFrame vf = vehicle_frame_from_roof(setup.roof_T, setup.veh.antenna_height_m,
							setup.veh.heading);
	const Eigen::Vector3d p_V = Rigid3d::from_pose(setup.extrinsics) * p_S;
	return vf.O + vf.R_TC * p_V;
}

Eigen::Vector3d plan_scanner_to_vehicle(const PlanSetup &setup, const Eigen::Vector3d &p_S)
{
	return Rigid3d::from_pose(setup.extrinsics) * p_S;
}

double plan_height_above_ground(const PlanSetup &setup, const Eigen::Vector3d &p_S)
{
	return plan_scanner_to_vehicle(setup, p_S)(2) - setup.ground_z_m;
}

std::vector<Eigen::Vector3d> plan_stations(const PlanSetup &setup)
{
	const VehicleFrame vf = vehicle_frame_from_roof(setup.roof_T, setup.veh.antenna_height_m,
							setup.veh.heading);
	// Around the roof and the scanner: they are what every set-up must see.
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(setup.extrinsics);
	Eigen::Vector3d c = vehicle_T_scanner.translation();
	for (int i = 0; i < 6; ++i)
		c += vf.R_TC.transpose() * (setup.roof_T[i] - vf.O);
	c /= 7.0;
	const double z = std::isfinite(setup.ground_z_m) ? setup.ground_z_m + setup.survey.instrument_height_m
							 : vehicle_T_scanner.translation()(2);
	return plan_survey_stations(setup.survey, vf.R_TC, vf.O, c, z);
}

namespace {

void survey_points(const PlanSetup &setup, const std::vector<CommonObs> &obs, std::vector<std::string> *ids,
		   std::vector<Eigen::Vector3d> *xyz)
{
	*ids = setup.veh.roof_ids();
	xyz->assign(setup.roof_T, setup.roof_T + 6);
	for (const auto &o : obs) {
		ids->push_back(o.id);
		xyz->push_back(o.p_T);
	}
}

}  // namespace

Eigen::MatrixXd plan_joint_covariance(const PlanSetup &setup, const std::vector<CommonObs> &obs)
{
	std::vector<std::string> ids;
	std::vector<Eigen::Vector3d> xyz;
	survey_points(setup, obs, &ids, &xyz);
	const PlanSurvey &sv = setup.survey;
	return plan_survey_covariance(plan_stations(setup), ids, xyz, sv.faces, sv.rounds, sv.inst);
}

std::vector<CommonObs> plan_observations(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres,
					 const std::vector<FixPrediction> &fixes)
{
	const VehicleConfig &veh = setup.veh;
	const Eigen::Matrix3d cov_T = veh.ts_sigma_m * veh.ts_sigma_m * Eigen::Matrix3d::Identity();
	std::vector<CommonObs> obs;
	CommonObs fo;
	fo.id = setup.sc.feature_id;
	fo.source = "feature point";
	fo.p_S = setup.sc.feature_xyz_m;
	fo.p_T = plan_scanner_to_ts(setup, fo.p_S);
	fo.cov_S = veh.feature_sigma_m * veh.feature_sigma_m * Eigen::Matrix3d::Identity();
	fo.cov_T = cov_T;
	obs.push_back(fo);
	for (size_t i = 0; i < spheres.size(); ++i) {
		if (!fixes[i].locks)
			continue;   // the daemon logs no fix for it
		CommonObs o;
		o.id = spheres[i].id;
		o.source = "planned sphere " + spheres[i].id;
		o.p_S = spheres[i].p_S;
		o.p_T = plan_scanner_to_ts(setup, o.p_S);
		// As solve takes a logged fix: its sigmas, floored.
		o.cov_S = Eigen::Matrix3d::Zero();
		for (int a = 0; a < 3; ++a) {
			const double s = std::max(fixes[i].sigma_m(a), veh.sphere_sigma_floor_m);
			o.cov_S(a, a) = s * s;
		}
		o.cov_T = cov_T;
		obs.push_back(o);
	}
	return obs;
}

namespace {

// Rotation axis of angle k (3, 4, 5) in the scanner frame: p_V = t +
// R3(γ)R2(β)R1(α)p_S, so α turns about the scanner's x, β about R1ᵀ·y,
// γ about (R2R1)ᵀ·z.
Eigen::Vector3d angle_axis_S(const Pose &e, int k)
{
	const double a = deg2rad(e.alpha_deg), b = deg2rad(e.beta_deg);
	if (k == 3)
		return Eigen::Vector3d::UnitX();
	if (k == 4)
		return R1(a).transpose() * Eigen::Vector3d::UnitY();
	return (R2(b) * R1(a)).transpose() * Eigen::Vector3d::UnitZ();
}

// RMS distance of the centred points from a line along axis.
double spread_across(const std::vector<Eigen::Vector3d> &p, const Eigen::Vector3d &axis)
{
	Eigen::Vector3d m = Eigen::Vector3d::Zero();
	for (const auto &q : p)
		m += q;
	m /= (double)p.size();
	double ss = 0;
	for (const auto &q : p) {
		const Eigen::Vector3d d = q - m;
		ss += (d - d.dot(axis) * axis).squaredNorm();
	}
	return std::sqrt(ss / (double)p.size());
}

// Share of parameter k's predicted variance that remains when the common
// points' scanner-side and TS-side covariances are scaled by the factors
// given (same computation; −1 when it is refused).
// The solve with the common points' covariances scaled (scanner side by
// scale_S, TS side by scale_T: in the joint covariance their rows and
// columns, the roof's block kept).  Throws InputError when refused.
SolveResult solve_scaled(const PlanSetup &setup, const std::vector<CommonObs> &obs, const Eigen::MatrixXd *joint,
			 double scale_S, double scale_T)
{
	std::vector<CommonObs> o2 = obs;
	for (auto &o : o2) {
		o.cov_S *= scale_S;
		o.cov_T *= scale_T;
	}
	VehicleConfig veh = setup.veh;
	veh.a_posteriori = false;
	if (!joint)
		return solve_compute(veh, setup.sc, setup.roof_T, o2, false);
	Eigen::MatrixXd j = *joint;
	const Eigen::Index n = j.rows() - 18;
	const double r = std::sqrt(scale_T);
	j.bottomRows(n) *= r;
	j.rightCols(n) *= r;
	return solve_compute(veh, setup.sc, setup.roof_T, o2, false, nullptr, &j);
}

double variance_share(const PlanSetup &setup, const std::vector<CommonObs> &obs, const Eigen::MatrixXd *joint,
		      int k, double sig, double scale_S, double scale_T)
{
	try {
		const SolveResult r = solve_scaled(setup, obs, joint, scale_S, scale_T);
		const double s = pose_param(r.extrinsics.sigma, k);
		return sig > 0 ? std::min(1.0, s * s / (sig * sig)) : 0.0;
	} catch (const InputError &) {
		return -1;
	}
}

std::string survey_words(const PlanSetup &setup)
{
	char buf[200];
	if (!setup.survey.raw) {
		std::snprintf(buf, sizeof buf, "%.1f mm per TS axis", setup.veh.ts_sigma_m * 1e3);
	} else {
		const size_t n = setup.survey.stations_V.empty() ? (size_t)setup.survey.setups
								 : setup.survey.stations_V.size();
		std::snprintf(buf, sizeof buf, "raw readings from %zu set-up%s, %d face%s, %d round%s", n,
			      n == 1 ? "" : "s", setup.survey.faces, setup.survey.faces == 1 ? "" : "s",
			      setup.survey.rounds, setup.survey.rounds == 1 ? "" : "s");
	}
	return buf;
}

std::string explain(const PlanSetup &setup, const std::vector<CommonObs> &obs, const Eigen::MatrixXd *joint,
		    const PlanPrediction &pr)
{
	const int k = pr.weakest;
	char buf[600];
	const double sig = pose_param(pr.sigma, k);
	if (k >= 3) {
		std::vector<Eigen::Vector3d> pts;
		for (const auto &o : obs)
			pts.push_back(o.p_S);
		const Eigen::Vector3d axis = angle_axis_S(setup.extrinsics, k);
		int ax = 0;
		axis.cwiseAbs().maxCoeff(&ax);
		double spread[3];
		for (int j = 3; j < 6; ++j)
			spread[j - 3] = spread_across(pts, angle_axis_S(setup.extrinsics, j));
		int best = 0;
		for (int j = 1; j < 3; ++j)
			if (spread[j] > spread[best])
				best = j;
		// Where to add spread: the scan plane's direction across the axis
		// (the plane's normal y is limited to S ≤ R).
		Eigen::Vector3d d = axis.cross(Eigen::Vector3d::UnitY());
		std::string where;
		if (d.norm() > 0.3) {
			d.normalize();
			int dj = 0;
			d.cwiseAbs().maxCoeff(&dj);
			const Eigen::Vector3d d_V = Rigid3d::from_pose(setup.extrinsics).rotation() * d;
			where = std::string("along the scanner's ") + axis_name(dj) +
				(std::fabs(d_V(2)) > 0.7 ? " (at different heights)" : " (farther apart sideways)");
		} else {
			where = "farther apart in the scan plane";
		}
		std::snprintf(buf, sizeof buf,
			      "%s (rotation about the scanner's %s axis) is the weakest: %.3f deg, %.1f mm at %.0f m; "
			      "the %zu common points spread only %.2f m RMS across that axis, against %.2f m for %s; "
			      "spread the spheres %s",
			      kPlanParamNames[k], axis_name(ax), sig, deg2rad(sig) * setup.lever_m * 1e3,
			      setup.lever_m, obs.size(), spread[k - 3], spread[best], kPlanParamNames[best + 3],
			      where.c_str());
		std::string why = buf;
		// The vehicle frame's part (roof points only) is a floor no sphere moves.
		const double roof = variance_share(setup, obs, joint, k, sig, 1e-8, 1e-8);
		if (roof >= 0) {
			std::snprintf(buf, sizeof buf,
				      "; %.0f %% of its variance is the vehicle frame from the roof survey "
				      "(%.3f deg at %s), which no sphere placement changes",
				      roof * 100, sig * std::sqrt(roof), survey_words(setup).c_str());
			why += buf;
		}
		return why;
	}
	// A translation: how much of its variance the total station alone gives
	// (the scanner-side covariances nearly removed, same computation).
	const double share = variance_share(setup, obs, joint, k, sig, 1e-8, 1.0);
	if (share < 0)
		std::snprintf(buf, sizeof buf, "%s (translation) is the weakest: %.1f mm", kPlanParamNames[k], sig * 1e3);
	else
		std::snprintf(buf, sizeof buf,
			      "%s (translation) is the weakest: %.1f mm; %.0f %% of its variance comes from the "
			      "total station (roof points and common points, %s), the rest from the "
			      "scanner-side fixes%s",
			      kPlanParamNames[k], sig * 1e3, share * 100, survey_words(setup).c_str(),
			      share > 0.5 ? ": a more precise survey helps more than more spheres" : "");
	return buf;
}

}  // namespace

namespace {

// The prediction with the fixes already modelled; the explanation (two more
// solves) only when asked, so that the placement search stays cheap.
// joint: the planned survey's covariance when already known (the search's
// SurveyBlocks), else computed here when the survey is raw.
PlanPrediction predict_with(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres,
			    std::vector<FixPrediction> fixes, bool with_reason, const Eigen::MatrixXd *joint_given = nullptr)
{
	PlanPrediction pr;
	pr.fixes = std::move(fixes);
	for (const auto &f : pr.fixes)
		pr.used.push_back(f.locks);
	std::vector<CommonObs> obs;
	Eigen::MatrixXd joint;
	const Eigen::MatrixXd *jp = nullptr;
	try {
		obs = plan_observations(setup, spheres, pr.fixes);
		if (setup.survey.raw) {
			joint = joint_given ? *joint_given : plan_joint_covariance(setup, obs);
			jp = &joint;
			// Each point weighted by its own block, as solve weights adjusted points.
			for (size_t i = 0; i < obs.size(); ++i)
				obs[i].cov_T = joint.block<3, 3>(18 + 3 * (Eigen::Index)i, 18 + 3 * (Eigen::Index)i);
		}
		VehicleConfig veh = setup.veh;
		veh.a_posteriori = false;   // noiseless observations: σ0 is 0
		const SolveResult r = solve_compute(veh, setup.sc, setup.roof_T, obs, false, nullptr, jp);
		pr.sigma = r.extrinsics.sigma;
		pr.vehicle_sigma = r.vehicle_to_ts.sigma;
	} catch (const InputError &e) {
		pr.error = e.what();
		return pr;
	}
	pr.ok = true;
	pr.weakest = 0;
	for (int k = 0; k < 6; ++k) {
		const double w = weighed(pr.sigma, k, setup.lever_m);
		if (w > pr.worst) {
			pr.worst = w;
			pr.weakest = k;
		}
	}
	if (with_reason) {
		pr.why = explain(setup, obs, jp, pr);
		try {
			pr.floor = solve_scaled(setup, obs, jp, 1e-8, 1e-8).extrinsics.sigma;
		} catch (const InputError &) {
			pr.floor = Pose{NAN, NAN, NAN, NAN, NAN, NAN};
		}
	}
	return pr;
}

}  // namespace

PlanPrediction plan_predict(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres)
{
	std::vector<FixPrediction> fixes;
	for (const auto &s : spheres)
		fixes.push_back(plan_fix(setup, s.p_S));
	return predict_with(setup, spheres, std::move(fixes), true);
}

PlanPrediction plan_predict_joint(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres,
				  const Eigen::MatrixXd &joint, std::vector<FixPrediction> fixes)
{
	if (!setup.survey.raw)
		throw InputError("plan_predict_joint: a joint covariance is a raw survey's");
	if (fixes.empty())
		for (const auto &s : spheres)
			fixes.push_back(plan_fix(setup, s.p_S));
	else if (fixes.size() != spheres.size())
		throw InputError("plan_predict_joint: one fix per sphere");
	return predict_with(setup, spheres, std::move(fixes), true, &joint);
}

namespace {

struct Candidate {
	PlannedSphere s;
	FixPrediction f;
	double half_deg;    // angular half-width of the arc
	int block = -1;     // its part in the survey's SurveyBlocks
};

bool compatible(const Candidate &a, const Candidate &b)
{
	if ((a.s.p_S - b.s.p_S).norm() < kMinSeparation_m)
		return false;
	return std::fabs(a.f.angle_deg - b.f.angle_deg) > a.half_deg + b.half_deg + kShadowMargin_deg;
}

}  // namespace

std::vector<PlannedSphere> plan_recommend(const PlanSetup &setup, int count, const PlanReach &reach)
{
	if (count < 2)
		throw InputError("--count: at least 2 spheres are needed (with the feature point, 3 common points)");
	if (!std::isfinite(setup.ground_z_m))
		throw InputError("the recommendation depends on the ground, which is not known: give it as site: "
				 "ground_z_m in the vehicle file, in a --site file, or with --ground-z-m");
	const PlanSensor &sn = setup.sensor;
	std::vector<Candidate> cand;
	const double a0 = sn.start_deg + reach.fan_margin_deg, a1 = sn.stop_deg - reach.fan_margin_deg;
	for (double d = reach.range_min_m; d <= reach.range_max_m + 1e-9; d += kGridRange_m) {
		for (double a = a0; a <= a1 + 1e-9; a += kGridAngle_deg) {
			const double th = deg2rad(a);
			for (int j = 0; j < kGridS; ++j) {
				const double S = reach.s_min_m + (reach.s_max_m - reach.s_min_m) * j / (kGridS - 1);
				const Eigen::Vector3d p(-d * std::cos(th), setup.side * S, -d * std::sin(th));
				const double h = plan_height_above_ground(setup, p);
				if (h < reach.stand_min_m || h > reach.stand_max_m)
					continue;
				Candidate c;
				c.s.p_S = p;
				c.f = plan_fix(setup, p);
				if (!c.f.locks || c.f.quality != "good" ||
				    c.f.lock_s > reach.lock_fraction * sn.dwell_s)
					continue;
				c.half_deg = rad2deg(std::asin(c.f.r_cut_m / c.f.range_m));
				cand.push_back(c);
			}
		}
	}
	// The planned survey's covariance in parts: one network per candidate
	// here, a small inverse per placement tried below.
	std::unique_ptr<SurveyBlocks> blocks;
	if (setup.survey.raw) {
		std::vector<std::string> ids = setup.veh.roof_ids();
		std::vector<Eigen::Vector3d> xyz(setup.roof_T, setup.roof_T + 6);
		ids.push_back(setup.sc.feature_id);
		xyz.push_back(plan_scanner_to_ts(setup, setup.sc.feature_xyz_m));
		const PlanSurvey &sv = setup.survey;
		blocks = std::make_unique<SurveyBlocks>(plan_stations(setup), ids, xyz, sv.faces, sv.rounds, sv.inst);
		std::vector<Candidate> kept;
		for (auto &c : cand) {
			c.block = blocks->add(plan_scanner_to_ts(setup, c.s.p_S));
			if (c.block >= 0)
				kept.push_back(c);
		}
		cand.swap(kept);
	}
	if ((int)cand.size() < count)
		throw InputError("no placement of " + std::to_string(count) + " spheres: only " +
				 std::to_string(cand.size()) + " reachable positions give a good fix (stands " +
				 std::to_string(reach.stand_min_m) + "–" + std::to_string(reach.stand_max_m) +
				 " m above the ground at vehicle z " + std::to_string(setup.ground_z_m) + " m)");
	// By telegram angle, so that quantile starts spread across the fan.
	std::sort(cand.begin(), cand.end(), [](const Candidate &x, const Candidate &y) {
		return x.f.angle_deg < y.f.angle_deg ||
		       (x.f.angle_deg == y.f.angle_deg && x.f.range_m < y.f.range_m);
	});
	const size_t nc = cand.size();
	auto score = [&](const std::vector<size_t> &idx) {
		if (reach.both_sides && idx.size() >= 2) {
			bool lo = false, hi = false;
			for (size_t i : idx) {
				lo = lo || cand[i].f.angle_deg < 90.0;
				hi = hi || cand[i].f.angle_deg > 90.0;
			}
			if (!lo || !hi)
				return std::numeric_limits<double>::infinity();
		}
		for (size_t i = 0; i < idx.size(); ++i)
			for (size_t j = i + 1; j < idx.size(); ++j)
				if (!compatible(cand[idx[i]], cand[idx[j]]))
					return std::numeric_limits<double>::infinity();
		std::vector<PlannedSphere> sp;
		std::vector<FixPrediction> fx;
		std::vector<int> parts;
		for (size_t i : idx) {
			sp.push_back(cand[i].s);
			fx.push_back(cand[i].f);
			parts.push_back(cand[i].block);
		}
		if (blocks) {
			const Eigen::MatrixXd joint = blocks->joint(parts);
			const PlanPrediction p = predict_with(setup, sp, std::move(fx), false, &joint);
			return p.ok ? p.worst : std::numeric_limits<double>::infinity();
		}
		const PlanPrediction p = predict_with(setup, sp, std::move(fx), false);
		return p.ok ? p.worst : std::numeric_limits<double>::infinity();
	};
	std::vector<size_t> best;
	double best_score = std::numeric_limits<double>::infinity();
	for (int st = 0; st < kStarts; ++st) {
		std::vector<size_t> idx;
		for (int i = 0; i < count; ++i) {
			const double q = (i + 0.5 + (st - kStarts / 2) * 0.5 / kStarts) / count;
			idx.push_back(std::min(nc - 1, (size_t)std::max(0.0, q * (double)nc)));
			// Alternate near and far within the start's stripe.
			if (st % 2 && idx.back() + 1 < nc)
				idx.back() += 1;
		}
		double sc = score(idx);
		for (int pass = 0; pass < kMaxPasses; ++pass) {
			bool improved = false;
			for (int slot = 0; slot < count; ++slot) {
				for (size_t c = 0; c < nc; ++c) {
					if (std::find(idx.begin(), idx.end(), c) != idx.end())
						continue;
					std::vector<size_t> trial = idx;
					trial[(size_t)slot] = c;
					const double t = score(trial);
					if (t < sc * (1 - 1e-9)) {
						sc = t;
						idx = trial;
						improved = true;
					}
				}
			}
			if (!improved)
				break;
		}
		if (sc < best_score) {
			best_score = sc;
			best = idx;
		}
	}
	if (!std::isfinite(best_score))
		throw InputError("no placement of " + std::to_string(count) +
				 " spheres among the reachable positions gives a solvable geometry");
	std::sort(best.begin(), best.end(),
		  [&](size_t x, size_t y) { return cand[x].f.angle_deg < cand[y].f.angle_deg; });
	std::vector<PlannedSphere> out;
	for (size_t i = 0; i < best.size(); ++i) {
		PlannedSphere s = cand[best[i]].s;
		s.id = "R" + std::to_string(i + 1);
		out.push_back(s);
	}
	return out;
}

double plan_cost_min(const PlanProcedure &p)
{
	const double pointings = (double)p.faces * p.rounds * (7 + p.spheres);
	return 3.0 * p.spheres + p.setups * (10.0 + 0.5 * pointings);
}

bool PlanTarget::met_by(const Pose &sigma) const
{
	double ang = 0, tr = 0;
	for (int k = 0; k < 3; ++k) {
		tr = std::max(tr, pose_param(sigma, k));
		ang = std::max(ang, pose_param(sigma, k + 3));
	}
	if (!std::isfinite(ang) || !std::isfinite(tr))
		return false;
	return (!std::isfinite(deg) || ang <= deg) && (!std::isfinite(mm) || tr * 1e3 <= mm);
}

PlanSearch plan_cheapest(const PlanSetup &setup, const PlanReach &reach, const PlanTarget &target, int max_spheres)
{
	const bool given = !setup.survey.stations_V.empty();
	std::vector<PlanProcedure> all;
	for (int n = 2; n <= max_spheres; ++n)
		for (int su = 1; su <= 4; ++su)
			for (int f = 1; f <= 2; ++f)
				for (int r = 1; r <= 3; ++r) {
					if (given && su != (int)setup.survey.stations_V.size())
						continue;
					PlanProcedure p;
					p.spheres = n;
					p.setups = given ? (int)setup.survey.stations_V.size() : su;
					p.faces = f;
					p.rounds = r;
					all.push_back(p);
				}
	if (given && all.empty())
		throw InputError("--setups: the target search needs 1–4 set-ups");
	// Cheapest first; ties: fewer spheres, then fewer set-ups (less to carry).
	std::stable_sort(all.begin(), all.end(), [](const PlanProcedure &a, const PlanProcedure &b) {
		return plan_cost_min(a) < plan_cost_min(b);
	});
	std::map<int, std::vector<PlannedSphere>> placement;
	PlanSearch out;
	double best_worst = std::numeric_limits<double>::infinity();
	for (const PlanProcedure &p : all) {
		if (!placement.count(p.spheres)) {
			try {
				placement[p.spheres] = plan_recommend(setup, p.spheres, reach);
			} catch (const InputError &) {
				placement[p.spheres].clear();
			}
		}
		const auto &sp = placement[p.spheres];
		PlanTried t;
		t.proc = p;
		t.cost_min = plan_cost_min(p);
		if (!sp.empty()) {
			PlanSetup s2 = setup;
			s2.survey.raw = true;
			s2.survey.setups = p.setups;
			s2.survey.faces = p.faces;
			s2.survey.rounds = p.rounds;
			PlanPrediction pr;
			try {
				pr = plan_predict(s2, sp);
			} catch (const InputError &) {
				pr.ok = false;
			}
			t.ok = pr.ok;
			if (pr.ok) {
				t.sigma = pr.sigma;
				t.met = target.met_by(pr.sigma);
				double w = 0;
				for (int k = 0; k < 6; ++k)
					w = std::max(w, k < 3 ? pose_param(pr.sigma, k) * 1e3 / (std::isfinite(target.mm) ? target.mm : 1e9)
							      : pose_param(pr.sigma, k) / (std::isfinite(target.deg) ? target.deg : 1e9));
				if (t.met || w < best_worst) {
					best_worst = std::min(best_worst, w);
					out.proc = p;
					out.spheres = sp;
					out.pred = pr;
				}
			}
		}
		out.tried.push_back(t);
		if (t.met) {
			out.met = true;
			break;
		}
	}
	if (out.spheres.empty())
		throw InputError("no procedure of the search gives a solvable geometry");
	return out;
}

HeadingBias plan_heading_bias(const VehicleConfig &veh, const Eigen::Vector3d roof_T[6], double tilt_deg)
{
	HeadingBias hb;
	hb.tilt_deg = tilt_deg;
	const double h = veh.antenna_height_m;
	const VehicleFrame pf = vehicle_frame_from_roof(roof_T, h, Heading::Platform);
	const VehicleFrame hf = vehicle_frame_from_roof(roof_T, h, Heading::Horizontal);
	hb.roll_deg = rad2deg(pf.angles_rad(0));
	hb.pitch_deg = rad2deg(pf.angles_rad(1));
	hb.measured_deg = wrap180(rad2deg(hf.angles_rad(2) - pf.angles_rad(2)));
	// The roof in the vehicle frame, levelled, then tilted by tilt_deg about
	// a horizontal axis in every direction (10° steps).
	Eigen::Vector3d roof_V[6];
	for (int i = 0; i < 6; ++i)
		roof_V[i] = pf.R_TC.transpose() * (roof_T[i] - pf.O);
	double ss = 0;
	int n = 0;
	for (int d = 0; d < 360; d += 10, ++n) {
		const double phi = deg2rad(d);
		const Eigen::Matrix3d R = R3(phi) * R1(deg2rad(tilt_deg)) * R3(-phi);
		Eigen::Vector3d t[6];
		for (int i = 0; i < 6; ++i)
			t[i] = R * roof_V[i];
		const VehicleFrame a = vehicle_frame_from_roof(t, h, Heading::Platform);
		const VehicleFrame b = vehicle_frame_from_roof(t, h, Heading::Horizontal);
		const double e = wrap180(rad2deg(b.angles_rad(2) - a.angles_rad(2)));
		ss += e * e;
		hb.max_deg = std::max(hb.max_deg, std::fabs(e));
	}
	hb.rms_deg = std::sqrt(ss / n);
	return hb;
}

}  // namespace lmscal
