// SPDX-License-Identifier: BSD-2-Clause
// rigid.cpp — the rigid transform and its conversions (rigid.hpp): Pose,
// homogeneous matrix, roll-pitch-yaw and quaternion.  The formulas for
// roll-pitch-yaw are those of docs/store.md.
#include "rigid.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

#include "frames.hpp"

namespace lmscal {

namespace {

// How far from orthonormal a rotation may be: products of a few dozen
// rotations stay within 1e-13; a matrix farther off is not one.
constexpr double kOrthoTol = 1e-9;

bool is_rotation(const Eigen::Matrix3d &R)
{
	return ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kOrthoTol) &&
	       R.determinant() > 0;
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad)
{
	return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
		Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
		Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
		.toRotationMatrix();
}

// With R = Rz(y)·Ry(p)·Rx(r):
//   R(2,0) = −sin p,  R(0,0) = cos y cos p,  R(1,0) = sin y cos p,
//   R(2,1) = cos p sin r,  R(2,2) = cos p cos r.
// Pitch comes from atan2 rather than asin, which loses half its digits near
// ±90°.  When cos p vanishes, R(1,1) = cos r and R(1,2) = −sin r once yaw is
// set to 0.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d &R)
{
	const double cp = std::hypot(R(0, 0), R(1, 0));
	const double pitch = std::atan2(-R(2, 0), cp);
	// Below this cos p the first-column terms are rounding noise.
	const double kGimbal = 1e-12;
	if (cp < kGimbal)
		return Eigen::Vector3d(std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0);
	return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d &R)
{
	// Eigen's quaternion is Hamilton's (q·v·q* rotates v actively), the one
	// ROS and URDF tools use; its matrix conversion picks the largest
	// diagonal term first, so no branch loses digits.
	Eigen::Quaterniond q(R);
	q.normalize();
	if (q.w() < 0 || (q.w() == 0 && (q.x() < 0 || (q.x() == 0 && (q.y() < 0 || (q.y() == 0 && q.z() < 0))))))
		q.coeffs() = -q.coeffs();
	return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
}

Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d &xyzw)
{
	return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]).normalized().toRotationMatrix();
}

Pose pose_from_angles(const Eigen::Vector3d &t_m, const Eigen::Vector3d &angles_rad)
{
	Pose p;
	p.x_m = t_m(0);
	p.y_m = t_m(1);
	p.z_m = t_m(2);
	p.alpha_deg = wrap360(rad2deg(angles_rad(0)));
	p.beta_deg = wrap360(rad2deg(angles_rad(1)));
	p.gamma_deg = wrap360(rad2deg(angles_rad(2)));
	return p;
}

Rigid3d::Rigid3d(const Eigen::Matrix3d &R, const Eigen::Vector3d &t_m) : R_(R), t_(t_m)
{
	assert(is_rotation(R_));
}

Rigid3d Rigid3d::from_pose(const Pose &p)
{
	return Rigid3d(rotation_from_angles(deg2rad(p.alpha_deg), deg2rad(p.beta_deg), deg2rad(p.gamma_deg)),
		       Eigen::Vector3d(p.x_m, p.y_m, p.z_m));
}

Rigid3d Rigid3d::from_matrix(const Eigen::Matrix4d &T)
{
	if (!(T.row(3) == Eigen::RowVector4d(0, 0, 0, 1)))
		throw std::invalid_argument("rigid transform: last row of the 4x4 matrix is not 0 0 0 1");
	const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
	if (!is_rotation(R))
		throw std::invalid_argument("rigid transform: the 3x3 block is not a rotation");
	return Rigid3d(R, T.topRightCorner<3, 1>());
}

Rigid3d Rigid3d::from_rpy(const Eigen::Vector3d &rpy_rad, const Eigen::Vector3d &t_m)
{
	return Rigid3d(rotation_from_rpy(rpy_rad(0), rpy_rad(1), rpy_rad(2)), t_m);
}

Rigid3d Rigid3d::from_quaternion(const Eigen::Vector4d &xyzw, const Eigen::Vector3d &t_m)
{
	return Rigid3d(rotation_from_quaternion(xyzw), t_m);
}

Pose Rigid3d::pose() const
{
	return pose_from_angles(t_, angles_from_rotation(R_));
}

Eigen::Matrix4d Rigid3d::matrix() const
{
	Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
	T.topLeftCorner<3, 3>() = R_;
	T.topRightCorner<3, 1>() = t_;
	return T;
}

Eigen::Vector3d Rigid3d::rpy() const
{
	return rpy_from_rotation(R_);
}

Eigen::Vector4d Rigid3d::quaternion() const
{
	return quaternion_from_rotation(R_);
}

Rigid3d Rigid3d::inverse() const
{
	const Eigen::Matrix3d Rt = R_.transpose();
	return Rigid3d(Rt, -(Rt * t_));
}

Rigid3d Rigid3d::operator*(const Rigid3d &b_T_c) const
{
	return Rigid3d(R_ * b_T_c.R_, t_ + R_ * b_T_c.t_);
}

}  // namespace lmscal
