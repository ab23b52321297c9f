// SPDX-License-Identifier: BSD-2-Clause
// vehicle.cpp — the vehicle frame of docs/method.md §6 from the roof points,
// the roof as measured, the vehicle-frame drawing of a result and the
// empirical window of a scanner.
#include "vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "frames.hpp"
#include "repeat.hpp"
#include "rigid.hpp"

namespace lmscal {

const char *const kPoseParamNames[6] = {"x_m", "y_m", "z_m", "alpha_deg", "beta_deg", "gamma_deg"};

std::vector<std::string> VehicleConfig::roof_ids() const
{
	return {edge_a[0], edge_a[1], edge_b[0], edge_b[1], front_antenna, rear_antenna};
}

const ScannerConfig *VehicleConfig::scanner(const std::string &name) const
{
	for (const auto &s : scanners)
		if (s.name == name)
			return &s;
	return nullptr;
}

namespace {

double hdist(const Eigen::Vector3d &p, const Eigen::Vector3d &q)
{
	return std::hypot(q.x() - p.x(), q.y() - p.y());
}

// Slope angle from p to q: rise over horizontal run.
double slope(const Eigen::Vector3d &p, const Eigen::Vector3d &q, const char *what)
{
	double h = hdist(p, q);
	if (h < 1e-3)
		throw InputError(std::string("roof points: ") + what +
				 " has no horizontal length (points coincide in plan)");
	return std::atan((q.z() - p.z()) / h);
}

}  // namespace

namespace {

// The paper's frame (method.md §6, `heading: horizontal`): pitch from the long
// edges, roll from the short ones, heading the antenna line's bearing.  Exact
// for a rectangle of marks; on marks off square the short edges also climb
// with the pitch, which leaks into the roll.
Eigen::Matrix3d roof_frame_slopes(const Eigen::Vector3d roof_T[6], const Eigen::Vector3d &b,
				Eigen::Vector3d *angles_rad)
{
	const Eigen::Vector3d &a0 = roof_T[0], &a1 = roof_T[1], &b0 = roof_T[2], &b1 = roof_T[3];
	const double beta = 0.5 * (slope(a0, a1, "edge a") + slope(b0, b1, "edge b"));
	// Short edges a -> b: rear ends (a1 -> b1) and front ends (a0 -> b0).
	const double s = 0.5 * (slope(a1, b1, "rear short edge") + slope(a0, b0, "front short edge"));
	const double sa = std::sin(s) / std::cos(beta);
	if (std::fabs(sa) > 1)
		throw InputError("roof points: platform roll has no solution (|sin s / cos beta| > 1)");
	const double alpha = -std::asin(sa);
	const double gamma = -std::atan2(b.y(), b.x());
	*angles_rad = Eigen::Vector3d(alpha, beta, gamma);
	return rotation_from_angles(alpha, beta, gamma);
}

// The platform's own frame (method.md §6, `heading: platform`): Z the normal
// of the plane of the four corners (the cross product of its diagonals, which
// no squareness or pitch of the marks biases), X the antenna line projected
// onto that plane, Y = Z × X.
Eigen::Matrix3d roof_frame_platform(const Eigen::Vector3d roof_T[6], const Eigen::Vector3d &b,
				Eigen::Vector3d *angles_rad)
{
	const Eigen::Vector3d &a0 = roof_T[0], &a1 = roof_T[1], &b0 = roof_T[2], &b1 = roof_T[3];
	const Eigen::Vector3d n = (a1 - b0).cross(b1 - a0);
	// Diagonals of 1 m crossing at under 0.06° (or a plane seen edge on) give
	// no normal to trust.
	if (n.norm() < 1e-3 * (a1 - b0).norm() * (b1 - a0).norm())
		throw InputError("roof points: the platform corners do not span a plane (diagonals parallel); "
				 "check the roof point roles");
	const Eigen::Vector3d z = n.normalized();
	if (z.z() <= 0)
		throw InputError("roof points: the platform's normal points down; edge_b must be on the +Y "
				 "side of edge_a, edges front -> rear (check the roof point roles)");
	const Eigen::Vector3d bx = b - b.dot(z) * z;
	if (bx.norm() < 1e-3)
		throw InputError("roof points: the antenna line stands normal to the platform (no heading); "
				 "check the roof point roles");
	Eigen::Matrix3d R;
	R.col(0) = bx.normalized();
	R.col(2) = z;
	R.col(1) = z.cross(R.col(0));
	*angles_rad = angles_from_rotation(R);
	return R;
}

}  // namespace

VehicleFrame vehicle_frame_from_roof(const Eigen::Vector3d roof_T[6], double antenna_height_m,
				     Heading heading)
{
	const Eigen::Vector3d &a0 = roof_T[0], &a1 = roof_T[1], &b0 = roof_T[2], &b1 = roof_T[3];
	const Eigen::Vector3d &front = roof_T[4], &rear = roof_T[5];
	const Eigen::Vector3d b = rear - front;
	if (std::hypot(b.x(), b.y()) < 1e-3)
		throw InputError("roof points: front and rear antenna coincide in plan");
	Eigen::Vector3d angles;
	VehicleFrame f;
	// b, the antenna line front -> rear, in both.
	f.R_TC = heading == Heading::Platform ? roof_frame_platform(roof_T, b, &angles)
					      : roof_frame_slopes(roof_T, b, &angles);
	// The roles must describe the van as §6 assumes, or the frame is silently
	// mirrored or reversed: edges front -> rear along the antenna line, b on +Y.
	const Eigen::Vector3d xv = f.R_TC.col(0), yv = f.R_TC.col(1);
	if ((a1 - a0).dot(xv) <= 0 || (b1 - b0).dot(xv) <= 0)
		throw InputError("roof points: edge_a/edge_b do not run front -> rear along the antenna line "
				 "(front_antenna -> rear_antenna); check the roof point roles");
	if ((b0 - a0).dot(yv) <= 0 || (b1 - a1).dot(yv) <= 0)
		throw InputError("roof points: edge_b is not on the +Y side of edge_a; swap edge_a and edge_b "
				 "(and check front/rear)");
	f.O = front - antenna_height_m * f.R_TC.col(2);
	f.angles_rad = angles;
	return f;
}

}  // namespace lmscal

