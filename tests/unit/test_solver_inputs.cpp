// SPDX-License-Identifier: BSD-2-Clause
// test_solver_inputs.cpp — every reader of the solver against good and bad
// input: vehicle.yaml (the committed file, unknown/duplicate/missing keys,
// bad values), survey CSV (column order, dialects, synonyms, quotes, bad
// header, bad number), the byte limits of every text input, repeated ids
// merged or refused, polar CSV (docs/method.md §5), the real Leica GSI lines of
// docs/survey-formats.md, polar and dashed GSI blocks and malformed words,
// LandXML CgPoint (axis order, units, references, bad XML), the
// results log (last record per id, torn last line, bad middle line, states,
// merging) and sphere matching (found, ambiguous, poor, --match syntax).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <unistd.h>

#include "csv.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "gsi.hpp"
#include "landxml.hpp"
#include "match.hpp"
#include "resultslog.hpp"
#include "survey.hpp"
#include "survey_read.hpp"
#include "textio.hpp"
#include "vehicle.hpp"
#include "vehicle_read.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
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
		print_error("%.12g != %.12g (tol %g)\n", a, b, tol);
		fail();
	}
}

static void assert_contains(const std::string &s, const char *frag)
{
	if (s.find(frag) == std::string::npos) {
		print_error("'%s' does not contain '%s'\n", s.c_str(), frag);
		fail();
	}
}

static std::string temp_file(const std::string &text)
{
	char path[] = "/tmp/test_solver_inputs_XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	assert_int_equal(write(fd, text.data(), text.size()), (ssize_t)text.size());
	close(fd);
	return path;
}

template <typename F> static std::string error_of(F f)
{
	try {
		f();
	} catch (const InputError &e) {
		return e.what();
	}
	print_error("no InputError thrown\n");
	fail();
	return "";
}

// ---- vehicle.yaml

static void test_vehicle_committed(void **state)
{
	(void)state;
	VehicleConfig v = vehicle_load("etc/vehicle.yaml");
	assert_true(v.heading == Heading::Horizontal);
	assert_near(v.antenna_height_m, 0.317, 0);
	assert_near(v.sphere_radius_m, 0.075, 0);
	auto ids = v.roof_ids();
	const char *want[6] = {"C2", "C1", "C4", "C5", "C3", "C6"};
	for (int i = 0; i < 6; ++i)
		assert_string_equal(ids[i].c_str(), want[i]);
	assert_int_equal(v.scanners.size(), 3);
	const ScannerConfig *rear = v.scanner("rear");
	assert_non_null(rear);
	assert_string_equal(rear->feature_id.c_str(), "201");
	assert_near(rear->feature_xyz_m.y(), -0.063, 0);
	assert_near(rear->range[0].centre, 2.488, 0);
	assert_near(rear->range[5].centre, 268.90, 0);
	assert_near(rear->range[5].tolerance, 1, 0);
	assert_string_equal(v.scanner("left")->feature_id.c_str(), "101");
	assert_string_equal(v.scanner("right")->feature_id.c_str(), "301");
	assert_null(v.scanner("front"));
}

static const char kMinimalVehicle[] =
	"scanners:\n"
	"  - name: rear\n"
	"    feature_id: \"201\"\n";

static void test_vehicle_minimal_defaults(void **state)
{
	(void)state;
	std::string p = temp_file(kMinimalVehicle);
	VehicleConfig v = vehicle_load(p);
	unlink(p.c_str());
	assert_true(v.heading == Heading::Platform);
	assert_near(v.ts_sigma_m, 0.002, 0);
	assert_false(v.a_posteriori);
	assert_false(v.scanners[0].range[0].set);
}

static std::string vehicle_error(const std::string &text)
{
	std::string p = temp_file(text);
	std::string e = error_of([&] { vehicle_load(p); });
	unlink(p.c_str());
	// Every message starts with the file name and a line (and a column where the
	// node is known: FILE:LINE:COL).
	assert_contains(e, (p + ":").c_str());
	return e;
}

static void test_vehicle_errors(void **state)
{
	(void)state;
	std::string base = kMinimalVehicle;
	assert_contains(vehicle_error("heading: platform\nbogus: 1\n" + base), ":2:1: bogus: unknown key");
	assert_contains(vehicle_error("heading: sideways\n" + base), ":1:10: heading: 'sideways'");
	assert_contains(vehicle_error("antenna_height_m: 0.3x\n" + base), ":1:19: antenna_height_m: '0.3x' is not");
	assert_contains(vehicle_error("heading: platform\nheading: horizontal\n" + base), ":2:1: heading: duplicate key");
	assert_contains(vehicle_error("heading: platform\n"), "scanners: missing");
	assert_contains(vehicle_error("scanners:\n  - name: rear\n"), ":2:5: scanners[0].feature_id: missing");
	assert_contains(vehicle_error("scanners:\n  - name: Rear\n    feature_id: x\n"), "is not [a-z0-9_-]+");
	assert_contains(vehicle_error(base + "  - name: rear\n    feature_id: \"301\"\n"),
			":4: scanners[1].name: duplicate scanner 'rear'");
	assert_contains(vehicle_error("precision:\n  ts_sigma_m: -1\n" + base), ":2:15: precision.ts_sigma_m: must be > 0");
	assert_contains(vehicle_error("precision:\n  covariance: maybe\n" + base), "precision.covariance");
	assert_contains(vehicle_error("edge_a: [C2]\n" + base), ":1:9: edge_a: expected [FRONT_ID, REAR_ID]");
	assert_contains(vehicle_error("edge_a: [C2, C3]\n" + base), "roof point 'C3' has two roles");
	assert_contains(vehicle_error("scanners:\n  - name: rear\n    feature_id: C1\n"), "also a roof point");
	assert_contains(vehicle_error(base + "    empirical_range:\n      x_m: [2.49, 0.01]\n"),
			"empirical_range.y_m: missing");
	assert_contains(vehicle_error(base + "    empirical_range:\n      x_m: [2.49]\n"),
			":5:12: scanners[0].empirical_range.x_m: expected a list of 2 numbers");
	assert_contains(vehicle_error("scanners: [\n"), "YAML:");
	assert_contains(error_of([] { vehicle_load("/nonexistent/vehicle.yaml"); }),
			"/nonexistent/vehicle.yaml:0: cannot open");
}

