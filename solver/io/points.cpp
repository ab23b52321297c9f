// SPDX-License-Identifier: BSD-2-Clause
// points.cpp — reading the --points CSV (scanner frame) with the survey
// module's cartesian CSV parser.
#include "points.hpp"
#include "survey_read.hpp"

#include "textio.hpp"

namespace lmscal {

std::vector<SurveyPoint> points_read(const std::string &path, const CsvDialect &dialect)
{
	return xyz_csv_parse(path, read_text_file(path, kMaxInputBytes), dialect);
}

}  // namespace lmscal
