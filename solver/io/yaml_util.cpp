// SPDX-License-Identifier: BSD-2-Clause
// yaml_util.cpp — libyaml's document loader turned into a YamlNode tree with
// positions, and the typed accessors the configuration readers use.
#include "yaml_util.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <yaml.h>

#include "error.hpp"

namespace lmscal {

void input_fail(const std::string &file, YamlPos at, const std::string &field,
		const std::string &msg)
{
	std::string s = file + ":" + std::to_string(at.line) + ":" + std::to_string(at.col) + ": ";
	if (!field.empty())
		s += field + ": ";
	throw InputError(s + msg);
}

namespace {

YamlPos pos(const yaml_mark_t &m)
{
	return YamlPos{(long)m.line + 1, (long)m.column + 1};
}

// Aliases share nodes, so a small file can expand exponentially: cap the
// converted size far above any vehicle file (a few hundred nodes).
constexpr long kMaxNodes = 100000;

YamlNode convert(const std::string &file, yaml_document_t *doc, yaml_node_t *node, int depth,
		 long *count)
{
	YamlNode out;
	// Deep nesting only comes from a hostile file; the vehicle file has 4 levels.
	if (depth > 64)
		input_fail(file, pos(node->start_mark), "", "nesting too deep");
	if (++*count > kMaxNodes)
		input_fail(file, pos(node->start_mark), "", "document too large (aliases?)");
	out.line = pos(node->start_mark);
	switch (node->type) {
	case YAML_SCALAR_NODE:
		out.kind = YamlNode::Scalar;
		out.scalar.assign((const char *)node->data.scalar.value, node->data.scalar.length);
		out.quoted = node->data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
			     node->data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
		break;
	case YAML_SEQUENCE_NODE:
		out.kind = YamlNode::Sequence;
		for (yaml_node_item_t *it = node->data.sequence.items.start;
		     it < node->data.sequence.items.top; ++it)
			out.items.push_back(convert(file, doc, yaml_document_get_node(doc, *it), depth + 1, count));
		break;
	case YAML_MAPPING_NODE:
		out.kind = YamlNode::Mapping;
		for (yaml_node_pair_t *p = node->data.mapping.pairs.start;
		     p < node->data.mapping.pairs.top; ++p) {
			yaml_node_t *k = yaml_document_get_node(doc, p->key);
			yaml_node_t *v = yaml_document_get_node(doc, p->value);
			YamlPos kline = pos(k->start_mark);
			if (k->type != YAML_SCALAR_NODE)
				input_fail(file, kline, "", "mapping key is not a plain string");
			std::string key((const char *)k->data.scalar.value, k->data.scalar.length);
			for (size_t i = 0; i < out.map.size(); ++i)
				if (out.map[i].first == key)
					input_fail(file, kline, key,
						   "duplicate key (first at line " +
						   std::to_string(out.key_lines[i].line) + ")");
			out.map.emplace_back(key, convert(file, doc, v, depth + 1, count));
			out.key_lines.push_back(kline);
		}
		break;
	default:
		input_fail(file, out.line, "", "empty node");
	}
	return out;
}

}  // namespace

YamlNode yaml_load_text(const std::string &name, const std::string &text)
{
	yaml_parser_t parser;
	yaml_document_t doc;
	if (!yaml_parser_initialize(&parser))
		throw std::runtime_error("libyaml: out of memory");
	yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char *>(text.data()),
				     text.size());
	if (!yaml_parser_load(&parser, &doc)) {
		std::string msg = parser.problem ? parser.problem : "syntax error";
		YamlPos line = pos(parser.problem_mark);
		yaml_parser_delete(&parser);
		input_fail(name, line, "", "YAML: " + msg);
	}
	yaml_node_t *root = yaml_document_get_root_node(&doc);
	if (!root) {
		yaml_document_delete(&doc);
		yaml_parser_delete(&parser);
		input_fail(name, 0, "", "empty document");
	}
	YamlNode out;
	try {
		long count = 0;
		out = convert(name, &doc, root, 0, &count);
	} catch (...) {
		yaml_document_delete(&doc);
		yaml_parser_delete(&parser);
		throw;
	}
	yaml_document_delete(&doc);
	yaml_parser_delete(&parser);
	return out;
}

double yaml_number(const std::string &file, const YamlNode &n, const std::string &field)
{
	if (n.kind != YamlNode::Scalar || n.scalar.empty())
		input_fail(file, n.line, field, "expected a number");
	const char *s = n.scalar.c_str();
	char *end = nullptr;
	errno = 0;
	double v = std::strtod(s, &end);
	if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v))
		input_fail(file, n.line, field, "'" + n.scalar + "' is not a finite number");
	return v;
}

std::string yaml_string(const std::string &file, const YamlNode &n, const std::string &field)
{
	if (n.kind != YamlNode::Scalar || n.scalar.empty())
		input_fail(file, n.line, field, "expected a non-empty string");
	return n.scalar;
}

void yaml_check_keys(const std::string &file, const YamlNode &n, const std::string &field,
		     const std::vector<std::string> &allowed)
{
	if (n.kind != YamlNode::Mapping)
		input_fail(file, n.line, field, "expected a mapping");
	for (size_t i = 0; i < n.map.size(); ++i) {
		bool ok = false;
		for (const auto &a : allowed)
			ok = ok || a == n.map[i].first;
		if (!ok) {
			std::string f = field.empty() ? n.map[i].first : field + "." + n.map[i].first;
			input_fail(file, n.key_lines[i], f, "unknown key");
		}
	}
}

const YamlNode *yaml_get(const YamlNode &n, const std::string &key)
{
	if (n.kind != YamlNode::Mapping)
		return nullptr;
	for (const auto &kv : n.map)
		if (kv.first == key)
			return &kv.second;
	return nullptr;
}

}  // namespace lmscal
