// export.hpp — a stored version's extrinsics (scanner -> vehicle) in the
// formats other software reads: YAML, JSON, a 4×4 homogeneous matrix, a URDF
// <joint>, and the arguments of ROS static_transform_publisher.
//
// ROS and URDF use fixed-axis roll-pitch-yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll),
// with active right-handed rotations; METHOD.md's R1/R2/R3 are passive.  Both
// describe the same matrix R of p_vehicle = t + R·p_scanner, so the export
// goes angles -> R (frames.hpp) -> rpy, never by rearranging angle signs.
#pragma once

#include <string>

#include <Eigen/Dense>

#include "result.hpp"

namespace lmscal {

// R of p_target = t + R·p_source for a pose of METHOD.md §3.
Eigen::Matrix3d pose_rotation(const Pose &p);
// [R t; 0 0 0 1], the homogeneous matrix of the same transform.
Eigen::Matrix4d pose_matrix(const Pose &p);
// (roll, pitch, yaw) in radians with R = Rz(yaw)·Ry(pitch)·Rx(roll);
// pitch in [−π/2, π/2].  At pitch = ±π/2 only roll ∓ yaw is defined: yaw is 0.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d &R);
// Rz(yaw)·Ry(pitch)·Rx(roll), active rotations.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);

enum class ExportFormat { Yaml, Json, Matrix, Urdf, Ros };
// "yaml", "json", "matrix", "urdf", "ros"; throws std::invalid_argument.
ExportFormat export_format_parse(const std::string &name);
// The text of r's extrinsics in a format; frames name the parent (vehicle)
// and child (scanner) links/frames.  Ends with a newline.
std::string export_text(const SolveResult &r, ExportFormat f, const std::string &parent_frame,
			const std::string &child_frame);

}  // namespace lmscal
