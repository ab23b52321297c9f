// SPDX-License-Identifier: BSD-2-Clause
// test_solver_ground_report.cpp — the fused ground profile drawing and the
// ground check's HTML page.  Ray-cast scans of the parked van of
// tests/data/scenes/ground_*.yaml (ground 2.4 m down, tilted 0.26°, a wall
// at y = 8 m, σ_r = 7 mm): the page's tags balance, each scanner has its
// name, its verdict figures as `--json` rounds them and one point group of
// at most kGroundProfileMaxPoints; a scanner 10 mm high and rolled 0.5° is
// marked flagged.  The drawing's scale bars are checked against points at
// known heights, and the solve report's section is read from a recording
// written with the project's encoder.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "cloud_args.hpp"
#include "frames.hpp"
#include "ground.hpp"
#include "ground_report.hpp"
#include "recording.hpp"
#include "report_html.hpp"
#include "rigid.hpp"
#include "solver_fixture.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

// ---- the scene -------------------------------------------------------------

static const double kSigmaR = 0.007;
static const int kBeams = 1141;   // −5° … 185° in 0.1667° steps

static double beam_deg(int i) { return (-50000 + 1667.0 * i) * 1e-4; }

static Pose make_pose(double x, double y, double z, double a, double b, double g)
{
	return fixture_pose(x, y, z, a, b, g);
}

// The poses of tests/data/scenes/ground_{rear,left,right}.yaml.
static Pose scene_pose(const std::string &name)
{
	if (name == "rear")
		return make_pose(2.6, 0.0, -0.3, 30, 0, 270);
	if (name == "left")
		return make_pose(1.0, 0.9, 0.2, 20, 0, 225);
	return make_pose(1.0, -0.9, 0.2, 20, 0, 315);
}

// Ranges (m) of one scan of the ground and the wall; 0 = no echo.
static std::vector<double> cast(const Pose &truth, std::mt19937_64 &rng)
{
	const Eigen::Vector3d g_pt(0, 0, -2.4), g_n = Eigen::Vector3d(0.004, -0.002, 1).normalized();
	const Eigen::Vector3d w_pt(0, 8, 0), w_n(0, 1, 0);
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(truth);
	const Eigen::Matrix3d &R = vehicle_T_scanner.rotation();
	const Eigen::Vector3d &t = vehicle_T_scanner.translation();
	std::normal_distribution<double> noise(0.0, kSigmaR);
	std::vector<double> r(kBeams, 0.0);
	for (int i = 0; i < kBeams; ++i) {
		const Eigen::Vector3d d = R * scanner_point_from_polar(1.0, beam_deg(i));
		double best = 1e30;
		for (int k = 0; k < 2; ++k) {
			const Eigen::Vector3d &pt = k ? w_pt : g_pt, &n = k ? w_n : g_n;
			const double nd = n.dot(d);
			if (std::fabs(nd) < 1e-9)
				continue;
			const double rr = n.dot(pt - t) / nd;
			if (rr > 0 && rr < best)
				best = rr;
		}
		if (best < 40.0)
			r[i] = best + noise(rng);
	}
	return r;
}

// Scanner `name` scanning with its true pose, its points mapped with `used`,
// its ground line fitted.
static GroundScanner scanner(const std::string &name, const Pose &used, int scans, uint64_t seed)
{
	std::mt19937_64 rng(seed);
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(used);
	std::vector<Eigen::Vector3d> pts;
	for (int s = 0; s < scans; ++s) {
		const std::vector<double> r = cast(scene_pose(name), rng);
		for (int i = 0; i < kBeams; ++i)
			if (r[i] > 0)
				pts.push_back(vehicle_T_scanner * scanner_point_from_polar(r[i], beam_deg(i)));
	}
	GroundScanner g;
	g.name = name;
	std::string err;
	assert_int_equal(ground_fit_line(pts, GroundFitOptions{}, &g.line, &g.points, &err), 0);
	return g;
}

// ---- HTML checks -----------------------------------------------------------

