// SPDX-License-Identifier: BSD-2-Clause
// gsi.hpp — Leica GSI-8 and GSI-16 (docs/survey-formats.md): one block per
// line, words in any order, unknown word indices skipped; a block with a
// point id (WI 11) and target coordinates (81/82/83) is a point, one with
// Hz/V/slope distance (21/22/31) is reduced from the station block before it
// (docs/method.md §5).  A value written as dashes is missing: the point is kept
// as unusable.  Bytes in, points out; errors name FILE:LINE: field.
#pragma once

#include <string>
#include <vector>

#include "network.hpp"
#include "survey.hpp"

namespace lmscal {

// Whether the first block looks like GSI (a '*' or a GSI-8 word).
bool gsi_looks_like(const std::string &first_line);

// The records of a GSI file (lines from text_lines).  With raw, polar
// blocks are readings of the network (appended to *raw, one set-up per
// station block, code block WI 41/42/43 and at the file's start) rather
// than points reduced from the station block; blocks with coordinates stay
// points.
std::vector<SurveyPoint> gsi_parse(const std::string &file, const std::vector<std::string> &lines,
				   RawSurvey *raw = nullptr);

// One word split (exposed for tests): word index of 2 or 3 digits, the four
// info characters, sign and data.
struct GsiWord {
	int wi = 0;
	char units = '.';
	std::string data;      // without sign
	bool negative = false;
};
GsiWord gsi_split_word(const std::string &file, long line, const std::string &word, bool gsi16);
// A data field of dashes (in part or whole): not measured.
bool gsi_missing(const GsiWord &w);
// Values: lengths in metres (units 0, 1, 6, 7, 8), angles in radians
// (units 2, 3, 4, 5).  Throw InputError on a malformed or missing value.
double gsi_length_m(const std::string &file, long line, const GsiWord &w);
double gsi_angle_rad(const std::string &file, long line, const GsiWord &w);

}  // namespace lmscal
