// SPDX-License-Identifier: BSD-2-Clause
// test_solver_report.cpp — the HTML reports: well-formed (every tag closed in
// order), self-contained (nothing fetched), the numbers and point ids of the
// result present, text escaped, the antennas found where the vehicle frame
// puts them (which needs roof points taken into the vehicle frame the right
// way round), and the repeatability page.
#include <cctype>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.hpp"
#include "html.hpp"
#include "repeat.hpp"
#include "report_html.hpp"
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

// Every <tag> closed by its </tag> in order, self-closing <tag/> allowed,
// <!DOCTYPE> skipped; a '<' not starting a tag is an error (unescaped text).
static std::string tag_balance_error(const std::string &h)
{
	std::vector<std::string> stack;
	size_t i = 0;
	while ((i = h.find('<', i)) != std::string::npos) {
		const size_t end = h.find('>', i);
		if (end == std::string::npos)
			return "unterminated tag at " + std::to_string(i);
		std::string tag = h.substr(i + 1, end - i - 1);
		i = end + 1;
		if (tag.compare(0, 8, "!DOCTYPE") == 0)
			continue;
		if (tag.empty() || !(std::isalpha((unsigned char)tag[0]) || tag[0] == '/'))
			return "stray '<' before '" + tag.substr(0, 20) + "'";
		if (tag.find('<') != std::string::npos)
			return "'<' inside tag " + tag.substr(0, 20);
		const bool closing = tag[0] == '/';
		const bool self = tag.back() == '/';
		std::string name = tag.substr(closing ? 1 : 0);
		name = name.substr(0, name.find_first_of(" \t\n/"));
		if (self)
			continue;
		if (!closing) {
			stack.push_back(name);
		} else {
			if (stack.empty() || stack.back() != name)
				return "</" + name + "> closes <" + (stack.empty() ? "nothing" : stack.back()) + ">";
			stack.pop_back();
		}
	}
	if (!stack.empty())
		return "<" + stack.back() + "> never closed";
	return "";
}

static void assert_contains(const std::string &h, const std::string &s)
{
	if (h.find(s) == std::string::npos) {
		std::fprintf(stderr, "report lacks '%s'\n", s.c_str());
		fail();
	}
}

static void assert_self_contained(const std::string &h)
{
	assert_true(h.find("http") == std::string::npos);
	assert_true(h.find("src=") == std::string::npos);
	assert_true(h.find("href") == std::string::npos);
	assert_true(h.find("<script") == std::string::npos);
	for (size_t i = 0; (i = h.find("url(", i)) != std::string::npos; i++)
		assert_true(h.compare(i, 5, "url(#") == 0);   // only the page's own markers
}

static void test_checker_catches_errors(void **state)
{
	(void)state;
	assert_string_equal(tag_balance_error("<p><b>x</b></p>").c_str(), "");
	assert_false(tag_balance_error("<p><b>x</p></b>").empty());
	assert_false(tag_balance_error("<p>x").empty());
	assert_false(tag_balance_error("<p>a < b</p>").empty());
	assert_string_equal(tag_balance_error("<!DOCTYPE html><meta a=\"1\"/><p></p>").c_str(), "");
}

