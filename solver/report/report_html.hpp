// SPDX-License-Identifier: BSD-2-Clause
// report_html.hpp — self-contained HTML reports (inline CSS and SVG, no
// external resources): one solve, the scanners of a van, and a
// repeatability study.  The page and SVG helpers every page uses are in
// html.hpp.
#pragma once

#include <string>
#include <vector>

#include "repeat.hpp"
#include "report_van.hpp"
#include "result.hpp"

namespace lmscal {

// The page for one solve, as a string (report_html_write writes it).
// extra_html: further sections (complete HTML, e.g. the ground profile of
// ground_report.hpp) placed after the drawings.
std::string report_html_solve(const SolveResult &r, const std::string &extra_html = std::string());
// The page for one solve written to path; throws std::runtime_error on I/O error.
void report_html_write(const std::string &path, const SolveResult &r);
// report_html_write with extra sections; throws std::runtime_error on I/O error.
void report_html_solve_write(const std::string &path, const SolveResult &r,
			     const std::string &extra_html);
// One page for the scanners of a van solved together (report_van.hpp): the
// correlations, then each scanner's sections (extra_html per scanner, as
// for one), the survey network once.
std::string report_html_van(const VanReport &v, const std::vector<std::string> &extra_html);
void report_html_van_write(const std::string &path, const VanReport &v, const std::vector<std::string> &extra_html);
// The page for repeated runs against their mean.
std::string report_html_repeat(const RepeatSummary &s, const std::string &title);
// Writes a repeatability page; throws std::runtime_error on I/O error.
void report_html_repeat_write(const std::string &path, const RepeatSummary &s,
			      const std::string &title);
}  // namespace lmscal
