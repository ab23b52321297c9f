// SPDX-License-Identifier: BSD-2-Clause
// cmd_plan.hpp — `lmscal plan` (pre-analysis, plan.hpp); main.cpp dispatches here.
#pragma once

#include <string>

#include "result.hpp"

namespace lmscal {

// argv after the subcommand word; returns the exit code (0 ok, 1 bad input or usage).
int cmd_plan(int argc, char **argv);

// The HTML section a solve's report carries: the plan's prediction for the
// solve's own sphere positions (the dwell from the log's fixes) beside the
// sigmas achieved.  Never throws: a prediction that cannot be made becomes
// a sentence saying why.
std::string plan_report_section(const std::string &vehicle_path, const std::string &spheres_log,
				const SolveResult &r);

}  // namespace lmscal
