// SPDX-License-Identifier: BSD-2-Clause
// result_json.hpp — the JSON form of a SolveResult (result.hpp): the
// contract of `lmscal solve --json` (docs/design.md) and the version store's
// file format.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "result.hpp"

namespace lmscal {

// JSON of the contract (docs/design.md, lmscal --json) plus the store's fields.
nlohmann::json to_json(const SolveResult &r);
SolveResult result_from_json(const nlohmann::json &j);   // throws on bad input
nlohmann::json pose_json(const PoseEstimate &p);
// {x, y, z, alpha, beta, gamma} of standard deviations (m, degrees); null
// where undefined (no redundancy).
nlohmann::json sigma_json(const Pose &sigma);
// {"order": [[scanner, parameter], …], "matrix": [[…]]}: the joint
// covariance of several scanners' extrinsics (m, degrees).
nlohmann::json van_covariance_json(const std::vector<std::pair<std::string, std::string>> &order,
				   const std::vector<std::vector<double>> &matrix);

}  // namespace lmscal
