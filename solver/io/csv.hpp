// SPDX-License-Identifier: BSD-2-Clause
// csv.hpp — survey CSV files with a header that names the columns (never a
// guessed order): cartesian `id,x,y,z` and its synonyms, or polar (direction,
// zenith angle, slope distance, reduced with docs/method.md §5).  Delimiter and
// decimal mark per CsvDialect; fields may be quoted ("a;b", "" for a quote);
// `#` starts a comment line.  Bytes in, points out; errors name
// FILE:LINE: field.
#pragma once

#include <string>
#include <vector>

#include "network.hpp"
#include "survey.hpp"

namespace lmscal {

enum class CsvKind { NotCsv, Cartesian, Polar };

// What the header line (the first line that is not blank or a comment)
// announces; NotCsv when it names no id column.
CsvKind csv_kind(const std::vector<std::string> &lines, const CsvDialect &dialect);

// The records of a cartesian or polar CSV (lines from text_lines).  With
// raw, the rows of a polar CSV are readings of the network (appended to
// *raw; a new set-up whenever the `setup` value or the station changes)
// rather than points reduced from their station.
std::vector<SurveyPoint> csv_parse(const std::string &file, const std::vector<std::string> &lines,
				   const CsvDialect &dialect, double sphere_radius_m, RawSurvey *raw = nullptr);

// One CSV line split into fields (trimmed, quotes removed); throws on an
// unterminated quote.  Exposed for tests.
std::vector<std::string> csv_split(const std::string &file, long line, const std::string &text, char delim);

}  // namespace lmscal
