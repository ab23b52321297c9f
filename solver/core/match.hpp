// SPDX-License-Identifier: BSD-2-Clause
// match.hpp — which logged sphere is which TS point.  Distances between
// points are frame-invariant (docs/method.md §7), so every injective assignment
// of the smaller set into the larger is scored by the RMS mismatch of all
// pairwise distances (the feature point, fixed on both sides, included).
// The best is accepted when its RMS is within tolerance and the second best
// is clearly worse: outside the tolerance and more than twice the best's
// RMS; otherwise the caller must pass --match.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct MatchResult {
	std::vector<std::pair<size_t, size_t>> pairs;   // (sphere index, candidate index)
	double best_rms_m = 0;
	double second_rms_m = -1;    // −1 when there was only one assignment
};

// Throws InputError (listing the candidates and the best assignments) when
// the assignment is poor or ambiguous, or when there are too many to try.
MatchResult match_spheres(const Eigen::Vector3d &feature_S, const Eigen::Vector3d &feature_T,
			  const std::vector<std::string> &sphere_ids,
			  const std::vector<Eigen::Vector3d> &spheres_S,
			  const std::vector<std::string> &cand_ids,
			  const std::vector<Eigen::Vector3d> &cands_T, double tolerance_m);

// Parses "TSID=SPHEREID,TSID=SPHEREID,…"; throws InputError naming the
// --match option on a malformed or repeated entry.
std::vector<std::pair<std::string, std::string>> match_parse_option(const std::string &spec);

}  // namespace lmscal
