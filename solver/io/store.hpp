// SPDX-License-Identifier: BSD-2-Clause
// store.hpp — the version store of solver results (docs/store.md):
// DIR/<scanner>/v<NNNN>.json, one immutable file per solve, and
// DIR/<scanner>/current naming the accepted version.  Readers here; the
// writer is store_save (commands.hpp).  Also the small command-line parser
// shared by the store's subcommands.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "result.hpp"

namespace lmscal {

// Scanner names follow the daemon's rule [a-z0-9_-]+; they become a directory.
bool store_scanner_name_ok(const std::string &name);
// DIR/<scanner>; throws std::runtime_error on a bad scanner name.
std::string store_scanner_dir(const std::string &dir, const std::string &scanner);
// "v0007.json" for 7.
std::string store_version_file(int version);
// Version numbers present, ascending; empty when the scanner has none.
std::vector<int> store_versions(const std::string &dir, const std::string &scanner);
// The accepted version from `current`, 0 when there is none yet.  Throws
// naming the file when it exists but does not hold a version number.
int store_current(const std::string &dir, const std::string &scanner);
// The stored bytes of one version; throws naming the file.
std::string store_read_text(const std::string &dir, const std::string &scanner, int version);
// One version parsed; throws "FILE: field 'x': why" on damage, and when the
// file's own version or scanner disagrees with its name.
SolveResult store_load(const std::string &dir, const std::string &scanner, int version);
// "7", "v7" or "v0007" -> 7; throws on anything else.
int store_parse_version(const std::string &arg);
// The version an optional argument names, or `current` when absent.
int store_resolve(const std::string &dir, const std::string &scanner, const std::string *arg);

// Command-line arguments: "--name value" options, "--flag" switches and
// positional words, in any order.  Throws std::invalid_argument on an unknown
// option, a missing value or a repeated option.
struct CliArgs {
	std::map<std::string, std::string> opts;
	std::set<std::string> flags;
	std::vector<std::string> positional;
	bool has(const std::string &o) const { return opts.count(o) || flags.count(o); }
	std::string get(const std::string &o, const std::string &def = "") const
	{
		auto it = opts.find(o);
		return it == opts.end() ? def : it->second;
	}
};
CliArgs cli_parse(int argc, char **argv, const std::set<std::string> &value_opts,
		  const std::set<std::string> &flag_opts);

// "v0003" for 3, "-" for 0.
std::string store_version_label(int version);

}  // namespace lmscal

namespace lmscal {
// Exit codes of the store's subcommands: bad input or I/O, and bad usage.
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;
}  // namespace lmscal
