// SPDX-License-Identifier: BSD-2-Clause
// frames.hpp — rotation convention of docs/method.md §3 and angle helpers.
// R = R3(γ)·R2(β)·R1(α) with R1(α) = AngleAxis(−α, X), etc.  Angles are
// recovered from R by the formulas of §3, never by eulerAngles().
#pragma once

#include <Eigen/Dense>

namespace lmscal {

constexpr double kPi = 3.14159265358979323846;
inline double deg2rad(double d) { return d * kPi / 180.0; }
inline double rad2deg(double r) { return r * 180.0 / kPi; }

Eigen::Matrix3d R1(double alpha_rad);
Eigen::Matrix3d R2(double beta_rad);
Eigen::Matrix3d R3(double gamma_rad);
// R3(γ)·R2(β)·R1(α).
Eigen::Matrix3d rotation_from_angles(double alpha_rad, double beta_rad, double gamma_rad);
// (α, β, γ) in radians, each as returned by asin/atan2 (not wrapped).
Eigen::Vector3d angles_from_rotation(const Eigen::Matrix3d &R);
// Degrees into [0, 360).
double wrap360(double deg);
// Degrees into (−180, 180].
double wrap180(double deg);

}  // namespace lmscal
