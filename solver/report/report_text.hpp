// SPDX-License-Identifier: BSD-2-Clause
// report_text.hpp — the human-readable report of one solve, printed by
// `lmscal solve` without --json: the paper's tables 2, 4 and 5 side by side
// (vehicle -> TS, scanner -> TS, scanner -> vehicle) with sigmas, the
// residual of every common point in mm, σ0, the common points' evidence and
// the checks.
#pragma once

#include <ostream>
#include <string>

#include "result.hpp"

namespace lmscal {

void report_text_write(std::ostream &out, const SolveResult &r);
// Parts shared with `lmscal show`: one line per common point saying where
// it came from (the fix or the file line), and the checks with their limits
// and every quantity compared.
std::string report_text_evidence(const SolveResult &r);
// When a logged fix was seen: its first record (the lock) to the record used,
// or the one time when they are the same or the first was not recorded.
std::string evidence_time_span(const PointEvidence &e);
std::string report_text_checks(const SolveResult &r);
// What reading the inputs noted (merged repeats, unused unusable points),
// headed, or empty when nothing was noted.
std::string report_text_input_notes(const SolveResult &r);
// v with a fixed number of decimals (with its sign when sign), missing when
// v is not finite: the one number formatter of the text, HTML, repeat and
// store reports.
std::string fixed_text(double v, int decimals, bool sign = false, const char *missing = "-");

}  // namespace lmscal
