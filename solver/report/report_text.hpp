// report_text.hpp — the human-readable report of one solve, printed by
// `lmscal solve` without --json: the paper's tables 2, 4 and 5 side by side
// (vehicle -> TS, scanner -> TS, scanner -> vehicle) with sigmas, the
// residual of every common point in mm, σ0 and the checks.
#pragma once

#include <ostream>

#include "result.hpp"

namespace lmscal {

void report_text_write(std::ostream &out, const SolveResult &r);

}  // namespace lmscal
