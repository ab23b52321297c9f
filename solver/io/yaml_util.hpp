// yaml_util.hpp — a YAML file loaded into a small tree that remembers the
// line of every node, so that the solver's configuration readers can report
// `FILE:LINE: field: message`.  Anchors/aliases and tags are not supported
// (a vehicle file has no use for them); duplicate mapping keys are errors.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace lmscal {

struct YamlNode {
	enum Kind { Scalar, Sequence, Mapping } kind = Scalar;
	long line = 0;                  // 1-based
	std::string scalar;             // Scalar only
	bool quoted = false;            // Scalar written in quotes
	std::vector<YamlNode> items;    // Sequence
	std::vector<std::pair<std::string, YamlNode>> map; // Mapping, in file order
	std::vector<long> key_lines;    // Mapping: line of each key
};

// Loads path; throws InputError on syntax errors, duplicate keys or an empty
// document.
YamlNode yaml_load_file(const std::string &path);

// Typed access with errors naming file, line and the dotted field path.
double yaml_number(const std::string &file, const YamlNode &n, const std::string &field);
std::string yaml_string(const std::string &file, const YamlNode &n, const std::string &field);
// Checks that every key of the mapping n is in allowed; throws naming the first that is not.
void yaml_check_keys(const std::string &file, const YamlNode &n, const std::string &field,
		     const std::vector<std::string> &allowed);
// The value of key in mapping n, or nullptr.
const YamlNode *yaml_get(const YamlNode &n, const std::string &key);

}  // namespace lmscal