// The vehicle frame of a level van pointing north is the identity shifted.
static void test_vehicle_frame_level(void **state)
{
	(void)state;
	Eigen::Vector3d roof[6] = {{0, -0.5, 0}, {1, -0.5, 0}, {0, 0.5, 0}, {1, 0.5, 0}, {0, 0, 0.317},
				   {2.2, 0, 0.317}};
	for (Heading h : {Heading::Platform, Heading::Horizontal}) {
		VehicleFrame f = vehicle_frame_from_roof(roof, 0.317, h);
		assert_true((f.R_TC - Eigen::Matrix3d::Identity()).norm() < 1e-12);
		assert_true(f.O.norm() < 1e-12);
	}
	// Roles swapped: edges reversed, or b on the −Y side.
	Eigen::Vector3d rev[6] = {roof[1], roof[0], roof[3], roof[2], roof[4], roof[5]};
	assert_contains(error_of([&] { vehicle_frame_from_roof(rev, 0.317, Heading::Platform); }),
			"front -> rear");
	Eigen::Vector3d swp[6] = {roof[2], roof[3], roof[0], roof[1], roof[4], roof[5]};
	assert_contains(error_of([&] { vehicle_frame_from_roof(swp, 0.317, Heading::Horizontal); }),
			"+Y side");
	// Coincident antennas in plan: refused.
	roof[5] = Eigen::Vector3d(0, 0, 1);
	assert_contains(error_of([&] { vehicle_frame_from_roof(roof, 0.317, Heading::Platform); }),
			"coincide");
}

// ---- survey CSV

static void test_csv_orders_and_delimiters(void **state)
{
	(void)state;
	SurveyFormat fmt;
	auto a = survey_parse("a.csv", "# comment\nz;id;y;x\n1.5;0012;2.5;3.5\n\n", 0.075, &fmt);
	assert_true(fmt == SurveyFormat::Csv);
	assert_int_equal(a.size(), 1);
	assert_string_equal(a[0].id.c_str(), "0012");   // ids are strings
	assert_near(a[0].xyz_m.x(), 3.5, 0);
	assert_near(a[0].xyz_m.z(), 1.5, 0);
	auto b = survey_parse("b.csv", "id\tx_m\ty_m\tz_m\tcode\r\nP1\t1\t2\t3\troof\r\n", 0.075);
	assert_near(b[0].xyz_m.y(), 2, 0);
	assert_int_equal(b[0].line, 2);
	// A repeat is returned as written; the merge keeps one.
	auto c = survey_parse("c.csv", "id,x,y,z\nA,1,2,3\nA,1,2,3\n", 0.075);
	assert_int_equal(c.size(), 2);
	std::vector<std::string> notes;
	assert_int_equal(survey_merge({c}, 0.01, &notes).size(), 1);
	assert_int_equal(notes.size(), 0);
}

static void test_csv_errors(void **state)
{
	(void)state;
	assert_contains(error_of([] { survey_parse("s.csv", "code,east,north,h\nA,1,2,3\n", 0.075); }),
			"s.csv:1: header: expected columns naming the id");
	assert_contains(error_of([] { survey_parse("s.csv", "point x y z\nA 1 2 3\n", 0.075); }),
			"s.csv:1: header: not a survey header");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y\nA,1,2\n", 0.075); }),
			"s.csv:1: header: expected columns naming the id, north (x), east (y) and height (z)");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,1,2,3\n# c\nB,1,2.x,3\n", 0.075); }),
			"s.csv:4: y: '2.x' is not a decimal number");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,1,2\n", 0.075); }),
			"s.csv:2: expected 4 fields, found 3");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,x,z\n", 0.075); }), "column 'x' twice");
	assert_contains(error_of([] { survey_parse("s.csv", "# only\n\n", 0.075); }), "no data");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\n", 0.075); }), "no points");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,nan,2,3\n", 0.075); }),
			"s.csv:2: x: 'nan' is not a finite number");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,1,-inf,3\n", 0.075); }),
			"s.csv:2: y: '-inf' is not a finite number");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,0x1p3,2,3\n", 0.075); }),
			"s.csv:2: x: '0x1p3' is a hexadecimal number");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\nA,1e999,2,3\n", 0.075); }),
			"s.csv:2: x: '1e999' is out of range");
	assert_contains(error_of([] { survey_parse("s.csv", "id,x,y,z\n,1,2,3\n", 0.075); }), "s.csv:2: id: empty");
	assert_contains(error_of([] { survey_read("/nonexistent.csv", 0.075); }), "/nonexistent.csv:0: cannot open");
	// The --points file keeps refusing a disagreeing repeat: one table, one value.
	assert_contains(error_of([] { xyz_csv_parse("p.csv", "id,x,y,z\nA,1,2,3\nA,1,2,3.01\n"); }),
			"p.csv:3: id: point 'A' repeated with different coordinates (first at p.csv:2)");
	assert_int_equal(xyz_csv_parse("p.csv", "id,x,y,z\nA,1,2,3\nA,1,2,3\n").size(), 1);
}

// CSV as depots write it: ';' or tab with decimal commas, quotes, header
// words of office packages, units in the header; forced dialects.
static void test_csv_dialects(void **state)
{
	(void)state;
	auto a = survey_parse("a.csv", "Name;Easting;Northing;Elevation\nC1;0,867;2,642;-0,071\n", 0.075);
	assert_string_equal(a[0].id.c_str(), "C1");
	assert_near(a[0].xyz_m.x(), 2.642, 1e-15);   // north
	assert_near(a[0].xyz_m.y(), 0.867, 1e-15);
	assert_near(a[0].xyz_m.z(), -0.071, 1e-15);
	auto b = survey_parse("b.csv", "Point\tN\tE\tH\nP 7\t5400002,5\t500000,25\t1,5e1\n", 0.075);
	assert_string_equal(b[0].id.c_str(), "P 7");
	assert_near(b[0].xyz_m.x(), 5400002.5, 0);
	assert_near(b[0].xyz_m.z(), 15, 0);
	// Under ';' either mark, one per number; forced, only the one given.
	assert_near(survey_parse("c.csv", "id;x;y;z\nA;1.5;2,5;3\n", 0.075)[0].xyz_m.y(), 2.5, 0);
	assert_contains(error_of([] { survey_parse("c.csv", "id;x;y;z\nA;1.005,5;2;3\n", 0.075); }),
			"c.csv:2: x: '1.005,5' has both '.' and ','");
	assert_contains(error_of([] { survey_parse("c.csv", "id;x;y;z\nA;1.5;2;3\n", 0.075, nullptr,
						   CsvDialect{0, CsvDialect::Decimal::Comma}); }),
			"c.csv:2: x: '1.5' has a '.' where this file's decimal mark is ','");
	assert_contains(error_of([] { survey_parse("d.csv", "id;x;y;z\nA;1,5;2;3\n", 0.075, nullptr,
						   CsvDialect{0, CsvDialect::Decimal::Point}); }),
			"d.csv:2: x: '1,5' has a ','");
	assert_contains(error_of([] { survey_parse("e.csv", "id,x,y,z\nA,\"1,5\",2,3\n", 0.075); }),
			"e.csv:2: x: '1,5' has a ','");
	// Quotes: a delimiter and a doubled quote inside a field.
	auto f = survey_parse("f.csv", "\"Point ID\",\"Northing (m)\",\"Easting [m]\",\"Elevation\"\n"
			      "\"A,\"\"1\"\"\", \"1.25\" ,2,3\n", 0.075);
	assert_string_equal(f[0].id.c_str(), "A,\"1\"");
	assert_near(f[0].xyz_m.x(), 1.25, 0);
	// A forced delimiter overrides the header's look.
	auto g = survey_parse("g.csv", "id,x,y,z,note;remark\nA,1,2,3,roof;left\n", 0.075, nullptr,
			      CsvDialect{',', CsvDialect::Decimal::Detect});
	assert_string_equal(g[0].id.c_str(), "A");
	assert_near(g[0].xyz_m.z(), 3, 0);
	assert_contains(error_of([] { survey_parse("h.csv", "id,x,y,z\nA,1,2,3\n", 0.075, nullptr,
						   CsvDialect{0, CsvDialect::Decimal::Comma}); }),
			"h.csv:1: header: a decimal comma needs another delimiter");
	assert_contains(error_of([] { survey_parse("i.csv", "id,x,northing,y,z\n", 0.075); }),
			"i.csv:1: header: columns 'x' and 'northing' both give the north coordinate");
	assert_contains(error_of([] { survey_parse("j.csv", "id,N (ft),E,H\n", 0.075); }),
			"j.csv:1: header: column 'N (ft)' is not in metres");
	assert_contains(error_of([] { survey_parse("k.csv", "id,x,y,z\n\"A,1,2,3\n", 0.075); }),
			"k.csv:2: column 1: quote not closed");
	// Every line end, and a BOM before the header.
	for (const char *eol : {"\n", "\r\n", "\r"}) {
		const std::string t = std::string("\xEF\xBB\xBFid,x,y,z") + eol + "A,1,2,3" + eol + "# c" + eol + "B,4,5,6";
		auto p = survey_parse("l.csv", t, 0.075);
		assert_int_equal(p.size(), 2);
		assert_int_equal(p[1].line, 4);
		assert_near(p[1].xyz_m.z(), 6, 0);
	}
}

