// SPDX-License-Identifier: BSD-2-Clause
// solve.cpp — the solve pipeline: inputs -> common points -> vehicle frame ->
// scanner -> TS adjustment -> extrinsics with propagated sigmas -> checks.
// Sigma propagation is linear: the Jacobian of each output with respect to
// the roof coordinates and the scanner -> TS parameters, by central
// differences through the very functions that compute the outputs.
#include "solve.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "adjust.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "match.hpp"
#include "rigid.hpp"
#include "plan.hpp"
#include "stats.hpp"
#include "survey.hpp"

#ifndef LMSCAL_VERSION
#define LMSCAL_VERSION "0.0.0"
#endif

namespace lmscal {

namespace {

typedef Eigen::Matrix<double, 6, 1> Vec6;
typedef Eigen::Matrix<double, 18, 1> Vec18;

constexpr double kRoofStep_m = 1e-6;    // finite-difference step on roof coordinates
constexpr double kParamStep = 1e-7;     // on the scanner -> TS parameters (m, rad)
constexpr double kSigma0Alpha = 0.01;   // σ0 check: two-sided 99 % interval

Vec6 pose_vector(const Eigen::Vector3d &t, const Eigen::Matrix3d &R)
{
	Vec6 v;
	v.head<3>() = t;
	v.tail<3>() = angles_from_rotation(R);
	return v;
}

// Difference of two pose vectors with the angles wrapped to (−π, π].
Vec6 pose_diff(const Vec6 &a, const Vec6 &b)
{
	Vec6 d = a - b;
	for (int k = 3; k < 6; ++k)
		d(k) = deg2rad(wrap180(rad2deg(d(k))));
	return d;
}

VehicleFrame frame_of(const Vec18 &roof, const VehicleConfig &veh)
{
	Eigen::Vector3d r[6];
	for (int i = 0; i < 6; ++i)
		r[i] = roof.segment<3>(3 * i);
	return vehicle_frame_from_roof(r, veh.antenna_height_m, veh.heading);
}

// The extrinsics from the vehicle frame f and the scanner -> TS parameters th.
Vec6 extrinsics_of(const VehicleFrame &f, const Vec6 &th)
{
	const Eigen::Matrix3d R_TS = rotation_from_angles(th(3), th(4), th(5));
	const Eigen::Vector3d t_TS = th.head<3>();
	return pose_vector(f.R_TC.transpose() * (t_TS - f.O), f.R_TC.transpose() * R_TS);
}

Pose to_pose(const Vec6 &v)
{
	return pose_from_angles(v.head<3>(), v.tail<3>());
}

Pose to_sigma(const Eigen::MatrixXd &cov6)
{
	Pose p;
	p.x_m = std::sqrt(cov6(0, 0));
	p.y_m = std::sqrt(cov6(1, 1));
	p.z_m = std::sqrt(cov6(2, 2));
	p.alpha_deg = rad2deg(std::sqrt(cov6(3, 3)));
	p.beta_deg = rad2deg(std::sqrt(cov6(4, 4)));
	p.gamma_deg = rad2deg(std::sqrt(cov6(5, 5)));
	return p;
}

Check range_check(const ScannerConfig &sc, const EmpiricalWindow &w, const Pose &ext)
{
	Check c;
	c.name = "empirical_range";
	if (!w.set) {
		c.message = "no empirical range configured for scanner " + sc.name;
		c.basis = "none";
		return c;
	}
	char buf[200];
	if (w.source == "store history")
		std::snprintf(buf, sizeof buf, "store history: mean of %d accepted versions ± max(%g sigma, minimum)",
			      w.versions, kWindowK);
	else
		std::snprintf(buf, sizeof buf, "vehicle file's window for scanner %s", sc.name.c_str());
	c.basis = buf;
	std::string bad;
	for (int k = 0; k < 6; ++k) {
		const double v = pose_param(ext, k);
		// Angles on the branch of the centre, so 0.5° reads 360.5° beside 360 ± 1.
		const double d = k < 3 ? v - w.centre[k] : wrap180(v - w.centre[k]);
		CheckItem it;
		it.name = kPoseParamNames[k];
		it.unit = k < 3 ? "m" : "deg";
		it.value = w.centre[k] + d;
		it.lo = w.centre[k] - w.half_width[k];
		it.hi = w.centre[k] + w.half_width[k];
		it.ok = std::fabs(d) <= w.half_width[k];
		c.items.push_back(it);
		if (it.ok)
			continue;
		std::snprintf(buf, sizeof buf, "%s%s %.4f outside %.4f ± %.4f", bad.empty() ? "" : "; ",
			      kPoseParamNames[k], it.value, w.centre[k], w.half_width[k]);
		bad += buf;
	}
	const std::string from = " (" + w.source + ")";
	if (bad.empty()) {
		c.message = "all six parameters inside the empirical range of scanner " + sc.name + from;
	} else {
		c.ok = false;
		c.message = "outside the empirical range of scanner " + sc.name + from + ": " + bad;
	}
	return c;
}

// The surveyed roof against the vehicle file's nominal geometry: a wrong
// point id, a prism on the wrong mark or a bent platform shows here before
// it turns into a wrong vehicle frame.
Check roof_check(const VehicleConfig &veh, const Eigen::Vector3d roof_T[6])
{
	Check c;
	c.name = "roof_geometry";
	const RoofMeasured m = roof_measure(roof_T);
	const RoofGeometry &g = veh.roof_geometry;
	const auto ids = veh.roof_ids();
	auto length = [&](const std::string &name, double v, double nominal) {
		CheckItem it;
		it.name = name;
		it.unit = "m";
		it.value = v;
		if (g.set && std::isfinite(nominal)) {
			it.lo = nominal - g.tolerance_m;
			it.hi = nominal + g.tolerance_m;
			it.ok = v >= it.lo && v <= it.hi;
		}
		c.items.push_back(it);
	};
	length("edge " + ids[0] + "-" + ids[1], m.edge_a_m, g.edge_a_m);
	length("edge " + ids[2] + "-" + ids[3], m.edge_b_m, g.edge_b_m);
	length("front " + ids[0] + "-" + ids[2], m.front_width_m, g.front_width_m);
	length("rear " + ids[1] + "-" + ids[3], m.rear_width_m, g.rear_width_m);
	const std::string corner[4] = {ids[0], ids[1], ids[3], ids[2]};
	for (int i = 0; i < 4; ++i) {
		CheckItem it;
		it.name = "angle at " + corner[i];
		it.unit = "deg";
		it.value = m.corner_angle_deg[i];
		if (g.set) {
			it.lo = 90 - g.right_angle_tolerance_deg;
			it.hi = 90 + g.right_angle_tolerance_deg;
			it.ok = it.value >= it.lo && it.value <= it.hi;
		}
		c.items.push_back(it);
	}
	length(ids[4] + " above the corners", m.front_antenna_above_m, g.front_antenna_above_m);
	length(ids[5] + " above the corners", m.rear_antenna_above_m, g.rear_antenna_above_m);
	std::string bad;
	for (const CheckItem &it : c.items)
		if (!it.ok) {
			char buf[160];
			std::snprintf(buf, sizeof buf, "%s%s %.4f outside [%.4f, %.4f] %s", bad.empty() ? "" : "; ",
				      it.name.c_str(), it.value, it.lo, it.hi, it.unit.c_str());
			bad += buf;
		}
	if (!g.set) {
		c.basis = "none (no roof_geometry in the vehicle file)";
		c.message = "roof measured; no nominal roof geometry in " + (veh.path.empty() ? std::string("the vehicle file") : veh.path) +
			    " to check it against";
	} else {
		char buf[160];
		std::snprintf(buf, sizeof buf, "vehicle file roof_geometry: lengths ± %.4f m, corners 90 ± %.2f deg",
			      g.tolerance_m, g.right_angle_tolerance_deg);
		c.basis = buf;
		c.ok = bad.empty();
		c.message = c.ok ? "roof edges, corner angles and antenna heights match the vehicle file"
				 : "roof geometry differs from the vehicle file: " + bad;
	}
	return c;
}


}  // namespace


namespace {

// The survey as one network (docs/method.md §5) makes the TS coordinates
// of the roof and of the common points correlated.  The fit keeps its
// estimate (each point weighted by its own 3×3 block); its sigmas come from
// the linearised estimator θ = θ̂ + G_T·dp_T + G_S·dp_S with G_T = N⁻¹AᵀW
// and G_S = −G_T·m·R, carried with the joint covariance of roof and common
// points and the scanner side's own.
void joint_propagation(const Eigen::MatrixXd *cov_joint, const std::vector<CommonObs> &obs,
		       const AdjustResult &ar, const Eigen::Matrix<double, 6, 18> &Jv,
		       const Eigen::Matrix<double, 6, 18> &Jr, const Eigen::Matrix<double, 6, 6> &Js,
		       Eigen::Matrix<double, 6, 6> *cov_V, Eigen::Matrix<double, 6, 6> *cov_S6,
		       Eigen::Matrix<double, 6, 6> *cov_E, SolveSensitivity *sens)
{
	const Eigen::Index n = (Eigen::Index)obs.size();
	if (cov_joint && (cov_joint->rows() != 18 + 3 * n || cov_joint->cols() != 18 + 3 * n))
		throw std::logic_error("solve: joint TS covariance of the wrong size");
	const Eigen::Matrix3d R = rotation_from_angles(ar.params(3), ar.params(4), ar.params(5));
	const double m = ar.params(6);
	Eigen::Matrix<double, 6, 6> N = Eigen::Matrix<double, 6, 6>::Zero();
	std::vector<Eigen::Matrix<double, 3, 6>> A((size_t)n);
	std::vector<Eigen::Matrix3d> W((size_t)n);
	for (Eigen::Index i = 0; i < n; ++i) {
		const CommonObs &o = obs[(size_t)i];
		A[(size_t)i] = adjust_jacobian(ar.params, o.p_S, 6).leftCols<6>();
		W[(size_t)i] = (o.cov_T + m * m * R * o.cov_S * R.transpose()).inverse();
		N += A[(size_t)i].transpose() * W[(size_t)i] * A[(size_t)i];
	}
	const Eigen::Matrix<double, 6, 6> Ninv = N.inverse();
	Eigen::MatrixXd G_T(6, 3 * n);
	Eigen::Matrix<double, 6, 6> cov_th_S = Eigen::Matrix<double, 6, 6>::Zero();
	for (Eigen::Index i = 0; i < n; ++i) {
		const Eigen::Matrix<double, 6, 3> g = Ninv * A[(size_t)i].transpose() * W[(size_t)i];
		G_T.middleCols<3>(3 * i) = g;
		const Eigen::Matrix<double, 6, 3> gs = -m * g * R;
		cov_th_S += gs * obs[(size_t)i].cov_S * gs.transpose();
	}
	// The fit's own scaling (a posteriori: σ0²) applies to both parts.
	const double scale = ar.cov(0, 0) / Ninv(0, 0);
	if (sens) {
		sens->d_roof = Jr;
		sens->d_points = std::sqrt(scale) * Js * G_T;
		sens->cov_scanner_side = scale * Js * cov_th_S * Js.transpose();
	}
	if (!cov_joint)
		return;   // the sigmas as the independent model gives them (same values)
	const Eigen::MatrixXd S_TT = cov_joint->bottomRightCorner(3 * n, 3 * n);
	*cov_S6 = scale * (G_T * S_TT * G_T.transpose() + cov_th_S);
	*cov_V = Jv * cov_joint->topLeftCorner<18, 18>() * Jv.transpose();
	Eigen::MatrixXd M(6, 18 + 3 * n);
	M.leftCols<18>() = Jr;
	M.rightCols(3 * n) = std::sqrt(scale) * Js * G_T;
	*cov_E = M * *cov_joint * M.transpose() + scale * Js * cov_th_S * Js.transpose();
}

// heading: horizontal takes the antennas' horizontal bearing for the
// heading; with the antennas at different heights above the platform and
// the van out of level that bearing is off the exact heading (method.md
// §6) by an amount the survey shows but no sigma does.
Check heading_bias_check(const VehicleConfig &veh, const Eigen::Vector3d roof_T[6])
{
	const HeadingBias hb = plan_heading_bias(veh, roof_T, 2.0);
	Check c;
	c.name = "heading_bias";
	c.basis = "heading: horizontal against the exact heading at the surveyed roof; vehicle file "
		  "precision.heading_bias_limit_deg";
	c.ok = std::fabs(hb.measured_deg) <= veh.heading_bias_limit_deg;
	char buf[400];
	std::snprintf(buf, sizeof buf,
		      "heading: horizontal is %.3f deg off the exact heading at this roof (roll %.2f, pitch %.2f deg)%s; "
		      "2 deg out of level would make it %.2f deg RMS",
		      hb.measured_deg, hb.roll_deg, hb.pitch_deg,
		      c.ok ? "" : ", above the limit: level the van or use heading: platform", hb.rms_deg);
	c.message = buf;
	CheckItem it;
	it.name = "heading bias";
	it.unit = "deg";
	it.value = hb.measured_deg;
	it.lo = -veh.heading_bias_limit_deg;
	it.hi = veh.heading_bias_limit_deg;
	it.ok = c.ok;
	c.items.push_back(it);
	return c;
}

}  // namespace

std::vector<std::string> van_point_ids(const std::vector<std::string> &roof_ids,
				       const std::vector<std::vector<std::string>> &ids)
{
	std::vector<std::string> all = roof_ids;
	std::set<std::string> seen(all.begin(), all.end());
	for (const auto &one : ids)
		for (const std::string &id : one)
			if (seen.insert(id).second)
				all.push_back(id);
	return all;
}

Eigen::MatrixXd van_covariance(const std::vector<SolveSensitivity> &sens,
			       const std::vector<std::vector<std::string>> &ids,
			       const std::vector<std::string> &all_ids, const Eigen::MatrixXd &sigma)
{
	std::map<std::string, Eigen::Index> at;
	for (size_t i = 0; i < all_ids.size(); ++i)
		at[all_ids[i]] = (Eigen::Index)i;
	const Eigen::Index k = (Eigen::Index)sens.size();
	Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 * k, 3 * (Eigen::Index)all_ids.size());
	Eigen::MatrixXd own = Eigen::MatrixXd::Zero(6 * k, 6 * k);
	for (Eigen::Index s = 0; s < k; ++s) {
		const SolveSensitivity &ss = sens[(size_t)s];
		M.block(6 * s, 0, 6, 18) = ss.d_roof;
		for (size_t j = 0; j < ids[(size_t)s].size(); ++j)
			M.block(6 * s, 3 * at.at(ids[(size_t)s][j]), 6, 3) += ss.d_points.middleCols(3 * (Eigen::Index)j, 3);
		own.block(6 * s, 6 * s, 6, 6) = ss.cov_scanner_side;
	}
	Eigen::MatrixXd c = M * sigma * M.transpose() + own;
	// Angles in degrees, as every sigma lmscal reports.
	for (Eigen::Index s = 0; s < k; ++s)
		for (int q = 3; q < 6; ++q) {
			c.row(6 * s + q) *= 180.0 / kPi;
			c.col(6 * s + q) *= 180.0 / kPi;
		}
	return c;
}

