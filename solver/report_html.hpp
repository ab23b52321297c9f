// report_html.hpp — self-contained HTML reports (inline CSS and SVG, no
// external resources): one solve (report_html_write in commands.hpp), and a
// repeatability study.
#pragma once

#include <string>

#include "repeat.hpp"
#include "result.hpp"

namespace lmscal {

// The page for one solve, as a string (report_html_write writes it).
std::string report_html_solve(const SolveResult &r);
// The page for repeated runs against their mean.
std::string report_html_repeat(const RepeatSummary &s, const std::string &title);
// Writes a repeatability page; throws std::runtime_error on I/O error.
void report_html_repeat_write(const std::string &path, const RepeatSummary &s,
			      const std::string &title);
// Text with & < > " ' escaped for HTML.
std::string html_escape(const std::string &s);

}  // namespace lmscal
