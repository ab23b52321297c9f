// SPDX-License-Identifier: BSD-2-Clause
// store.hpp — the version store of solver results (docs/store.md):
// DIR/<scanner>/v<NNNN>.json, one immutable file per solve, and
// DIR/<scanner>/current naming the accepted version: its writer and its
// readers.
#pragma once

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

// Saves r as a new immutable version in dir; sets r.version / r.supersedes;
// updates `current` when !r.flagged.  Throws std::runtime_error with a message.
void store_save(const std::string &dir, SolveResult &r);

// "v0003" for 3, "-" for 0.
std::string store_version_label(int version);

}  // namespace lmscal
