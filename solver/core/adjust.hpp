// SPDX-License-Identifier: BSD-2-Clause
// adjust.hpp — the scanner -> TS adjustment (docs/method.md §7): Umeyama's
// closed form, then Gauss-Newton on (x, y, z, α, β, γ[, scale]) of the
// docs/method.md §3 model p_T = t + m·R3(γ)R2(β)R1(α)·p_S with analytic Jacobian.
//
// Both sides are observations: point i has covariance Σ_T,i in the TS frame
// and Σ_S,i in the scanner frame; the fit weights its TS-frame residual by
// (Σ_T,i + m²·R Σ_S,i Rᵀ)⁻¹ (the scanner noise carried through the current
// rotation).  Outputs residuals (observed − fitted, TS frame), σ0 =
// sqrt(vᵀPv / r), the parameter covariance (a priori N⁻¹ or a posteriori
// σ0²·N⁻¹) and Baarda's w statistic of every coordinate (a priori σ0 = 1).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct AdjustInput {
	std::vector<std::string> ids;               // for messages
	std::vector<Eigen::Vector3d> p_S, p_T;      // scanner frame, TS frame (m)
	std::vector<Eigen::Matrix3d> cov_S, cov_T;  // m²
	bool estimate_scale = false;
	bool a_posteriori = false;
	double min_spread_m = 0.05;                 // degenerate-geometry threshold
};

struct AdjustResult {
	// Parameters: x, y, z (m), α, β, γ (rad, as iterated), scale (1 unless estimated).
	Eigen::Matrix<double, 7, 1> params;
	Eigen::Matrix3d R_TS;
	Eigen::Vector3d t_TS;
	double scale = 1.0;
	Eigen::MatrixXd cov;                 // 6x6 or 7x7, same order as params
	std::vector<Eigen::Vector3d> v_T;    // residuals observed − fitted (m)
	std::vector<Eigen::Vector3d> w;      // Baarda w per axis
	double vtpv = 0;
	double sigma0 = 0;
	int redundancy = 0;
	int iterations = 0;
};

// Throws InputError for < 3 points, near-collinear points (second singular
// value of the centred coordinates below min_spread_m, on either side), or a
// fit that does not converge.
AdjustResult adjust_scanner_to_ts(const AdjustInput &in);

// U = 6 or 7 parameters: sizes known at run time, bounded at compile time,
// which keeps the matrices on the stack and the products small.
typedef Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 7> AdjustJacobian;
typedef Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7> AdjustNormal;
typedef Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1> AdjustVector;

// The model's prediction and its 3xU Jacobian at params (exposed for the
// derivative test).
Eigen::Vector3d adjust_model(const Eigen::Matrix<double, 7, 1> &params, const Eigen::Vector3d &p_S);
AdjustJacobian adjust_jacobian(const Eigen::Matrix<double, 7, 1> &params, const Eigen::Vector3d &p_S,
			       int nparams);

// Baarda's critical value for one coordinate (α0 = 0.001, two-sided).
constexpr double kBaardaCritical = 3.29;

}  // namespace lmscal
