// SPDX-License-Identifier: BSD-2-Clause
// repeat_csv.hpp — the runs of a repeatability study from a CSV file
// `run,x,y,z,alpha,beta,gamma` (metres, degrees; header required, columns in
// any order).
#pragma once

#include <string>
#include <vector>

#include "repeat.hpp"

namespace lmscal {

// Throws InputError "FILE:LINE: field: message".
std::vector<RepeatRun> repeat_read_csv(const std::string &path);

}  // namespace lmscal
