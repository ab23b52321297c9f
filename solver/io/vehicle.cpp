// SPDX-License-Identifier: BSD-2-Clause
// vehicle.cpp — reading vehicle.yaml into a VehicleConfig, and the vehicle
// frame of docs/method.md §6 from the roof points.
#include "vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "frames.hpp"
#include "repeat.hpp"
#include "survey.hpp"
#include "yaml_util.hpp"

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

double positive(const std::string &file, const YamlNode &n, const std::string &field)
{
	double v = yaml_number(file, n, field);
	if (!(v > 0))
		input_fail(file, n.line, field, "must be > 0");
	return v;
}

std::vector<double> number_list(const std::string &file, const YamlNode &n,
				const std::string &field, size_t count)
{
	if (n.kind != YamlNode::Sequence || n.items.size() != count)
		input_fail(file, n.line, field, "expected a list of " + std::to_string(count) + " numbers");
	std::vector<double> out;
	for (size_t i = 0; i < count; ++i)
		out.push_back(yaml_number(file, n.items[i], field + "[" + std::to_string(i) + "]"));
	return out;
}

void read_edge(const std::string &file, const YamlNode &n, const std::string &field,
	       std::string out[2])
{
	if (n.kind != YamlNode::Sequence || n.items.size() != 2)
		input_fail(file, n.line, field, "expected [FRONT_ID, REAR_ID]");
	out[0] = yaml_string(file, n.items[0], field + "[0]");
	out[1] = yaml_string(file, n.items[1], field + "[1]");
}

ScannerConfig read_scanner(const std::string &file, const YamlNode &n, const std::string &field)
{
	yaml_check_keys(file, n, field, {"name", "feature_id", "feature_xyz_m", "empirical_range"});
	ScannerConfig s;
	s.line = n.line;
	const YamlNode *v = yaml_get(n, "name");
	if (!v)
		input_fail(file, n.line, field + ".name", "missing");
	s.name = yaml_string(file, *v, field + ".name");
	// [a-z0-9_-]+, the daemon's scanner names (docs/design.md contract).
	const bool name_ok = !s.name.empty() &&
		std::all_of(s.name.begin(), s.name.end(), [](char c) {
			return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
		});
	if (!name_ok)
		input_fail(file, v->line, field + ".name", "'" + s.name + "' is not [a-z0-9_-]+");
	v = yaml_get(n, "feature_id");
	if (!v)
		input_fail(file, n.line, field + ".feature_id", "missing");
	s.feature_id = yaml_string(file, *v, field + ".feature_id");
	if ((v = yaml_get(n, "feature_xyz_m"))) {
		auto xyz = number_list(file, *v, field + ".feature_xyz_m", 3);
		s.feature_xyz_m = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
	}
	if ((v = yaml_get(n, "empirical_range"))) {
		std::string f = field + ".empirical_range";
		std::vector<std::string> keys(kPoseParamNames, kPoseParamNames + 6);
		yaml_check_keys(file, *v, f, keys);
		for (int i = 0; i < 6; ++i) {
			const YamlNode *p = yaml_get(*v, kPoseParamNames[i]);
			if (!p)
				input_fail(file, v->line, f + "." + kPoseParamNames[i], "missing");
			auto ct = number_list(file, *p, f + "." + kPoseParamNames[i], 2);
			if (!(ct[1] > 0))
				input_fail(file, p->line, f + "." + kPoseParamNames[i],
					   "tolerance must be > 0");
			s.range[i].centre = ct[0];
			s.range[i].tolerance = ct[1];
			s.range[i].set = true;
		}
	}
	return s;
}

}  // namespace

VehicleConfig vehicle_load(const std::string &path)
{
	return vehicle_parse(path, read_text_file(path));
}