// Every non-void element closed in order; returns the first problem or "".
static std::string tag_balance(const std::string &h)
{
	static const char *kVoid[] = {"meta", "br", "hr", "img", "input", "link"};
	std::vector<std::string> stack;
	std::size_t i = 0;
	while ((i = h.find('<', i)) != std::string::npos) {
		std::size_t e = h.find('>', i);
		if (e == std::string::npos)
			return "unterminated tag at " + std::to_string(i);
		std::string tag = h.substr(i + 1, e - i - 1);
		i = e + 1;
		if (tag.empty() || tag[0] == '!')
			continue;
		const bool closing = tag[0] == '/';
		const bool self = tag.back() == '/';
		std::string name = tag.substr(closing ? 1 : 0);
		name = name.substr(0, name.find_first_of(" \t\n/"));
		bool is_void = false;
		for (const char *v : kVoid)
			is_void = is_void || name == v;
		if (self || is_void)
			continue;
		if (!closing) {
			stack.push_back(name);
		} else {
			if (stack.empty() || stack.back() != name)
				return "</" + name + "> closes <" + (stack.empty() ? "" : stack.back()) + ">";
			stack.pop_back();
		}
	}
	return stack.empty() ? "" : "<" + stack.back() + "> never closed";
}

static std::size_t count(const std::string &h, const std::string &what)
{
	std::size_t n = 0;
	for (std::size_t i = h.find(what); i != std::string::npos; i = h.find(what, i + 1))
		++n;
	return n;
}

// The table row of one scanner (from <tr data-scanner="NAME" to </tr>).
static std::string row(const std::string &h, const std::string &name)
{
	const std::size_t a = h.find("<tr data-scanner=\"" + name + "\"");
	if (a == std::string::npos)
		return "";
	return h.substr(a, h.find("</tr>", a) - a);
}

static std::string fmt(double v, int decimals)
{
	char b[64];
	snprintf(b, sizeof b, "%.*f", decimals, v);
	return b;
}

// The d attribute of the point path of one scanner as (x, y) pairs.
static std::vector<std::pair<double, double>> drawn_points(const std::string &h, const std::string &name)
{
	std::vector<std::pair<double, double>> out;
	const std::size_t g = h.find("<g class=\"ground-scanner\" data-scanner=\"" + name + "\">");
	if (g == std::string::npos)
		return out;
	const std::size_t d = h.find("d=\"", h.find("class=\"ground-points\"", g));
	const std::string path = h.substr(d + 3, h.find('"', d + 3) - d - 3);
	const char *c = path.c_str();
	while (*c == 'M') {
		char *end;
		const double x = strtod(c + 1, &end);
		if (*end != ',')
			break;
		const double y = strtod(end + 1, &end);
		if (strncmp(end, "h0.1", 4) != 0)
			break;
		out.push_back({x, y});
		c = end + 4;
	}
	assert_true(*c == '\0');   // the whole path parsed
	return out;
}

// One element: its start tag, and the text of the element right after it.
struct Elem {
	std::string tag, next_text;
};

static std::vector<Elem> elements(const std::string &h, const std::string &name)
{
	std::vector<Elem> out;
	for (std::size_t i = h.find("<" + name + " "); i != std::string::npos; i = h.find("<" + name + " ", i + 1)) {
		Elem e;
		e.tag = h.substr(i, h.find('>', i) - i + 1);
		const std::size_t t = h.find('<', i + e.tag.size());
		if (t != std::string::npos && h.compare(t, 5, "<text") == 0) {
			const std::size_t a = h.find('>', t) + 1;
			e.next_text = h.substr(a, h.find("</text>", a) - a);
		}
		out.push_back(e);
	}
	return out;
}

static bool has(const std::string &tag, const std::string &attr_value)
{
	return tag.find(attr_value) != std::string::npos;
}

static double num_attr(const std::string &tag, const std::string &name)
{
	const std::size_t a = tag.find(" " + name + "=\"");
	assert_true(a != std::string::npos);
	return strtod(tag.c_str() + a + name.size() + 3, nullptr);
}

