// SPDX-License-Identifier: BSD-2-Clause
// ground_report.cpp — the fused ground profile drawing and the ground check's
// HTML page.  The heights of 7 mm range noise and of a 10 mm offset vanish on
// a drawing metres wide, so the profile is drawn with its own vertical scale
// in mm (the exaggeration is printed, with scale bars on both axes); every
// scanner gets a strip of the same scales so that strips compare directly.
#include "ground_report.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "html.hpp"
#include "rigid.hpp"

namespace lmscal {

using namespace html;

namespace {

constexpr double kPiR = 3.14159265358979323846;
// Fraction of a scanner's points left off at each end of its ground line.
constexpr double kDrawnQuantile = 0.01;
constexpr double kPlanMaxHeightPx = 560;

// One colour per scanner; no red (the flag colour) and no grey (the planes).
const char *const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd",
                                "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
constexpr std::size_t kPaletteSize = sizeof kPalette / sizeof kPalette[0];

const char *colour(std::size_t i) { return kPalette[i % kPaletteSize]; }

// Smallest of 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8 × 10^k that is >= x: the strip's
// height range, fine steps so that the points fill most of it.
double nice_ceil(double x)
{
	if (!(x > 0) || !std::isfinite(x))
		return 1;
	const double p = std::pow(10.0, std::floor(std::log10(x)));
	for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0})
		if (m * p >= x * (1 - 1e-12))
			return m * p;
	return 10 * p;
}

// Everything the drawings need of one profile, in plane coordinates.
struct Strip {
	Eigen::Vector3d axis;                 // horizontal direction along the line
	std::vector<double> t_m, h_mm;        // per drawn point
	double line_t0 = 0, line_t1 = 0;      // the fitted line's drawn extent
	double line_h0 = 0, line_h1 = 0;      // its heights there, mm
	std::size_t outside = 0;              // points beyond the drawn extent
};

Strip make_strip(const GroundProfile &p, const GroundPlane &plane)
{
	Strip s;
	s.axis = ground_profile_axis(p.line, plane);
	const Eigen::Vector3d &c = p.line.centroid;
	const Eigen::Vector3d &u = p.line.direction;
	// The drawn extent: the central 98 % of the points along the line.  The
	// ground is seen out to tens of metres at grazing incidence, a few
	// points per metre there; the full extent would squeeze the dense part
	// near the van into a few pixels.
	std::vector<double> t_all;
	t_all.reserve(p.points_vehicle.size());
	for (const Eigen::Vector3d &q : p.points_vehicle)
		t_all.push_back((q - c).dot(s.axis));
	double t_lo = 0, t_hi = 0;
	if (!t_all.empty()) {
		std::vector<double> sorted = t_all;
		std::sort(sorted.begin(), sorted.end());
		t_lo = sorted[std::size_t(kDrawnQuantile * double(sorted.size() - 1))];
		t_hi = sorted[std::size_t((1.0 - kDrawnQuantile) * double(sorted.size() - 1))];
	}
	for (std::size_t k = 0; k < p.points_vehicle.size(); ++k) {
		if (t_all[k] < t_lo || t_all[k] > t_hi) {
			++s.outside;
			continue;
		}
		s.t_m.push_back(t_all[k]);
		s.h_mm.push_back(plane.distance_m(p.points_vehicle[k]) * 1000.0);
	}
	// The line c + σ·u is at horizontal position σ·(u·axis); its ends are
	// drawn over the points' extent.
	const double ua = u.dot(s.axis);
	const double h_c = plane.distance_m(c) * 1000.0;
	const double dh_per_m = std::fabs(ua) > 1e-9 ? plane.normal.dot(u) / ua * 1000.0 : 0.0;
	s.line_t0 = t_lo;
	s.line_t1 = t_hi;
	s.line_h0 = h_c + dh_per_m * t_lo;
	s.line_h1 = h_c + dh_per_m * t_hi;
	return s;
}

