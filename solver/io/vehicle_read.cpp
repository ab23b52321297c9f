// SPDX-License-Identifier: BSD-2-Clause
// vehicle_read.cpp — reading vehicle.yaml into a VehicleConfig.
#include "vehicle_read.hpp"

#include <cmath>

#include "error.hpp"
#include "frames.hpp"
#include "survey_read.hpp"
#include "yaml_util.hpp"

namespace lmscal {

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

namespace {

// The total station's data-sheet precision (docs/method.md §5): the
// weights of raw readings.  σ_Hz and σ_D are needed; σ_V is σ_Hz unless
// given, the ppm part and the target centring 0 unless given.
void read_instrument(const std::string &path, const YamlNode &v, VehicleConfig *c)
{
	yaml_check_keys(path, v, "instrument",
			{"sigma_hz_arcsec", "sigma_v_arcsec", "sigma_d_mm", "sigma_d_ppm", "centring_mm"});
	InstrumentModel &m = c->instrument;
	m.from_instrument = true;
	const double arcsec = kPi / (180.0 * 3600.0);
	const YamlNode *p = yaml_get(v, "sigma_hz_arcsec");
	if (!p)
		input_fail(path, v.line, "instrument.sigma_hz_arcsec", "missing (the direction's sigma)");
	m.sigma_hz_rad = positive(path, *p, "instrument.sigma_hz_arcsec") * arcsec;
	m.sigma_v_rad = m.sigma_hz_rad;
	if ((p = yaml_get(v, "sigma_v_arcsec")))
		m.sigma_v_rad = positive(path, *p, "instrument.sigma_v_arcsec") * arcsec;
	if (!(p = yaml_get(v, "sigma_d_mm")))
		input_fail(path, v.line, "instrument.sigma_d_mm", "missing (the distance's sigma, a in a + b·D)");
	m.sigma_d_m = positive(path, *p, "instrument.sigma_d_mm") * 1e-3;
	auto non_negative = [&](const char *key) {
		const YamlNode *q = yaml_get(v, key);
		if (!q)
			return 0.0;
		const std::string field = std::string("instrument.") + key;
		const double x = yaml_number(path, *q, field);
		if (!(x >= 0) || x > 1e3)
			input_fail(path, q->line, field, "must be between 0 and 1000");
		return x;
	};
	m.sigma_d_ppm = non_negative("sigma_d_ppm");
	m.centring_m = non_negative("centring_mm") * 1e-3;
}

// The site's keys (the vehicle file's `site:` block, or a site file's top
// level; prefix "site." or "" in messages).  Stands: a centre lower than
// 0.05 m would put the sphere on the ground, higher than 10 m is no stand.
SiteConfig read_site(const std::string &path, const YamlNode &v, const std::string &prefix)
{
	yaml_check_keys(path, v, prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1),
			{"ground_z_m", "stand_height_m"});
	SiteConfig s;
	s.file = path;
	s.line = v.line;
	const YamlNode *p;
	if ((p = yaml_get(v, "ground_z_m"))) {
		s.ground_z_m = yaml_number(path, *p, prefix + "ground_z_m");
		if (!std::isfinite(s.ground_z_m) || std::fabs(s.ground_z_m) > 100)
			input_fail(path, p->line, prefix + "ground_z_m", "implausible (|z| > 100 m)");
		s.ground_set = true;
	}
	if ((p = yaml_get(v, "stand_height_m"))) {
		const auto lh = number_list(path, *p, prefix + "stand_height_m", 2);
		if (!(lh[0] >= 0.05) || !(lh[1] <= 10) || !(lh[0] < lh[1]))
			input_fail(path, p->line, prefix + "stand_height_m",
				   "expected [lo, hi] with 0.05 <= lo < hi <= 10 (m above the ground)");
		s.stand_lo_m = lh[0];
		s.stand_hi_m = lh[1];
	}
	return s;
}

}  // namespace

SiteConfig site_load(const std::string &path)
{
	return site_parse(path, read_text_file(path));
}

SiteConfig site_parse(const std::string &path, const std::string &text)
{
	const YamlNode root = yaml_load_text(path, text);
	if (root.kind != YamlNode::Mapping)
		input_fail(path, root.line, "", "expected the keys ground_z_m and stand_height_m");
	return read_site(path, root, "");
}

VehicleConfig vehicle_parse(const std::string &path, const std::string &text)
{
	YamlNode root = yaml_load_text(path, text);
	VehicleConfig c;
	c.path = path;
	yaml_check_keys(path, root, "", {"edge_a", "edge_b", "front_antenna", "rear_antenna",
					 "antenna_height_m", "heading", "sphere", "precision",
					 "instrument", "roof_geometry", "site", "scanners"});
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
				 "feature_sigma_m", "covariance", "min_spread_m", "match_tolerance_m",
				 "heading_bias_limit_deg"});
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
		if ((p = yaml_get(*v, "heading_bias_limit_deg")))
			c.heading_bias_limit_deg = positive(path, *p, "precision.heading_bias_limit_deg");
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
	if ((v = yaml_get(root, "instrument")))
		read_instrument(path, *v, &c);
	c.instrument.ts_sigma_m = c.ts_sigma_m;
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
	if ((v = yaml_get(root, "site"))) {
		if (v->kind != YamlNode::Mapping)
			input_fail(path, v->line, "site", "expected the keys ground_z_m and stand_height_m");
		c.site = read_site(path, *v, "site.");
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

}  // namespace lmscal