// The <td> contents of a table row.
static std::vector<std::string> cells(const std::string &r)
{
	std::vector<std::string> out;
	for (std::size_t i = r.find("<td"); i != std::string::npos; i = r.find("<td", i + 1)) {
		const std::size_t a = r.find('>', i) + 1;
		out.push_back(r.substr(a, r.find("</td>", a) - a));
	}
	return out;
}

// ---- tests -----------------------------------------------------------------

static void test_decimation_bounded_and_even(void **)
{
	GroundScanner g;
	g.name = "s";
	for (int i = 0; i < 10001; ++i)
		g.points.push_back(Eigen::Vector3d(0.001 * i, 0, 0));
	GroundProfile p = ground_profile_make(g, true);
	assert_true(p.points_vehicle.size() <= kGroundProfileMaxPoints);
	// Stride ceil(10001 / 2000) = 6: points 0, 6, 12, … (1667 of them).
	assert_int_equal(p.points_vehicle.size(), 1667);
	for (std::size_t k = 0; k < p.points_vehicle.size(); ++k)
		assert_true(std::fabs(p.points_vehicle[k].x() - 0.006 * double(k)) < 1e-12);
	g.points.resize(700);
	p = ground_profile_make(g, false);
	assert_int_equal(p.points_vehicle.size(), 700);
	assert_false(p.ok);
	p = ground_profile_make(g, true, 100);
	assert_int_equal(p.points_vehicle.size(), 100);
}

static void test_axis_horizontal_and_signed(void **)
{
	GroundPlane pl;
	pl.normal = Eigen::Vector3d(0.004, -0.002, 1).normalized();
	GroundLine l;
	l.direction = Eigen::Vector3d(0.3, -1.0, 0.05).normalized();
	Eigen::Vector3d a = ground_profile_axis(l, pl);
	assert_true(std::fabs(a.norm() - 1) < 1e-12);
	assert_true(std::fabs(a.dot(pl.normal)) < 1e-12);   // in the plane
	assert_true(a.y() > 0);                              // larger component (Y) positive
	// Same line, opposite direction: the same axis.
	l.direction = -l.direction;
	assert_true((ground_profile_axis(l, pl) - a).norm() < 1e-12);
	// Along X: X positive.
	l.direction = Eigen::Vector3d(-1, 0.2, 0).normalized();
	assert_true(ground_profile_axis(l, pl).x() > 0);
}