void sigma0_bounds(int redundancy, double *lo, double *hi)
{
	// The quantiles take a root search over the incomplete gamma function,
	// and the plan solves thousands of candidate geometries with the same
	// few redundancies: the small ones are kept once computed.
	struct Bounds {
		bool known;
		double lo, hi;
	};
	thread_local Bounds known[64] = {};
	if (redundancy > 0 && redundancy < 64 && known[redundancy].known) {
		*lo = known[redundancy].lo;
		*hi = known[redundancy].hi;
		return;
	}
	*lo = std::sqrt(chi2_quantile(kSigma0Alpha / 2, redundancy) / redundancy);
	*hi = std::sqrt(chi2_quantile(1 - kSigma0Alpha / 2, redundancy) / redundancy);
	if (redundancy > 0 && redundancy < 64)
		known[redundancy] = {true, *lo, *hi};
}

SolveResult solve_compute(const VehicleConfig &veh, const ScannerConfig &sc,
			  const Eigen::Vector3d roof_T[6], const std::vector<CommonObs> &obs,
			  bool estimate_scale, const EmpiricalWindow *window, const Eigen::MatrixXd *cov_T_joint,
			  SolveSensitivity *sensitivity)
{
	SolveResult r;
	r.scanner = sc.name;
	r.software_version = LMSCAL_VERSION;

	// The extrinsics do not depend on where the TS frame's origin is, but
	// the finite differences below do: on a national grid (N 5 400 000 m) a
	// 1e-6 m step is a few spacings of doubles.  Everything is computed
	// relative to the roof points' centroid and the TS poses shifted back.
	Eigen::Vector3d origin_T = Eigen::Vector3d::Zero();
	for (int i = 0; i < 6; ++i)
		origin_T += roof_T[i] / 6.0;
	Vec18 roof;
	for (int i = 0; i < 6; ++i)
		roof.segment<3>(3 * i) = roof_T[i] - origin_T;
	const VehicleFrame vf = frame_of(roof, veh);
	Vec6 v_pose = pose_vector(vf.O, vf.R_TC);

	AdjustInput in;
	for (const auto &o : obs) {
		in.ids.push_back(o.id);
		in.p_S.push_back(o.p_S);
		in.p_T.push_back(o.p_T - origin_T);
		in.cov_S.push_back(o.cov_S);
		in.cov_T.push_back(o.cov_T);
	}
	in.estimate_scale = estimate_scale;
	in.a_posteriori = veh.a_posteriori;
	in.min_spread_m = veh.min_spread_m;
	const AdjustResult ar = adjust_scanner_to_ts(in);
	const Vec6 th = ar.params.head<6>();
	const Vec6 ext = extrinsics_of(vf, th);

	// Jacobians by central differences.
	Eigen::Matrix<double, 6, 18> Jv, Jr;
	for (int j = 0; j < 18; ++j) {
		Vec18 rp = roof, rm = roof;
		rp(j) += kRoofStep_m;
		rm(j) -= kRoofStep_m;
		VehicleFrame fp = frame_of(rp, veh), fm = frame_of(rm, veh);
		Jv.col(j) = pose_diff(pose_vector(fp.O, fp.R_TC), pose_vector(fm.O, fm.R_TC)) /
			    (2 * kRoofStep_m);
		Jr.col(j) = pose_diff(extrinsics_of(fp, th), extrinsics_of(fm, th)) /
			    (2 * kRoofStep_m);
	}
	Eigen::Matrix<double, 6, 6> Js;
	for (int j = 0; j < 6; ++j) {
		Vec6 tp = th, tm = th;
		tp(j) += kParamStep;
		tm(j) -= kParamStep;
		Js.col(j) = pose_diff(extrinsics_of(vf, tp), extrinsics_of(vf, tm)) /
			    (2 * kParamStep);
	}
	const double s2 = veh.ts_sigma_m * veh.ts_sigma_m;
	Eigen::Matrix<double, 6, 6> cov_S6 = ar.cov.topLeftCorner<6, 6>();
	Eigen::Matrix<double, 6, 6> cov_V = s2 * Jv * Jv.transpose();
	Eigen::Matrix<double, 6, 6> cov_E = s2 * Jr * Jr.transpose() + Js * cov_S6 * Js.transpose();
	if (cov_T_joint || sensitivity)
		joint_propagation(cov_T_joint, obs, ar, Jv, Jr, Js, &cov_V, &cov_S6, &cov_E,
				  sensitivity);

	v_pose.head<3>() += origin_T;
	Vec6 th_T = th;
	th_T.head<3>() += origin_T;
	r.vehicle_to_ts.value = to_pose(v_pose);
	r.vehicle_to_ts.sigma = to_sigma(cov_V);
	r.scanner_to_ts.value = to_pose(th_T);
	r.scanner_to_ts.sigma = to_sigma(cov_S6);
	r.extrinsics.value = to_pose(ext);
	r.extrinsics.sigma = to_sigma(cov_E);
	r.scale = ar.scale;
	r.scale_estimated = estimate_scale;
	r.sigma0 = ar.sigma0;
	r.redundancy = ar.redundancy;

	double ss = 0, wmax = 0;
	size_t imax = 0;
	int kmax = 0;
	for (size_t i = 0; i < obs.size(); ++i) {
		Residual res;
		res.id = obs[i].id;
		res.dx_mm = ar.v_T[i](0) * 1e3;
		res.dy_mm = ar.v_T[i](1) * 1e3;
		res.dz_mm = ar.v_T[i](2) * 1e3;
		res.norm_mm = ar.v_T[i].norm() * 1e3;
		int k;
		res.standardised = ar.w[i].cwiseAbs().maxCoeff(&k);
		if (res.standardised > wmax) {
			wmax = res.standardised;
			imax = i;
			kmax = k;
		}
		ss += ar.v_T[i].squaredNorm();
		r.residuals.push_back(res);
		CommonPoint cp;
		cp.id = obs[i].id;
		for (int a = 0; a < 3; ++a) {
			cp.scanner[a] = obs[i].p_S(a);
			cp.ts[a] = obs[i].p_T(a);
		}
		cp.evidence = obs[i].evidence;
		for (int a = 0; a < 3; ++a)
			cp.evidence.sigma_used_m[a] = std::sqrt(obs[i].cov_S(a, a));
		r.points.push_back(cp);
	}
	r.rms_mm = std::sqrt(ss / (double)obs.size()) * 1e3;
	const auto ids = veh.roof_ids();
	for (int i = 0; i < 6; ++i)
		r.roof_ts[ids[i]] = {roof_T[i](0), roof_T[i](1), roof_T[i](2)};

	const EmpiricalWindow file_window = empirical_window(sc, {});
	r.checks.push_back(range_check(sc, window ? *window : file_window, r.extrinsics.value));
	{
		Check c;
		c.name = "sigma0";
		double lo, hi;
		sigma0_bounds(ar.redundancy, &lo, &hi);
		char buf[240];
		c.ok = ar.sigma0 >= lo && ar.sigma0 <= hi;
		std::snprintf(buf, sizeof buf, "sigma0 %.3f %s the 99%% interval [%.3f, %.3f] for redundancy %d%s",
			      ar.sigma0, c.ok ? "inside" : "outside", lo, hi, ar.redundancy,
			      c.ok ? "" : (ar.sigma0 > hi ? ": residuals larger than the stated precisions"
					  : ": residuals much smaller than the stated precisions"));
		c.message = buf;
		c.basis = "two-sided 99% chi-square interval";
		CheckItem it;
		it.name = "sigma0";
		it.value = ar.sigma0;
		it.lo = lo;
		it.hi = hi;
		it.ok = c.ok;
		c.items.push_back(it);
		r.checks.push_back(c);
		r.settings["sigma0_lower"] = lo;
		r.settings["sigma0_upper"] = hi;
	}
	{
		Check c;
		c.name = "outlier";
		char buf[240];
		static const char axis[3] = {'x', 'y', 'z'};
		c.ok = wmax <= kBaardaCritical;
		if (c.ok)
			std::snprintf(buf, sizeof buf, "largest w statistic %.2f (point %s, %c) <= %.2f", wmax,
				      obs[imax].id.c_str(), axis[kmax], kBaardaCritical);
		else
			std::snprintf(buf, sizeof buf, "point %s is an outlier: w statistic %.2f on %c > %.2f "
				      "(Baarda, alpha0 = 0.001); remeasure it or leave it out", obs[imax].id.c_str(),
				      wmax, axis[kmax], kBaardaCritical);
		c.message = buf;
		c.basis = "Baarda w-test, alpha0 = 0.001";
		CheckItem it;
		it.name = std::string("largest |w| (point ") + obs[imax].id + ")";
		it.value = wmax;
		it.lo = 0;
		it.hi = kBaardaCritical;
		it.ok = c.ok;
		c.items.push_back(it);
		r.checks.push_back(c);
	}
	r.checks.push_back(roof_check(veh, roof_T));
	if (veh.heading == Heading::Horizontal)
		r.checks.push_back(heading_bias_check(veh, roof_T));
	for (const auto &c : r.checks)
		r.flagged = r.flagged || !c.ok;

	r.settings["ts_sigma_m"] = veh.ts_sigma_m;
	r.settings["sphere_sigma_floor_m"] = veh.sphere_sigma_floor_m;
	r.settings["points_sigma_m"] = veh.points_sigma_m;
	r.settings["feature_sigma_m"] = veh.feature_sigma_m;
	r.settings["covariance_a_posteriori"] = veh.a_posteriori ? 1 : 0;
	r.settings["heading_platform"] = veh.heading == Heading::Platform ? 1 : 0;
	r.settings["antenna_height_m"] = veh.antenna_height_m;
	r.settings["sphere_radius_m"] = veh.sphere_radius_m;
	r.settings["baarda_critical"] = kBaardaCritical;
	// The file's window, so that a later solve knows which history belongs to it.
	for (int k = 0; k < 6; ++k)
		if (sc.range[k].set) {
			r.settings[std::string("empirical_range.") + kPoseParamNames[k] + ".centre"] = sc.range[k].centre;
			r.settings[std::string("empirical_range.") + kPoseParamNames[k] + ".tolerance"] = sc.range[k].tolerance;
		}
	if (estimate_scale)
		r.settings["scale_sigma"] = std::sqrt(ar.cov(6, 6));
	return r;
}


}  // namespace lmscal