// The height range to show: every fitted line whole (a clipped end would
// draw a wrong slope), and the points up to the |h| below which 99.5 % of
// them lie (a few strays are drawn on the strip's edge).
double height_extent_mm(const std::vector<Strip> &strips)
{
	std::vector<double> a;
	double lines = 0;
	for (const Strip &s : strips) {
		for (double h : s.h_mm)
			a.push_back(std::fabs(h));
		lines = std::max({lines, std::fabs(s.line_h0), std::fabs(s.line_h1)});
	}
	if (a.empty())
		return lines;
	std::size_t q = std::size_t(0.995 * double(a.size() - 1));
	std::nth_element(a.begin(), a.begin() + long(q), a.end());
	return std::max(lines, a[q]);
}

std::string attr_line(double x1, double y1, double x2, double y2, const char *stroke, double width,
                      const std::string &extra = std::string())
{
	return "<line x1=\"" + n1(x1) + "\" y1=\"" + n1(y1) + "\" x2=\"" + n1(x2) + "\" y2=\"" + n1(y2) +
	       "\" stroke=\"" + stroke + "\" stroke-width=\"" + fx(width, 1) + "\"" + extra + "/>\n";
}

std::string text_at(double x, double y, const std::string &text, const char *fill,
                    const char *anchor = nullptr)
{
	return "<text x=\"" + n1(x) + "\" y=\"" + n1(y) + "\" fill=\"" + fill + "\"" +
	       (anchor ? std::string(" text-anchor=\"") + anchor + "\"" : std::string()) + ">" +
	       html_escape(text) + "</text>\n";
}

std::string profile_drawing(const std::vector<GroundProfile> &profiles, const GroundPlane &plane,
                            const std::string &plane_label, double limit_mm)
{
	std::vector<Strip> strips;
	for (const GroundProfile &p : profiles)
		strips.push_back(make_strip(p, plane));
	double t_lo = 0, t_hi = 0;
	for (const Strip &s : strips) {
		t_lo = std::min(t_lo, s.line_t0);
		t_hi = std::max(t_hi, s.line_t1);
	}
	if (!(t_hi - t_lo > 0.1)) {
		t_lo -= 0.05;
		t_hi += 0.05;
	}
	const double range_mm = nice_ceil(std::max({height_extent_mm(strips), limit_mm * 1.5, 1.0}));
	View w;
	w.width = 720;
	const double ml = 72, mr = 24, strip_h = 150, gap = 28, top = 16;
	const double sx = (w.width - ml - mr) / (t_hi - t_lo);   // px per m
	const double sy = (strip_h / 2 - 4) / range_mm;         // px per mm
	auto X = [&](double t) { return ml + (t - t_lo) * sx; };
	for (std::size_t i = 0; i < profiles.size(); ++i) {
		const GroundProfile &p = profiles[i];
		const Strip &s = strips[i];
		const double y_top = top + double(i) * (strip_h + gap) + 14;
		const double y0 = y_top + strip_h / 2;
		auto Y = [&](double h) { return y0 - std::max(-range_mm, std::min(range_mm, h)) * sy; };
		const char *ink = colour(i);
		w.body += "<rect x=\"" + n1(ml) + "\" y=\"" + n1(y_top) + "\" width=\"" + n1(w.width - ml - mr) +
		          "\" height=\"" + n1(strip_h) + "\" fill=\"#fff\" stroke=\"" +
		          (p.ok ? "#ddd" : "#b00020") + "\"/>\n";
		w.body += text_at(ml, y_top - 4,
		                  p.name + (p.ok ? "" : " — FLAGGED") + " (" + std::to_string(s.t_m.size()) +
		                          " points drawn, " + std::to_string(s.outside) + " beyond the ends)",
		                  p.ok ? ink : "#b00020");
		// The reference plane as the zero line, the limits as dotted lines.
		w.body += attr_line(ml, y0, w.width - mr, y0, "#555", 1.2, " stroke-dasharray=\"6,3\"");
		w.body += text_at(w.width - mr - 4, y_top + 12, "0 mm: " + plane_label, "#555", "end");
		if (limit_mm > 0 && limit_mm < range_mm && limit_mm * sy >= 4)   // distinct from the zero line
			for (double h : {limit_mm, -limit_mm})
				w.body += attr_line(ml, Y(h), w.width - mr, Y(h), "#e57373", 1.0,
				                    " stroke-dasharray=\"2,3\"");
		const int dec = range_mm < 10 && range_mm != std::floor(range_mm) ? 1 : 0;
		w.body += text_at(ml - 4, y_top + 8, "+" + fx(range_mm, dec) + " mm", "#555", "end");
		w.body += text_at(ml - 4, y0 + 4, "0", "#555", "end");
		w.body += text_at(ml - 4, y_top + strip_h, "−" + fx(range_mm, dec) + " mm", "#555", "end");
		// The points as dots (a zero-length round-capped stroke each).
		w.body += "<g class=\"ground-scanner\" data-scanner=\"" + html_escape(p.name) + "\">\n";
		std::string d;
		d.reserve(s.t_m.size() * 18);
		for (std::size_t k = 0; k < s.t_m.size(); ++k)
			d += "M" + n1(X(s.t_m[k])) + "," + n1(Y(s.h_mm[k])) + "h0.1";
		w.body += "<path class=\"ground-points\" d=\"" + d + "\" stroke=\"" + ink +
		          "\" stroke-opacity=\"0.55\" stroke-width=\"2.4\" stroke-linecap=\"round\" fill=\"none\"/>\n";
		w.body += attr_line(X(s.line_t0), Y(s.line_h0), X(s.line_t1), Y(s.line_h1), "#000", 2.2,
		                    " class=\"ground-line\"");
		w.body += attr_line(X(s.line_t0), Y(s.line_h0), X(s.line_t1), Y(s.line_h1), ink, 1.2);
		w.body += "</g>\n";
	}
	// Scale bars in a strip below: horizontal (m) and vertical (mm), and the
	// exaggeration they imply.
	const double y = top + double(profiles.size()) * (strip_h + gap);
	const double bar_m = nice_length(0.2 * (t_hi - t_lo));
	w.body += attr_line(ml, y + 4, ml + bar_m * sx, y + 4, "#333", 3);
	w.body += text_at(ml + bar_m * sx + 6, y + 8, fx(bar_m, bar_m < 1 ? 1 : 0) + " m", "#333");
	const double bar_mm = nice_length(range_mm / 2);
	const double xb = w.width / 2;
	w.body += attr_line(xb, y, xb, y + bar_mm * sy, "#333", 3);
	const double exaggeration = sy * 1000.0 / sx;
	w.body += text_at(xb + 8, y + 8,
	                  fx(bar_mm, bar_mm < 1 ? 1 : 0) + " mm (heights drawn ×" +
	                          fx(exaggeration, 0) + ")",
	                  "#333");
	w.height = y + std::max(bar_mm * sy, 12.0) + 10;
	return svg_close(w, "ground profile per scanner, height above the reference plane");
}