// Bytes that are no survey: control bytes with their place, files too large.
static void test_text_limits(void **state)
{
	(void)state;
	assert_contains(error_of([] { survey_parse("a.csv", "id,x,y,z\nA,\x01,2,3\n", 0.075); }),
			"a.csv:2: column 3: control byte 0x01");
	assert_contains(error_of([] { survey_parse("a.csv", "id,x,y,z\r\nA,1,2,3\r\nB\x1b", 0.075); }),
			"a.csv:3: column 2: control byte 0x1b");
	assert_contains(error_of([] { survey_parse("a.gsi", std::string("110001+00000001\0", 16), 0.075); }),
			"a.gsi:1: column 16: control byte 0x00");
	// Bytes of other encodings pass, and are escaped where a message quotes them.
	assert_contains(error_of([] { survey_parse("a.csv", "id,x,y,z\nA,1\xb0,2,3\n", 0.075); }),
			"a.csv:2: x: '1\\xb0' is not a decimal number");
	assert_contains(error_of([] { survey_parse("big.csv", std::string(kMaxInputBytes + 1, ' '), 0.075); }),
			"big.csv:0: file of 67108865 bytes is larger than the 64 MiB");
	// A file is refused by its size before it is read (a sparse file here).
	char path[] = "/tmp/test_solver_inputs_big_XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	assert_int_equal(ftruncate(fd, (off_t)kMaxInputBytes + 1), 0);
	close(fd);
	const std::string p = path;
	assert_contains(error_of([&] { survey_read(p, 0.075); }), "is larger than the 64 MiB");
	unlink(path);
}

static void test_merge_repeats(void **state)
{
	(void)state;
	// 2 mm per axis: two measurements of one point differ by < 9.5 mm in 99 %.
	const double tol = survey_repeat_tolerance_m(0.002);
	assert_near(tol, 0.002 * std::sqrt(2 * 11.3449), 1e-6);
	auto a = survey_parse("a.csv", "id,x,y,z\nA,1,2,3\nB,0,0,0\nD,0,0,0\n", 0.075);
	auto b = survey_parse("b.csv", "id,x,y,z\n\nB,0,0,0.0000001\nA,1,2,3.004\nD,0,0,0.05\n", 0.075);
	std::vector<std::string> notes;
	auto m = survey_merge({a, b}, tol, &notes);
	assert_int_equal(m.size(), 3);
	assert_near(m["A"].xyz_m.z(), 3.002, 1e-12);   // the mean
	assert_true(m["A"].unusable.empty());
	assert_int_equal(notes.size(), 1);   // B is identical: no note
	assert_contains(notes[0], "point 'A' measured 2 times (a.csv:2, b.csv:4), at most 4.0 mm apart; their mean is used");
	assert_contains(m["D"].unusable, "b.csv:5: id: point 'D' measured at a.csv:4 and b.csv:5, 50.0 mm apart");
	// An unusable record gives way to a usable one of the same id.
	SurveyPoint u = a[0];
	u.unusable = "x.gsi:9: height (WI 83): not measured (dashes)";
	u.xyz_m.z() = 0;
	auto n = survey_merge({{u}, a}, tol, &notes);
	assert_true(n["A"].unusable.empty());
	assert_near(n["A"].xyz_m.z(), 3, 0);
}

// ---- polar CSV (docs/method.md §5)

static void test_polar_csv(void **state)
{
	(void)state;
	SurveyFormat fmt;
	auto p = survey_parse("p.csv",
			      "# station 100 200 10 1.5\n"
			      "id,hz_gon,v_gon,sd_m,sphere\n"
			      "S1,50,100,10,1\n"
			      "R1,0,0,2,0\n"
			      "# station 0 0 0 0\n"
			      "R2,300,50,4,no\n",
			      0.075, &fmt);
	assert_true(fmt == SurveyFormat::PolarCsv);
	assert_int_equal(p.size(), 3);
	// 50 gon = 45°, horizontal sight (100 gon): distance 10 + r0.
	const double d = 10.075 / std::sqrt(2.0);
	assert_near(p[0].xyz_m.x(), 100 + d, 1e-9);
	assert_near(p[0].xyz_m.y(), 200 + d, 1e-9);
	assert_near(p[0].xyz_m.z(), 11.5, 1e-9);
	// Zenith 0: straight up, plain point r0 = 0.
	assert_near(p[1].xyz_m.x(), 100, 1e-9);
	assert_near(p[1].xyz_m.z(), 13.5, 1e-9);
	// 300 gon = 270°, zenith 45°: x 0, y −4 sin 45°, z 4 cos 45°.
	assert_near(p[2].xyz_m.x(), 0, 1e-9);
	assert_near(p[2].xyz_m.y(), -4 / std::sqrt(2.0), 1e-9);
	assert_near(p[2].xyz_m.z(), 4 / std::sqrt(2.0), 1e-9);
	// Station per row, degrees, explicit r0.
	auto q = survey_parse("q.csv", "id;hz_deg;zenith_deg;sd_m;r0_m;stn_x;stn_y;stn_z;hi_m\nS;90;90;5;0.1;1;1;1;0.5\n", 0.075);
	assert_near(q[0].xyz_m.x(), 1, 1e-9);
	assert_near(q[0].xyz_m.y(), 6.1, 1e-9);
	assert_near(q[0].xyz_m.z(), 1.5, 1e-9);
	assert_contains(error_of([] { survey_parse("q.csv", "id,hz_gon,v_gon,sd_m\nA,1,2,-3\n", 0.075); }),
			"q.csv:2: sd_m: negative");
	assert_contains(error_of([] { survey_parse("q.csv", "id,hz_gon,sd_m\nA,1,2\n", 0.075); }),
			"q.csv:1: header: polar CSV needs");
	assert_contains(error_of([] { survey_parse("q.csv", "id,hz_gon,v_gon,sd_m,stn_x\nA,1,2,3,4\n", 0.075); }),
			"station columns");
	assert_contains(error_of([] { survey_parse("q.csv", "# station 1 2 x 4\nid,hz_gon,v_gon,sd_m\nA,1,2,3\n", 0.075); }),
			"q.csv:1: station Z");
	assert_contains(error_of([] { survey_parse("q.csv", "id,hz_gon,v_gon,sd_m,sphere\nA,1,2,3,maybe\n", 0.075); }),
			"q.csv:2: sphere:");
}

