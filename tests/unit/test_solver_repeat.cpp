// SPDX-License-Identifier: BSD-2-Clause
// test_solver_repeat.cpp — repeatability (docs/method.md §8) on synthetic runs
// whose answers are worked by hand below, including angles across 0°/360°
// and the worked mean of 359.55° and 0.51°; the runs CSV reader's errors;
// and `lmscal repeat` from a CSV and from stored versions.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.hpp"
#include "error.hpp"
#include "repeat.hpp"
#include "repeat_csv.hpp"
#include "repeat_report.hpp"
#include "run_command.hpp"
#include "solver_fixture.hpp"
#include "store.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

static void assert_near(double a, double b, double tol)
{
	if (!(std::fabs(a - b) <= tol)) {
		std::fprintf(stderr, "%.17g != %.17g (tol %g)\n", a, b, tol);
		fail();
	}
}

static RepeatRun run(const char *name, double x, double y, double z, double a, double b, double g)
{
	return {name, fixture_pose(x, y, z, a, b, g)};
}

// Three runs, by hand:
//   x  2.4880 2.4890 2.4900   diffs 0 +1 +2 mm, mean 2.4890, deviations −1 0 +1 mm, s = 1 mm
//   y  0.0010 −0.0010 0       diffs 0 −2 −1 mm, mean 0,      deviations +1 −1 0,     s = 1 mm
//   z  −0.682 −0.681 −0.683   diffs 0 +1 −1 mm, mean −0.682, s = 1 mm
//   α  359.55 0.51 359.97     on one branch 359.55 360.51 359.97: diffs 0 +0.96 +0.42,
//                             mean 1080.03/3 = 360.01 -> 0.01, deviations −0.46 +0.50 −0.04,
//                             s = sqrt((0.2116 + 0.25 + 0.0016)/2) = sqrt(0.2316)
//   β  0.50 0.52 0.48         diffs 0 +0.02 −0.02, mean 0.50, s = 0.02
//   γ  268.8 268.9 268.7      diffs 0 +0.1 −0.1, mean 268.8, s = 0.1
static void test_three_runs_by_hand(void **state)
{
	(void)state;
	const RepeatSummary s = repeat_compute({
		run("a", 2.4880, 0.0010, -0.682, 359.55, 0.50, 268.8),
		run("b", 2.4890, -0.0010, -0.681, 0.51, 0.52, 268.9),
		run("c", 2.4900, 0.0000, -0.683, 359.97, 0.48, 268.7),
	});
	const double tol_mm = 1e-9, tol_deg = 1e-9;
	assert_int_equal(s.differences.size(), 3);
	for (int k = 0; k < 6; k++)
		assert_near(s.differences[0][k], 0, 0);
	assert_near(s.differences[1][0], 1.0, tol_mm);
	assert_near(s.differences[2][0], 2.0, tol_mm);
	assert_near(s.differences[1][1], -2.0, tol_mm);
	assert_near(s.differences[2][1], -1.0, tol_mm);
	assert_near(s.differences[1][2], 1.0, tol_mm);
	assert_near(s.differences[2][2], -1.0, tol_mm);
	assert_near(s.differences[1][3], 0.96, tol_deg);
	assert_near(s.differences[2][3], 0.42, tol_deg);
	assert_near(s.differences[1][4], 0.02, tol_deg);
	assert_near(s.differences[2][5], -0.1, tol_deg);

	assert_near(s.std_dev[0], 1.0, tol_mm);
	assert_near(s.std_dev[1], 1.0, tol_mm);
	assert_near(s.std_dev[2], 1.0, tol_mm);
	assert_near(s.std_dev[3], std::sqrt(0.2316), tol_deg);
	assert_near(s.std_dev[4], 0.02, tol_deg);
	assert_near(s.std_dev[5], 0.1, tol_deg);

	assert_near(s.mean.x_m, 2.4890, 1e-12);
	assert_near(s.mean.y_m, 0.0, 1e-12);
	assert_near(s.mean.z_m, -0.682, 1e-12);
	assert_near(s.mean.alpha_deg, 0.01, tol_deg);
	assert_near(s.mean.beta_deg, 0.50, tol_deg);
	assert_near(s.mean.gamma_deg, 268.8, tol_deg);
}