std::string plan_drawing(const std::vector<GroundProfile> &profiles, const GroundPlane &plane)
{
	std::vector<Eigen::Vector2d> pts;
	pts.push_back(Eigen::Vector2d(0, 0));
	struct Seg {
		Eigen::Vector3d a, b;
	};
	std::vector<Seg> segs;
	for (const GroundProfile &p : profiles) {
		const Strip s = make_strip(p, plane);
		const Eigen::Vector3d a = p.line.centroid + s.line_t0 * s.axis;
		const Eigen::Vector3d b = p.line.centroid + s.line_t1 * s.axis;
		segs.push_back({a, b});
		pts.push_back(a.head<2>());
		pts.push_back(b.head<2>());
		if (p.have_origin)
			pts.push_back(p.origin_vehicle.head<2>());
	}
	// A ground line runs tens of metres; along vehicle Y the view would be
	// taller than a page: narrow it until it fits kPlanMaxHeightPx.
	View w = fit_view(pts, 720);
	for (int k = 0; k < 3 && w.height > kPlanMaxHeightPx; ++k)
		w = fit_view(pts, std::max(160.0, 2 * w.margin + (w.width - 2 * w.margin) *
		                                                      (kPlanMaxHeightPx - 2 * w.margin) /
		                                                      (w.height - 2 * w.margin)));
	const double span = std::max(w.u1 - w.u0, w.v1 - w.v0);
	const double axis_len = nice_length(0.12 * span);
	line(w, 0, 0, axis_len, 0, "#555", 1.2, "arrow");
	label(w, axis_len, 0, "X (to the rear)", "#555", 4, 12);
	line(w, 0, 0, 0, axis_len, "#555", 1.2, "arrow");
	label(w, 0, axis_len, "Y", "#555", 4, 0);
	label(w, 0, 0, "O (vehicle)", "#555", 6, 14);
	for (std::size_t i = 0; i < profiles.size(); ++i) {
		const GroundProfile &p = profiles[i];
		const Seg &g = segs[i];
		const char *ink = colour(i);
		if (p.have_origin) {
			w.body += attr_line(w.px(p.origin_vehicle.x()), w.py(p.origin_vehicle.y()),
			                    w.px(p.line.centroid.x()), w.py(p.line.centroid.y()), ink, 0.8,
			                    " stroke-dasharray=\"3,3\"");
			dot(w, p.origin_vehicle.x(), p.origin_vehicle.y(), 3, "#000", "#000");
		}
		line(w, g.a.x(), g.a.y(), g.b.x(), g.b.y(), ink, 4);
		dot(w, p.line.centroid.x(), p.line.centroid.y(), 3.5, "#fff", ink);
		// The name at the segment's end farther from the van, clear of the others.
		const Eigen::Vector3d &end = g.a.head<2>().norm() > g.b.head<2>().norm() ? g.a : g.b;
		w.body += "<text x=\"" + n1(w.px(end.x()) + 6) + "\" y=\"" + n1(w.py(end.y()) - 6) + "\" fill=\"" +
		          (p.ok ? ink : "#b00020") +
		          "\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\">" +
		          html_escape(p.name + (p.ok ? "" : " (FLAGGED)")) + "</text>\n";
	}
	const double strip_y = w.height + 14;
	w.height += 28;
	const double sb = nice_length(0.2 * (w.u1 - w.u0));
	w.body += attr_line(w.width - w.margin - sb * w.scale, strip_y, w.width - w.margin, strip_y, "#333", 3);
	w.body += text_at(w.width - w.margin - sb * w.scale - 6, strip_y + 4, fx(sb, sb < 1 ? 1 : 0) + " m",
	                  "#333", "end");
	return svg_close(w, "plan view of the ground lines, vehicle frame X-Y");
}