VehicleConfig vehicle_parse(const std::string &path, const std::string &text)
{
	YamlNode root = yaml_load_text(path, text);
	VehicleConfig c;
	c.path = path;
	yaml_check_keys(path, root, "", {"edge_a", "edge_b", "front_antenna", "rear_antenna",
					 "antenna_height_m", "heading", "sphere", "precision",
					 "roof_geometry", "scanners"});
	const YamlNode *v;
	if ((v = yaml_get(root, "edge_a")))
		read_edge(path, *v, "edge_a", c.edge_a);
	if ((v = yaml_get(root, "edge_b")))
		read_edge(path, *v, "edge_b", c.edge_b);
	if ((v = yaml_get(root, "front_antenna")))
		c.front_antenna = yaml_string(path, *v, "front_antenna");
	if ((v = yaml_get(root, "rear_antenna")))
		c.rear_antenna = yaml_string(path, *v, "rear_antenna");
	if ((v = yaml_get(root, "antenna_height_m"))) {
		c.antenna_height_m = yaml_number(path, *v, "antenna_height_m");
		if (std::fabs(c.antenna_height_m) > 10)
			input_fail(path, v->line, "antenna_height_m", "implausible (|h| > 10 m)");
	}
	if ((v = yaml_get(root, "heading"))) {
		std::string h = yaml_string(path, *v, "heading");
		if (h == "platform")
			c.heading = Heading::Platform;
		else if (h == "horizontal")
			c.heading = Heading::Horizontal;
		else
			input_fail(path, v->line, "heading", "'" + h + "' is not platform or horizontal");
	}
	if ((v = yaml_get(root, "sphere"))) {
		yaml_check_keys(path, *v, "sphere", {"radius_m"});
		if (const YamlNode *r = yaml_get(*v, "radius_m"))
			c.sphere_radius_m = positive(path, *r, "sphere.radius_m");
	}
	if ((v = yaml_get(root, "precision"))) {
		yaml_check_keys(path, *v, "precision",
				{"ts_sigma_m", "sphere_sigma_floor_m", "points_sigma_m",
				 "feature_sigma_m", "covariance", "min_spread_m", "match_tolerance_m"});
		const YamlNode *p;
		if ((p = yaml_get(*v, "ts_sigma_m")))
			c.ts_sigma_m = positive(path, *p, "precision.ts_sigma_m");
		if ((p = yaml_get(*v, "sphere_sigma_floor_m")))
			c.sphere_sigma_floor_m = positive(path, *p, "precision.sphere_sigma_floor_m");
		if ((p = yaml_get(*v, "points_sigma_m")))
			c.points_sigma_m = positive(path, *p, "precision.points_sigma_m");
		if ((p = yaml_get(*v, "feature_sigma_m")))
			c.feature_sigma_m = positive(path, *p, "precision.feature_sigma_m");
		if ((p = yaml_get(*v, "min_spread_m")))
			c.min_spread_m = positive(path, *p, "precision.min_spread_m");
		if ((p = yaml_get(*v, "match_tolerance_m")))
			c.match_tolerance_m = positive(path, *p, "precision.match_tolerance_m");
		if ((p = yaml_get(*v, "covariance"))) {
			std::string s = yaml_string(path, *p, "precision.covariance");
			if (s == "a_priori")
				c.a_posteriori = false;
			else if (s == "a_posteriori")
				c.a_posteriori = true;
			else
				input_fail(path, p->line, "precision.covariance",
					   "'" + s + "' is not a_priori or a_posteriori");
		}
	}
	if ((v = yaml_get(root, "roof_geometry"))) {
		yaml_check_keys(path, *v, "roof_geometry",
				{"edge_a_m", "edge_b_m", "front_width_m", "rear_width_m",
				 "antenna_above_corners_m", "tolerance_m", "right_angle_tolerance_deg"});
		RoofGeometry &g = c.roof_geometry;
		g.set = true;
		g.line = v->line;
		const YamlNode *p;
		if ((p = yaml_get(*v, "edge_a_m")))
			g.edge_a_m = positive(path, *p, "roof_geometry.edge_a_m");
		if ((p = yaml_get(*v, "edge_b_m")))
			g.edge_b_m = positive(path, *p, "roof_geometry.edge_b_m");
		if ((p = yaml_get(*v, "front_width_m")))
			g.front_width_m = positive(path, *p, "roof_geometry.front_width_m");
		if ((p = yaml_get(*v, "rear_width_m")))
			g.rear_width_m = positive(path, *p, "roof_geometry.rear_width_m");
		if ((p = yaml_get(*v, "antenna_above_corners_m"))) {
			auto fr = number_list(path, *p, "roof_geometry.antenna_above_corners_m", 2);
			g.front_antenna_above_m = fr[0];
			g.rear_antenna_above_m = fr[1];
		}
		if ((p = yaml_get(*v, "tolerance_m")))
			g.tolerance_m = positive(path, *p, "roof_geometry.tolerance_m");
		if ((p = yaml_get(*v, "right_angle_tolerance_deg")))
			g.right_angle_tolerance_deg = positive(path, *p, "roof_geometry.right_angle_tolerance_deg");
	}
	v = yaml_get(root, "scanners");
	if (!v)
		input_fail(path, root.line, "scanners", "missing");
	if (v->kind != YamlNode::Sequence || v->items.empty())
		input_fail(path, v->line, "scanners", "expected a non-empty list");
	for (size_t i = 0; i < v->items.size(); ++i) {
		ScannerConfig s = read_scanner(path, v->items[i], "scanners[" + std::to_string(i) + "]");
		for (const auto &o : c.scanners) {
			if (o.name == s.name)
				input_fail(path, s.line, "scanners[" + std::to_string(i) + "].name",
					   "duplicate scanner '" + s.name + "' (first at line " +
					   std::to_string(o.line) + ")");
		}
		c.scanners.push_back(s);
	}
	// Roof ids must be six distinct points, and no feature point may be one of them.
	auto ids = c.roof_ids();
	for (size_t i = 0; i < ids.size(); ++i)
		for (size_t j = i + 1; j < ids.size(); ++j)
			if (ids[i] == ids[j])
				input_fail(path, root.line, "edge_a/edge_b/front_antenna/rear_antenna",
					   "roof point '" + ids[i] + "' has two roles");
	for (const auto &s : c.scanners)
		for (const auto &id : ids)
			if (s.feature_id == id)
				input_fail(path, s.line, "feature_id",
					   "'" + id + "' is also a roof point");
	return c;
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

VehicleFrame vehicle_frame_from_roof(const Eigen::Vector3d roof_T[6], double antenna_height_m,
				     Heading heading)
{
	const Eigen::Vector3d &a0 = roof_T[0], &a1 = roof_T[1], &b0 = roof_T[2], &b1 = roof_T[3];
	const Eigen::Vector3d &front = roof_T[4], &rear = roof_T[5];
	const double beta = 0.5 * (slope(a0, a1, "edge a") + slope(b0, b1, "edge b"));
	// Short edges a -> b: rear ends (a1 -> b1) and front ends (a0 -> b0).
	const double s = 0.5 * (slope(a1, b1, "rear short edge") + slope(a0, b0, "front short edge"));
	const double sa = std::sin(s) / std::cos(beta);
	if (std::fabs(sa) > 1)
		throw InputError("roof points: platform roll has no solution (|sin s / cos beta| > 1)");
	const double alpha = -std::asin(sa);
	const Eigen::Vector3d b = rear - front;
	if (std::hypot(b.x(), b.y()) < 1e-3)
		throw InputError("roof points: front and rear antenna coincide in plan");
	const double gamma_h = -std::atan2(b.y(), b.x());
	double gamma = gamma_h;
	if (heading == Heading::Platform) {
		const Eigen::Vector3d y0(std::sin(beta) * std::sin(alpha), std::cos(alpha),
					 -std::cos(beta) * std::sin(alpha));
		const double A = b.x() * y0.x() + b.y() * y0.y();
		const double B = b.x() * y0.y() - b.y() * y0.x();
		const double C = b.z() * y0.z();
		const double rho = std::hypot(A, B);
		const double q = -C / rho;
		if (!(rho > 0) || std::fabs(q) > 1)
			throw InputError("roof points: antenna line cannot lie in the platform's x-z plane "
					 "(no heading root); check the roof point roles");
		const double phi = std::atan2(B, A), d = std::acos(q);
		const double g1 = phi + d, g2 = phi - d;
		const double e1 = std::fabs(wrap180(rad2deg(g1 - gamma_h)));
		const double e2 = std::fabs(wrap180(rad2deg(g2 - gamma_h)));
		gamma = e1 <= e2 ? g1 : g2;
		gamma = gamma_h + deg2rad(wrap180(rad2deg(gamma - gamma_h)));
	}
	VehicleFrame f;
	f.R_TC = rotation_from_angles(alpha, beta, gamma);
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
	f.angles_rad = Eigen::Vector3d(alpha, beta, gamma);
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

namespace {

Eigen::Matrix3d rotation_of(const Pose &p)
{
	return rotation_from_angles(deg2rad(p.alpha_deg), deg2rad(p.beta_deg), deg2rad(p.gamma_deg));
}

}  // namespace

VehicleScene vehicle_scene(const SolveResult &r)
{
	VehicleScene s;
	const Eigen::Matrix3d R_vt = rotation_of(r.vehicle_to_ts.value);
	const Eigen::Vector3d t_vt(r.vehicle_to_ts.value.x_m, r.vehicle_to_ts.value.y_m, r.vehicle_to_ts.value.z_m);
	// p_vehicle = R_vtᵀ·(p_ts − t_vt), the inverse of vehicle -> TS.
	auto to_vehicle = [&](const Eigen::Vector3d &p_ts) { return Eigen::Vector3d(R_vt.transpose() * (p_ts - t_vt)); };
	for (const auto &kv : r.roof_ts)
		if (kv.second.size() == 3)
			s.roof.push_back({kv.first, to_vehicle(Eigen::Vector3d(kv.second[0], kv.second[1], kv.second[2]))});
	for (const CommonPoint &c : r.points) {
		s.common.push_back({c.id, to_vehicle(Eigen::Vector3d(c.ts[0], c.ts[1], c.ts[2]))});
		Eigen::Vector3d d_ts = Eigen::Vector3d::Zero();
		for (const Residual &e : r.residuals)
			if (e.id == c.id)
				d_ts = Eigen::Vector3d(e.dx_mm, e.dy_mm, e.dz_mm) / 1000.0;
		s.residual_m.push_back(R_vt.transpose() * d_ts);
	}
	s.scanner_origin = Eigen::Vector3d(r.extrinsics.value.x_m, r.extrinsics.value.y_m, r.extrinsics.value.z_m);
	s.scanner_axes = rotation_of(r.extrinsics.value);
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