// Points on a line along X at xs (ascending, m), h0 mm above the plane at
// x = 0 and rising slope mm per m: on the drawing they lie on the fitted
// line, h × (px per mm of the vertical scale bar) above the zero line, their
// spacing × (px per m of the horizontal bar) apart, and the printed
// exaggeration is the ratio of the two scales.  The fitted line must not
// have its ends clipped to the strip (that would draw a wrong slope).
static void check_drawing_scales(double h0_mm, double slope_mm_per_m, const std::vector<double> &xs)
{
	GroundPlane pl;   // z = 0
	GroundScanner g;
	g.name = "solo";
	for (double x : xs)
		g.points.push_back(Eigen::Vector3d(x, 1.0, 1e-3 * (h0_mm + slope_mm_per_m * x)));
	g.line.centroid = Eigen::Vector3d(0, 1.0, 1e-3 * h0_mm);
	g.line.direction = Eigen::Vector3d(1.0, 0, 1e-3 * slope_mm_per_m).normalized();
	std::vector<GroundProfile> ps{ground_profile_make(g, true, xs.size())};
	const std::string h = ground_profile_svg(ps, pl, "test plane", 0.0);
	assert_string_equal(tag_balance(h).c_str(), "");

	// The zero line (dashed 6,3) and the scale bars (stroke-width 3.0).
	double y0 = -1, px_per_m = -1, px_per_mm = -1, exaggeration = -1, gl_y1 = -1, gl_y2 = -1;
	const std::string profile_svg = h.substr(0, h.find("</svg>"));   // not the plan view's bar
	for (const Elem &e : elements(profile_svg, "line")) {
		if (has(e.tag, "stroke-dasharray=\"6,3\""))
			y0 = num_attr(e.tag, "y1");
		if (has(e.tag, "class=\"ground-line\"")) {
			gl_y1 = num_attr(e.tag, "y1");
			gl_y2 = num_attr(e.tag, "y2");
		}
		if (!has(e.tag, "stroke=\"#333\" stroke-width=\"3.0\""))
			continue;
		const double x1 = num_attr(e.tag, "x1"), x2 = num_attr(e.tag, "x2");
		const double y1 = num_attr(e.tag, "y1"), y2 = num_attr(e.tag, "y2");
		double len;
		char unit[8] = "", rest[64] = "";
		int ex = 0;
		if (y1 == y2 && sscanf(e.next_text.c_str(), "%lf %7s", &len, unit) == 2 && !strcmp(unit, "m")) {
			px_per_m = (x2 - x1) / len;
		} else if (x1 == x2 &&
		           sscanf(e.next_text.c_str(), "%lf mm (heights drawn %63[^0-9]%d)", &len, rest, &ex) == 3) {
			px_per_mm = (y2 - y1) / len;
			exaggeration = ex;
		}
	}
	assert_true(y0 > 0 && px_per_m > 0 && px_per_mm > 0 && exaggeration > 0);
	assert_true(std::fabs(exaggeration - px_per_mm * 1000 / px_per_m) <= 0.5 + 0.01 * exaggeration);

	auto pts = drawn_points(h, "solo");
	// The outermost 1 % at each end is not drawn: xs[q0 … q1] are.
	const std::size_t n = xs.size();
	const std::size_t q0 = std::size_t(0.01 * double(n - 1)), q1 = std::size_t(0.99 * double(n - 1));
	assert_int_equal(pts.size(), q1 - q0 + 1);
	for (std::size_t k = 0; k < pts.size(); ++k) {
		const double x = xs[q0 + k], h_mm = h0_mm + slope_mm_per_m * x;
		// Coordinates are printed to 0.1 px: 0.05 px rounding each, the
		// scale bars' error growing with the distance.
		assert_true(std::fabs((y0 - pts[k].second) - h_mm * px_per_mm) < 0.3 + 0.002 * std::fabs(h_mm * px_per_mm));
		const double dx_px = (x - xs[q0]) * px_per_m;
		assert_true(std::fabs((pts[k].first - pts[0].first) - dx_px) < 0.15 + 0.002 * dx_px);
	}
	// The fitted line lies on the points at both ends.
	assert_true(std::fabs(gl_y1 - pts.front().second) < 0.15);
	assert_true(std::fabs(gl_y2 - pts.back().second) < 0.15);
}

static std::vector<double> spaced(double from, double to, double step)
{
	std::vector<double> v;
	for (int i = 0; from + step * i <= to + 1e-9; ++i)
		v.push_back(from + step * i);
	return v;
}

static void test_drawing_scales(void **)
{
	check_drawing_scales(4.0, 0.0, spaced(-5, 5, 0.1));      // level, 4 mm high, ±5 m
	check_drawing_scales(-3.0, 8.73, spaced(-20, 20, 0.1));  // 0.5° of tilt over ±20 m: ±175 mm
	// As the ground is seen: dense near the van, sparse far out on one side.
	// The few far points set the line's end height, far above where most
	// points are: the strip must still hold the whole line.
	std::vector<double> xs = spaced(-2, 2, 0.0004);
	for (double x : spaced(2.12, 20, 0.12))
		xs.push_back(x);
	check_drawing_scales(0.0, 8.73, xs);
}

