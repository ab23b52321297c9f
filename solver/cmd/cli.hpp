// SPDX-License-Identifier: BSD-2-Clause
// cli.hpp — what every subcommand shares: the table of exit codes
// (lmscal(1), EXIT STATUS) and the one option parser.
#pragma once

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace lmscal {

// Exit codes, the same for every subcommand.
constexpr int kExitOk = 0;        // accepted
constexpr int kExitError = 1;     // bad input, I/O error or refused geometry
constexpr int kExitUsage = 1;     // bad usage: lmscal(1) gives it no code of its own
constexpr int kExitFlagged = 3;   // computed, but a check failed

// Command-line arguments: "--name value" (or "--name=value") options,
// "--flag" switches and positional words, in any order.  Options in
// multi_opts may be repeated and keep every value in order.
struct CliArgs {
	std::map<std::string, std::string> opts;
	std::map<std::string, std::vector<std::string>> multi;
	std::set<std::string> flags;
	std::vector<std::string> positional;
	bool has(const std::string &o) const { return opts.count(o) || flags.count(o) || multi.count(o); }
	std::string get(const std::string &o, const std::string &def = "") const
	{
		auto it = opts.find(o);
		return it == opts.end() ? def : it->second;
	}
	std::vector<std::string> all(const std::string &o) const
	{
		auto it = multi.find(o);
		return it == multi.end() ? std::vector<std::string>() : it->second;
	}
};

// What went wrong on the command line; what() is the whole message.
struct CliError : std::invalid_argument {
	enum Kind { Unknown, NeedsValue, Twice } kind;
	std::string word;   // the option as written
	CliError(Kind k, const std::string &w, const std::string &msg)
		: std::invalid_argument(msg), kind(k), word(w) {}
};

// Throws CliError ("--x needs a value", "--x given twice", "unknown option
// --x") on an unknown option, a missing value or a repeated single option.
CliArgs cli_parse(int argc, char **argv, const std::set<std::string> &value_opts,
		  const std::set<std::string> &flag_opts,
		  const std::set<std::string> &multi_opts = {});

// "lmscal CMD: MSG" on stderr, then the usage when one is given; returns
// code, so that a subcommand ends with `return cli_fail(...)`.
int cli_fail(const char *cmd, const char *msg, int code, const char *usage = nullptr);

}  // namespace lmscal
