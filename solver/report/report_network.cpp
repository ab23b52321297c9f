// SPDX-License-Identifier: BSD-2-Clause
// report_network.cpp — the survey network in the text and HTML reports (see
// report_network.hpp).  Residuals are shown in the units a surveyor reads:
// arc seconds for directions and zenith angles, millimetres for distances.
#include "report_network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "html.hpp"
#include "report_text.hpp"

namespace lmscal {

namespace {

bool is_angle(const NetObsSummary &o)
{
	return o.kind != "sd";
}

// A residual or MDB in arc seconds (angles, given in degrees) or mm.
double shown(const NetObsSummary &o, double v)
{
	return is_angle(o) ? v * 3600.0 : v * 1e3;
}

const char *unit_of(const NetObsSummary &o)
{
	return is_angle(o) ? "\"" : "mm";
}

std::string place(const NetObsSummary &o)
{
	return o.file + ":" + std::to_string(o.line);
}

int rejected_count(const NetworkSummary &n)
{
	int k = 0;
	for (const NetObsSummary &o : n.observations)
		k += o.rejected;
	return k;
}

std::string summary_line(const NetworkSummary &n)
{
	char buf[240];
	std::snprintf(buf, sizeof buf, "%zu set-up(s), %zu readings (%d rejected), redundancy %d, sigma0 %s",
		      n.setups.size(), n.observations.size(), rejected_count(n), n.redundancy,
		      fixed_text(n.sigma0, 3, false, "-").c_str());
	return buf;
}

// The readings not rejected, largest |w| first.
std::vector<const NetObsSummary *> by_w(const NetworkSummary &n)
{
	std::vector<const NetObsSummary *> v;
	for (const NetObsSummary &o : n.observations)
		if (!o.rejected)
			v.push_back(&o);
	std::stable_sort(v.begin(), v.end(), [](const NetObsSummary *a, const NetObsSummary *b) {
		return std::fabs(a->w) > std::fabs(b->w);
	});
	return v;
}

// The instrument's errors as both faces showed them, in arc seconds.
std::string instrument_text(const NetworkSummary &n)
{
	static const char *const names[3] = {"collimation", "tilting axis", "vertical index"};
	std::string s = "instrument errors (from both faces):";
	bool any = false;
	for (int k = 0; k < 3; ++k) {
		if (!n.instrument_estimated[k])
			continue;
		s += std::string(any ? "," : "") + " " + names[k] + " " + fixed_text(n.instrument_deg[k] * 3600, 1, true, "-") +
		     "\" ± " + fixed_text(n.instrument_sigma_deg[k] * 3600, 1, false, "-") + "\"";
		any = true;
	}
	return any ? s : "instrument errors: not estimated (no target read in both faces)";
}

}  // namespace

std::string report_network_text(const NetworkSummary &n)
{
	if (!n.present)
		return "";
	std::string s = "survey network (raw readings adjusted as one network): " + summary_line(n) + "\n";
	s += "datum: " + n.datum + "\n";
	s += "variance components: hz " + fixed_text(n.variance_component[0], 3, false, "-") + ", v " +
	     fixed_text(n.variance_component[1], 3, false, "-") + ", sd " +
	     fixed_text(n.variance_component[2], 3, false, "-") + " (1 when the instrument block holds)\n";
	s += instrument_text(n) + "\n";
	s += "set-up            station x (m)   y (m)       z (m)     sigma (mm)           orientation (deg)\n";
	for (const NetSetupSummary &u : n.setups) {
		char buf[240];
		std::snprintf(buf, sizeof buf, "%-14s %12.4f %11.4f %9.4f   %5s %5s %5s   %11.5f %s\n", u.id.c_str(),
			      u.xyz[0], u.xyz[1], u.xyz[2],
			      u.station_fixed ? "fixed" : fixed_text(u.sigma_xyz[0] * 1e3, 2, false, "-").c_str(),
			      u.station_fixed ? "" : fixed_text(u.sigma_xyz[1] * 1e3, 2, false, "-").c_str(),
			      u.station_fixed ? "" : fixed_text(u.sigma_xyz[2] * 1e3, 2, false, "-").c_str(),
			      u.orientation_deg,
			      u.orientation_fixed ? "(fixed)"
						  : ("± " + fixed_text(u.sigma_orientation_deg * 3600, 1, false, "-") + "\"").c_str());
		s += buf;
	}
	for (const std::string &r : n.notes)
		s += "rejected: " + r + "\n";
	const auto w = by_w(n);
	if (!w.empty()) {
		s += "largest normalised residuals kept:\n";
		for (size_t i = 0; i < w.size() && i < 3; ++i) {
			const NetObsSummary &o = *w[i];
			char buf[240];
			std::snprintf(buf, sizeof buf, "  %s: %s of %s from set-up %d, w %.2f, residual %.2f %s, MDB %s %s\n",
				      place(o).c_str(), o.kind.c_str(), o.point.c_str(), o.setup, o.w, shown(o, o.residual),
				      unit_of(o), fixed_text(shown(o, o.mdb), 1, false, "-").c_str(), unit_of(o));
			s += buf;
		}
	}
	return s;
}

namespace {

// The plan view of the network in the TS frame: east to the right, north
// up; rays from each set-up to what it read, points with their horizontal
// error ellipses exaggerated to be seen.
std::string network_plan(const NetworkSummary &n)
{
	using namespace html;
	std::map<std::string, Eigen::Vector2d> at;   // (east, north)
	std::vector<Eigen::Vector2d> pts;
	for (const NetPointSummary &p : n.points) {
		at[p.id] = Eigen::Vector2d(p.xyz[1], p.xyz[0]);
		pts.push_back(at[p.id]);
	}
	for (const NetSetupSummary &u : n.setups)
		pts.emplace_back(u.xyz[1], u.xyz[0]);
	View w = fit_view(pts, 640, 520);
	// Rays, once per set-up and point.
	std::map<std::pair<int, std::string>, bool> rejected_only;
	for (const NetObsSummary &o : n.observations) {
		auto key = std::make_pair(o.setup, o.point);
		auto it = rejected_only.find(key);
		rejected_only[key] = (it == rejected_only.end() || it->second) && o.rejected;
	}
	for (const auto &kv : rejected_only) {
		const NetSetupSummary &u = n.setups[(size_t)kv.first.first - 1];
		auto p = at.find(kv.first.second);
		if (p == at.end())
			continue;
		line(w, u.xyz[1], u.xyz[0], p->second.x(), p->second.y(), kv.second ? "#d81b60" : "#c8c8c8", 0.6);
	}
	// Ellipses: the largest semi-axis drawn at 12 px.  The closed form of
	// the 2 x 2 eigenproblem (computeDirect) is exact enough for a drawing;
	// the iterative solver's 2 x 2 instantiation costs 7 s of compile time.
	const auto horizontal = [](const NetPointSummary &p) {
		Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
		es.computeDirect((Eigen::Matrix2d() << p.cov[1][1], p.cov[1][0], p.cov[0][1], p.cov[0][0]).finished());
		return es;
	};
	double smax = 0;
	for (const NetPointSummary &p : n.points)
		smax = std::max(smax, std::sqrt(std::max(0.0, horizontal(p).eigenvalues()(1))));
	const double exaggeration = smax > 0 ? 12.0 / (smax * w.scale) : 1.0;
	for (const NetPointSummary &p : n.points) {
		const Eigen::Vector2d q = at[p.id];
		const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es = horizontal(p);
		const double a = std::sqrt(std::max(0.0, es.eigenvalues()(1))) * exaggeration * w.scale;
		const double b = std::sqrt(std::max(0.0, es.eigenvalues()(0))) * exaggeration * w.scale;
		const Eigen::Vector2d major = es.eigenvectors().col(1);
		// SVG's y runs down: the angle from the east axis turns sign.
		const double ang = -std::atan2(major.y(), major.x()) * 180.0 / M_PI;
		if (a > 0.3)
			w.body += "<ellipse cx=\"" + n1(w.px(q.x())) + "\" cy=\"" + n1(w.py(q.y())) + "\" rx=\"" +
				  fx(a, 2) + "\" ry=\"" + fx(std::max(b, 0.3), 2) + "\" transform=\"rotate(" + fx(ang, 1) +
				  " " + n1(w.px(q.x())) + " " + n1(w.py(q.y())) + ")\" fill=\"none\" stroke=\"#1e88e5\" "
				  "stroke-width=\"1\"/>\n";
		dot(w, q.x(), q.y(), 2.0, p.fixed ? "#222" : "#1e88e5", p.fixed ? "#222" : "#1e88e5");
		label(w, q.x(), q.y(), p.id, "#333");
	}
	for (const NetSetupSummary &u : n.setups) {
		const double x = w.px(u.xyz[1]), y = w.py(u.xyz[0]);
		w.body += "<path d=\"M" + n1(x) + "," + n1(y - 6) + " L" + n1(x + 5.5) + "," + n1(y + 4) + " L" +
			  n1(x - 5.5) + "," + n1(y + 4) + " z\" fill=\"#ef6c00\" stroke=\"#ef6c00\"/>\n";
		w.obstacles.push_back({x - 6, y - 7, x + 6, y + 5});
		label(w, u.xyz[1], u.xyz[0], u.id, "#ef6c00", 7, 12);
	}
	char note[160];
	std::snprintf(note, sizeof note, "error ellipses (1σ) × %.0f", exaggeration);
	w.body += "<text x=\"" + n1(w.margin) + "\" y=\"" + n1(w.height - 8) + "\" fill=\"#555\">" + note + "</text>\n";
	return svg_close(w, "survey network, plan view (east right, north up)");
}

}  // namespace

std::string report_network_html(const NetworkSummary &n)
{
	using namespace html;
	if (!n.present)
		return "";
	std::string h = "<h2>Survey network</h2>\n<p>Raw readings adjusted as one network: " +
			html_escape(summary_line(n)) + ". Datum: " + html_escape(n.datum) +
			". Variance components (1 when the instrument's stated precision holds): directions " +
			fx(n.variance_component[0], 3) + ", zenith angles " + fx(n.variance_component[1], 3) +
			", distances " + fx(n.variance_component[2], 3) + ". " + html_escape(instrument_text(n)) + ".</p>\n";
	h += network_plan(n);
	h += "<p>Orange: set-ups; blue: adjusted points with their horizontal error ellipses; black: known "
	     "points; grey: rays read; magenta: rays whose every reading was rejected.</p>\n";
	h += "<table>\n<tr><th class=\"l\">set-up</th><th class=\"l\">from</th><th>x (m)</th><th>y (m)</th>"
	     "<th>z (m)</th><th>σ x, y, z (mm)</th><th>orientation (°)</th><th>σ (\")</th></tr>\n";
	for (const NetSetupSummary &u : n.setups)
		h += "<tr><td class=\"l\">" + html_escape(u.id) + "</td><td class=\"l\"><code>" +
		     html_escape(u.file + ":" + std::to_string(u.line)) + "</code></td><td>" + fx(u.xyz[0], 4) +
		     "</td><td>" + fx(u.xyz[1], 4) + "</td><td>" + fx(u.xyz[2], 4) + "</td><td>" +
		     (u.station_fixed ? std::string("fixed")
				      : fx(u.sigma_xyz[0] * 1e3, 2) + ", " + fx(u.sigma_xyz[1] * 1e3, 2) + ", " +
					fx(u.sigma_xyz[2] * 1e3, 2)) +
		     "</td><td>" + fx(u.orientation_deg, 5) + "</td><td>" +
		     (u.orientation_fixed ? std::string("fixed") : fx(u.sigma_orientation_deg * 3600, 1)) + "</td></tr>\n";
	h += "</table>\n";
	if (!n.notes.empty()) {
		h += "<p class=\"fail\">Rejected by data snooping (one per pass, the largest |w| above the critical value):</p>\n<ul>\n";
		for (const std::string &r : n.notes)
			h += "<li><code>" + html_escape(r) + "</code></li>\n";
		h += "</ul>\n";
	}
	h += "<h2>Survey readings</h2>\n<table>\n<tr><th class=\"l\">where</th><th>set-up</th><th class=\"l\">point</th>"
	     "<th class=\"l\">kind</th><th>face</th><th>residual</th><th>w</th><th>r</th><th>MDB</th></tr>\n";
	for (const NetObsSummary &o : n.observations) {
		const std::string cls = o.rejected ? " class=\"fail\"" : std::fabs(o.w) > 3.29 ? " class=\"fail\"" : "";
		h += "<tr" + cls + "><td class=\"l\"><code>" + html_escape(place(o)) + "</code></td><td>" +
		     std::to_string(o.setup) + "</td><td class=\"l\">" + html_escape(o.point) + "</td><td class=\"l\">" +
		     o.kind + (o.rejected ? " (rejected)" : "") + "</td><td>" + (o.face2 ? "II" : "I") + "</td><td>" +
		     fx(shown(o, o.residual), 2) + " " + unit_of(o) + "</td><td>" + fx(o.w, 2) + "</td><td>" +
		     fx(o.redundancy, 3) + "</td><td>" + fx(shown(o, o.mdb), 1) + " " + unit_of(o) + "</td></tr>\n";
	}
	h += "</table>\n<p>Residual: as read − adjusted (face II as read). w: Baarda's normalised residual "
	     "(a priori σ0 = 1); r: redundancy number; MDB: the smallest error the w-test finds with 80 % "
	     "power at α0 = 0.001.</p>\n";
	return h;
}

}  // namespace lmscal