static std::string page(const Pose &left_used, GroundReport *rep_out)
{
	std::vector<GroundScanner> sc;
	sc.push_back(scanner("rear", scene_pose("rear"), 8, 1));
	sc.push_back(scanner("left", left_used, 8, 2));
	sc.push_back(scanner("right", scene_pose("right"), 8, 3));
	GroundLimits lim;
	GroundReport rep;
	std::string err;
	assert_int_equal(ground_check(sc, lim, &rep, &err), 0);
	std::vector<GroundProfile> ps;
	std::vector<GroundReportInput> in;
	for (std::size_t i = 0; i < sc.size(); ++i) {
		ps.push_back(ground_profile_make(sc[i], rep.scanners[i].ok));
		in.push_back({sc[i].name, "/rec/" + sc[i].name + ".bin", "pose", 8, 9000});
	}
	*rep_out = rep;
	return report_html_ground(rep, lim, ps, in);
}

static void check_page(const std::string &h, const GroundReport &rep)
{
	assert_string_equal(tag_balance(h).c_str(), "");
	assert_int_equal(count(h, "class=\"ground-points\""), 3);
	assert_int_equal(count(h, "class=\"ground-line\""), 3);
	for (const GroundVerdict &v : rep.scanners) {
		const std::string r = row(h, v.name);
		assert_false(r.empty());
		// The figures as printed: height 2 decimals, tilt 3 (as the text report).
		assert_non_null(strstr(r.c_str(), ("<td>" + fmt(v.height_offset_mm, 2) + "</td>").c_str()));
		assert_non_null(strstr(r.c_str(), ("<td>" + fmt(v.tilt_deg, 3) + "</td>").c_str()));
		assert_non_null(strstr(r.c_str(), v.ok ? "data-verdict=\"ok\"" : "data-verdict=\"flagged\""));
		const auto pts = drawn_points(h, v.name);
		assert_true(pts.size() > 500);
		assert_true(pts.size() <= kGroundProfileMaxPoints);
		assert_non_null(strstr(h.c_str(), ("/rec/" + v.name + ".bin").c_str()));
	}
}

static void test_page_truth(void **)
{
	GroundReport rep;
	const std::string h = page(scene_pose("left"), &rep);
	assert_true(rep.ok());
	check_page(h, rep);
	assert_non_null(strstr(h.c_str(), "class=\"banner ok\""));
	assert_null(strstr(h.c_str(), "FLAGGED"));
	// With the true poses every drawn point is within 4 σ_r of the zero line:
	// the scale makes ±20 mm the strip, so no point sits on its edge.
	for (const GroundVerdict &v : rep.scanners)
		assert_true(std::fabs(v.height_offset_mm) < 2.0);
}

static void test_page_flagged(void **)
{
	Pose bad = scene_pose("left");
	bad.z_m += 0.010;
	bad.beta_deg += 0.5;
	GroundReport rep;
	const std::string h = page(bad, &rep);
	assert_int_equal(rep.flagged.size(), 1);
	assert_string_equal(rep.flagged[0].c_str(), "left");
	check_page(h, rep);
	assert_non_null(strstr(h.c_str(), "<p class=\"banner fail\">FLAGGED: left</p>"));
	assert_non_null(strstr(row(h, "left").c_str(), "FLAGGED"));
	assert_null(strstr(row(h, "rear").c_str(), "FLAGGED"));
	assert_null(strstr(row(h, "right").c_str(), "FLAGGED"));
	// Its strip and its plan-view label say so too.
	assert_non_null(strstr(h.c_str(), "left — FLAGGED"));
	assert_non_null(strstr(h.c_str(), "left (FLAGGED)"));
	// 10 mm up and 0.5° of roll: reported height and tilt of that order.
	const GroundVerdict &v = rep.scanners[1];
	assert_true(v.tilt_deg > 0.3 && v.tilt_deg < 0.7);
}

// ---- the solve report's section from a recording --------------------------

static std::string tmp_path(const char *leaf)
{
	static std::string dir;
	if (dir.empty()) {
		char tmpl[] = "/tmp/test_ground_report.XXXXXX";
		assert_non_null(mkdtemp(tmpl));
		dir = tmpl;
	}
	return dir + "/" + leaf;
}