std::string legend(const std::vector<GroundProfile> &profiles)
{
	std::string h = "<p>";
	for (std::size_t i = 0; i < profiles.size(); ++i)
		h += std::string(i ? " &nbsp; " : "") + "<span style=\"color:" + colour(i) + "\">&#9632;</span> " +
		     html_escape(profiles[i].name);
	return h + "</p>\n";
}

}  // namespace

GroundProfile ground_profile_make(const GroundScanner &g, bool ok, std::size_t max_points)
{
	GroundProfile p;
	p.name = g.name;
	p.line = g.line;
	p.ok = ok;
	const std::size_t n = g.points.size();
	if (max_points == 0)
		return p;
	// Stride so that the drawn subset spans all of the scans and beams.
	const std::size_t stride = (n + max_points - 1) / max_points;
	p.points_vehicle.reserve(std::min(n, max_points));
	for (std::size_t k = 0; k < n && p.points_vehicle.size() < max_points; k += std::max<std::size_t>(stride, 1))
		p.points_vehicle.push_back(g.points[k]);
	return p;
}

Eigen::Vector3d ground_profile_axis(const GroundLine &line, const GroundPlane &plane)
{
	Eigen::Vector3d a = line.direction - plane.normal.dot(line.direction) * plane.normal;
	if (a.norm() < 1e-9)
		a = plane.normal.unitOrthogonal();   // a line along the normal: no ground, any axis
	a.normalize();
	const double key = std::fabs(a.x()) >= std::fabs(a.y()) ? a.x() : a.y();
	return key < 0 ? Eigen::Vector3d(-a) : a;
}