// docs/method.md §8: 359.55° and 0.51° are 0.96° apart; their mean is 0.03°,
// whichever comes first (a naive mean would say 180.03°).
static void test_worked_wrap(void **state)
{
	(void)state;
	const RepeatSummary s = repeat_compute({run("1", 0, 0, 0, 359.55, 0, 0), run("2", 0, 0, 0, 0.51, 0, 0)});
	assert_near(s.differences[1][3], 0.96, 1e-9);
	assert_near(s.mean.alpha_deg, 0.03, 1e-9);
	assert_near(s.std_dev[3], 0.96 / std::sqrt(2.0), 1e-9);
	const RepeatSummary r = repeat_compute({run("1", 0, 0, 0, 0.51, 0, 0), run("2", 0, 0, 0, 359.55, 0, 0)});
	assert_near(r.differences[1][3], -0.96, 1e-9);
	assert_near(r.mean.alpha_deg, 0.03, 1e-9);
	// Written as −0.45° instead of 359.55°: the same angle, the same answer.
	const RepeatSummary n = repeat_compute({run("1", 0, 0, 0, -0.45, 0, 0), run("2", 0, 0, 0, 0.51, 0, 0)});
	assert_near(n.mean.alpha_deg, 0.03, 1e-9);
	// A mean just below 0 is reported in [0, 360).
	const RepeatSummary m = repeat_compute({run("1", 0, 0, 0, 359.0, 0, 0), run("2", 0, 0, 0, 0.5, 0, 0)});
	assert_near(m.mean.alpha_deg, 359.75, 1e-9);

	// JSON carries the same numbers under the documented keys.
	const nlohmann::json j = repeat_json(s);
	assert_near(j["differences"][1]["alpha_deg"].get<double>(), 0.96, 1e-9);
	assert_near(j["mean"]["alpha"].get<double>(), 0.03, 1e-9);
	assert_near(j["std"]["alpha_deg"].get<double>(), 0.96 / std::sqrt(2.0), 1e-9);
	assert_int_equal(j["runs"].size(), 2);
	assert_string_equal(j["runs"][1]["run"].get<std::string>().c_str(), "2");

	bool threw = false;
	try {
		repeat_compute({run("1", 0, 0, 0, 0, 0, 0)});
	} catch (const std::invalid_argument &) {
		threw = true;
	}
	assert_true(threw);
}

static std::string write_temp(const std::string &text)
{
	char path[] = "/tmp/test_solver_repeat_XXXXXX";
	const int fd = mkstemp(path);
	assert_true(fd >= 0);
	assert_int_equal(write(fd, text.data(), text.size()), (ssize_t)text.size());
	close(fd);
	return path;
}

static std::string csv_error(const std::string &text, std::string *path_out = nullptr)
{
	const std::string path = write_temp(text);
	std::string msg;
	try {
		repeat_read_csv(path);
	} catch (const InputError &e) {
		msg = e.what();
	}
	if (path_out)
		*path_out = path;
	else
		unlink(path.c_str());
	return msg;
}

static void test_csv_reader(void **state)
{
	(void)state;
	// Columns in any order, CRLF, comments, blank lines, a BOM.
	const std::string path = write_temp("\xEF\xBB\xBFrun, alpha,beta,gamma,x,y,z\r\n"
					    "# first session\r\n"
					    "mon,359.55,0.5,268.8,2.488,0.001,-0.682\r\n"
					    "\r\n"
					    "tue,0.51,0.52,268.9,2.489,-0.001,-0.681\r\n");
	const std::vector<RepeatRun> runs = repeat_read_csv(path);
	unlink(path.c_str());
	assert_int_equal(runs.size(), 2);
	assert_string_equal(runs[1].name.c_str(), "tue");
	assert_near(runs[1].pose.alpha_deg, 0.51, 0);
	assert_near(runs[1].pose.z_m, -0.681, 0);

	struct Case {
		const char *text;
		const char *expect;   // after "FILE:"
	} cases[] = {
		{"r,x,y,z,alpha,beta,gamma\n", ":1: header: unknown column 'r'"},
		{"run,x,y,z,alpha,beta\n1,0,0,0,0,0\n", ":1: header: missing column 'gamma'"},
		{"run,x,y,z,alpha,beta,gamma\n1,0,0,0,0,0,0\n2,2.48x,0,0,0,0,0\n", ":3: x: '2.48x' is not a number"},
		{"run,x,y,z,alpha,beta,gamma\n1,0,0,0,0,0\n", ":2: 6 fields, header has 7"},
		{"run,x,y,z,alpha,beta,gamma\n1,0,0,0,,0,0\n", ":2: alpha: '' is not a number"},
		{"run,x,y,z,alpha,beta,gamma\n1,0,0,0,0,0,0\n1,0,0,0,0,0,0\n", ":3: run: '1' appears twice"},
		{"run,x,y,z,alpha,beta,gamma\n1,0,0,0,0,nan,0\n", ":2: beta: 'nan' is not a number"},
		{"run,x,y,z,x,beta,gamma\n", ":1: header: column 'x' twice"},
		{"", ":0: header: no header"},
	};
	for (const Case &c : cases) {
		std::string p;
		const std::string msg = csv_error(c.text, &p);
		unlink(p.c_str());
		if (msg.compare(0, p.size(), p) != 0 || msg.find(c.expect) != p.size()) {
			std::fprintf(stderr, "expected '%s%s', got '%s'\n", p.c_str(), c.expect, msg.c_str());
			fail();
		}
	}
	std::string missing;
	try {
		repeat_read_csv("/nonexistent/runs.csv");
	} catch (const InputError &e) {
		missing = e.what();
	}
	assert_true(missing.find("/nonexistent/runs.csv:0:") == 0);
}

