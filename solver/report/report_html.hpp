// report_html.hpp — self-contained HTML reports (inline CSS and SVG, no
// external resources): one solve (report_html_write in commands.hpp), and a
// repeatability study.  The page and SVG helpers in namespace html are the
// ones every report page uses (ground_report.cpp too), so all pages look alike.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "repeat.hpp"
#include "result.hpp"

namespace lmscal {

// The page for one solve, as a string (report_html_write writes it).
// extra_html: further sections (complete HTML, e.g. the ground profile of
// ground_report.hpp) placed after the drawings.
std::string report_html_solve(const SolveResult &r, const std::string &extra_html = std::string());
// report_html_write with extra sections; throws std::runtime_error on I/O error.
void report_html_solve_write(const std::string &path, const SolveResult &r,
			     const std::string &extra_html);
// The page for repeated runs against their mean.
std::string report_html_repeat(const RepeatSummary &s, const std::string &title);
// Writes a repeatability page; throws std::runtime_error on I/O error.
void report_html_repeat_write(const std::string &path, const RepeatSummary &s,
			      const std::string &title);
// Text with & < > " ' escaped for HTML.
std::string html_escape(const std::string &s);

namespace html {

// v with `decimals` decimals; "–" when not finite.
std::string fx(double v, int decimals);
inline std::string n1(double v) { return fx(v, 1); }
// <!DOCTYPE …><head> with the shared style, up to and including <body>.
std::string page_head(const std::string &title);
// Writes text to path; throws std::runtime_error naming the path.
void write_file(const std::string &path, const std::string &text);
// A length near x of the form 1, 2 or 5 × 10^k.
double nice_length(double x);

// A 2-D view: world coordinates (m) fitted into an SVG box, v up.
struct View {
	double u0 = 0, u1 = 1, v0 = 0, v1 = 1;   // world extent shown
	double scale = 1;                         // px per m
	double width = 640, height = 320, margin = 36;
	std::string body;

	double px(double u) const { return margin + (u - u0) * scale; }
	double py(double v) const { return margin + (v1 - v) * scale; }   // v up
};
// The view of width px holding pts with a margin, equal scale on both axes.
View fit_view(const std::vector<Eigen::Vector2d> &pts, double width);
void line(View &w, double ua, double va, double ub, double vb, const char *color, double stroke,
	  const char *arrow = nullptr);
void label(View &w, double u, double v, const std::string &text, const char *color, double dx = 5,
	   double dy = -5);
void dot(View &w, double u, double v, double r_px, const char *fill, const char *stroke);
// The <svg> element around w.body, with a <title> and the arrow markers
// "arrow" (grey) and "arrowres" (magenta).
std::string svg_close(const View &w, const std::string &title);

}  // namespace html

}  // namespace lmscal
