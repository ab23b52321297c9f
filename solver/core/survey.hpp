// SPDX-License-Identifier: BSD-2-Clause
// survey.hpp — total-station files (docs/survey-formats.md, docs/method.md §5),
// recognised by content, into points of the TS frame (x north, y east, z up):
// CSV with a named header (cartesian or polar, several dialects, csv.hpp),
// Leica GSI-8/GSI-16 (coordinates or polar blocks, gsi.hpp) and LandXML
// <CgPoint> (landxml.hpp).
//
// The points and the CSV dialect; the readers are in io/survey_read.hpp.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct SurveyPoint {
	std::string id;
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
	std::string file;
	long line = 0;
	std::string unusable;   // empty: usable; else FILE:LINE: field: why not
};

enum class SurveyFormat { Csv, PolarCsv, Gsi, LandXml };

// How CSV fields are separated and which decimal mark numbers use.  0 /
// Detect: the delimiter from the header line (tab, else ';', else ','); a
// number may use ',' or '.' as its decimal mark when the delimiter is not ','.
struct CsvDialect {
	char delimiter = 0;
	enum class Decimal { Detect, Point, Comma } decimal = Decimal::Detect;
};

}  // namespace lmscal
