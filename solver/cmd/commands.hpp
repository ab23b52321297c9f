// SPDX-License-Identifier: BSD-2-Clause
// commands.hpp — the subcommands main.cpp dispatches to, one file each in
// this directory (cmd_<name>.cpp).  Each takes the arguments after its own
// word and returns the exit code (cli.hpp).
#pragma once

#include "cli.hpp"

namespace lmscal {

// The usage of lmscal and its exit codes, for --help.
extern const char kLmscalHelp[];

int cmd_solve(int argc, char **argv);
int cmd_history(int argc, char **argv);
int cmd_show(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_export(int argc, char **argv);
int cmd_repeat(int argc, char **argv);
int cmd_plan(int argc, char **argv);
int cmd_cloud(int argc, char **argv);
int cmd_ground(int argc, char **argv);

}  // namespace lmscal