// ---- Leica GSI (docs/survey-formats.md, its sample lines)

static const char kGsi8[] =
	"110001+00000001 21.322+03496940 22.322+09364360 31..00+00030485 51..1.+0000+000 87..10+00001500 81..00+00515836 82..00+00525871 83..00+00003079";
static const char kGsi16[] =
	"*110002+00000000GDEM5415 21.024+0000000003545100 22.024+0000000009117510 31...0+0000000000013825 51....+000000000017+000 87...0+0000000000001300 88...0+0000000000001324";

static void test_gsi_words(void **state)
{
	(void)state;
	GsiWord w = gsi_split_word("f", 1, "21.322+03496940", false);
	assert_int_equal(w.wi, 21);
	assert_near(rad2deg(gsi_angle_rad("f", 1, w)) / 0.9, 34.96940, 1e-9);   // gon
	w = gsi_split_word("f", 1, "22.322+09364360", false);
	assert_near(rad2deg(gsi_angle_rad("f", 1, w)) / 0.9, 93.64360, 1e-9);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "31..00+00030485", false)), 30.485, 1e-12);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "87..10+00001500", false)), 1.500, 1e-12);
	w = gsi_split_word("f", 1, "21.024+0000000003545100", true);
	assert_near(rad2deg(gsi_angle_rad("f", 1, w)), 35 + 45 / 60.0 + 10.0 / 3600, 1e-9);
	w = gsi_split_word("f", 1, "22.024+0000000009117510", true);
	assert_near(rad2deg(gsi_angle_rad("f", 1, w)), 91 + 17 / 60.0 + 51.0 / 3600, 1e-9);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "31...0+0000000000013825", true)), 13.825, 1e-12);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "88...0+0000000000001324", true)), 1.324, 1e-12);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "83..06-00012345", false)), -1.2345, 1e-12);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "83..08+00012345", false)), 0.12345, 1e-12);
	assert_near(gsi_length_m("f", 1, gsi_split_word("f", 1, "83..01+00010000", false)), 3.048, 1e-12);
	// A 3-digit word index (digital levels).
	w = gsi_split_word("f", 1, "573.326+00001000", false);
	assert_int_equal(w.wi, 573);
	assert_near(rad2deg(gsi_angle_rad("f", 1, gsi_split_word("f", 1, "21.325+01000000", false))), 360.0 * 100 / 6400, 1e-9);
}

static void test_gsi_lines(void **state)
{
	(void)state;
	SurveyFormat fmt;
	auto p = survey_parse("a.gsi", kGsi8, 0.075, &fmt);
	assert_true(fmt == SurveyFormat::Gsi);
	assert_int_equal(p.size(), 1);
	assert_string_equal(p[0].id.c_str(), "1");
	assert_near(p[0].xyz_m.x(), 525.871, 1e-9);   // northing
	assert_near(p[0].xyz_m.y(), 515.836, 1e-9);   // easting
	assert_near(p[0].xyz_m.z(), 3.079, 1e-9);
	auto q = survey_parse("b.gsi", std::string(kGsi16) + "\n", 0.075, &fmt);
	assert_true(fmt == SurveyFormat::Gsi);
	assert_string_equal(q[0].id.c_str(), "GDEM5415");
	// Reduced from a station at the origin: hi 1.324, reflector 1.300.
	const double A = deg2rad(35 + 45 / 60.0 + 10.0 / 3600), U = deg2rad(91 + 17 / 60.0 + 51.0 / 3600);
	assert_near(q[0].xyz_m.x(), 13.825 * std::sin(U) * std::cos(A), 1e-9);
	assert_near(q[0].xyz_m.y(), 13.825 * std::sin(U) * std::sin(A), 1e-9);
	assert_near(q[0].xyz_m.z(), 1.324 + 13.825 * std::cos(U) - 1.300, 1e-9);
	// Both lines in one file, with a station block first that moves the polar point.
	auto r = survey_parse("c.gsi",
			      std::string("110099+0000STN1 84..00+00001000 85..00+00002000 86..00+00000500 88..00+00001500\n") +
			      kGsi8 + "\n" + kGsi16 + "\n", 0.075);
	assert_int_equal(r.size(), 2);
	assert_near(r[1].xyz_m.x(), 2.0 + 13.825 * std::sin(U) * std::cos(A), 1e-9);
	assert_near(r[1].xyz_m.y(), 1.0 + 13.825 * std::sin(U) * std::sin(A), 1e-9);
	assert_near(r[1].xyz_m.z(), 0.5 + 1.324 + 13.825 * std::cos(U) - 1.300, 1e-9);
}

static void test_gsi_errors(void **state)
{
	(void)state;
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 21.322*03496940\n", 0.075); }),
			"g.gsi:1: GSI word '21.322*03496940': sign is not + or -");
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 81..00+0051583\n", 0.075); }),
			"g.gsi:1: GSI word '81..00+0051583': wrong length for GSI-8");
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 81..00+0051x836 82..00+00525871 83..00+00003079\n", 0.075); }),
			"g.gsi:1: GSI WI 81: data '0051x836' is not numeric");
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 81..09+00515836 82..00+00525871 83..00+00003079\n", 0.075); }),
			"units code '9' is not a length");
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 81..00+00515836\n", 0.075); }),
			"incomplete target coordinates");
	// A direction alone (a backsight) has no position: kept, unusable.
	auto d = survey_parse("g.gsi", "110001+00000001 21.322+03496940\n", 0.075);
	assert_int_equal(d.size(), 1);
	assert_contains(d[0].unusable, "g.gsi:1: point '1' has neither coordinates");
	assert_contains(error_of([] { survey_parse("g.gsi", "110001+00000001 21.324+00060000 22.322+09364360 31..00+00030485\n", 0.075); }),
			"minutes or seconds > 59");
}