static void test_solve_report(void **state)
{
	(void)state;
	SolveResult r = fixture_result();
	r.version = 3;
	r.supersedes = 1;
	{
		Check c;
		c.name = "outlier";
		c.ok = false;
		c.message = "point <204> & friends: w > 3.29";
		r.checks.push_back(c);
	}
	r.flagged = true;
	const std::string h = report_html_solve(r);
	const std::string err = tag_balance_error(h);
	if (!err.empty()) {
		std::fprintf(stderr, "%s\n", err.c_str());
		fail();
	}
	assert_true(h.compare(0, 15, "<!DOCTYPE html>") == 0);
	assert_self_contained(h);
	assert_contains(h, "<style>");
	assert_contains(h, "<svg");
	// The three transforms with sigmas (translations' sigmas in mm).
	for (const char *n : {"1.6987", "1.3792", "359.5842", "4.2048", "269.2601", "2.4884", "-0.6819",
			      "358.4226", "0.5101", "268.7934", "6.20 mm", "0.2600"})
		assert_contains(h, n);
	// Residuals in mm per point id, and the statistics.
	for (const char *id : {">201<", ">202<", ">203<", ">204<"})
		assert_contains(h, id);
	for (const char *n : {"5.5", "7.0", "10.3", "11.5", "3.7", "-3.8", "8.90 mm", "1.120"})
		assert_contains(h, n);
	assert_contains(h, "v0003");
	assert_contains(h, "FLAGGED");
	assert_contains(h, "empirical_range");
	// Text is escaped, never markup.
	assert_contains(h, "point &lt;204&gt; &amp; friends");
	assert_true(h.find("<204>") == std::string::npos);
	// Roof points in the vehicle frame: the antennas C3 and C6 lie on its
	// X–Z plane (|Y| < 2 cm); the platform corners are ~0.49 m off it.
	assert_contains(h, "C3 (antenna)");
	assert_contains(h, "C6 (antenna)");
	for (const char *c : {"C1 (antenna)", "C2 (antenna)", "C4 (antenna)", "C5 (antenna)"})
		assert_true(h.find(c) == std::string::npos);
	assert_contains(h, "xS");
	assert_contains(h, "mm (drawn ×");
	assert_contains(h, r.inputs[0].sha256);

	char path[] = "/tmp/test_solver_report_XXXXXX";
	const int fd = mkstemp(path);
	close(fd);
	report_html_write(path, r);
	FILE *f = std::fopen(path, "rb");
	std::string back;
	char buf[4096];
	size_t n;
	while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
		back.append(buf, n);
	std::fclose(f);
	unlink(path);
	assert_true(back == h);
	bool named = false;
	try {
		report_html_write("/nonexistent/dir/r.html", r);
	} catch (const std::runtime_error &e) {
		named = std::strstr(e.what(), "/nonexistent/dir/r.html") != nullptr;
	}
	assert_true(named);
}

// A result with nothing to draw still makes a valid page.
static void test_empty_result_report(void **state)
{
	(void)state;
	SolveResult r;
	r.scanner = "left";
	const std::string h = report_html_solve(r);
	assert_string_equal(tag_balance_error(h).c_str(), "");
	assert_self_contained(h);
}

static void test_repeat_report(void **state)
{
	(void)state;
	RepeatRun a{"run&1", fixture_pose(2.4880, 0.0010, -0.682, 359.55, 0.50, 268.8)};
	RepeatRun b{"run2", fixture_pose(2.4890, -0.0010, -0.681, 0.51, 0.52, 268.9)};
	RepeatRun c{"run3", fixture_pose(2.4900, 0.0000, -0.683, 359.97, 0.48, 268.7)};
	const RepeatSummary s = repeat_compute({a, b, c});
	const std::string h = report_html_repeat(s, "rear <test>");
	assert_string_equal(tag_balance_error(h).c_str(), "");
	assert_self_contained(h);
	assert_contains(h, "run&amp;1");
	assert_contains(h, "rear &lt;test&gt;");
	assert_contains(h, "0.0100");   // mean α
	assert_contains(h, "0.4812");   // std α = sqrt(0.2316)
	assert_contains(h, "0.9600");   // run2's α difference
	assert_contains(h, "1.00");     // std x, mm
	// One chart per parameter.
	size_t charts = 0;
	for (size_t i = 0; (i = h.find("<svg", i)) != std::string::npos; i++)
		charts++;
	assert_int_equal(charts, 6);
}

