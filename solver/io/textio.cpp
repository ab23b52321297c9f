// SPDX-License-Identifier: BSD-2-Clause
// textio.cpp — byte checks, line splitting and strict numbers for the
// solver's text inputs (see textio.hpp).
#include "textio.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "error.hpp"

namespace lmscal {

std::string text_checked(const std::string &file, const std::string &text, size_t max_bytes)
{
	if (max_bytes && text.size() > max_bytes)
		input_fail(file, 0, "", "file of " + std::to_string(text.size()) + " bytes is larger than the " +
			   std::to_string(max_bytes >> 20) + " MiB accepted for this input");
	size_t start = 0;
	if (text.compare(0, 3, "\xEF\xBB\xBF") == 0)
		start = 3;
	long line = 1, col = 1;
	for (size_t i = start; i < text.size(); ++i) {
		const unsigned char c = (unsigned char)text[i];
		if (c == '\n' || (c == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'))) {
			++line;
			col = 1;
			continue;
		}
		if (c == '\r' || c == '\t' || (c >= 0x20 && c != 0x7f)) {
			++col;
			continue;
		}
		char buf[64];
		std::snprintf(buf, sizeof buf, "control byte 0x%02x, not text%s", c,
			      c == 0 ? " (a binary file?)" : "");
		input_fail(file, line, "column " + std::to_string(col), buf);
	}
	return text.substr(start);
}

std::vector<std::string> text_lines(const std::string &text)
{
	std::vector<std::string> lines;
	std::string cur;
	for (size_t i = 0; i < text.size(); ++i) {
		const char c = text[i];
		if (c == '\n' || c == '\r') {
			lines.push_back(cur);
			cur.clear();
			if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n')
				++i;
		} else {
			cur += c;
		}
	}
	if (!cur.empty())
		lines.push_back(cur);
	return lines;
}

std::string text_trim(const std::string &s)
{
	size_t a = 0, b = s.size();
	while (a < b && std::isspace((unsigned char)s[a]))
		++a;
	while (b > a && std::isspace((unsigned char)s[b - 1]))
		--b;
	return s.substr(a, b - a);
}

std::string text_lower(std::string s)
{
	for (auto &c : s)
		c = (char)std::tolower((unsigned char)c);
	return s;
}

std::string text_quote(const std::string &s, size_t max_chars)
{
	std::string out = "'";
	size_t n = 0;
	for (unsigned char c : s) {
		if (n++ == max_chars) {
			out += "...";
			break;
		}
		if (c >= 0x20 && c < 0x7f && c != '\'') {
			out += (char)c;
		} else {
			char buf[8];
			std::snprintf(buf, sizeof buf, "\\x%02x", c);
			out += buf;
		}
	}
	return out + "'";
}

double text_number(const std::string &file, long line, const std::string &field, const std::string &s,
		   DecimalMark dm)
{
	if (s.empty())
		input_fail(file, line, field, "empty, expected a number");
	char mark = dm == DecimalMark::Comma ? ',' : '.';
	if (dm == DecimalMark::Either && s.find(',') != std::string::npos && s.find('.') == std::string::npos)
		mark = ',';
	const char other = mark == ',' ? '.' : ',';
	const bool decimal_comma = dm == DecimalMark::Comma;
	std::string c;   // the same number with '.' as its mark, for strtod
	size_t i = 0;
	if (s[i] == '+' || s[i] == '-')
		c += s[i++];
	size_t digits = 0, marks = 0;
	for (; i < s.size(); ++i) {
		const char ch = s[i];
		if (std::isdigit((unsigned char)ch)) {
			++digits;
			c += ch;
		} else if (ch == mark && marks == 0) {
			++marks;
			c += '.';
		} else {
			break;
		}
	}
	bool ok = digits > 0;
	if (ok && i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
		c += 'e';
		++i;
		if (i < s.size() && (s[i] == '+' || s[i] == '-'))
			c += s[i++];
		size_t ed = 0;
		for (; i < s.size() && std::isdigit((unsigned char)s[i]); ++i, ++ed)
			c += s[i];
		ok = ed > 0;
	}
	if (!ok || i != s.size()) {
		const std::string l = text_lower(s);
		std::string why = "is not a decimal number";
		if (l.find("0x") != std::string::npos)
			why = "is a hexadecimal number; write it in decimal";
		else if (l.find("nan") != std::string::npos || l.find("inf") != std::string::npos)
			why = "is not a finite number";
		else if (s.find(other) != std::string::npos)
			why = decimal_comma ? "has a '.' where this file's decimal mark is ','"
			      : dm == DecimalMark::Either ? "has both '.' and ',' (a thousands separator?)"
							  : "has a ',' (a thousands separator or a decimal comma) "
							    "where the decimal mark is '.'";
		input_fail(file, line, field, text_quote(s) + " " + why);
	}
	errno = 0;
	const double v = std::strtod(c.c_str(), nullptr);
	if (errno == ERANGE || !std::isfinite(v))
		input_fail(file, line, field, text_quote(s) + " is out of range");
	return v;
}

}  // namespace lmscal
