// SPDX-License-Identifier: BSD-2-Clause
// html.hpp — the building blocks of every HTML page the solver writes (one
// solve, a van, repeatability, ground, plan): escaping, numbers, the page
// head with the shared style, writing the file, and 2-D SVG drawings whose
// labels are placed so that none overlaps another.  Knows nothing of solves
// or scanners; the pages themselves are in report_html.cpp,
// ground_report.cpp, report_network.cpp and report_van.cpp.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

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

// A label's text box in SVG pixels (x right, y down).
struct Box {
	double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
	bool intersects(const Box &o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// A label waiting for placement: its anchor (the thing it names) and the
// offset it would like; place_labels sets x, y (the text's left baseline).
struct Label {
	double ax = 0, ay = 0;         // anchor, px
	double dx = 5, dy = -5;        // preferred offset of the left baseline, px
	std::string text, color;
	double x = 0, y = 0;
	bool leader = false;           // drawn away from its anchor: a thin line joins them
	bool fixed = false;            // placed at (x, y) by its maker (scale-bar texts)
};

// The box the text of l takes at (x, y): at most kLabelCharPx per character
// of an 11 px sans-serif font (Chromium with Debian's fonts renders up to
// 6.6 px on average per label), a line from the baseline up 10 px and down 3,
// with 1 px to spare on every side.
constexpr double kLabelCharPx = 7.0;
Box label_box(const Label &l, double x, double y);
// Places every label so that no two label boxes intersect and none leaves
// [0, width] × [0, *height]: the preferred spot first, then rings of
// candidates farther out, avoiding the obstacles (points, markers) where it
// can.  A label with no free spot at all goes into a row added below the
// drawing (*height grows), joined to its anchor by a leader.
void place_labels(std::vector<Label> &labels, const std::vector<Box> &obstacles, double width,
		  double *height);

// A 2-D view: world coordinates (m) fitted into an SVG box, v up.
struct View {
	double u0 = 0, u1 = 1, v0 = 0, v1 = 1;   // world extent shown
	double scale = 1;                         // px per m
	double width = 640, height = 320, margin = 36;
	std::string body;
	std::vector<Label> labels;                // placed and drawn by svg_close
	std::vector<Box> obstacles;               // what labels should not cover

	double px(double u) const { return margin + (u - u0) * scale; }
	double py(double v) const { return margin + (v1 - v) * scale; }   // v up
};
// The view of width px holding pts with a margin, equal scale on both axes.
// With max_height_px > 0 the scale also keeps the height within it, and the
// box is sized to its content (narrower than width when the height limits).
View fit_view(const std::vector<Eigen::Vector2d> &pts, double width, double max_height_px = 0);
void line(View &w, double ua, double va, double ub, double vb, const char *color, double stroke,
	  const char *arrow = nullptr);
// A label at world (u, v), preferably offset (dx, dy) px; placed without
// overlap when the view is closed.
void label(View &w, double u, double v, const std::string &text, const char *color, double dx = 5,
	   double dy = -5);
void dot(View &w, double u, double v, double r_px, const char *fill, const char *stroke);
// The <svg> element around w.body and its placed labels (class "lbl"), with
// a <title> and the arrow markers "arrow" (grey) and "arrowres" (magenta).
std::string svg_close(View &w, const std::string &title);

}  // namespace html

}  // namespace lmscal
