// SPDX-License-Identifier: BSD-2-Clause
// store_cmd.hpp — what the store's reading subcommands (history, show,
// diff) share: their common options, the pose table row, number formatting
// and the error report.
#pragma once

#include <exception>
#include <set>
#include <string>

#include "cli.hpp"
#include "result.hpp"

namespace lmscal {

struct StoreCmd {
	std::string dir, scanner;
	CliArgs args;
};

// --store and --scanner plus the given options; throws std::invalid_argument
// on bad usage.
StoreCmd store_cmd_args(int argc, char **argv, std::set<std::string> value_opts,
			std::set<std::string> flag_opts);
extern const char *const kStoreParamNames[6];
void pose_values(const Pose &p, double v[6]);
// The six values (sigma: translations in mm) as fixed-width columns.
std::string pose_row(const Pose &p, bool sigma);
// Prints the error (and the usage when usage) and returns the exit code.
int report_error(const std::exception &e, bool usage, const char *cmd);

}  // namespace lmscal
