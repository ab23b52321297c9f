// SPDX-License-Identifier: BSD-2-Clause
// commands.hpp — the solver's version-store side: saving a solve as an
// immutable version, the HTML report, and the subcommands that read the
// store (history, show, diff, export, repeat).  main.cpp dispatches here.
#pragma once
#include <string>
#include "result.hpp"
namespace lmscal {
// Saves r as a new immutable version in dir; sets r.version / r.supersedes; updates `current` when !r.flagged. Throws std::runtime_error with a message.
void store_save(const std::string &dir, SolveResult &r);
void report_html_write(const std::string &path, const SolveResult &r);   // throws on I/O error
int cmd_history(int argc, char **argv); int cmd_show(int argc, char **argv); int cmd_diff(int argc, char **argv);
int cmd_export(int argc, char **argv); int cmd_repeat(int argc, char **argv);   // argv after the subcommand word; return the exit code
}