// Blocks as instruments write them: dashes, unknown and 3-digit words,
// station blocks with carried heights, coordinates next to polar words.
static void test_gsi_real_exports(void **state)
{
	(void)state;
	// The dashed height of docs/survey-formats.md, among other blocks.
	const std::string f =
		"*110003+0000000000000P17 81..10+0000000000515836 82..10+0000000000525871 83..10+00000000000----- \r\n"
		"*410004+000000000000ROOF 42....+0000000000000001 71....+LEFT\r\n"
		"110005+000000w1 573.326+00001000 81..06+00012345 82..06+00054321 83..08+00000500\r\n";
	auto p = survey_parse("d.gsi", f, 0.075);
	assert_int_equal(p.size(), 2);
	assert_string_equal(p[0].id.c_str(), "P17");
	assert_contains(p[0].unusable, "d.gsi:1: height (WI 83): not measured (dashes)");
	assert_string_equal(p[1].id.c_str(), "w1");
	assert_true(p[1].unusable.empty());
	assert_near(p[1].xyz_m.x(), 5.4321, 1e-12);
	assert_near(p[1].xyz_m.y(), 1.2345, 1e-12);
	assert_near(p[1].xyz_m.z(), 0.005, 1e-12);

	// Station block (E 100, N 200, H 10, hi 1.6, reflector 1.5), then a polar
	// block in gon without 87 (the reflector height carries over), then one
	// with its own 87 and one with both coordinates and polar words.
	const std::string g =
		"110001+0000STN1 84..10+00100000 85..10+00200000 86..10+00010000 87..10+00001500 88..10+00001600\r"
		"110002+000000P1 21.102+10000000 22.102+09000000 31..00+00010000\r"
		"110003+000000P2 22.102+10000000 31..00+00005000 21.102+30000000 87..10+00002000\r"
		"110004+000000P3 21.102+00000000 22.102+10000000 31..00+00001000 81..00+00001000 82..00+00002000 83..00+00003000\r"
		"110005+000000P4 21.102+00000000 22.102+10000000 31..00+00001000 81..00+00001000 82..00+00002000 83..00+--------\r";
	auto q = survey_parse("p.gsi", g, 0.075);
	assert_int_equal(q.size(), 4);
	// P1: Hz 100 gon (east), V 90 gon: 10 m horizontal, 10·cos(90 gon) up.
	const double v1 = deg2rad(81.0);
	assert_near(q[0].xyz_m.x(), 200 + 10 * std::sin(v1) * std::cos(kPi / 2), 1e-9);
	assert_near(q[0].xyz_m.y(), 100 + 10 * std::sin(v1), 1e-9);
	assert_near(q[0].xyz_m.z(), 10 + 1.6 + 10 * std::cos(v1) - 1.5, 1e-9);
	// P2: Hz 300 gon (west), level, reflector 2.0.
	assert_near(q[1].xyz_m.x(), 200, 1e-9);
	assert_near(q[1].xyz_m.y(), 100 - 5, 1e-9);
	assert_near(q[1].xyz_m.z(), 10 + 1.6 - 2.0, 1e-9);
	// P3: the instrument's coordinates win.
	assert_near(q[2].xyz_m.x(), 2, 1e-12);
	assert_near(q[2].xyz_m.z(), 3, 1e-12);
	// P4: its height was not computed, the polar words give it (reflector 2.0 carried).
	assert_true(q[3].unusable.empty());
	assert_near(q[3].xyz_m.x(), 201, 1e-9);
	assert_near(q[3].xyz_m.z(), 10 + 1.6 - 2.0, 1e-9);

	// A station whose height is dashed: its polar points cannot be used.
	auto r = survey_parse("s.gsi",
			      "110001+0000STN1 84..10+00100000 85..10+00200000 86..10+0000---- 88..10+00001600\n"
			      "110002+000000P1 21.102+10000000 22.102+09000000 31..00+00010000\n", 0.075);
	assert_int_equal(r.size(), 1);
	assert_contains(r[0].unusable, "s.gsi:1: station height (WI 86): not measured");
	// A dashed distance.
	auto s = survey_parse("t.gsi", "110002+000000P1 21.102+10000000 22.102+09000000 31..00+-------- \n", 0.075);
	assert_contains(s[0].unusable, "t.gsi:1: slope distance (WI 31): not measured");
	// A note line some tools put above the blocks.
	assert_int_equal(survey_parse("n.gsi", std::string("# job 12\n") + kGsi8 + "\n", 0.075).size(), 1);
	// A used word of the wrong length is still an error; an unused one is skipped.
	assert_contains(error_of([] { survey_parse("u.gsi", "110002+000000P1 81..00+0000010000 82..00+00000000 83..00+00000000\n", 0.075); }),
			"u.gsi:1: GSI word '81..00+0000010000': wrong length for GSI-8");
	assert_contains(error_of([] { survey_parse("u.gsi", "110002+000000P1 hello\n", 0.075); }),
			"u.gsi:1: GSI word 'hello': not a GSI word");
}

static const char kLandXml[] =
	"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
	"<!-- written by hand -->\n"
	"<LandXML xmlns=\"http://www.landxml.org/schema/LandXML-1.2\" version=\"1.2\">\n"
	"  <Units><Metric linearUnit=\"meter\" areaUnit=\"squareMeter\" volumeUnit=\"cubicMeter\"/></Units>\n"
	"  <CgPoints name=\"job &amp; co\">\n"
	"    <CgPoint name=\"C1\" code=\"roof\">5400002.642 500000.867 0.071</CgPoint>\n"
	"    <CgPoint name=\"A&#38;B\"><![CDATA[1 2 3]]></CgPoint>\n"
	"    <CgPoint name=\"C1b\" pntRef=\"C1\"/>\n"
	"    <CgPoint name=\"flat\">10 20</CgPoint>\n"
	"  </CgPoints>\n"
	"</LandXML>\n";