std::string ground_profile_svg(const std::vector<GroundProfile> &profiles, const GroundPlane &plane,
                               const std::string &plane_label, double limit_mm)
{
	std::string h = legend(profiles);
	h += profile_drawing(profiles, plane, plane_label, limit_mm);
	h += "<p>Each scanner's ground points (a sample of at most " + std::to_string(kGroundProfileMaxPoints) +
	     " of its inliers; the outermost 1 % at each end of its line not drawn) as height above the " +
	     html_escape(plane_label) +
	     ", against the position along its ground line (m, from the centroid of its ground points); "
	     "heights exaggerated. Black: the fitted ground line; dotted red: the height limit.</p>\n";
	h += plan_drawing(profiles, plane);
	h += "<p>Plan view (vehicle X–Y): where each scanner's ground line lies; black dots: the "
	     "scanners' origins (extrinsics), dashed to the centroid of their ground.</p>\n";
	return h;
}

namespace {

// Plan view (vehicle X–Y) of the shared surfaces: each surface's two
// segments in their scanners' colours, the point where the lines pass
// closest ringed (red when flagged), the scanners' origins.
std::string surfaces_plan(const SurfaceReport &sr)
{
	std::vector<Eigen::Vector2d> pts;
	pts.push_back(Eigen::Vector2d(0, 0));
	for (const Eigen::Vector3d &o : sr.origins_vehicle)
		pts.push_back(o.head<2>());
	for (const SharedSurface &s : sr.surfaces) {
		for (const SurfaceSegment *g : {&s.seg_a, &s.seg_b}) {
			pts.push_back(g->end0().head<2>());
			pts.push_back(g->end1().head<2>());
		}
	}
	// Walls on both sides make the view tall: narrow it until it fits, as the ground plan does.
	View w = fit_view(pts, 640);
	for (int k = 0; k < 3 && w.height > kPlanMaxHeightPx; ++k)
		w = fit_view(pts, std::max(160.0, 2 * w.margin + (w.width - 2 * w.margin) *
		                                                      (kPlanMaxHeightPx - 2 * w.margin) /
		                                                      (w.height - 2 * w.margin)));
	w.width += 150;   // room on the right for the offset labels
	const double span = std::max(w.u1 - w.u0, w.v1 - w.v0);
	const double axis_len = nice_length(0.12 * span);
	line(w, 0, 0, axis_len, 0, "#555", 1.2, "arrow");
	label(w, axis_len, 0, "X (to the rear)", "#555", 4, 12);
	line(w, 0, 0, 0, axis_len, "#555", 1.2, "arrow");
	label(w, 0, axis_len, "Y", "#555", 4, 0);
	for (std::size_t i = 0; i < sr.origins_vehicle.size(); ++i) {
		const Eigen::Vector3d &o = sr.origins_vehicle[i];
		dot(w, o.x(), o.y(), 3.5, colour(i), "#000");
		if (i < sr.names.size())
			label(w, o.x(), o.y(), sr.names[i], colour(i), 6, -6);
	}
	for (const SharedSurface &s : sr.surfaces) {
		w.body += "<g class=\"surface\" data-scanners=\"" + html_escape(s.name_a + "+" + s.name_b) + "\">\n";
		const std::size_t idx[2] = {s.a, s.b};
		const SurfaceSegment *seg[2] = {&s.seg_a, &s.seg_b};
		for (int k = 0; k < 2; ++k) {
			const Eigen::Vector3d e0 = seg[k]->end0(), e1 = seg[k]->end1();
			w.body += attr_line(w.px(e0.x()), w.py(e0.y()), w.px(e1.x()), w.py(e1.y()), colour(idx[k]), 3,
			                    " class=\"surface-line\"");
		}
		const Eigen::Vector3d &q = s.pair.point;
		w.body += "<circle cx=\"" + n1(w.px(q.x())) + "\" cy=\"" + n1(w.py(q.y())) +
		          "\" r=\"7\" fill=\"none\" stroke=\"" + (s.ok ? "#333" : "#b00020") +
		          "\" stroke-width=\"1.5\"/>\n";
		w.body += "<text x=\"" + n1(w.px(q.x()) + 10) + "\" y=\"" + n1(w.py(q.y()) + 4) + "\" fill=\"" +
		          (s.ok ? "#333" : "#b00020") + "\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\">" +
		          html_escape(fx(s.offset_mm, 2) + " mm" + (s.ok ? "" : " FLAGGED")) + "</text>\n";
		w.body += "</g>\n";
	}
	const double strip_y = w.height + 14;
	w.height += 28;
	const double sb = nice_length(0.2 * (w.u1 - w.u0));
	w.body += attr_line(w.width - w.margin - sb * w.scale, strip_y, w.width - w.margin, strip_y, "#333", 3);
	w.body += text_at(w.width - w.margin - sb * w.scale - 6, strip_y + 4, fx(sb, sb < 1 ? 1 : 0) + " m",
	                  "#333", "end");
	return svg_close(w, "plan view of the surfaces seen by two scanners, vehicle frame X-Y");
}

// The shared-surface section: one row per surface seen by two scanners.
std::string surfaces_section(const SurfaceReport &sr, double max_surface_mm)
{
	std::string h = "<h2>Surfaces seen by two scanners</h2>\n";
	if (sr.surfaces.empty()) {
		h += "<p>No surface off the ground was seen by two scanners (straight segments found per "
		     "scanner:";
		for (std::size_t i = 0; i < sr.segments.size(); ++i)
			h += std::string(i ? "," : "") + " " + std::to_string(sr.segments[i]);
		h += ").</p>\n";
		return h;
	}
	h += "<table>\n<tr><th class=\"l\">scanners</th><th>points</th><th>offset (mm)</th>"
	     "<th>angle between lines (°)</th><th>noise 1σ (mm)</th><th>limit (mm)</th>"
	     "<th class=\"l\">where (vehicle frame, m)</th><th class=\"l\">verdict</th></tr>\n";
	for (const SharedSurface &s : sr.surfaces) {
		const std::string pair = s.name_a + "+" + s.name_b;
		const Eigen::Vector3d &q = s.pair.point;
		h += "<tr data-scanners=\"" + html_escape(pair) + "\" data-verdict=\"" + (s.ok ? "ok" : "flagged") +
		     "\"><td class=\"l\">" + html_escape(s.name_a) + " + " + html_escape(s.name_b) + "</td><td>" +
		     std::to_string(s.seg_a.points) + " + " + std::to_string(s.seg_b.points) + "</td><td>" +
		     fx(s.offset_mm, 2) + "</td><td>" + fx(s.angle_deg, 1) + "</td><td>" + fx(s.noise_mm, 2) +
		     "</td><td>" + fx(max_surface_mm, 2) + "</td><td class=\"l\">(" + fx(q.x(), 2) + ", " +
		     fx(q.y(), 2) + ", " + fx(q.z(), 2) + ")</td><td class=\"l " +
		     (s.ok ? "ok\">ok" : "fail\">FLAGGED") + "</td></tr>\n";
	}
	h += "</table>\n";
	h += surfaces_plan(sr);
	h += "<p>Each scanner sees a plane as a straight line in its scan plane; two "
	     "scanners' lines on one surface must meet. Offset: the distance between the two lines "
	     "where they pass closest (along their common normal, + when the second scanner's line "
	     "is on the first scanner's side), at the point given. Noise: its 1σ from the scatter "
	     "of the two line fits. It does not see errors that slide a line within the surface. "
	     "Plan view: each surface's two segments in their scanners' colours, ringed where the "
	     "lines pass closest (red when flagged), the scanners' origins as dots.</p>\n";
	return h;
}

}  // namespace

