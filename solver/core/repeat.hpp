// SPDX-License-Identifier: BSD-2-Clause
// repeat.hpp — repeatability of calibrations (docs/method.md §8): parameter sets
// of n runs compared as differences from the first, their n − 1 standard
// deviations and the adopted mean, angles unwrapped onto one branch first.
// The runs come from stored versions or from a CSV file (repeat_csv.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "result.hpp"

namespace lmscal {

struct RepeatRun {
	std::string name;      // CSV "run" column or "v0003"
	Pose pose;             // m, degrees
};

// Order of the six parameters in the arrays below: x, y, z, α, β, γ.
using Params6 = std::array<double, 6>;

struct RepeatSummary {
	std::vector<RepeatRun> runs;
	// Per run, including the first (all zero): translations in mm, angles
	// in degrees wrapped to (−180, 180].
	std::vector<Params6> differences;
	Params6 std_dev{};     // sample standard deviations (n − 1): mm, degrees
	Pose mean;             // m, degrees in [0, 360)
};

// Needs at least 2 runs; throws std::invalid_argument otherwise.
RepeatSummary repeat_compute(const std::vector<RepeatRun> &runs);
// x, y, z, α, β, γ of p in the order of Params6.
Params6 repeat_params(const Pose &p);

}  // namespace lmscal