static void test_landxml(void **state)
{
	(void)state;
	SurveyFormat fmt;
	auto p = survey_parse("a.xml", kLandXml, 0.075, &fmt);
	assert_true(fmt == SurveyFormat::LandXml);
	assert_int_equal(p.size(), 4);
	assert_string_equal(p[0].id.c_str(), "C1");
	assert_int_equal(p[0].line, 6);
	assert_near(p[0].xyz_m.x(), 5400002.642, 0);   // northing first (LandXML 1.2)
	assert_near(p[0].xyz_m.y(), 500000.867, 0);
	assert_string_equal(p[1].id.c_str(), "A&B");
	assert_near(p[1].xyz_m.z(), 3, 0);
	assert_near(p[2].xyz_m.y(), 500000.867, 0);
	assert_contains(p[3].unusable, "a.xml:9: CgPoint 'flat': no elevation");
	// Axes east before north in the coordinate system's WKT (the base
	// geographic system's axes, deeper, do not count); feet.
	const std::string en =
		"<LandXML><Units><Imperial linearUnit=\"USSurveyFoot\"/></Units>"
		"<CoordinateSystem ogcWktCode='PROJCS[\"x\",GEOGCS[\"g\",AXIS[\"Lat\",NORTH],AXIS[\"Lon\",EAST]],"
		"AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]'/>"
		"<CgPoints><CgPoint name=\"P\">3937 7874 39.37</CgPoint></CgPoints></LandXML>";
	auto q = survey_parse("b.xml", en, 0.075);
	assert_near(q[0].xyz_m.x(), 2400, 1e-9);   // north, from the second number
	assert_near(q[0].xyz_m.y(), 1200, 1e-9);
	assert_near(q[0].xyz_m.z(), 12, 1e-9);
	auto bad = [](const std::string &body) {
		return error_of([&] { survey_parse("c.xml", "<LandXML>\n<CgPoints>\n" + body + "\n</CgPoints>\n</LandXML>\n", 0.075); });
	};
	assert_contains(bad("<CgPoint name=\"A\">1 2 3</CgPoints>"), "c.xml:3: XML: </CgPoints> does not close <CgPoint>");
	assert_contains(bad("<CgPoint>1 2 3</CgPoint>"), "c.xml:3: CgPoint name: missing");
	assert_contains(bad("<CgPoint name=\"A\">1 2 3 4</CgPoint>"), "c.xml:3: CgPoint 'A': expected 2 or 3 coordinates, found 4");
	assert_contains(bad("<CgPoint name=\"A\">1 nan 3</CgPoint>"), "c.xml:3: CgPoint 'A': 'nan' is not a finite number");
	assert_contains(bad("<CgPoint name=\"A&foo;\">1 2 3</CgPoint>"), "c.xml:3: XML: unknown entity");
	assert_contains(bad("<CgPoint name=\"B\" pntRef=\"Z\"/>"), "c.xml:3: CgPoint pntRef: point 'Z' is not defined");
	assert_contains(error_of([] { survey_parse("d.xml", "<!DOCTYPE x [<!ENTITY a \"b\">]>\n<LandXML/>", 0.075); }),
			"d.xml:1: XML: a DOCTYPE with declarations is not read");
	assert_contains(error_of([] { survey_parse("e.xml", "<LandXML>\n<CgPoints>\n", 0.075); }), "not closed at the end");
	assert_contains(error_of([] { survey_parse("f.xml", "<LandXML>\n</LandXML>\n", 0.075); }), "holds no <CgPoint>");
}

// ---- results log

static std::string fix_line(const char *scanner, int id, double x, double y, double z, const char *state,
			    const char *quality = "good", double sigma = 0.0005)
{
	char buf[600];
	std::snprintf(buf, sizeof buf,
		      "{\"event\":\"sphere\",\"time\":\"2026-12-14T10:00:00.000000Z\",\"scanner\":\"%s\",\"id\":%d,"
		      "\"state\":\"%s\",\"x\":%.6f,\"y\":%.6f,\"z\":%.6f,\"r\":0.0674,\"s\":0.0329,"
		      "\"sigma_x\":%g,\"sigma_y\":%g,\"sigma_z\":%g,\"scans\":250,\"points\":17.2,"
		      "\"rms\":0.0068,\"first_scan\":1,\"last_scan\":250,\"quality\":\"%s\"}\n",
		      scanner, id, state, x, y, z, sigma, sigma, sigma, quality);
	return buf;
}

static void test_log_last_record_and_torn_line(void **state)
{
	(void)state;
	std::string log = "{\"event\":\"start\",\"time\":\"t\"}\n" + fix_line("rear", 1, 1, 0.03, -1, "locked") +
			  fix_line("left", 1, 9, 9, 9, "final") + fix_line("rear", 2, -1, 0.03, -1, "locked") +
			  fix_line("rear", 1, 1.001, 0.03, -1, "final") + "{\"event\":\"sphere\",\"scanner\":\"re";
	std::vector<std::string> warn;
	auto f = spheres_parse("r.jsonl", log, "rear", &warn);
	assert_int_equal(f.size(), 2);
	assert_string_equal(f[0].id.c_str(), "1");
	assert_near(f[0].xyz_m.x(), 1.001, 1e-12);   // last record per id
	assert_string_equal(f[0].state.c_str(), "final");
	assert_int_equal(f[0].line, 5);
	assert_int_equal(warn.size(), 1);
	assert_contains(warn[0], "r.jsonl:6: torn or unparseable last line skipped");
}

static void test_log_errors(void **state)
{
	(void)state;
	std::vector<std::string> warn;
	std::string good = fix_line("rear", 1, 1, 0.03, -1, "final");
	// A damaged line that still ends like a record is an error ...
	assert_contains(error_of([&] { spheres_parse("r.jsonl", good + "{\"event\":\"sphere\",}\n" + good, "rear", &warn); }),
			"r.jsonl:2: not a JSON object");
	// ... a torn write fenced off by a restarted daemon is skipped with a warning.
	warn.clear();
	auto torn = spheres_parse("r.jsonl", good + "{\"event\":\"sphere\",\"scanner\":\"rear\",\"id\":7,\"st\n" +
					     fix_line("rear", 8, 2, 0.03, -1, "final"), "rear", &warn);
	assert_int_equal(torn.size(), 2);
	assert_int_equal(warn.size(), 1);
	assert_contains(warn[0], "r.jsonl:2: torn line (an interrupted write) skipped");
	warn.clear();
	std::string nox = good;
	nox.replace(nox.find("\"x\":"), 4, "\"q\":");
	assert_contains(error_of([&] { spheres_parse("r.jsonl", good + nox, "rear", &warn); }),
			"r.jsonl:2: x: missing in sphere record");
	std::string strx = good;
	strx.replace(strx.find("\"x\":1.000000"), 12, "\"x\":\"1.0\"");
	assert_contains(error_of([&] { spheres_parse("r.jsonl", strx, "rear", &warn); }), "r.jsonl:1: x: not a number");
	assert_contains(error_of([&] { spheres_parse("r.jsonl", "[1,2]\n" + good, "rear", &warn); }),
			"r.jsonl:1: not a JSON object");
	assert_contains(error_of([&] { spheres_parse("r.jsonl", "{\"time\":\"t\"}\n" + good, "rear", &warn); }),
			"r.jsonl:1: event: missing");
	// States and quality.
	warn.clear();
	auto f = spheres_parse("r.jsonl", fix_line("rear", 1, 1, 0, 0, "lost") + fix_line("rear", 2, 2, 0, 0, "final", "poor"),
			       "rear", &warn);
	assert_int_equal(f.size(), 1);
	assert_string_equal(f[0].id.c_str(), "2");
	assert_int_equal(warn.size(), 2);
	assert_contains(warn[0], "state: sphere 1 skipped, state 'lost'");
	assert_contains(warn[1], "quality: sphere 2 has quality 'poor'; used");
	// A blank trailing line is not a torn line.
	warn.clear();
	f = spheres_parse("r.jsonl", good + "\n\n", "rear", &warn);
	assert_int_equal(f.size(), 1);
	assert_true(warn.empty());
}

