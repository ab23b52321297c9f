// SPDX-License-Identifier: BSD-2-Clause
// textio.hpp — what every text reader of the solver's inputs shares: the
// checks on the bytes (size, NUL and control bytes), a UTF-8 BOM and the
// three line ends, strict decimal numbers, and escaping of file bytes quoted
// in messages.  Bytes in, values out; errors are InputError naming
// FILE:LINE: field.  No printing.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lmscal {

// Survey-type inputs larger than this are refused: a calibration job holds
// tens of points, a big site job a few hundred thousand lines of ~100 bytes.
constexpr size_t kMaxInputBytes = 64u << 20;

// The text without a leading UTF-8 BOM, after refusing NUL and control
// bytes other than tab, CR and LF (FILE:LINE: column C: ...), and text over
// max_bytes (0: no limit).
std::string text_checked(const std::string &file, const std::string &text, size_t max_bytes);

// Lines split at LF, CRLF or a lone CR (old instruments), without the ends.
std::vector<std::string> text_lines(const std::string &text);

// Whitespace trimmed from both ends.
std::string text_trim(const std::string &s);

// Lower case (ASCII).
std::string text_lower(std::string s);

// A decimal number: optional sign, digits with one decimal mark, optional
// exponent.  Refused: empty, hex floats, nan/inf, a value out of range, a
// thousands separator.  The decimal mark is '.', ',' or either (one per
// number).
enum class DecimalMark { Point, Comma, Either };
double text_number(const std::string &file, long line, const std::string &field, const std::string &s,
		   DecimalMark mark = DecimalMark::Point);

// s quoted for a message: printable ASCII as is, other bytes as \xNN, and at
// most max_chars of it.
std::string text_quote(const std::string &s, size_t max_chars = 40);

}  // namespace lmscal