static int run_repeat(std::vector<std::string> args, std::string *out)
{
	return run_command(cmd_repeat, std::move(args), out);
}

static void test_cmd_repeat(void **state)
{
	(void)state;
	const std::string csv = write_temp("run,x,y,z,alpha,beta,gamma\n"
					   "a,2.4880,0.0010,-0.682,359.55,0.50,268.8\n"
					   "b,2.4890,-0.0010,-0.681,0.51,0.52,268.9\n"
					   "c,2.4900,0.0000,-0.683,359.97,0.48,268.7\n");
	std::string out;
	assert_int_equal(run_repeat({"--runs", csv, "--json"}, &out), 0);
	nlohmann::json j = nlohmann::json::parse(out);
	assert_near(j["mean"]["alpha"].get<double>(), 0.01, 1e-9);
	assert_near(j["std"]["x_mm"].get<double>(), 1.0, 1e-9);
	assert_near(j["differences"][2]["alpha_deg"].get<double>(), 0.42, 1e-9);
	assert_int_equal(run_repeat({"--runs", csv}, &out), 0);
	assert_true(out.find("0.0100") != std::string::npos);   // the mean α
	assert_true(out.find("+0.9600") != std::string::npos);
	const std::string report = csv + ".html";
	assert_int_equal(run_repeat({"--runs", csv, "--report", report}, &out), 0);
	assert_int_equal(access(report.c_str(), R_OK), 0);
	unlink(report.c_str());
	unlink(csv.c_str());

	// From stored versions: the extrinsics of each.
	char tmpl[] = "/tmp/test_solver_repeat_d_XXXXXX";
	const std::string dir = mkdtemp(tmpl);
	const double gammas[3] = {359.9, 0.3, 0.2};
	for (double g : gammas) {
		SolveResult r = fixture_result();
		r.extrinsics.value.gamma_deg = g;
		store_save(dir, r);
	}
	assert_int_equal(run_repeat({"--store", dir, "--scanner", "rear", "1", "v2", "v0003", "--json"}, &out), 0);
	j = nlohmann::json::parse(out);
	assert_near(j["mean"]["gamma"].get<double>(), 0.1333333333333333, 1e-9);
	assert_string_equal(j["runs"][2]["run"].get<std::string>().c_str(), "v0003");
	assert_near(j["differences"][1]["gamma_deg"].get<double>(), 0.4, 1e-9);

	// Usage and input errors.
	assert_int_equal(run_repeat({"--store", dir, "--scanner", "rear", "1"}, &out), kExitUsage);
	assert_int_equal(run_repeat({"--store", dir, "--scanner", "rear", "1", "1"}, &out), kExitError);
	assert_int_equal(run_repeat({"--store", dir, "--scanner", "rear", "1", "9"}, &out), kExitError);
	assert_int_equal(run_repeat({"--runs", "/nonexistent.csv"}, &out), kExitError);
	assert_int_equal(run_repeat({"--runs", "x.csv", "--store", dir}, &out), kExitUsage);
	assert_int_equal(run_repeat({}, &out), kExitUsage);
	const std::string cmd = "rm -rf '" + dir + "'";
	assert_int_equal(std::system(cmd.c_str()), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_three_runs_by_hand),
		cmocka_unit_test(test_worked_wrap),
		cmocka_unit_test(test_csv_reader),
		cmocka_unit_test(test_cmd_repeat),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