// A value the daemon could not compute, written as null: that fix only.
static void test_log_null_field(void **state)
{
	(void)state;
	std::string nul = fix_line("rear", 2, 2, 0.03, -1, "final");
	nul.replace(nul.find("\"sigma_y\":"), 17, "\"sigma_y\":null,");
	std::string nid = fix_line("rear", 5, 5, 0.03, -1, "final");
	nid.replace(nid.find("\"id\":5"), 6, "\"id\":null");
	std::vector<std::string> warn;
	auto f = spheres_parse("r.jsonl", fix_line("rear", 1, 1, 0.03, -1, "final") + nul +
					  fix_line("rear", 3, 3, 0.03, -1, "final") + nid +
					  // A later good record of 3, a later null one of 1.
					  fix_line("rear", 3, 3.001, 0.03, -1, "final"), "rear", &warn);
	assert_int_equal(f.size(), 2);
	assert_string_equal(f[0].id.c_str(), "1");
	assert_string_equal(f[1].id.c_str(), "3");
	assert_near(f[1].xyz_m.x(), 3.001, 1e-12);
	assert_int_equal(warn.size(), 2);
	assert_contains(warn[0], "r.jsonl:4: id: null; sphere record skipped");
	assert_contains(warn[1], "r.jsonl:2: sigma_y: null; sphere 2 not usable, skipped");
	// The last record per id is the answer, even when it is the null one.
	warn.clear();
	std::string n1 = fix_line("rear", 1, 1, 0.03, -1, "final");
	n1.replace(n1.find("\"quality\":\"good\""), 16, "\"quality\":null");
	auto g = spheres_parse("r.jsonl", fix_line("rear", 1, 1, 0.03, -1, "final") + n1, "rear", &warn);
	assert_int_equal(g.size(), 0);
	assert_contains(warn[0], "r.jsonl:2: quality: null; sphere 1 not usable");
}

static void test_log_merge(void **state)
{
	(void)state;
	std::vector<std::string> warn;
	// Ids 1 and 3 are the same sphere after a reconnection (1.5 mm apart,
	// sigmas 0.5 mm): merged by inverse-variance weights; id 2 is 3 cm away.
	std::string log = fix_line("rear", 1, 1.0000, 0.03, -1, "final", "good", 0.0005) +
			  fix_line("rear", 2, 1.0300, 0.03, -1, "final", "good", 0.0005) +
			  fix_line("rear", 3, 1.0015, 0.03, -1, "final", "good", 0.001);
	auto m = spheres_merge(spheres_parse("r.jsonl", log, "rear", &warn), &warn);
	assert_int_equal(m.size(), 2);
	assert_int_equal(m[0].ids.size(), 2);
	assert_string_equal(m[0].ids[1].c_str(), "3");
	// Weights 4:1.
	assert_near(m[0].xyz_m.x(), (4 * 1.0 + 1.0015) / 5, 1e-9);
	assert_near(m[0].sigma_m.x(), 1 / std::sqrt(1 / 0.0005 / 0.0005 + 1 / 0.001 / 0.001), 1e-12);
	assert_contains(warn.back(), "merged");

	// A sphere nudged by 4 mm: the daemon ended fix 5 'moved' and locked
	// fix 6 at the new place.  Within the merge distance, yet two positions:
	// the later one is used, never their mean.
	warn.clear();
	std::string moved = fix_line("rear", 5, 2.0000, 0.03, -1, "final", "good", 0.0005);
	moved.insert(moved.rfind('}'), ",\"end\":\"moved\"");
	const std::string nudged = moved + fix_line("rear", 6, 2.0040, 0.03, -1, "final", "good", 0.0005);
	auto n = spheres_merge(spheres_parse("n.jsonl", nudged, "rear", &warn), &warn);
	assert_int_equal(n.size(), 1);
	assert_string_equal(n[0].id.c_str(), "6");
	assert_near(n[0].xyz_m.x(), 2.0040, 1e-12);
	assert_contains(warn.back(), "fix 5 ended 'moved' and fix 6 is its new place 4.0 mm away; fix 5 not used");
	// Moved far (to another place): both fixes stay, unmerged.
	warn.clear();
	const std::string far = moved + fix_line("rear", 7, 2.5, 0.03, -1, "final", "good", 0.0005);
	assert_int_equal(spheres_merge(spheres_parse("f.jsonl", far, "rear", &warn), &warn).size(), 2);
}

// ---- matching

static void paper_points(std::vector<Eigen::Vector3d> *S, std::vector<Eigen::Vector3d> *T)
{
	*S = {{0, -0.0630, 0}, {-1.6536, 0.0329, -0.7833}, {1.5443, 0.0289, -0.8418}, {2.2372, 0.0213, -0.8509}};
	*T = {{4.2684, 1.3639, -0.6078}, {4.1908, -0.2730, -1.4255}, {4.1660, 2.9205, -1.4310}, {4.1458, 3.6051, -1.4314}};
}

static void test_match_paper(void **state)
{
	(void)state;
	std::vector<Eigen::Vector3d> S, T;
	paper_points(&S, &T);
	// Logged in another order under daemon ids, plus a TS point of another scanner.
	std::vector<std::string> sph = {"7", "5", "6"};
	std::vector<Eigen::Vector3d> sphS = {S[3], S[1], S[2]};
	std::vector<std::string> cand = {"202", "203", "204", "102"};
	std::vector<Eigen::Vector3d> candT = {T[1], T[2], T[3], Eigen::Vector3d(0.5, 0.2, 0.3)};
	MatchResult r = match_spheres(S[0], T[0], sph, sphS, cand, candT, 0.015);
	assert_int_equal(r.pairs.size(), 3);
	// Sphere 7 -> 204, 5 -> 202, 6 -> 203.
	assert_string_equal(cand[r.pairs[0].second].c_str(), "204");
	assert_string_equal(cand[r.pairs[1].second].c_str(), "202");
	assert_string_equal(cand[r.pairs[2].second].c_str(), "203");
	assert_true(r.best_rms_m < 0.015);
	assert_true(r.second_rms_m > 0.03);
	// More logged spheres than candidates: a spurious fix is left out.
	sph.push_back("9");
	sphS.push_back(Eigen::Vector3d(-3, 0.02, -1.9));
	cand.pop_back();
	candT.pop_back();
	r = match_spheres(S[0], T[0], sph, sphS, cand, candT, 0.015);
	assert_int_equal(r.pairs.size(), 3);
	for (const auto &p : r.pairs)
		assert_true(sph[p.first] != "9");
}

