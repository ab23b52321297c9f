// cmd_plan.hpp — `lmscal plan` (pre-analysis, plan.hpp); main.cpp dispatches here.
#pragma once

namespace lmscal {

// argv after the subcommand word; returns the exit code (0 ok, 1 bad input or usage).
int cmd_plan(int argc, char **argv);

}  // namespace lmscal