// The placement pass: crowded anchors (labels that would print on top of
// each other, like C2/C4 and C1/C5 in a side view) come out with no two
// boxes intersecting and every box inside the drawing.
static void test_label_placement(void **state)
{
	(void)state;
	using namespace lmscal::html;
	for (int trial = 0; trial < 50; trial++) {
		std::vector<Label> ls;
		unsigned seed = 12345u + (unsigned)trial;
		auto rnd = [&](double lo, double hi) {
			seed = seed * 1103515245u + 12345u;
			return lo + (hi - lo) * ((seed >> 8) & 0xFFFF) / 65535.0;
		};
		const int n = 5 + trial % 25;
		for (int i = 0; i < n; i++) {
			Label l;
			// Half of them in one 10 px cluster, the rest anywhere.
			l.ax = i % 2 ? rnd(100, 110) : rnd(0, 400);
			l.ay = i % 2 ? rnd(100, 110) : rnd(0, 250);
			l.text = i % 3 ? "C" + std::to_string(i) : "C" + std::to_string(i) + " (antenna)";
			l.color = "#000";
			ls.push_back(l);
		}
		Label fixed;
		fixed.text = "0.5 m";
		fixed.fixed = true;
		fixed.x = 300;
		fixed.y = 240;
		ls.push_back(fixed);
		std::vector<Box> obstacles = {{95, 95, 115, 115}};
		double height = 250;
		place_labels(ls, obstacles, 400, &height);
		assert_true(height >= 250);
		for (size_t i = 0; i < ls.size(); i++) {
			const Box a = label_box(ls[i], ls[i].x, ls[i].y);
			assert_true(a.x0 >= 0 && a.y0 >= 0 && a.x1 <= 400 && a.y1 <= height);
			for (size_t k = i + 1; k < ls.size(); k++)
				if (a.intersects(label_box(ls[k], ls[k].x, ls[k].y))) {
					std::fprintf(stderr, "trial %d: '%s' and '%s' overlap\n", trial, ls[i].text.c_str(),
						     ls[k].text.c_str());
					fail();
				}
		}
		assert_true(ls.back().x == 300 && ls.back().y == 240);   // fixed stays
	}
	// An uncrowded label keeps its preferred offset.
	std::vector<Label> one(1);
	one[0].ax = 50;
	one[0].ay = 50;
	one[0].text = "C1";
	double h = 100;
	place_labels(one, {}, 200, &h);
	assert_true(one[0].x == 55 && one[0].y == 45 && !one[0].leader);
}

// The labels of a solve report's drawings, read back from the SVG text:
// no two of their boxes intersect.
static void test_report_labels_do_not_overlap(void **state)
{
	(void)state;
	using namespace lmscal::html;
	const std::string h = report_html_solve(fixture_result());
	std::vector<Box> boxes;
	std::vector<std::string> texts;
	size_t svgs = 0;
	for (size_t s0 = 0; (s0 = h.find("<svg", s0)) != std::string::npos; s0++) {
		const size_t s1 = h.find("</svg>", s0);
		boxes.clear();
		texts.clear();
		svgs++;
		static const std::string key = "<text class=\"lbl\" x=\"";
		for (size_t i = s0; (i = h.find(key, i)) != std::string::npos && i < s1; i++) {
			Label l;
			const double x = std::strtod(h.c_str() + i + key.size(), nullptr);
			const size_t yq = h.find("y=\"", i);
			const double y = std::strtod(h.c_str() + yq + 3, nullptr);
			const size_t t0 = h.find('>', i) + 1;
			l.text = h.substr(t0, h.find("</text>", t0) - t0);
			// Entities are one character each.
			std::string plain;
			for (size_t k = 0; k < l.text.size(); k++) {
				if (l.text[k] == '&') {
					k = l.text.find(';', k);
					plain += 'x';
				} else {
					plain += l.text[k];
				}
			}
			l.text = plain;
			boxes.push_back(label_box(l, x, y));
			texts.push_back(l.text);
		}
		for (size_t a = 0; a < boxes.size(); a++)
			for (size_t b = a + 1; b < boxes.size(); b++)
				if (boxes[a].intersects(boxes[b])) {
					std::fprintf(stderr, "'%s' and '%s' overlap\n", texts[a].c_str(), texts[b].c_str());
					fail();
				}
		assert_true(boxes.size() >= 8 || svgs > 2);
	}
	assert_true(svgs >= 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_checker_catches_errors),
		cmocka_unit_test(test_label_placement),
		cmocka_unit_test(test_report_labels_do_not_overlap),
		cmocka_unit_test(test_solve_report),
		cmocka_unit_test(test_empty_result_report),
		cmocka_unit_test(test_repeat_report),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