static void test_match_ambiguous_and_poor(void **state)
{
	(void)state;
	// Two spheres mirror-symmetric about the feature point: the distances cannot tell them apart.
	Eigen::Vector3d fS(0, -0.063, 0), fT(5, 5, 0);
	std::vector<Eigen::Vector3d> sphS = {{-1.5, 0.03, -1}, {1.5, 0.03, -1}};
	std::vector<Eigen::Vector3d> candT = {{5 - 1, 5 - 1.1180, -1}, {5 + 1, 5 + 1.1180, -1}};
	std::string e = error_of([&] { match_spheres(fS, fT, {"1", "2"}, sphS, {"A", "B"}, candT, 0.015); });
	assert_contains(e, "matching: ambiguous");
	assert_contains(e, "TS candidates: A B; logged spheres: 1 2");
	assert_contains(e, "--match TSID=SPHEREID");
	// Break the symmetry by 40 mm: the runner-up is 27 mm RMS off, accepted.
	std::vector<Eigen::Vector3d> asym = {{-1.5, 0.03, -1}, {1.54, 0.03, -1}};
	std::vector<Eigen::Vector3d> asymT = {asym[0] - fS + fT, asym[1] - fS + fT};
	MatchResult ok = match_spheres(fS, fT, {"1", "2"}, asym, {"A", "B"}, asymT, 0.015);
	assert_near(ok.best_rms_m, 0, 1e-12);
	assert_near(ok.second_rms_m, 0.02725, 0.0001);
	assert_int_equal(ok.pairs[0].second, 0);
	// 20 mm asymmetry and B 15 mm off: best 11.3 mm, runner-up 21.2 mm is
	// outside the tolerance but not twice the best: ambiguous.
	std::vector<Eigen::Vector3d> asym2 = {{-1.5, 0.03, -1}, {1.52, 0.03, -1}};
	std::vector<Eigen::Vector3d> asym2T = {asym2[0] - fS + fT, asym2[1] - fS + fT + Eigen::Vector3d(0.015, 0, 0)};
	e = error_of([&] { match_spheres(fS, fT, {"1", "2"}, asym2, {"A", "B"}, asym2T, 0.015); });
	assert_contains(e, "matching: ambiguous");
	// Nothing fits within 15 mm.
	std::vector<Eigen::Vector3d> far = {{5, 9, -1}, {5, 12, -1}};
	e = error_of([&] { match_spheres(fS, fT, {"1", "2"}, sphS, {"A", "B"}, far, 0.015); });
	assert_contains(e, "mismatches distances by");
	auto m = match_parse_option("202=5,203=6");
	assert_int_equal(m.size(), 2);
	assert_string_equal(m[1].first.c_str(), "203");
	assert_string_equal(m[1].second.c_str(), "6");
	assert_contains(error_of([] { match_parse_option("202=5,203"); }), "--match: '203' is not TSID=SPHEREID");
	assert_contains(error_of([] { match_parse_option("202=5,202=6"); }), "repeats an id");
	assert_contains(error_of([] { match_parse_option("=5"); }), "not TSID=SPHEREID");
}

// ---- hostile input: random mutations of good files either parse or raise
// InputError, nothing else (and nothing ASan/UBSan would see).

static std::string mutate(std::mt19937 &rng, std::string s)
{
	static const char kChars[] = "0123456789+-.,;\t\n\r\"#*{}[]:eE x";
	std::uniform_int_distribution<int> op(0, 4), ch(0, (int)sizeof kChars - 2), byte(0, 255);
	const int n = 1 + (int)(rng() % 4);
	for (int k = 0; k < n && !s.empty(); ++k) {
		size_t at = rng() % s.size();
		switch (op(rng)) {
		case 0: s[at] = kChars[ch(rng)]; break;
		case 1: s.erase(at, 1 + rng() % 8); break;
		case 2: s.insert(at, 1, kChars[ch(rng)]); break;
		case 3: s[at] = (char)byte(rng); break;
		default: s.resize(at); break;
		}
	}
	return s;
}

template <typename F> static void survive(F f, long *ok, long *rejected)
{
	try {
		f();
		++*ok;
	} catch (const InputError &) {
		++*rejected;
	}
}

static void test_mutations(void **state)
{
	(void)state;
	std::mt19937 rng(31);
	long ok = 0, rejected = 0;
	const std::string csv = "# c\nid,x,y,z\nC1,2.642,0.867,0.071\n201,4.2684,1.3639,-0.6078\n";
	const std::string polar = "# station 1 2 3 1.5\nid;hz_gon;v_gon;sd_m;sphere\nS1;50;100;10;1\nR1;0;0;2;0\n";
	const std::string gsi = std::string(kGsi8) + "\n" + kGsi16 + "\n";
	std::string log;
	for (int i = 1; i <= 3; ++i)
		log += fix_line("rear", i, i, 0.03, -1, "final");
	for (int i = 0; i < 3000; ++i) {
		std::string a = mutate(rng, csv), b = mutate(rng, polar), c = mutate(rng, gsi), d = mutate(rng, log);
		survive([&] { survey_parse("m.csv", a, 0.075); }, &ok, &rejected);
		survive([&] { survey_parse("m.csv", b, 0.075); }, &ok, &rejected);
		survive([&] { survey_parse("m.gsi", c, 0.075); }, &ok, &rejected);
		const std::string x = mutate(rng, kLandXml);
		survive([&] { survey_parse("m.xml", x, 0.075); }, &ok, &rejected);
		survive([&] {
			std::vector<std::string> w;
			spheres_merge(spheres_parse("m.jsonl", d, "rear", &w), &w);
		}, &ok, &rejected);
	}
	std::string veh;
	{
		FILE *f = std::fopen("etc/vehicle.yaml", "rb");
		assert_non_null(f);
		char buf[4096];
		size_t n;
		while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
			veh.append(buf, n);
		std::fclose(f);
	}
	for (int i = 0; i < 300; ++i) {
		std::string p = temp_file(mutate(rng, veh));
		survive([&] { vehicle_load(p); }, &ok, &rejected);
		unlink(p.c_str());
	}
	// An alias bomb stays bounded.
	std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
	for (int i = 0; i < 8; ++i)
		bomb += std::string(1, (char)('b' + i)) + ": &" + (char)('b' + i) + " [*" + (char)('a' + i) + ", *" +
			(char)('a' + i) + ", *" + (char)('a' + i) + ", *" + (char)('a' + i) + ", *" + (char)('a' + i) +
			", *" + (char)('a' + i) + ", *" + (char)('a' + i) + ", *" + (char)('a' + i) + ", *" +
			(char)('a' + i) + ", *" + (char)('a' + i) + "]\n";
	std::string bp = temp_file(bomb);
	assert_contains(error_of([&] { vehicle_load(bp); }), "too large");
	unlink(bp.c_str());
	print_message("mutations: %ld parsed, %ld rejected with InputError\n", ok, rejected);
	// Both outcomes must occur, or the mutations test nothing.
	assert_true(ok > 100 && rejected > 100);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_vehicle_committed),
		cmocka_unit_test(test_vehicle_minimal_defaults),
		cmocka_unit_test(test_vehicle_errors),
		cmocka_unit_test(test_vehicle_frame_level),
		cmocka_unit_test(test_csv_orders_and_delimiters),
		cmocka_unit_test(test_csv_errors),
		cmocka_unit_test(test_csv_dialects),
		cmocka_unit_test(test_text_limits),
		cmocka_unit_test(test_merge_repeats),
		cmocka_unit_test(test_polar_csv),
		cmocka_unit_test(test_gsi_words),
		cmocka_unit_test(test_gsi_lines),
		cmocka_unit_test(test_gsi_errors),
		cmocka_unit_test(test_gsi_real_exports),
		cmocka_unit_test(test_landxml),
		cmocka_unit_test(test_log_last_record_and_torn_line),
		cmocka_unit_test(test_log_errors),
		cmocka_unit_test(test_log_null_field),
		cmocka_unit_test(test_log_merge),
		cmocka_unit_test(test_match_paper),
		cmocka_unit_test(test_match_ambiguous_and_poor),
		cmocka_unit_test(test_mutations),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
