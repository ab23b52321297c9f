// SPDX-License-Identifier: BSD-2-Clause
// export.cpp — the extrinsics in YAML, JSON, matrix, URDF and ROS 2 forms.
// The conversion to roll-pitch-yaw is explained in rigid.hpp and
// docs/store.md.
#include "export.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "frames.hpp"
#include "result_json.hpp"
#include "rigid.hpp"
#include "store.hpp"

namespace lmscal {

ExportFormat export_format_parse(const std::string &name)
{
	if (name == "yaml")
		return ExportFormat::Yaml;
	if (name == "json")
		return ExportFormat::Json;
	if (name == "matrix")
		return ExportFormat::Matrix;
	if (name == "urdf")
		return ExportFormat::Urdf;
	if (name == "ros")
		return ExportFormat::Ros;
	throw std::invalid_argument("--format '" + name + "': not yaml, json, matrix, urdf or ros");
}

namespace {

// The shortest decimal that reads back as the same double, so exports are
// exact yet 2.4884 stays "2.4884".
std::string num(double v)
{
	char b[64];
	for (int digits = 15; digits <= 17; digits++) {
		std::snprintf(b, sizeof b, "%.*g", digits, v);
		if (std::strtod(b, nullptr) == v)
			break;
	}
	return b;
}

std::string num_or_null(double v)
{
	return std::isfinite(v) ? num(v) : std::string("null");
}

// A frame name as part of an XML name ("a/b" -> "a_b").
std::string child_token(const std::string &f)
{
	std::string o = f;
	for (char &c : o)
		if (c == '/')
			c = '_';
	return o;
}

// Frame names go into XML attributes and YAML scalars: keep them plain.
void check_frame_name(const std::string &f)
{
	if (f.empty())
		throw std::invalid_argument("empty frame name");
	for (char c : f)
		if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '/' || c == '.'))
			throw std::invalid_argument("frame name '" + f + "': only letters, digits, _ - / .");
}

std::string yaml_text(const SolveResult &r, const std::string &parent, const std::string &child)
{
	const Pose &v = r.extrinsics.value, &s = r.extrinsics.sigma;
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(v);
	const Eigen::Matrix3d &R = vehicle_T_scanner.rotation();
	const Eigen::Vector3d rpy = vehicle_T_scanner.rpy();
	std::string y;
	y += "# lmscal extrinsics, scanner -> vehicle: p_" + parent + " = t + R * p_" + child + "\n";
	y += "# R = R3(gamma)*R2(beta)*R1(alpha) (docs/method.md section 3) = Rz(yaw)*Ry(pitch)*Rx(roll)\n";
	y += "scanner: " + r.scanner + "\n";
	y += "version: " + std::to_string(r.version) + "\n";
	y += "time: \"" + r.time_utc + "\"\n";
	y += std::string("flagged: ") + (r.flagged ? "true" : "false") + "\n";
	y += "parent_frame: " + parent + "\n";
	y += "child_frame: " + child + "\n";
	y += "translation_m: {x: " + num(v.x_m) + ", y: " + num(v.y_m) + ", z: " + num(v.z_m) + "}\n";
	y += "angles_deg: {alpha: " + num(wrap360(v.alpha_deg)) + ", beta: " + num(wrap360(v.beta_deg)) +
	     ", gamma: " + num(wrap360(v.gamma_deg)) + "}\n";
	y += "sigma: {x_m: " + num_or_null(s.x_m) + ", y_m: " + num_or_null(s.y_m) +
	     ", z_m: " + num_or_null(s.z_m) + ", alpha_deg: " + num_or_null(s.alpha_deg) +
	     ", beta_deg: " + num_or_null(s.beta_deg) + ", gamma_deg: " + num_or_null(s.gamma_deg) + "}\n";
	y += "rpy_rad: {roll: " + num(rpy[0]) + ", pitch: " + num(rpy[1]) + ", yaw: " + num(rpy[2]) + "}\n";
	const Eigen::Vector4d q = vehicle_T_scanner.quaternion();
	y += "quaternion: {x: " + num(q[0]) + ", y: " + num(q[1]) + ", z: " + num(q[2]) + ", w: " + num(q[3]) +
	     "}   # Hamilton, ROS order\n";
	y += "rotation:\n";
	for (int i = 0; i < 3; i++)
		y += "  - [" + num(R(i, 0)) + ", " + num(R(i, 1)) + ", " + num(R(i, 2)) + "]\n";
	return y;
}

