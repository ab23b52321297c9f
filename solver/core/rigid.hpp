// SPDX-License-Identifier: BSD-2-Clause
// rigid.hpp — a rigid transform target_T_source, p_target = t + R·p_source,
// and every form the project writes it in: the six parameters of a Pose
// (metres and degrees, docs/method.md §3), the 4×4 homogeneous matrix, the
// fixed-axis roll-pitch-yaw of ROS and URDF, and the unit quaternion
// (docs/store.md, export).  Callers hold a Rigid3d and ask it for the form
// they need; no one else turns angles into a matrix for a Pose.
//
// Not here: the elementary rotations and the angles back from a matrix
// (frames.hpp), which the adjustment uses on its radian parameter vector
// with analytic Jacobians; this type is built on them.
//
// ROS and URDF use R = Rz(yaw)·Ry(pitch)·Rx(roll) with active right-handed
// rotations; the method's R1/R2/R3 are passive.  Both describe the same
// matrix R, so conversions go angles -> R -> rpy, never by rearranging
// angle signs.
#pragma once

#include <Eigen/Dense>

#include "result.hpp"

namespace lmscal {

// Rz(yaw)·Ry(pitch)·Rx(roll), active rotations.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);
// (roll, pitch, yaw) in radians with R = Rz(yaw)·Ry(pitch)·Rx(roll);
// pitch in [−π/2, π/2].  At pitch = ±π/2 only roll ∓ yaw is defined: yaw is 0.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d &R);
// The unit quaternion (x, y, z, w) of R: Hamilton convention (Eigen's and
// ROS's), in ROS's order, w >= 0 (q and −q are the same rotation).
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d &R);
// The rotation of (x, y, z, w), normalised first.
Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d &xyzw);

// The Pose of translation t_m and the §3 angles (α, β, γ) in radians as
// angles_from_rotation gives them: degrees, each wrapped into [0, 360).
Pose pose_from_angles(const Eigen::Vector3d &t_m, const Eigen::Vector3d &angles_rad);

// target_T_source.  Invariant: R is a rotation (RᵀR = I and det R = +1 to
// rounding); the constructor asserts it, the from_* functions make it so.
class Rigid3d {
public:
	// The identity.
	Rigid3d() = default;
	Rigid3d(const Eigen::Matrix3d &R, const Eigen::Vector3d &t_m);

	// R = R3(γ)·R2(β)·R1(α) of the pose's angles, t = (x, y, z).
	static Rigid3d from_pose(const Pose &p);
	// [R t; 0 0 0 1]; throws std::invalid_argument when T is not one
	// (last row, RᵀR = I within 1e-9, det R > 0).
	static Rigid3d from_matrix(const Eigen::Matrix4d &T);
	static Rigid3d from_rpy(const Eigen::Vector3d &rpy_rad, const Eigen::Vector3d &t_m);
	static Rigid3d from_quaternion(const Eigen::Vector4d &xyzw, const Eigen::Vector3d &t_m);

	const Eigen::Matrix3d &rotation() const { return R_; }
	const Eigen::Vector3d &translation() const { return t_; }
	// Metres and degrees in [0, 360), angles by docs/method.md §3.
	Pose pose() const;
	Eigen::Matrix4d matrix() const;
	// As rpy_from_rotation and quaternion_from_rotation of rotation().
	Eigen::Vector3d rpy() const;
	Eigen::Vector4d quaternion() const;

	// source_T_target.
	Rigid3d inverse() const;
	// a_T_b * b_T_c = a_T_c.
	Rigid3d operator*(const Rigid3d &b_T_c) const;
	// t + R·p_source.
	Eigen::Vector3d operator*(const Eigen::Vector3d &p_source) const { return t_ + R_ * p_source; }

private:
	Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
	Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

}  // namespace lmscal
