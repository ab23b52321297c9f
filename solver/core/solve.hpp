// SPDX-License-Identifier: BSD-2-Clause
// solve.hpp — the computation of one `lmscal solve` (its inputs are read by
// solve_inputs.hpp): the vehicle frame (docs/method.md §6), the scanner -> TS
// adjustment and the extrinsics (docs/method.md §7) with propagated standard
// deviations, and the checks (empirical range, σ0 plausibility, outliers, roof geometry).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "result.hpp"
#include "survey.hpp"
#include "vehicle.hpp"

namespace lmscal {

// One common point, known in both frames with its covariances (m²).
struct CommonObs {
	std::string id;              // TS id
	std::string source;          // scanner-side origin (sphere id, points file line)
	Eigen::Vector3d p_S, p_T;
	Eigen::Matrix3d cov_S, cov_T;
	PointEvidence evidence;      // copied into the result's CommonPoint
};

// How one scanner's extrinsics depend on the TS side, for the joint
// covariance of several scanners solved against one survey (rows x, y, z
// in m, α, β, γ in rad): δE = d_roof·δroof + d_points·δp_T (points in the
// order of obs) + the scanner side's part, whose covariance is
// cov_scanner_side (independent between scanners).
struct SolveSensitivity {
	Eigen::Matrix<double, 6, 18> d_roof = Eigen::Matrix<double, 6, 18>::Zero();
	Eigen::MatrixXd d_points;                  // 6 × 3n
	Eigen::Matrix<double, 6, 6> cov_scanner_side = Eigen::Matrix<double, 6, 6>::Zero();
};

// The computation alone (no files): roof points in the order of
// VehicleConfig::roof_ids, each with covariance ts_sigma_m² per axis, unless
// cov_T_joint gives the joint covariance (m², 18 + 3n square: the six roof
// points, then obs in order) of a survey adjusted as one network.
// Fills every numeric field of the result, its points, roof_ts, settings,
// checks and flagged; not inputs, time or version.  The empirical range is
// checked against window (null: the vehicle file's).  Throws InputError on
// refused geometry.
SolveResult solve_compute(const VehicleConfig &veh, const ScannerConfig &sc,
			  const Eigen::Vector3d roof_T[6], const std::vector<CommonObs> &obs,
			  bool estimate_scale, const EmpiricalWindow *window = nullptr,
			  const Eigen::MatrixXd *cov_T_joint = nullptr, SolveSensitivity *sensitivity = nullptr);

// Several scanners solved against one survey: the ids their sensitivities
// refer to, the roof's first, then each scanner's common points (obs order)
// not yet listed.
std::vector<std::string> van_point_ids(const std::vector<std::string> &roof_ids,
				       const std::vector<std::vector<std::string>> &ids);
// The joint covariance of the scanners' extrinsics (6 per scanner; m and
// degrees): Σ_E = M·Σ·Mᵀ + the scanners' own parts, M each scanner's
// sensitivity placed at the points' places in all_ids, Σ the survey's joint
// covariance of all_ids (3 per point).
Eigen::MatrixXd van_covariance(const std::vector<SolveSensitivity> &sens,
			       const std::vector<std::vector<std::string>> &ids,
			       const std::vector<std::string> &all_ids, const Eigen::MatrixXd &sigma);

// σ0 bounds used by the check: two-sided 99 % chi-square interval for redundancy r.
void sigma0_bounds(int redundancy, double *lo, double *hi);

}  // namespace lmscal
