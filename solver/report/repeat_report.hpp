// SPDX-License-Identifier: BSD-2-Clause
// repeat_report.hpp — a repeatability study (repeat.hpp) as JSON and as the
// text table of `lmscal repeat`.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "repeat.hpp"

namespace lmscal {

// {"runs":[…], "differences":[…], "std":{…}, "mean":{…}} (docs/store.md).
nlohmann::json repeat_json(const RepeatSummary &s);
// The human-readable table.
std::string repeat_text(const RepeatSummary &s);

}  // namespace lmscal
