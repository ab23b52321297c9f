// SPDX-License-Identifier: BSD-2-Clause
// frames.cpp — the rotation convention of docs/method.md §3: elementary rotations,
// their product R3(γ)·R2(β)·R1(α), the angles back from a matrix, and angle
// wrapping.  Nothing here knows about scanners or vehicles.
#include "frames.hpp"

#include <cmath>

namespace lmscal {

// R1(α) = [[1,0,0],[0,cos α, sin α],[0,−sin α, cos α]]: a passive rotation
// about X, i.e. AngleAxis(−α, X).
Eigen::Matrix3d R1(double alpha_rad)
{
	const double c = std::cos(alpha_rad), s = std::sin(alpha_rad);
	Eigen::Matrix3d R;
	R << 1, 0, 0,
	     0, c, s,
	     0, -s, c;
	return R;
}

Eigen::Matrix3d R2(double beta_rad)
{
	const double c = std::cos(beta_rad), s = std::sin(beta_rad);
	Eigen::Matrix3d R;
	R << c, 0, -s,
	     0, 1, 0,
	     s, 0, c;
	return R;
}

Eigen::Matrix3d R3(double gamma_rad)
{
	const double c = std::cos(gamma_rad), s = std::sin(gamma_rad);
	Eigen::Matrix3d R;
	R << c, s, 0,
	     -s, c, 0,
	     0, 0, 1;
	return R;
}

Eigen::Matrix3d rotation_from_angles(double alpha_rad, double beta_rad, double gamma_rad)
{
	return R3(gamma_rad) * R2(beta_rad) * R1(alpha_rad);
}

// For R = R3·R2·R1: R(2,0) = sin β, R(2,1) = −cos β sin α, R(2,2) = cos β cos α,
// R(1,0) = −sin γ cos β, R(0,0) = cos γ cos β.  asin is clamped because a
// product of rotations can leave |R(2,0)| a few ulps above 1.
Eigen::Vector3d angles_from_rotation(const Eigen::Matrix3d &R)
{
	double s = R(2, 0);
	if (s > 1.0)
		s = 1.0;
	if (s < -1.0)
		s = -1.0;
	const double beta = std::asin(s);
	const double alpha = std::atan2(-R(2, 1), R(2, 2));
	const double gamma = std::atan2(-R(1, 0), R(0, 0));
	return Eigen::Vector3d(alpha, beta, gamma);
}

double wrap360(double deg)
{
	if (!std::isfinite(deg))
		return deg;
	double w = std::fmod(deg, 360.0);
	if (w < 0)
		w += 360.0;
	// fmod of a tiny negative number plus 360 rounds to exactly 360.
	if (w >= 360.0)
		w -= 360.0;
	return w;
}

double wrap180(double deg)
{
	if (!std::isfinite(deg))
		return deg;
	double w = wrap360(deg);
	if (w > 180.0)
		w -= 360.0;
	return w;
}

}  // namespace lmscal