std::string report_html_ground(const GroundReport &rep, const GroundLimits &lim,
                               const std::vector<GroundProfile> &profiles,
                               const std::vector<GroundReportInput> &inputs,
                               const SurfaceReport *surfaces, double max_surface_mm)
{
	std::string h = page_head("lmscal: ground check");
	h += "<h1>Ground consistency check</h1>\n";
	const bool surfaces_ok = !surfaces || surfaces->ok();
	if (rep.ok() && surfaces_ok) {
		h += "<p class=\"banner ok\">all scanners agree with the common ground plane</p>\n";
	} else if (rep.ok()) {
		std::string names;
		for (const auto &f : surfaces->flagged)
			names += (names.empty() ? "" : ", ") + f;
		h += "<p class=\"banner fail\">FLAGGED surfaces: " + html_escape(names) + "</p>\n";
	} else {
		std::string names;
		for (const auto &f : rep.flagged)
			names += (names.empty() ? "" : ", ") + f;
		if (!surfaces_ok) {
			names += "; surfaces";
			for (const auto &f : surfaces->flagged)
				names += " " + f;
		}
		h += "<p class=\"banner fail\">FLAGGED: " + html_escape(names) + "</p>\n";
	}
	if (!rep.note.empty())
		h += "<p><b>Note:</b> " + html_escape(rep.note) + ".</p>\n";
	const GroundPlane &pl = rep.plane;
	const double plane_tilt = std::acos(std::min(1.0, pl.normal.z())) * 180.0 / kPiR;
	h += "<p>Common ground plane: normal (" + fx(pl.normal.x(), 5) + ", " + fx(pl.normal.y(), 5) + ", " +
	     fx(pl.normal.z(), 5) + "), " + fx(-pl.d_m, 4) + " m below the vehicle origin, " +
	     fx(plane_tilt, 3) + "° from the vehicle XY plane. Limits: |height| ≤ " + fx(lim.max_height_mm, 2) +
	     " mm, tilt ≤ " + fx(lim.max_tilt_deg, 3) + "°.</p>\n";
	h += "<h2>Verdict</h2>\n<table>\n<tr><th class=\"l\">scanner</th><th>ground points</th>"
	     "<th>height offset (mm)</th><th>tilt (°)</th><th>RMS (mm)</th><th>limit height (mm)</th>"
	     "<th>limit tilt (°)</th><th class=\"l\">reference</th><th class=\"l\">verdict</th></tr>\n";
	for (const GroundVerdict &v : rep.scanners) {
		h += "<tr data-scanner=\"" + html_escape(v.name) + "\" data-verdict=\"" + (v.ok ? "ok" : "flagged") +
		     "\"><td class=\"l\">" + html_escape(v.name) + "</td><td>" + std::to_string(v.points) + "</td><td>" +
		     fx(v.height_offset_mm, 2) + "</td><td>" + fx(v.tilt_deg, 3) + "</td><td>" + fx(v.rms_mm, 2) +
		     "</td><td>" + fx(lim.max_height_mm, 2) + "</td><td>" + fx(lim.max_tilt_deg, 3) + "</td><td class=\"l\">" +
		     (v.in_reference ? "yes" : "no") + "</td><td class=\"l " + (v.ok ? "ok\">ok" : "fail\">FLAGGED") +
		     "</td></tr>\n";
	}
	h += "</table>\n<p>Height: the scanner's ground above (+) or below (−) the common plane at the "
	     "centroid of its ground points; tilt: the angle between its ground line and the plane. A "
	     "scanner of the reference group is measured against the plane of the other reference "
	     "scanners (when they span one), so its figures can differ a little from the drawing, "
	     "which is against the common plane.</p>\n";
	if (surfaces)
		h += surfaces_section(*surfaces, max_surface_mm);
	h += "<h2>Fused ground profile</h2>\n";
	h += ground_profile_svg(profiles, rep.plane, "common ground plane", lim.max_height_mm);
	if (!inputs.empty()) {
		h += "<h2>Inputs</h2>\n<table>\n<tr><th class=\"l\">scanner</th><th class=\"l\">recording</th>"
		     "<th class=\"l\">extrinsics</th><th>scans used</th><th>points</th></tr>\n";
		for (const GroundReportInput &in : inputs)
			h += "<tr><td class=\"l\">" + html_escape(in.name) + "</td><td class=\"l\">" +
			     html_escape(in.recording) + "</td><td class=\"l\">" + html_escape(in.extrinsics_from) +
			     "</td><td>" + std::to_string(in.scans_used) + "</td><td>" + std::to_string(in.points) +
			     "</td></tr>\n";
		h += "</table>\n";
	}
	h += "</body>\n</html>\n";
	return h;
}

