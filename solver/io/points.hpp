// SPDX-License-Identifier: BSD-2-Clause
// points.hpp — the --points file: scanner-frame common points as a CSV with
// a header naming id,x,y,z (same rules as the cartesian survey CSV, see
// survey.hpp).  This is how the paper's table of sphere centres is fed in
// without a daemon log.
#pragma once

#include <string>
#include <vector>

#include "survey.hpp"

namespace lmscal {

// Throws InputError naming file, line and field.
std::vector<SurveyPoint> points_read(const std::string &path, const CsvDialect &dialect = CsvDialect());

}  // namespace lmscal
