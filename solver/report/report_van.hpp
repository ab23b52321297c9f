// SPDX-License-Identifier: BSD-2-Clause
// report_van.hpp — the scanners of one van solved together (lmscal solve
// without --scanner): how their extrinsics are correlated through the shared
// vehicle frame and survey, and the standard deviation of every difference
// between two scanners that those correlations give (what a comparison of
// two scanners, lmscal ground among them, must use).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "result.hpp"

namespace lmscal {

struct VanReport {
	std::string solve_id;
	std::vector<const SolveResult *> results;
	std::vector<std::pair<std::string, std::string>> order;   // (scanner, parameter)
	Eigen::MatrixXd covariance;                                  // m, degrees
};

// The standard deviation of parameter k of scanner b minus scanner a (m or
// degrees), from the joint covariance.
double van_difference_sigma(const VanReport &v, size_t a, size_t b, int k);
// The text section: the scanners, their correlations per parameter, the
// sigmas of their differences.
std::string report_van_text(const VanReport &v);
// The same as an HTML section.
std::string report_van_html(const VanReport &v);

}  // namespace lmscal