void report_html_ground_write(const std::string &path, const GroundReport &rep, const GroundLimits &lim,
                              const std::vector<GroundProfile> &profiles,
                              const std::vector<GroundReportInput> &inputs, const SurfaceReport *surfaces,
                              double max_surface_mm)
{
	write_file(path, report_html_ground(rep, lim, profiles, inputs, surfaces, max_surface_mm));
}

int ground_profile_section(const std::vector<Eigen::Vector3d> &pts, const std::string &recording,
                           std::uint64_t scans, const std::string &name, const Pose &vehicle_T_scanner,
                           double range_noise_mm, std::string *html_out, std::string *err,
                           const Pose *vehicle_to_ts, double max_tilt_deg)
{
	GroundFitOptions fit;
	fit.inlier_m = 3.0 * range_noise_mm * 1e-3;
	GroundScanner g;
	g.name = name;
	std::string e;
	if (ground_fit_line(pts, fit, &g.line, &g.points, &e) != 0) {
		*err = recording + ": no ground found: " + e;
		return -1;
	}
	GroundProfile p = ground_profile_make(g, true);
	p.have_origin = true;
	p.origin_vehicle = Eigen::Vector3d(vehicle_T_scanner.x_m, vehicle_T_scanner.y_m, vehicle_T_scanner.z_m);
	// The plane through the ground line that is level across it (its normal
	// the part of vehicle Z perpendicular to the line): the zero line is the
	// fitted line itself and the drawing shows the scatter about it, not the
	// slope of the van, which the table gives.
	const Eigen::Vector3d &u = g.line.direction;
	GroundPlane level;
	level.normal = Eigen::Vector3d::UnitZ() - u.z() * u;
	if (level.normal.norm() < 1e-6) {
		*err = recording + ": the ground line found is vertical";
		return -1;
	}
	level.normal.normalize();
	level.d_m = level.normal.dot(g.line.centroid);
	const double tilt_deg = std::asin(std::min(1.0, std::fabs(g.line.direction.z()))) * 180.0 / kPiR;
	std::string h = "<h2>Ground profile (recording)</h2>\n";
	h += "<p>The ground seen in <code>" + html_escape(recording) + "</code> (" + std::to_string(scans) +
	     " scans), mapped with the extrinsics above. One scanner's ground line fixes no plane: the "
	     "figures are against the vehicle's XY plane, which the ground matches only when the van "
	     "stands level.</p>\n";
	h += "<table>\n<tr><th class=\"l\">scanner</th><th>ground points</th><th>ground height z (m)</th>"
	     "<th>tilt to vehicle XY (°)</th><th>RMS (mm)</th><th>line length (m)</th></tr>\n";
	h += "<tr data-scanner=\"" + html_escape(name) + "\"><td class=\"l\">" + html_escape(name) + "</td><td>" +
	     std::to_string(g.points.size()) + "</td><td>" + fx(g.line.centroid.z(), 4) + "</td><td>" +
	     fx(tilt_deg, 3) + "</td><td>" + fx(g.line.rms_m * 1000.0, 2) + "</td><td>" +
	     fx(g.line.length_m, 2) + "</td></tr>\n</table>\n";
	if (vehicle_to_ts) {
		// The TS's vertical in the vehicle frame: the third row of R(vehicle -> TS).
		const Eigen::Vector3d up = Rigid3d::from_pose(*vehicle_to_ts).rotation().transpose() * Eigen::Vector3d::UnitZ();
		const double t = std::asin(std::min(1.0, std::fabs(u.dot(up)))) * 180.0 / kPiR;
		const bool ok = t <= max_tilt_deg;
		h += std::string("<p class=\"ground-verdict\">Ground tilt against the horizontal (the levelled total "
		                 "station's, through vehicle → TS): <b>") + fx(t, 3) + "°</b>, limit " + fx(max_tilt_deg, 3) +
		     "°: <span class=\"" + (ok ? "ok\">consistent" : "fail\">not consistent") + "</span>" +
		     (ok ? std::string(" — a level ground and these extrinsics agree.")
		         : std::string(" — either the ground slopes along the scan line or the extrinsics' tilt "
		                       "(α, β) is off; check on level ground.")) + "</p>\n";
	}
	h += ground_profile_svg({p}, level, "plane through its ground line", 0.0);
	*html_out = std::move(h);
	return 0;
}

}  // namespace lmscal
