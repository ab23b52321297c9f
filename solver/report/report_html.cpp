// SPDX-License-Identifier: BSD-2-Clause
// report_html.cpp — the HTML reports: one page, inline CSS and inline SVG,
// nothing fetched from elsewhere, so the file can be mailed or archived with
// the version it describes.  Drawings are in the vehicle frame: the roof
// points come from the TS via vehicle -> TS, the scanner's axes from the
// extrinsics, the common points (sphere centres, feature point) from the TS.
#include "report_html.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "export.hpp"
#include "frames.hpp"
#include "html.hpp"
#include "report_network.hpp"
#include "report_van.hpp"
#include "report_text.hpp"
#include "store.hpp"
#include "vehicle.hpp"

namespace lmscal {

using namespace html;

namespace {

// One projection of the scene: axes (a, b) of the vehicle frame, e.g. X–Y.
std::string draw_view(const VehicleScene &s, int a, int b, const char *title)
{
	static const char *axis_name[3] = {"X", "Y", "Z"};
	std::vector<Eigen::Vector2d> pts;
	auto P = [&](const Eigen::Vector3d &p) { return Eigen::Vector2d(p[a], p[b]); };
	pts.push_back(Eigen::Vector2d(0, 0));
	for (const auto &kv : s.roof)
		pts.push_back(P(kv.second));
	for (const auto &kv : s.common)
		pts.push_back(P(kv.second));
	pts.push_back(P(s.scanner_origin));
	View w = fit_view(pts, 720, 480);
	const double span = std::max(w.u1 - w.u0, w.v1 - w.v0);
	const double axis_len = nice_length(0.12 * span);

	// Vehicle axes at the origin (on the front antenna's axis).
	line(w, 0, 0, axis_len, 0, "#555", 1.2, "arrow");
	label(w, axis_len, 0, axis_name[a], "#555", 4, 12);
	line(w, 0, 0, 0, axis_len, "#555", 1.2, "arrow");
	label(w, 0, axis_len, axis_name[b], "#555", 4, 0);
	label(w, 0, 0, "O (vehicle)", "#555", 6, 14);

	// Roof points; the two antennas lie on the vehicle's X–Z plane by the
	// frame's definition (docs/method.md §6), so |Y| of a few cm marks them.
	for (const auto &kv : s.roof) {
		const Eigen::Vector2d q = P(kv.second);
		const bool antenna = std::fabs(kv.second[1]) < 0.02;
		if (antenna) {
			const double x = w.px(q[0]), y = w.py(q[1]);
			w.body += "<path d=\"M" + n1(x) + "," + n1(y - 7) + " L" + n1(x - 6) + "," + n1(y + 5) + " L" +
				  n1(x + 6) + "," + n1(y + 5) + " z\" fill=\"#f0a030\" stroke=\"#805010\"/>\n";
			w.obstacles.push_back({x - 6, y - 7, x + 6, y + 5});
			label(w, q[0], q[1], kv.first + " (antenna)", "#805010", 8, -6);
		} else {
			dot(w, q[0], q[1], 3.5, "#888", "#444");
			label(w, q[0], q[1], kv.first, "#444");
		}
	}

	// Scanner frame from the extrinsics.
	static const char *colour[3] = {"#c62828", "#2e7d32", "#1565c0"};
	static const char *sname[3] = {"xS", "yS", "zS"};
	const Eigen::Vector2d o = P(s.scanner_origin);
	for (int k = 0; k < 3; k++) {
		const Eigen::Vector2d e = P(s.scanner_origin + axis_len * s.scanner_axes.col(k));
		line(w, o[0], o[1], e[0], e[1], colour[k], 2.0);
		label(w, e[0], e[1], sname[k], colour[k], 3, 4);
	}
	dot(w, o[0], o[1], 3, "#000", "#000");
	label(w, o[0], o[1], "scanner", "#000", -50, 16);

	// Common points with their residual vectors, exaggerated.
	double max_res = 0;
	for (const auto &d : s.residual_m)
		max_res = std::max(max_res, Eigen::Vector2d(d[a], d[b]).norm());
	const double bar_m = nice_length(std::max(max_res, 1e-4));
	const double exaggeration = 0.08 * span / bar_m;
	for (size_t i = 0; i < s.common.size(); i++) {
		const Eigen::Vector2d q = P(s.common[i].second);
		const double r_px = std::max(2.0, s.sphere_radius_m * w.scale);
		w.body += "<circle cx=\"" + n1(w.px(q[0])) + "\" cy=\"" + n1(w.py(q[1])) + "\" r=\"" + n1(r_px) +
			  "\" fill=\"#bbdefb\" fill-opacity=\"0.6\" stroke=\"#1565c0\"/>\n";
		w.obstacles.push_back({w.px(q[0]) - r_px, w.py(q[1]) - r_px, w.px(q[0]) + r_px, w.py(q[1]) + r_px});
		label(w, q[0], q[1], s.common[i].first, "#0d47a1", r_px * 0.7 + 3, -r_px * 0.7 - 2);
		const Eigen::Vector2d d(s.residual_m[i][a], s.residual_m[i][b]);
		if (d.norm() > 0) {
			const Eigen::Vector2d e = q + exaggeration * d;
			line(w, q[0], q[1], e[0], e[1], "#d81b60", 1.8, "arrowres");
		}
	}
	// Scale bars in a strip below the drawing, where no point can hide them:
	// the residual vectors' on the left, the drawing's on the right, or on a
	// second line when a narrow drawing leaves no room for both.
	double strip_y = w.height + 14;
	w.height += 28;
	auto bar = [&](double x0_px, double len_px, const char *ink, const std::string &text, bool text_left) {
		w.body += "<line x1=\"" + n1(x0_px) + "\" y1=\"" + n1(strip_y) + "\" x2=\"" + n1(x0_px + len_px) +
			  "\" y2=\"" + n1(strip_y) + "\" stroke=\"" + ink + "\" stroke-width=\"3\"/>\n";
		Label l;
		l.text = text;
		l.color = ink;
		l.fixed = true;
		const Box bb = label_box(l, 0, 0);
		l.x = text_left ? x0_px - 6 - (bb.x1 - bb.x0 - 2) : x0_px + len_px + 6;
		l.y = strip_y + 4;
		l.ax = l.x;
		l.ay = l.y;
		w.labels.push_back(l);
		return label_box(l, l.x, l.y);
	};
	const Box left = bar(w.margin, exaggeration * bar_m * w.scale, "#d81b60",
			     "residual " + fx(bar_m * 1000, bar_m < 0.001 ? 1 : 0) + " mm (drawn ×" + fx(exaggeration, 0) +
				     ")", false);
	const double sb = nice_length(0.2 * (w.u1 - w.u0));
	const std::string sb_text = fx(sb, sb < 1 ? 1 : 0) + " m";
	Label probe;
	probe.text = sb_text;
	const Box pb = label_box(probe, 0, 0);
	if (w.width - w.margin - sb * w.scale - 6 - (pb.x1 - pb.x0) < left.x1 + 8) {
		strip_y += 18;
		w.height += 18;
	}
	bar(w.width - w.margin - sb * w.scale, sb * w.scale, "#333", sb_text, true);
	return svg_close(w, title);
}

std::string pose_rows(const char *name, const PoseEstimate &p)
{
	const Pose &v = p.value, &s = p.sigma;
	std::string h = "<tr><td class=\"l\">" + std::string(name) + "</td><td>" + fx(v.x_m, 4) + "</td><td>" +
			fx(v.y_m, 4) + "</td><td>" + fx(v.z_m, 4) + "</td><td>" + fx(wrap360(v.alpha_deg), 4) +
			"</td><td>" + fx(wrap360(v.beta_deg), 4) + "</td><td>" + fx(wrap360(v.gamma_deg), 4) +
			"</td></tr>\n";
	h += "<tr class=\"sigma\"><td class=\"l\">σ</td><td>" + fx(s.x_m * 1000, 2) + " mm</td><td>" +
	     fx(s.y_m * 1000, 2) + " mm</td><td>" + fx(s.z_m * 1000, 2) + " mm</td><td>" + fx(s.alpha_deg, 4) +
	     "</td><td>" + fx(s.beta_deg, 4) + "</td><td>" + fx(s.gamma_deg, 4) + "</td></tr>\n";
	return h;
}

// Settings that are switches, stored as 0/1 numbers.
std::string setting_text(const std::string &key, double v)
{
	if (key == "covariance_a_posteriori" || key == "heading_platform" || key == "scale_estimated")
		return v != 0 ? "yes" : "no";
	return fx(v, 6);
}

std::string item_number(const CheckItem &it, double v)
{
	const int decimals = it.unit == "m" ? 4 : it.unit == "deg" ? 3 : it.unit == "mm" ? 1 : 3;
	return fx(v, decimals) + (it.unit.empty() ? "" : it.unit == "deg" ? "°" : " " + it.unit);
}

// Every check with what it compared: each quantity's value beside its
// accepted interval, the source of the limits, and the verdict in words.
std::string checks_table(const SolveResult &r)
{
	std::string h = "<h2>Checks</h2>\n<table class=\"checks\">\n<tr><th class=\"l\">check</th>"
			"<th class=\"l\">quantity</th><th>value</th><th>accepted</th><th class=\"l\">result</th></tr>\n";
	for (const Check &c : r.checks) {
		const size_t rows = c.items.size() + 1;
		h += "<tr><td class=\"l\" rowspan=\"" + std::to_string(rows) + "\"><b>" + html_escape(c.name) +
		     "</b></td><td class=\"l\" colspan=\"3\">" + html_escape(c.message) +
		     (c.basis.empty() ? std::string() : "<br/><small>limits: " + html_escape(c.basis) + "</small>") +
		     "</td><td class=\"l " + (c.ok ? "ok\">ok" : "fail\">FAIL") + "</td></tr>\n";
		for (const CheckItem &it : c.items) {
			const bool lo = std::isfinite(it.lo), hi = std::isfinite(it.hi);
			std::string acc = lo && hi ? "[" + item_number(it, it.lo) + ", " + item_number(it, it.hi) + "]"
					  : hi ? "≤ " + item_number(it, it.hi)
					  : lo ? "≥ " + item_number(it, it.lo) : std::string("not checked");
			h += "<tr class=\"item\"><td class=\"l\">" + html_escape(it.name) + "</td><td>" +
			     item_number(it, it.value) + "</td><td>" + acc + "</td><td class=\"l" +
			     (!lo && !hi ? "\">–" : it.ok ? " ok\">ok" : " fail\">FAIL") + "</td></tr>\n";
		}
	}
	h += "</table>\n";
	return h;
}

std::string join_ids(const std::vector<std::string> &ids)
{
	std::string o;
	for (const auto &i : ids)
		o += (o.empty() ? "" : ", ") + i;
	return o;
}

// Per common point: where its scanner-frame value came from (the daemon's
// fix with its scans, points, fit RMS, sigmas and quality, or the file row),
// the sigma the fit assumed, and the residual it ended with.
std::string evidence_table(const SolveResult &r)
{
	if (r.points.empty())
		return "";
	std::string h = "<h2>Evidence per common point</h2>\n<table class=\"evidence\">\n"
			"<tr><th class=\"l\">point</th><th class=\"l\">from</th><th class=\"l\">fix (merged ids)</th>"
			"<th>scans</th><th>scan counters</th><th>points / scan</th><th>fit RMS (mm)</th>"
			"<th>σ<sub>x</sub> σ<sub>y</sub> σ<sub>z</sub> (mm)</th><th>σ used (mm)</th>"
			"<th class=\"l\">quality, state</th><th class=\"l\">time (UTC)</th><th>|v| (mm)</th><th>w</th></tr>\n";
	for (const CommonPoint &c : r.points) {
		const PointEvidence &e = c.evidence;
		const Residual *res = nullptr;
		for (const Residual &x : r.residuals)
			if (x.id == c.id)
				res = &x;
		auto sig3 = [](const double v[3]) {
			return fx(v[0] * 1000, 2) + " " + fx(v[1] * 1000, 2) + " " + fx(v[2] * 1000, 2);
		};
		h += "<tr><td class=\"l\">" + html_escape(c.id) + "</td>";
		if (e.kind.empty()) {
			h += "<td class=\"l\" colspan=\"10\">not recorded (a version written before evidence was kept)</td>";
		} else if (e.kind == "sphere") {
			h += "<td class=\"l\">results log <code>" + html_escape(e.source) + "</code></td><td class=\"l\">" +
			     html_escape(e.scanner) + " #" + html_escape(e.fix_id) +
			     (e.merged_ids.size() > 1 ? " (" + html_escape(join_ids(e.merged_ids)) + ")" : std::string()) +
			     "</td><td>" + std::to_string(e.scans) + "</td><td>" + std::to_string(e.first_scan) + "–" +
			     std::to_string(e.last_scan) + "</td><td>" + fx(e.points_per_scan, 1) + "</td><td>" +
			     fx(e.rms_m * 1000, 1) + "</td><td>" + sig3(e.sigma_m) + "</td><td>" + sig3(e.sigma_used_m) +
			     "</td><td class=\"l" + (e.quality == "poor" ? " fail" : "") + "\">" + html_escape(e.quality) +
			     ", " + html_escape(e.state) + "</td><td class=\"l\">" + html_escape(evidence_time_span(e)) + "</td>";
		} else {
			h += std::string("<td class=\"l\">") + (e.kind == "points" ? "points file" : "vehicle file") +
			     " <code>" + html_escape(e.source) + "</code></td><td class=\"l\">–</td><td>–</td><td>–</td>"
			     "<td>–</td><td>–</td><td>–</td><td>" + sig3(e.sigma_used_m) + "</td><td class=\"l\">–</td>"
			     "<td class=\"l\">–</td>";
		}
		h += "<td>" + (res ? fx(res->norm_mm, 1) : std::string("–")) + "</td><td>" +
		     (res ? fx(res->standardised, 2) : std::string("–")) + "</td></tr>\n";
	}
	h += "</table>\n<p>σ<sub>x,y,z</sub>: the daemon's standard errors of the fused centre; σ used: what the "
	     "fit assumed (the daemon's, raised to the vehicle file's floor, or the file's stated precision). "
	     "Scan counters: the device's counters of the first and last scan fused. |v|, w: the point's "
	     "residual (TS frame) and its largest standardised residual.</p>\n";
	return h;
}

}  // namespace

std::string report_html_solve(const SolveResult &r, const std::string &extra_html)
{
	const std::string title = "lmscal: scanner " + r.scanner +
				  (r.version ? ", " + store_version_label(r.version) : std::string());
	std::string h = page_head(title);
	h += "<h1>Extrinsic calibration of scanner " + html_escape(r.scanner) + "</h1>\n";
	h += std::string("<p class=\"banner ") + (r.flagged ? "fail\">FLAGGED: a check failed" : "ok\">accepted") +
	     "</p>\n";
	h += "<p>Version " + html_escape(store_version_label(r.version)) + " (supersedes " +
	     html_escape(store_version_label(r.supersedes)) + "), computed " + html_escape(r.time_utc) +
	     " by lmscal " + html_escape(r.software_version) + ". Scale " + fx(r.scale, 6) +
	     (r.scale_estimated ? " (estimated)" : " (fixed)") + ".</p>\n";

	h += "<h2>Result</h2>\n<table>\n<tr><th class=\"l\">transform</th><th>x (m)</th><th>y (m)</th>"
	     "<th>z (m)</th><th>α (°)</th><th>β (°)</th><th>γ (°)</th></tr>\n";
	h += pose_rows("vehicle → TS", r.vehicle_to_ts);
	h += pose_rows("scanner → TS", r.scanner_to_ts);
	h += pose_rows("scanner → vehicle (extrinsics)", r.extrinsics);
	h += "</table>\n<p>p<sub>target</sub> = (x, y, z) + R3(γ)·R2(β)·R1(α)·p<sub>source</sub>; "
	     "angles in [0°, 360°).</p>\n";

	h += checks_table(r);

	h += "<h2>Residuals</h2>\n<table>\n<tr><th class=\"l\">point</th><th>dx (mm)</th><th>dy (mm)</th>"
	     "<th>dz (mm)</th><th>|d| (mm)</th><th>w</th></tr>\n";
	for (const Residual &e : r.residuals)
		h += "<tr><td class=\"l\">" + html_escape(e.id) + "</td><td>" + fx(e.dx_mm, 1) + "</td><td>" +
		     fx(e.dy_mm, 1) + "</td><td>" + fx(e.dz_mm, 1) + "</td><td>" + fx(e.norm_mm, 1) + "</td><td>" +
		     fx(e.standardised, 2) + "</td></tr>\n";
	h += "</table>\n<p>Observed − fitted in the TS frame. RMS " + fx(r.rms_mm, 2) + " mm, σ0 " +
	     fx(r.sigma0, 3) + ", redundancy " + std::to_string(r.redundancy) + ".</p>\n";

	const VehicleScene s = vehicle_scene(r);
	h += "<h2>Plan view (vehicle X–Y)</h2>\n";
	h += draw_view(s, 0, 1, "plan view, vehicle frame X-Y");
	h += "<h2>Side view (vehicle X–Z)</h2>\n";
	h += draw_view(s, 0, 2, "side view, vehicle frame X-Z");
	h += "<p>Grey: roof points; orange: antennas; blue circles: common points (sphere centres and "
	     "the feature point, as the TS saw them) drawn at the sphere radius; red/green/blue: the "
	     "scanner's x, y, z axes from the extrinsics; magenta: residual vectors, exaggerated.</p>\n";
	h += report_network_html(r.network);
	h += extra_html;

	if (!r.points.empty()) {
		h += "<h2>Common points</h2>\n<table>\n<tr><th class=\"l\">point</th><th>x<sub>S</sub></th>"
		     "<th>y<sub>S</sub></th><th>z<sub>S</sub></th><th>X<sub>T</sub></th><th>Y<sub>T</sub></th>"
		     "<th>Z<sub>T</sub></th></tr>\n";
		for (const CommonPoint &c : r.points)
			h += "<tr><td class=\"l\">" + html_escape(c.id) + "</td><td>" + fx(c.scanner[0], 4) + "</td><td>" +
			     fx(c.scanner[1], 4) + "</td><td>" + fx(c.scanner[2], 4) + "</td><td>" + fx(c.ts[0], 4) +
			     "</td><td>" + fx(c.ts[1], 4) + "</td><td>" + fx(c.ts[2], 4) + "</td></tr>\n";
		h += "</table>\n";
	}
	h += evidence_table(r);
	if (!r.inputs.empty()) {
		h += "<h2>Inputs</h2>\n<table>\n<tr><th class=\"l\">role</th><th class=\"l\">file</th>"
		     "<th class=\"l\">SHA-256</th></tr>\n";
		for (const InputFile &f : r.inputs)
			h += "<tr><td class=\"l\">" + html_escape(f.role) + "</td><td class=\"l\">" + html_escape(f.path) +
			     "</td><td class=\"l\"><code>" + html_escape(f.sha256) + "</code></td></tr>\n";
		h += "</table>\n";
	}
	if (!r.input_notes.empty()) {
		h += "<h2>Notes on the inputs</h2>\n<ul>\n";
		for (const auto &n : r.input_notes)
			h += "<li>" + html_escape(n) + "</li>\n";
		h += "</ul>\n";
	}
	if (!r.settings.empty()) {
		h += "<h2>Settings</h2>\n<table>\n";
		for (const auto &kv : r.settings)
			h += "<tr><td class=\"l\">" + html_escape(kv.first) + "</td><td>" + setting_text(kv.first, kv.second) +
			     "</td></tr>\n";
		h += "</table>\n";
	}
	h += "</body>\n</html>\n";
	return h;
}

void report_html_write(const std::string &path, const SolveResult &r)
{
	write_file(path, report_html_solve(r));
}

void report_html_solve_write(const std::string &path, const SolveResult &r, const std::string &extra_html)
{
	write_file(path, report_html_solve(r, extra_html));
}

std::string report_html_van(const VanReport &v, const std::vector<std::string> &extra_html)
{
	std::string h = page_head("lmscal: the van's scanners, solve " + v.solve_id);
	h += "<h1>Extrinsic calibration of the van's scanners</h1>\n";
	h += report_van_html(v);
	for (size_t i = 0; i < v.results.size(); ++i) {
		// Each scanner's page without its head and the network, which is
		// shown once below; its headings one level down.
		SolveResult one = *v.results[i];
		one.network.present = false;
		std::string page = report_html_solve(one, i < extra_html.size() ? extra_html[i] : std::string());
		const size_t b = page.find("<h1>"), e = page.rfind("</body>");
		page = page.substr(b, e - b);
		for (const char *tag : {"h2", "h1"}) {
			const std::string t(tag), down = tag[1] == '1' ? "h2" : "h3";
			for (size_t at = 0; (at = page.find("<" + t + ">", at)) != std::string::npos;)
				page.replace(at, t.size() + 2, "<" + down + ">");
			for (size_t at = 0; (at = page.find("</" + t + ">", at)) != std::string::npos;)
				page.replace(at, t.size() + 3, "</" + down + ">");
		}
		h += "<hr/>\n" + page;
	}
	if (!v.results.empty())
		h += "<hr/>\n" + report_network_html(v.results.front()->network);
	h += "</body>\n</html>\n";
	return h;
}

void report_html_van_write(const std::string &path, const VanReport &v, const std::vector<std::string> &extra_html)
{
	write_file(path, report_html_van(v, extra_html));
}

// ---- repeatability ---------------------------------------------------------

namespace {

// One strip chart: each run's deviation from the mean, with the ±1 σ band.
std::string deviation_chart(const RepeatSummary &s, int k, const char *name, const char *unit)
{
	const size_t n = s.runs.size();
	// Deviations from the mean on the unwrapped branch: difference from the
	// first run minus the mean difference.
	double mean_d = 0;
	for (size_t i = 0; i < n; i++)
		mean_d += s.differences[i][k];
	mean_d /= (double)n;
	std::vector<double> dev(n);
	double lim = s.std_dev[k];
	for (size_t i = 0; i < n; i++) {
		dev[i] = s.differences[i][k] - mean_d;
		lim = std::max(lim, std::fabs(dev[i]));
	}
	if (!(lim > 0))
		lim = 1;
	lim *= 1.25;
	const double W = 340, H = 160, ml = 56, mr = 12, mt = 22, mb = 26;
	auto X = [&](size_t i) { return ml + (n == 1 ? 0.5 : (double)i / (double)(n - 1)) * (W - ml - mr); };
	auto Y = [&](double d) { return mt + (lim - d) / (2 * lim) * (H - mt - mb); };
	std::string g = "<svg width=\"340\" height=\"160\" viewBox=\"0 0 340 160\" role=\"img\">\n<title>" +
			std::string(name) + " deviation from the mean</title>\n";
	g += "<rect x=\"" + n1(ml) + "\" y=\"" + n1(Y(s.std_dev[k])) + "\" width=\"" + n1(W - ml - mr) +
	     "\" height=\"" + n1(Y(-s.std_dev[k]) - Y(s.std_dev[k])) + "\" fill=\"#e3f2fd\"/>\n";
	g += "<line x1=\"" + n1(ml) + "\" y1=\"" + n1(Y(0)) + "\" x2=\"" + n1(W - mr) + "\" y2=\"" + n1(Y(0)) +
	     "\" stroke=\"#1565c0\"/>\n";
	g += "<text x=\"4\" y=\"14\">" + std::string(name) + " − mean (" + unit + "), band ±1σ = ±" +
	     fx(s.std_dev[k], k < 3 ? 2 : 4) + "</text>\n";
	g += "<text x=\"4\" y=\"" + n1(Y(lim / 1.25) + 4) + "\">+" + fx(lim / 1.25, k < 3 ? 2 : 4) + "</text>\n";
	g += "<text x=\"4\" y=\"" + n1(Y(-lim / 1.25) + 4) + "\">−" + fx(lim / 1.25, k < 3 ? 2 : 4) + "</text>\n";
	for (size_t i = 0; i < n; i++) {
		g += "<circle cx=\"" + n1(X(i)) + "\" cy=\"" + n1(Y(dev[i])) + "\" r=\"4\" fill=\"#d81b60\"/>\n";
		g += "<text x=\"" + n1(X(i) - 10) + "\" y=\"" + n1(H - 8) + "\">" + html_escape(s.runs[i].name) +
		     "</text>\n";
	}
	g += "</svg>\n";
	return g;
}

}  // namespace

std::string report_html_repeat(const RepeatSummary &s, const std::string &title)
{
	std::string h = page_head("lmscal repeatability: " + title);
	h += "<h1>Repeatability: " + html_escape(title) + "</h1>\n";
	h += "<p>" + std::to_string(s.runs.size()) +
	     " runs of the scanner → vehicle transform. Differences from the first run (translations "
	     "in mm, angles in degrees wrapped to (−180°, 180°]), sample standard deviations (n − 1) "
	     "and the adopted mean, angles unwrapped onto one branch.</p>\n";
	static const char *head = "<th>x</th><th>y</th><th>z</th><th>α</th><th>β</th><th>γ</th>";
	h += "<h2>Runs</h2>\n<table>\n<tr><th class=\"l\">run</th>" + std::string(head) + "</tr>\n";
	for (const RepeatRun &r : s.runs)
		h += "<tr><td class=\"l\">" + html_escape(r.name) + "</td><td>" + fx(r.pose.x_m, 4) + "</td><td>" +
		     fx(r.pose.y_m, 4) + "</td><td>" + fx(r.pose.z_m, 4) + "</td><td>" + fx(wrap360(r.pose.alpha_deg), 4) +
		     "</td><td>" + fx(wrap360(r.pose.beta_deg), 4) + "</td><td>" + fx(wrap360(r.pose.gamma_deg), 4) +
		     "</td></tr>\n";
	h += "<tr><td class=\"l\"><b>mean</b></td><td>" + fx(s.mean.x_m, 4) + "</td><td>" + fx(s.mean.y_m, 4) +
	     "</td><td>" + fx(s.mean.z_m, 4) + "</td><td>" + fx(s.mean.alpha_deg, 4) + "</td><td>" +
	     fx(s.mean.beta_deg, 4) + "</td><td>" + fx(s.mean.gamma_deg, 4) + "</td></tr>\n</table>\n"
	     "<p>m and degrees.</p>\n";
	h += "<h2>Differences from " + html_escape(s.runs[0].name) +
	     "</h2>\n<table>\n<tr><th class=\"l\">run</th><th>dx (mm)</th><th>dy (mm)</th><th>dz (mm)</th>"
	     "<th>dα (°)</th><th>dβ (°)</th><th>dγ (°)</th></tr>\n";
	for (size_t i = 0; i < s.runs.size(); i++) {
		h += "<tr><td class=\"l\">" + html_escape(s.runs[i].name) + "</td>";
		for (int k = 0; k < 6; k++)
			h += "<td>" + fx(s.differences[i][k], k < 3 ? 2 : 4) + "</td>";
		h += "</tr>\n";
	}
	h += "<tr><td class=\"l\"><b>std (n − 1)</b></td>";
	for (int k = 0; k < 6; k++)
		h += "<td>" + fx(s.std_dev[k], k < 3 ? 2 : 4) + "</td>";
	h += "</tr>\n</table>\n";
	h += "<h2>Runs against their mean</h2>\n<div>\n";
	static const char *names[6] = {"x", "y", "z", "α", "β", "γ"};
	for (int k = 0; k < 6; k++)
		h += deviation_chart(s, k, names[k], k < 3 ? "mm" : "°");
	h += "</div>\n</body>\n</html>\n";
	return h;
}

void report_html_repeat_write(const std::string &path, const RepeatSummary &s, const std::string &title)
{
	write_file(path, report_html_repeat(s, title));
}

}  // namespace lmscal
