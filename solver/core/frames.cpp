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
// R(1,0) = −sin γ cos β, R(0,0) = cos γ cos β.  β comes from atan2 against
// cos β = |(R(2,1), R(2,2))| rather than from asin(R(2,0)), which loses half
// its digits near ±90° (10⁻⁸ rad at 10⁻⁸ rad from it) and needs clamping
// where rounding leaves |R(2,0)| above 1.  When cos β vanishes only α − γ or
// α + γ is defined: γ is set to 0, and then R(1,1) = cos α, R(1,2) = sin α.
Eigen::Vector3d angles_from_rotation(const Eigen::Matrix3d &R)
{
	const double cb = std::hypot(R(2, 1), R(2, 2));
	const double beta = std::atan2(R(2, 0), cb);
	// Below this cos β the terms of α and γ are rounding noise.
	const double kGimbal = 1e-12;
	if (std::hypot(R(0, 0), R(1, 0)) < kGimbal || cb < kGimbal)
		return Eigen::Vector3d(std::atan2(R(1, 2), R(1, 1)), beta, 0.0);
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