static std::string write_recording(const std::string &name, int n)
{
	std::mt19937_64 rng(7);
	static lmd_scan s;
	static uint8_t payload[COLA_MAX_PAYLOAD], frame[COLA_MAX_FRAME];
	const std::string path = tmp_path((name + ".bin").c_str());
	FILE *f = fopen(path.c_str(), "wb");
	assert_non_null(f);
	for (int k = 0; k < n; ++k) {
		memset(&s, 0, sizeof s);
		s.device_number = 1;
		s.scan_counter = uint16_t(100 + k);
		s.scan_freq_hz100 = 2500;
		s.n_ch16 = 1;
		struct lmd_channel &c = s.ch16[0];
		memcpy(c.content, "DIST1", 6);
		c.scale = 1.0f;
		c.start_1e4deg = -50000;
		c.step_1e4deg = 1667;
		c.count = kBeams;
		const std::vector<double> r = cast(scene_pose(name), rng);
		for (int i = 0; i < kBeams; ++i)
			c.data[i] = uint16_t(std::lround(r[i] * 1000.0));
		const ssize_t len = lmd_encode(&s, payload, sizeof payload);
		assert_true(len > 0);
		const ssize_t fl = cola_frame_encode(frame, sizeof frame, payload, size_t(len));
		assert_true(fl > 0);
		assert_int_equal(fwrite(frame, 1, size_t(fl), f), size_t(fl));
	}
	fclose(f);
	return path;
}

static void test_solve_section(void **)
{
	const std::string rec = write_recording("rear", 6);
	std::string html, err;
	assert_int_equal(ground_profile_section_from_recording(rec, "rear", scene_pose("rear"), 7.0, &html, &err), 0);
	assert_string_equal(tag_balance(html).c_str(), "");
	assert_int_equal(count(html, "class=\"ground-points\""), 1);
	// The ground is 2.4 m below the origin, tilted 0.26°: the line's height
	// at its centroid within 5 mm of that plane (0.26° over the centroid's
	// few metres of X and Y), its tilt to the vehicle XY plane under 0.3°.
	const std::vector<std::string> c = cells(row(html, "rear"));
	assert_int_equal(c.size(), 6);   // name, points, z, tilt, RMS, length
	assert_true(atoi(c[1].c_str()) > 1000);
	assert_true(std::fabs(atof(c[2].c_str()) + 2.4) < 0.05);
	assert_true(atof(c[3].c_str()) < 0.3);
	// RMS about its own line: below σ_r, above σ_r / 2 (the 3 σ band keeps
	// most of the scatter; the points lie at grazing angles).
	assert_true(atof(c[4].c_str()) > 3.5 && atof(c[4].c_str()) < 7.0);
	// On the solve page, after the drawings, tags still balanced.
	const std::string page = report_html_solve(fixture_result(), html);
	assert_string_equal(tag_balance(page).c_str(), "");
	assert_true(page.find("Ground profile (recording)") > page.find("Side view"));

	// Errors name the recording.
	assert_int_equal(ground_profile_section_from_recording(tmp_path("none.bin"), "rear", scene_pose("rear"),
	                                                       7.0, &html, &err), -1);
	assert_non_null(strstr(err.c_str(), "none.bin"));
	const std::string junk = tmp_path("junk.bin");
	FILE *f = fopen(junk.c_str(), "wb");
	assert_non_null(f);
	for (int i = 0; i < 5000; ++i)
		fputc((i * 37) & 0xff, f);
	fclose(f);
	assert_int_equal(ground_profile_section_from_recording(junk, "rear", scene_pose("rear"), 7.0, &html, &err), -1);
	assert_non_null(strstr(err.c_str(), "junk.bin"));
	unlink(rec.c_str());
	unlink(junk.c_str());
	rmdir(tmp_path("").c_str());
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_decimation_bounded_and_even),
		cmocka_unit_test(test_axis_horizontal_and_signed),
		cmocka_unit_test(test_drawing_scales),
		cmocka_unit_test(test_page_truth),
		cmocka_unit_test(test_page_flagged),
		cmocka_unit_test(test_solve_section),
	};
	return cmocka_run_group_tests(tests, nullptr, nullptr);
}