std::string json_text(const SolveResult &r, const std::string &parent, const std::string &child)
{
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(r.extrinsics.value);
	const Eigen::Matrix4d T = vehicle_T_scanner.matrix();
	const Eigen::Vector3d rpy = vehicle_T_scanner.rpy();
	nlohmann::json j;
	j["scanner"] = r.scanner;
	j["version"] = r.version;
	j["time"] = r.time_utc;
	j["flagged"] = r.flagged;
	j["parent_frame"] = parent;
	j["child_frame"] = child;
	j["extrinsics"] = pose_json(r.extrinsics);
	nlohmann::json m = nlohmann::json::array();
	for (int i = 0; i < 4; i++)
		m.push_back({T(i, 0), T(i, 1), T(i, 2), T(i, 3)});
	j["matrix"] = m;
	j["rpy"] = {{"roll", rpy[0]}, {"pitch", rpy[1]}, {"yaw", rpy[2]}};
	const Eigen::Vector4d q = vehicle_T_scanner.quaternion();
	j["quaternion"] = {{"x", q[0]}, {"y", q[1]}, {"z", q[2]}, {"w", q[3]}};
	return j.dump(1, '\t') + "\n";
}

std::string matrix_text(const SolveResult &r)
{
	const Eigen::Matrix4d T = Rigid3d::from_pose(r.extrinsics.value).matrix();
	std::string s;
	for (int i = 0; i < 4; i++) {
		for (int k = 0; k < 4; k++)
			s += (k ? " " : "") + num(T(i, k) == 0.0 ? 0.0 : T(i, k));   // no "-0"
		s += "\n";
	}
	return s;
}

std::string urdf_text(const SolveResult &r, const std::string &parent, const std::string &child)
{
	const Pose &v = r.extrinsics.value;
	const Eigen::Vector3d rpy = Rigid3d::from_pose(v).rpy();
	// A complete <robot>: URDF parsers refuse a joint whose links are not
	// declared, and a lone <joint> is not a document.
	return "<?xml version=\"1.0\"?>\n"
	       "<!-- lmscal extrinsics, " + store_version_label(r.version) +
	       (r.flagged ? " (FLAGGED)" : "") + ": the child link's pose in the parent link -->\n"
	       "<robot name=\"lmscal_" + child_token(child) + "\">\n"
	       "  <link name=\"" + parent + "\"/>\n"
	       "  <link name=\"" + child + "\"/>\n"
	       "  <joint name=\"" + child_token(parent) + "_to_" + child_token(child) + "\" type=\"fixed\">\n"
	       "    <parent link=\"" + parent + "\"/>\n"
	       "    <child link=\"" + child + "\"/>\n"
	       "    <origin xyz=\"" + num(v.x_m) + " " + num(v.y_m) + " " + num(v.z_m) + "\" rpy=\"" +
	       num(rpy[0]) + " " + num(rpy[1]) + " " + num(rpy[2]) + "\"/>\n"
	       "  </joint>\n"
	       "</robot>\n";
}

// ROS 2 static_transform_publisher with named arguments and a quaternion:
// the child's pose in the parent frame, i.e. the scanner -> vehicle
// transform.  The positional "x y z yaw pitch roll" form is deprecated and
// its angle order has been misread; the named form cannot be.
std::string ros_text(const SolveResult &r, const std::string &parent, const std::string &child)
{
	const Pose &v = r.extrinsics.value;
	const Eigen::Vector4d q = Rigid3d::from_pose(v).quaternion();
	return "ros2 run tf2_ros static_transform_publisher --x " + num(v.x_m) + " --y " + num(v.y_m) +
	       " --z " + num(v.z_m) + " --qx " + num(q[0]) + " --qy " + num(q[1]) + " --qz " + num(q[2]) +
	       " --qw " + num(q[3]) + " --frame-id " + parent + " --child-frame-id " + child + "\n";
}

}  // namespace

std::string export_text(const SolveResult &r, ExportFormat f, const std::string &parent_frame,
			const std::string &child_frame)
{
	check_frame_name(parent_frame);
	check_frame_name(child_frame);
	if (parent_frame == child_frame)
		throw std::invalid_argument("parent and child frame are both '" + parent_frame + "'");
	switch (f) {
	case ExportFormat::Yaml:
		return yaml_text(r, parent_frame, child_frame);
	case ExportFormat::Json:
		return json_text(r, parent_frame, child_frame);
	case ExportFormat::Matrix:
		return matrix_text(r);
	case ExportFormat::Urdf:
		return urdf_text(r, parent_frame, child_frame);
	case ExportFormat::Ros:
		return ros_text(r, parent_frame, child_frame);
	}
	throw std::invalid_argument("unknown export format");
}

}  // namespace lmscal
