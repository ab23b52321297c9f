// SPDX-License-Identifier: BSD-2-Clause
// export.hpp — a stored version's extrinsics (scanner -> vehicle) in the
// formats other software reads: YAML, JSON, a 4×4 homogeneous matrix, a URDF
// <robot> with the two links and their fixed joint, and a ROS 2
// static_transform_publisher command line (named arguments, quaternion).
//
// ROS and URDF use fixed-axis roll-pitch-yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll),
// with active right-handed rotations; docs/method.md's R1/R2/R3 are passive.  Both
// describe the same matrix R of p_vehicle = t + R·p_scanner, so the export
// goes angles -> R (frames.hpp) -> rpy, never by rearranging angle signs.
#pragma once

#include <string>

#include <Eigen/Dense>

#include "result.hpp"

namespace lmscal {

// R of p_target = t + R·p_source for a pose of docs/method.md §3.
Eigen::Matrix3d pose_rotation(const Pose &p);
// [R t; 0 0 0 1], the homogeneous matrix of the same transform.
Eigen::Matrix4d pose_matrix(const Pose &p);
// (roll, pitch, yaw) in radians with R = Rz(yaw)·Ry(pitch)·Rx(roll);
// pitch in [−π/2, π/2].  At pitch = ±π/2 only roll ∓ yaw is defined: yaw is 0.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d &R);
// The unit quaternion (x, y, z, w) of R: Hamilton convention (Eigen's and
// ROS's), in ROS's order, w >= 0 (q and −q are the same rotation).
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d &R);
Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d &xyzw);
// Rz(yaw)·Ry(pitch)·Rx(roll), active rotations.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);

enum class ExportFormat { Yaml, Json, Matrix, Urdf, Ros };
// "yaml", "json", "matrix", "urdf", "ros"; throws std::invalid_argument.
ExportFormat export_format_parse(const std::string &name);
// The text of r's extrinsics in a format; frames name the parent (vehicle)
// and child (scanner) links/frames; throws std::invalid_argument on a name
// outside [A-Za-z0-9_./-] or when both are the same.  Ends with a newline.
std::string export_text(const SolveResult &r, ExportFormat f, const std::string &parent_frame,
			const std::string &child_frame);

}  // namespace lmscal
