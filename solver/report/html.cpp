// SPDX-License-Identifier: BSD-2-Clause
// html.cpp — page and SVG helpers shared by the HTML reports (html.hpp):
// escaping, the page head and its style sheet, the 2-D view fitted to world
// coordinates, lines, dots and labels, and the label placement that keeps
// labels apart and inside the drawing.
#include "html.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "report_text.hpp"

namespace lmscal {

std::string html_escape(const std::string &s)
{
	std::string o;
	o.reserve(s.size());
	for (char c : s) {
		switch (c) {
		case '&': o += "&amp;"; break;
		case '<': o += "&lt;"; break;
		case '>': o += "&gt;"; break;
		case '"': o += "&quot;"; break;
		case '\'': o += "&#39;"; break;
		default: o += c;
		}
	}
	return o;
}

namespace html {

std::string fx(double v, int decimals)
{
	return fixed_text(v, decimals, false, "–");
}

const char kStyle[] =
	"body{font-family:system-ui,sans-serif;margin:2em;color:#222;max-width:60em}"
	"h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}"
	"table{border-collapse:collapse;margin:.5em 0}"
	"td,th{padding:.2em .6em;border:1px solid #ddd;text-align:right;font-variant-numeric:tabular-nums}"
	"th{background:#f3f3f3}td.l,th.l{text-align:left}"
	"tr.sigma td{color:#666;font-size:.9em}"
	".ok{color:#176f2c;font-weight:bold}.fail{color:#b00020;font-weight:bold}"
	".banner{padding:.5em 1em;border-radius:4px;display:inline-block}"
	".banner.ok{background:#e3f4e6}.banner.fail{background:#fde7ea}"
	"svg{border:1px solid #ccc;background:#fcfcfc;margin:.3em 0}"
	"svg text{font-size:11px;font-family:system-ui,sans-serif}"
	"code{font-size:.85em}";

std::string page_head(const std::string &title)
{
	return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>" +
	       html_escape(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
}

// ---- a 2-D view: world coordinates (m) fitted into an SVG box -----------

static void grow(double &lo, double &hi, double x)
{
	lo = std::min(lo, x);
	hi = std::max(hi, x);
}

View fit_view(const std::vector<Eigen::Vector2d> &pts, double width, double max_height_px)
{
	View w;
	double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
	for (const auto &p : pts) {
		grow(u0, u1, p[0]);
		grow(v0, v1, p[1]);
	}
	if (pts.empty()) {
		u0 = v0 = -1;
		u1 = v1 = 1;
	}
	// Keep a sensible minimum so that a cluster of points is not blown up.
	const double pad = std::max(0.1 * std::max(u1 - u0, v1 - v0), 0.2);
	w.u0 = u0 - pad;
	w.u1 = u1 + pad;
	w.v0 = v0 - pad;
	w.v1 = v1 + pad;
	w.width = width;
	w.scale = (width - 2 * w.margin) / (w.u1 - w.u0);
	if (max_height_px > 0) {
		// Sized to the content: the scale that fits both limits, the box
		// exactly around the padded extent.
		w.scale = std::min(w.scale, (max_height_px - 2 * w.margin) / (w.v1 - w.v0));
		w.width = (w.u1 - w.u0) * w.scale + 2 * w.margin;
		w.height = (w.v1 - w.v0) * w.scale + 2 * w.margin;
		return w;
	}
	w.height = std::max(180.0, (w.v1 - w.v0) * w.scale + 2 * w.margin);
	// Centre vertically when the minimum height leaves room.
	const double extra = (w.height - 2 * w.margin) / w.scale - (w.v1 - w.v0);
	w.v1 += extra / 2;
	w.v0 -= extra / 2;
	return w;
}

void line(View &w, double ua, double va, double ub, double vb, const char *color, double stroke,
	  const char *arrow)
{
	w.body += "<line x1=\"" + n1(w.px(ua)) + "\" y1=\"" + n1(w.py(va)) + "\" x2=\"" + n1(w.px(ub)) +
		  "\" y2=\"" + n1(w.py(vb)) + "\" stroke=\"" + color + "\" stroke-width=\"" + fx(stroke, 1) +
		  "\"" + (arrow ? std::string(" marker-end=\"url(#") + arrow + ")\"" : std::string()) + "/>\n";
}

void label(View &w, double u, double v, const std::string &text, const char *color, double dx,
	   double dy)
{
	Label l;
	l.ax = w.px(u);
	l.ay = w.py(v);
	l.dx = dx;
	l.dy = dy;
	l.text = text;
	l.color = color;
	w.labels.push_back(l);
}

void dot(View &w, double u, double v, double r_px, const char *fill, const char *stroke)
{
	w.body += "<circle cx=\"" + n1(w.px(u)) + "\" cy=\"" + n1(w.py(v)) + "\" r=\"" + fx(r_px, 1) +
		  "\" fill=\"" + fill + "\" stroke=\"" + stroke + "\"/>\n";
	w.obstacles.push_back({w.px(u) - r_px, w.py(v) - r_px, w.px(u) + r_px, w.py(v) + r_px});
}

Box label_box(const Label &l, double x, double y)
{
	// Characters, not bytes: "α" and "–" are one glyph each.
	size_t chars = 0;
	for (unsigned char c : l.text)
		chars += (c & 0xC0) != 0x80;
	return {x - 1, y - 11, x + kLabelCharPx * (double)chars + 1, y + 4};
}

void place_labels(std::vector<Label> &labels, const std::vector<Box> &obstacles, double width, double *height)
{
	std::vector<Box> placed;
	double extra_row_y = *height;   // where the next overflow row goes
	for (const Label &l : labels)
		if (l.fixed)
			placed.push_back(label_box(l, l.x, l.y));
	for (Label &l : labels) {
		if (l.fixed)
			continue;
		const Box b0 = label_box(l, 0, 0);
		const double tw = b0.x1 - b0.x0 - 2;
		// Candidates: the preferred offset, then 8 spots around the anchor on
		// rings 6, 14, 22, … px out.
		std::vector<std::pair<double, double>> cand;
		cand.emplace_back(l.ax + l.dx, l.ay + l.dy);
		for (double r = 6; r <= 150; r += 8) {
			cand.emplace_back(l.ax + r, l.ay + 4);             // right
			cand.emplace_back(l.ax + r * 0.7, l.ay - r * 0.7);  // upper right
			cand.emplace_back(l.ax + r * 0.7, l.ay + r * 0.7 + 10);  // lower right
			cand.emplace_back(l.ax - r - tw, l.ay + 4);        // left
			cand.emplace_back(l.ax - r * 0.7 - tw, l.ay - r * 0.7);
			cand.emplace_back(l.ax - r * 0.7 - tw, l.ay + r * 0.7 + 10);
			cand.emplace_back(l.ax - tw / 2, l.ay - r);         // above
			cand.emplace_back(l.ax - tw / 2, l.ay + r + 10);    // below
		}
		int best = -1, best_hits = 1 << 30;
		for (size_t i = 0; i < cand.size(); ++i) {
			const Box b = label_box(l, cand[i].first, cand[i].second);
			if (b.x0 < 0 || b.y0 < 0 || b.x1 > width || b.y1 > *height)
				continue;
			bool clash = false;
			for (const Box &p : placed)
				clash = clash || b.intersects(p);
			if (clash)
				continue;
			int hits = 0;
			for (const Box &o : obstacles)
				hits += b.intersects(o);
			if (hits < best_hits) {
				best = (int)i;
				best_hits = hits;
				if (hits == 0)
					break;
			}
		}
		if (best >= 0) {
			l.x = cand[best].first;
			l.y = cand[best].second;
			l.leader = std::hypot(l.x - l.ax, l.y - 4 - l.ay) > 40;
		} else {
			// No free spot inside: a row of its own below everything.
			l.x = std::max(1.0, std::min(l.ax - tw / 2, width - tw - 2));
			l.y = extra_row_y + 14;
			extra_row_y += 16;
			l.leader = true;
		}
		placed.push_back(label_box(l, l.x, l.y));
	}
	*height = std::max(*height, extra_row_y + (extra_row_y > *height ? 6 : 0));
}

std::string svg_close(View &w, const std::string &title)
{
	place_labels(w.labels, w.obstacles, w.width, &w.height);
	std::string text;
	for (const Label &l : w.labels) {
		if (l.leader) {
			const Box b = label_box(l, l.x, l.y);
			const double tx = std::max(b.x0, std::min(l.ax, b.x1)), ty = l.ay < b.y0 ? b.y0 : b.y1;
			text += "<line x1=\"" + n1(l.ax) + "\" y1=\"" + n1(l.ay) + "\" x2=\"" + n1(tx) + "\" y2=\"" +
				n1(ty) + "\" stroke=\"" + l.color + "\" stroke-width=\"0.6\" stroke-dasharray=\"2,2\"/>\n";
		}
		text += "<text class=\"lbl\" x=\"" + n1(l.x) + "\" y=\"" + n1(l.y) + "\" fill=\"" + l.color +
			"\" stroke=\"#fcfcfc\" stroke-width=\"3\" paint-order=\"stroke\">" + html_escape(l.text) +
			"</text>\n";
	}
	// Markers do not inherit the line's colour in SVG 1.1: one per colour.
	return "<svg width=\"" + n1(w.width) + "\" height=\"" + n1(w.height) + "\" viewBox=\"0 0 " +
	       n1(w.width) + " " + n1(w.height) + "\" role=\"img\">\n<title>" + html_escape(title) +
	       "</title>\n<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
	       "markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
	       "fill=\"#555\"/></marker><marker id=\"arrowres\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
	       "markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
	       "fill=\"#d81b60\"/></marker></defs>\n" +
	       w.body + text + "</svg>\n";
}

// A length near x of the form 1, 2 or 5 × 10^k.
double nice_length(double x)
{
	if (!(x > 0) || !std::isfinite(x))
		return 1;
	const double p = std::pow(10.0, std::floor(std::log10(x)));
	const double m = x / p;
	return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

void write_file(const std::string &path, const std::string &text)
{
	std::FILE *f = std::fopen(path.c_str(), "wb");
	if (!f)
		throw std::runtime_error(path + ": " + std::strerror(errno));
	const size_t n = std::fwrite(text.data(), 1, text.size(), f);
	const int err = errno;
	if (std::fclose(f) != 0 || n != text.size())
		throw std::runtime_error(path + ": write error: " + std::strerror(err ? err : EIO));
}

}  // namespace html

}  // namespace lmscal
