// SPDX-License-Identifier: BSD-2-Clause
// main.cpp — the `lmscal` command line: the first word names the
// subcommand, each in its own file in this directory (commands.hpp).
// Exit codes (cli.hpp): 0 accepted, 1 bad input or usage, 3 computed but
// flagged.
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"

int main(int argc, char **argv)
{
	using lmscal::kExitError;
	using lmscal::kExitOk;
	using lmscal::kLmscalHelp;
	if (argc < 2) {
		std::fputs(kLmscalHelp, stderr);
		return kExitError;
	}
	const std::string cmd = argv[1];
	int sub_argc = argc - 2;
	char **sub_argv = argv + 2;
	try {
		if (cmd == "--help" || cmd == "-h" || cmd == "help") {
			std::fputs(kLmscalHelp, stdout);
			return kExitOk;
		}
		if (cmd == "--version") {
			std::printf("lmscal %s\n", LMSCAL_VERSION);
			return kExitOk;
		}
		if (cmd == "solve")
			return lmscal::cmd_solve(sub_argc, sub_argv);
		if (cmd == "history")
			return lmscal::cmd_history(sub_argc, sub_argv);
		if (cmd == "show")
			return lmscal::cmd_show(sub_argc, sub_argv);
		if (cmd == "diff")
			return lmscal::cmd_diff(sub_argc, sub_argv);
		if (cmd == "export")
			return lmscal::cmd_export(sub_argc, sub_argv);
		if (cmd == "repeat")
			return lmscal::cmd_repeat(sub_argc, sub_argv);
		if (cmd == "plan")
			return lmscal::cmd_plan(sub_argc, sub_argv);
		if (cmd == "cloud")
			return lmscal::cmd_cloud(sub_argc, sub_argv);
		if (cmd == "ground")
			return lmscal::cmd_ground(sub_argc, sub_argv);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitError;
	}
	std::fprintf(stderr, "lmscal: unknown command '%s' (see lmscal --help)\n", cmd.c_str());
	return kExitError;
}