namespace lmscal {

RoofMeasured roof_measure(const Eigen::Vector3d roof_T[6])
{
	RoofMeasured m;
	const Eigen::Vector3d &a0 = roof_T[0], &a1 = roof_T[1], &b0 = roof_T[2], &b1 = roof_T[3];
	m.edge_a_m = (a1 - a0).norm();
	m.edge_b_m = (b1 - b0).norm();
	m.front_width_m = (b0 - a0).norm();
	m.rear_width_m = (b1 - a1).norm();
	// The quadrilateral a0 -> a1 -> b1 -> b0: the angle at each corner
	// between its two sides.
	const Eigen::Vector3d *q[4] = {&a0, &a1, &b1, &b0};
	for (int i = 0; i < 4; ++i) {
		const Eigen::Vector3d u = *q[(i + 1) % 4] - *q[i], w = *q[(i + 3) % 4] - *q[i];
		m.corner_angle_deg[i] = rad2deg(std::atan2(u.cross(w).norm(), u.dot(w)));
	}
	Eigen::Vector3d c = (a0 + a1 + b0 + b1) / 4;
	Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
	for (int i = 0; i < 4; ++i)
		M += (*q[i] - c) * (*q[i] - c).transpose();
	Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
	Eigen::Vector3d n = es.eigenvectors().col(0);   // smallest eigenvalue: the plane's normal
	if (n.z() < 0)
		n = -n;
	m.front_antenna_above_m = n.dot(roof_T[4] - c);
	m.rear_antenna_above_m = n.dot(roof_T[5] - c);
	return m;
}

VehicleScene vehicle_scene(const SolveResult &r)
{
	VehicleScene s;
	// The inverse of vehicle -> TS.
	const Rigid3d vehicle_T_ts = Rigid3d::from_pose(r.vehicle_to_ts.value).inverse();
	auto to_vehicle = [&](const Eigen::Vector3d &p_ts) { return vehicle_T_ts * p_ts; };
	for (const auto &kv : r.roof_ts)
		if (kv.second.size() == 3)
			s.roof.push_back({kv.first, to_vehicle(Eigen::Vector3d(kv.second[0], kv.second[1], kv.second[2]))});
	for (const CommonPoint &c : r.points) {
		s.common.push_back({c.id, to_vehicle(Eigen::Vector3d(c.ts[0], c.ts[1], c.ts[2]))});
		Eigen::Vector3d d_ts = Eigen::Vector3d::Zero();
		for (const Residual &e : r.residuals)
			if (e.id == c.id)
				d_ts = Eigen::Vector3d(e.dx_mm, e.dy_mm, e.dz_mm) / 1000.0;
		s.residual_m.push_back(vehicle_T_ts.rotation() * d_ts);
	}
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(r.extrinsics.value);
	s.scanner_origin = vehicle_T_scanner.translation();
	s.scanner_axes = vehicle_T_scanner.rotation();
	auto it = r.settings.find("sphere_radius_m");
	if (it != r.settings.end() && std::isfinite(it->second) && it->second > 0)
		s.sphere_radius_m = it->second;
	return s;
}

// 3 mm and 0.03°: below that the history's scatter is not the method's
// repeatability but a re-solve of the same data or rounding.
const double kWindowMinHalfWidth[6] = {0.003, 0.003, 0.003, 0.03, 0.03, 0.03};

EmpiricalWindow empirical_window(const ScannerConfig &sc, const std::vector<Pose> &history)
{
	EmpiricalWindow w;
	if ((int)history.size() >= kWindowMinVersions) {
		std::vector<RepeatRun> runs;
		const size_t first = history.size() > (size_t)kWindowMaxVersions ? history.size() - kWindowMaxVersions : 0;
		for (size_t i = first; i < history.size(); ++i)
			runs.push_back({"", history[i]});
		const RepeatSummary s = repeat_compute(runs);
		const double mean[6] = {s.mean.x_m, s.mean.y_m, s.mean.z_m, s.mean.alpha_deg, s.mean.beta_deg,
					s.mean.gamma_deg};
		w.set = true;
		w.source = "store history";
		w.versions = (int)runs.size();
		for (int k = 0; k < 6; ++k) {
			// repeat_compute gives translations' spread in mm.
			w.spread[k] = k < 3 ? s.std_dev[k] / 1000 : s.std_dev[k];
			w.centre[k] = mean[k];
			w.half_width[k] = std::max(kWindowK * w.spread[k], kWindowMinHalfWidth[k]);
		}
		return w;
	}
	bool all = true;
	for (int k = 0; k < 6; ++k)
		all = all && sc.range[k].set;
	if (!all)
		return w;
	w.set = true;
	w.source = "vehicle file";
	for (int k = 0; k < 6; ++k) {
		w.centre[k] = sc.range[k].centre;
		w.half_width[k] = sc.range[k].tolerance;
	}
	return w;
}

}  // namespace lmscal
