// SPDX-License-Identifier: BSD-2-Clause
// yaml_util.hpp — a YAML file loaded into a small tree that remembers the
// position of every node, so that the solver's configuration readers report
// `FILE:LINE:COL: field: message`, the form of lmscald's configuration and
// the simulator's scene.  Anchors/aliases and tags are not supported
// (a vehicle file has no use for them); duplicate mapping keys are errors.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "error.hpp"

namespace lmscal {

// A node's position, 1-based.  It converts to its line, so code that keeps
// or prints lines needs nothing else; input_fail() given a YamlPos (below)
// names the column too.
struct YamlPos {
	long line = 0;
	long col = 0;
	operator long() const { return line; }
};

// "FILE:LINE:COL: field: message"; the field part is left out when empty.
[[noreturn]] void input_fail(const std::string &file, YamlPos at, const std::string &field,
			     const std::string &msg);

struct YamlNode {
	enum Kind { Scalar, Sequence, Mapping } kind = Scalar;
	YamlPos line;                   // where the node starts
	std::string scalar;             // Scalar only
	bool quoted = false;            // Scalar written in quotes
	std::vector<YamlNode> items;    // Sequence
	std::vector<std::pair<std::string, YamlNode>> map; // Mapping, in file order
	std::vector<YamlPos> key_lines; // Mapping: position of each key
};

// Loads the YAML document text (name is used in messages); throws
// InputError on syntax errors, duplicate keys or an empty document.
YamlNode yaml_load_text(const std::string &name, const std::string &text);

// Typed access with errors naming file, line and the dotted field path.
double yaml_number(const std::string &file, const YamlNode &n, const std::string &field);
std::string yaml_string(const std::string &file, const YamlNode &n, const std::string &field);
// Checks that every key of the mapping n is in allowed; throws naming the first that is not.
void yaml_check_keys(const std::string &file, const YamlNode &n, const std::string &field,
		     const std::vector<std::string> &allowed);
// The value of key in mapping n, or nullptr.
const YamlNode *yaml_get(const YamlNode &n, const std::string &key);

}  // namespace lmscal
