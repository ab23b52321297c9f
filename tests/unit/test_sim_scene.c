/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_scene.c — the simulator's scene reader and pose geometry:
 * defaults, every kind of error with its FILE:LINE:COL, the shipped scenes,
 * the rotation convention of docs/method.md §3 and the LMS511 beam geometry.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "lms5xx.h"
#include "sim_geom.h"
#include "sim_scene.h"

static struct sim_scene sc;
static char err[512];

static int parse(const char *text)
{
	return sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err);
}

static void expect_error(const char *text, const char *want)
{
	int rc = parse(text);
	if (rc == 0 || strncmp(err, want, strlen(want)) != 0)
		print_error("scene:\n%s\nwant: %s\ngot:  %s\n", text, want, err);
	assert_int_equal(rc, -1);
	assert_memory_equal(err, want, strlen(want));
}

#define MIN "scanner:\n  pose: [1, 2, 3, 10, 20, 30]\n"

static void test_defaults(void **state)
{
	(void)state;
	assert_int_equal(parse(MIN), 0);
	const struct sim_scanner *s = &sc.scanner;
	assert_string_equal(s->name, "scanner");
	assert_true(s->pose[0] == 1 && s->pose[5] == 30);
	assert_true(s->frequency_hz == 25.0);
	assert_true(fabs(s->resolution_deg - 0.1667) < 1e-12);
	assert_true(s->start_deg == -5.0 && s->stop_deg == 185.0);
	assert_int_equal(s->echoes, 1);
	assert_int_equal(s->rssi, SIM_RSSI_8);
	assert_true(fabs(s->sigma_r_m - 0.007) < 1e-12);
	assert_true(s->max_range_m == 80.0);
	assert_int_equal(s->serial_number, 18110550);
	assert_int_equal(s->device_number, 1);
	assert_int_equal(s->tx_delay_us, 40500);
	assert_int_equal(s->tx_jitter_us, 0);
	assert_true(s->range_scale == 1.0 && s->range_bias_m == 0.0 && s->dropout_p == 0.0);
	assert_int_equal(sc.n_spheres, 0);
	assert_int_equal(sc.has_roof, 0);
	assert_int_equal(sc.has_total_station, 0);
	assert_string_equal(sc.feature_id, "201");
	assert_true(sc.feature_scanner_m[0] == 0 && sc.feature_scanner_m[1] == -0.063 &&
	            sc.feature_scanner_m[2] == 0);
	assert_true(fabs(sc.antenna_height_m - 0.317) < 1e-12);
}

static void test_full_scene(void **state)
{
	(void)state;
	const char *t =
		"scanner:\n"
		"  name: left\n  pose: [0, 0, 0, 0, 0, 0]\n  frequency_hz: 100\n  resolution_deg: 0.6667\n"
		"  start_deg: 0\n  stop_deg: 180\n  echoes: 3\n  rssi: none\n  sigma_r_m: 0\n"
		"  max_range_m: 40\n  serial_number: 42\n  device_number: 7\n"
		"  first_telegram_counter: 65535\n  first_scan_counter: 3\n  first_tick_us: 4294967295\n"
		"  tx_delay_us: 100\n  tx_jitter_us: 50\n  range_scale: 1.001\n  range_bias_m: -0.02\n"
		"  dropout_p: 0.01\n"
		"spheres:\n  - id: \"0012\"\n    centre_m: [1, 2, 3]\n    radius_m: 0.1\n    appear_s: 2\n    leave_s: 5\n"
		"  - {id: S2, centre_m: [4, 5, 6]}\n"
		"planes:\n  - {name: g, point: [0, 0, -1], normal: [0, 0, 2]}\n"
		"poles:\n  - {name: p, base: [1, 1, -1], radius_m: 0.05, height_m: 2}\n"
		"roof: {C1: [1,0,0], C2: [0,0,0], C3: [0,0,0.3], C4: [0,1,0], C5: [1,1,0], C6: [2,0,0],"
		" antenna_height_m: 0.3}\n"
		"total_station: {vehicle_to_ts: [1, 2, 3, 4, 5, 6], sigma_m: 0.002}\n"
		"feature: {id: \"101\", point_scanner_m: [0, -0.05, 0]}\n";
	assert_int_equal(parse(t), 0);
	assert_string_equal(sc.scanner.name, "left");
	assert_int_equal(sc.scanner.echoes, 3);
	assert_int_equal(sc.scanner.rssi, SIM_RSSI_NONE);
	assert_int_equal(sc.scanner.first_telegram_counter, 65535);
	assert_int_equal(sc.scanner.first_tick_us, 4294967295u);
	assert_int_equal(sc.scanner.tx_jitter_us, 50);
	assert_true(sc.scanner.range_scale == 1.001 && sc.scanner.range_bias_m == -0.02 &&
	            sc.scanner.dropout_p == 0.01);
	assert_int_equal(sc.n_spheres, 2);
	assert_string_equal(sc.spheres[0].id, "0012");   /* ids are strings */
	assert_true(sc.spheres[0].radius_m == 0.1 && sc.spheres[0].appear_s == 2 &&
	            sc.spheres[0].leave_s == 5);
	assert_true(sc.spheres[1].radius_m == 0.075 && sc.spheres[1].appear_s == 0 &&
	            isinf(sc.spheres[1].leave_s));
	assert_int_equal(sc.n_planes, 1);
	assert_true(fabs(sc.planes[0].normal[2] - 1.0) < 1e-15);   /* normalised */
	assert_int_equal(sc.n_poles, 1);
	assert_int_equal(sc.has_roof, 1);
	assert_true(sc.roof_m[5][0] == 2 && sc.antenna_height_m == 0.3);
	assert_int_equal(sc.has_total_station, 1);
	assert_true(sc.ts_sigma_m == 0.002);
	assert_string_equal(sc.feature_id, "101");
}

static void test_errors(void **state)
{
	(void)state;
	expect_error("", "t.yaml:1:1: empty scene");
	expect_error("planes: []\n", "t.yaml:1:1: scene: missing required key 'scanner'");
	expect_error(MIN "colour: red\n", "t.yaml:3:1: scene: unknown key 'colour'");
	expect_error(MIN "  pose: [0,0,0,0,0,0]\n", "t.yaml:3:3: scanner: duplicate key 'pose' (first at line 2)");
	expect_error(MIN "feature: {idx: 1}\n",
	             "t.yaml:3:11: feature: unknown key 'idx' (allowed: id, point_scanner_m)");
	expect_error(MIN "---\nscanner: {pose: [0,0,0,0,0,0]}\n",
	             "t.yaml:4:1: a second YAML document: the scene is one document");
	expect_error("scanner:\n  name: x\n", "t.yaml:2:3: scanner: missing required key 'pose'");
	expect_error("scanner:\n  pose: [1, 2, 3]\n", "t.yaml:2:9: scanner.pose: expected 6 numbers, found 3");
	expect_error("scanner:\n  pose: [1, 2, x, 4, 5, 6]\n",
	             "t.yaml:2:16: scanner.pose: 'x' is not a number");
	expect_error("scanner:\n  pose: [1, 2, \"3\", 4, 5, 6]\n",
	             "t.yaml:2:16: scanner.pose: expected a number");
	expect_error("scanner:\n  pose: 5\n", "t.yaml:2:9: scanner.pose: expected a list of 6 numbers");
	expect_error(MIN "  rssi: 12\n", "t.yaml:3:9: scanner.rssi: expected none, 8 or 16");
	expect_error(MIN "  echoes: 6\n", "t.yaml:3:11: scanner.echoes: 6 out of range [1, 5]");
	expect_error(MIN "  echoes: 0\n", "t.yaml:3:11: scanner.echoes: 0 out of range [1, 5]");
	expect_error(MIN "  echoes: -1\n", "t.yaml:3:11: scanner.echoes: -1 out of range [1, 5]");
	expect_error(MIN "  frequency_hz: 30\n", "t.yaml:3:17: scanner.frequency_hz: 30 Hz is not one of");
	expect_error(MIN "  frequency_hz: 100\n", "t.yaml:2:3: scanner.resolution_deg: 0.1667 deg is not offered at 100 Hz");
	{
		/* a step the family knows that its default frequency does not
		 * offer, from the table, so that a variant's table changes no test */
		uint32_t f = lms5xx.default_mode->freq_hz100, st = 0;
		for (size_t j = 0; j < lms5xx.n_known_steps && !st; j++)
			if (!lms5xx_mode_accepted(f, lms5xx.known_steps[j]))
				st = lms5xx.known_steps[j];
		assert_true(st != 0);
		char text[128], want[128];
		snprintf(text, sizeof text, MIN "  resolution_deg: %g\n", st / 10000.0);
		snprintf(want, sizeof want, "t.yaml:3:19: scanner.resolution_deg: %g deg is not offered at %g Hz",
		         st / 10000.0, f / 100.0);
		expect_error(text, want);
	}
	expect_error(MIN "  start_deg: 10\n  stop_deg: 10\n", "t.yaml:3:14: scanner: need -5 <= start_deg < stop_deg <= 185");
	expect_error(MIN "  stop_deg: 190\n", "t.yaml:3:13: scanner: need -5 <= start_deg < stop_deg <= 185");
	expect_error(MIN "  first_telegram_counter: 65536\n",
	             "t.yaml:3:27: scanner.first_telegram_counter: 65536 out of range [0, 65535]");
	expect_error(MIN "  first_tick_us: 4294967296\n",
	             "t.yaml:3:18: scanner.first_tick_us: 4294967296 out of range [0, 4294967295]");
	expect_error(MIN "  sigma_r_m: -0.1\n", "t.yaml:3:14: scanner.sigma_r_m: -0.1 out of range [0, 1]");
	expect_error(MIN "  range_scale: 1.2\n", "t.yaml:3:16: scanner.range_scale: 1.2 out of range [0.9, 1.1]");
	expect_error(MIN "  dropout_p: -0.1\n", "t.yaml:3:14: scanner.dropout_p: -0.1 out of range [0, 1]");
	expect_error(MIN "  tx_delay_us: 100\n  tx_jitter_us: 200\n",
	             "t.yaml:4:17: scanner.tx_jitter_us: larger than tx_delay_us");
	expect_error(MIN "spheres:\n  - centre_m: [0, 0, 0]\n", "t.yaml:4:5: spheres[]: missing required key 'id'");
	expect_error(MIN "spheres:\n  - {id: a, centre_m: [0, 0, 0]}\n  - {id: a, centre_m: [0, 0, 1]}\n",
	             "t.yaml:5:10: spheres[].id: 'a' used twice");
	expect_error(MIN "spheres:\n  - {id: a, centre_m: [0, 0, 0], radius_m: 0}\n",
	             "t.yaml:4:44: spheres[].radius_m: must be in (0, 10] m");
	expect_error(MIN "spheres:\n  - {id: a, centre_m: [0, 0, 0], appear_s: 5, leave_s: 4}\n",
	             "t.yaml:4:56: spheres[]: need 0 <= appear_s < leave_s");
	expect_error(MIN "spheres:\n  - {id: a b, centre_m: [0, 0, 0]}\n",
	             "t.yaml:4:10: spheres[].id: only printable ASCII");
	expect_error(MIN "spheres: {id: a}\n", "t.yaml:3:10: spheres: expected a list");
	expect_error(MIN "spheres:\n  - {id: C3, centre_m: [0, 0, 0]}\n",
	             "t.yaml:4:3: spheres: id 'C3' is also the id of a roof point");
	expect_error(MIN "spheres:\n  - {id: \"201\", centre_m: [0, 0, 0]}\n",
	             "t.yaml:4:3: spheres: id '201' is also the id of a feature point");
	expect_error(MIN "spheres:\n  - {id: \"\", centre_m: [0, 0, 0]}\n",
	             "t.yaml:4:10: spheres[].id: empty string");
	expect_error(MIN "planes:\n  - {name: g, point: [0, 0, 0], normal: [0, 0, 1], transmit: maybe}\n",
	             "t.yaml:4:62: planes[].transmit: 'maybe' must be true or false");
	expect_error(MIN "planes:\n  - {name: g, point: [0, 0, 0], normal: [0, 0, 0]}\n",
	             "t.yaml:4:41: planes[].normal: must not be zero");
	expect_error(MIN "poles:\n  - {name: p, base: [0, 0, 0], radius_m: 0.1}\n",
	             "t.yaml:4:5: poles[]: missing required key 'height_m'");
	expect_error(MIN "roof: {C1: [0,0,0]}\n", "t.yaml:3:7: roof: missing required key 'C2'");
	expect_error(MIN "total_station: {sigma_m: 0.1}\n",
	             "t.yaml:3:16: total_station: missing required key 'vehicle_to_ts'");
	expect_error(MIN "feature: {idx: 1}\n", "t.yaml:3:11: feature: unknown key 'idx'");
	expect_error("scanner:\n  pose: [1, 2\n", "t.yaml:3:1: YAML syntax:");
	expect_error("scanner: [1, 2]\n", "t.yaml:1:10: scanner: expected a mapping");
}

static void test_missing_file(void **state)
{
	(void)state;
	assert_int_equal(sim_scene_load("/nonexistent/scene.yaml", &sc, err, sizeof err), -1);
	assert_string_equal(err, "/nonexistent/scene.yaml: No such file or directory");
}

static void test_shipped_scenes(void **state)
{
	(void)state;
	const char *files[] = { "etc/demo/scene.yaml", "tests/data/scenes/one_sphere.yaml",
	                        "tests/data/scenes/roof_scanner.yaml",
	                        "tests/data/scenes/flat_ground.yaml" };
	for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
		int rc = sim_scene_load(files[i], &sc, err, sizeof err);
		if (rc)
			print_error("%s\n", err);
		assert_int_equal(rc, 0);
	}
	/* The demo: the paper's rear scanner and three spheres in sequence. */
	assert_int_equal(sim_scene_load("etc/demo/scene.yaml", &sc, err, sizeof err), 0);
	assert_int_equal(sc.n_spheres, 3);
	assert_true(sc.has_roof && sc.has_total_station);
	assert_true(sc.spheres[0].appear_s == 0 && sc.spheres[0].leave_s == 12);
	assert_true(sc.spheres[1].appear_s == 14 && sc.spheres[2].leave_s == 40);
	/* Each sphere lies S = 20..45 mm on the +y side of the scan plane. */
	struct sim_pose sTv;   /* vehicle -> scanner: inverse of the pose */
	const struct sim_pose *vTs = &sc.scanner.vehicle_T_scanner;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			sTv.R[i][j] = vTs->R[j][i];
	for (int i = 0; i < 3; i++)
		sTv.t[i] = -(sTv.R[i][0] * vTs->t[0] + sTv.R[i][1] * vTs->t[1] + sTv.R[i][2] * vTs->t[2]);
	for (unsigned k = 0; k < sc.n_spheres; k++) {
		double p[3];
		sim_pose_apply(&sTv, sc.spheres[k].centre_m, p);
		assert_true(p[1] >= 0.020 && p[1] <= 0.045);
	}
}

/* docs/method.md §3 written out: R1(α) = [[1,0,0],[0,c,s],[0,−s,c]] etc. */
static void test_rotation_convention(void **state)
{
	(void)state;
	struct sim_pose p;
	const double a = 30.0 * M_PI / 180.0;
	double v[3];
	sim_pose_from6(&p, (const double[6]){ 0, 0, 0, 30, 0, 0 });
	sim_pose_rotate(&p, (const double[3]){ 0, 1, 0 }, v);
	assert_true(fabs(v[0]) < 1e-15 && fabs(v[1] - cos(a)) < 1e-15 && fabs(v[2] + sin(a)) < 1e-15);
	sim_pose_from6(&p, (const double[6]){ 0, 0, 0, 0, 30, 0 });
	sim_pose_rotate(&p, (const double[3]){ 1, 0, 0 }, v);
	assert_true(fabs(v[0] - cos(a)) < 1e-15 && fabs(v[1]) < 1e-15 && fabs(v[2] - sin(a)) < 1e-15);
	sim_pose_from6(&p, (const double[6]){ 0, 0, 0, 0, 0, 30 });
	sim_pose_rotate(&p, (const double[3]){ 1, 0, 0 }, v);
	assert_true(fabs(v[0] - cos(a)) < 1e-15 && fabs(v[1] + sin(a)) < 1e-15 && fabs(v[2]) < 1e-15);
	/* Order R3·R2·R1: rotating e_y by α=90 then γ=90. */
	sim_pose_from6(&p, (const double[6]){ 1, 2, 3, 90, 0, 90 });
	sim_pose_apply(&p, (const double[3]){ 0, 1, 0 }, v);
	/* R1(90) e_y = (0, 0, -1); R3 keeps z. */
	assert_true(fabs(v[0] - 1) < 1e-12 && fabs(v[1] - 2) < 1e-12 && fabs(v[2] - 2) < 1e-12);
}

static void test_angle_round_trip(void **state)
{
	(void)state;
	const double cases[][3] = { { 358.4226, 0.5101, 268.7934 }, { 0, 0, 0 }, { 10, 80, 350 },
	                            { 359.5842, 1.5698, 0.4917 }, { 180, 45, 90 }, { 1, 271, 2 } };
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct sim_pose p, q;
		double six[6] = { 0, 0, 0, cases[i][0], cases[i][1], cases[i][2] }, a, b, g;
		sim_pose_from6(&p, six);
		sim_pose_angles_deg(&p, &a, &b, &g);
		assert_true(a >= 0 && a < 360 && b >= 0 && b < 360 && g >= 0 && g < 360);
		/* Angles may come back on the other branch (β > 90°): the
		 * rotation they describe must be the same. */
		sim_pose_from6(&q, (const double[6]){ 0, 0, 0, a, b, g });
		for (int r = 0; r < 3; r++)
			for (int c = 0; c < 3; c++)
				assert_true(fabs(p.R[r][c] - q.R[r][c]) < 1e-12);
	}
	struct sim_pose p;
	double a, b, g;
	sim_pose_from6(&p, (const double[6]){ 0, 0, 0, 358.4226, 0.5101, 268.7934 });
	sim_pose_angles_deg(&p, &a, &b, &g);
	assert_true(fabs(a - 358.4226) < 1e-9 && fabs(b - 0.5101) < 1e-9 && fabs(g - 268.7934) < 1e-9);
}

static void test_beam_geometry(void **state)
{
	(void)state;
	/* docs/cola-b.md §4 item 3: N = 190°/res + 1; step as sent on the wire. */
	const struct { double res; uint16_t step; unsigned n; } t[] = {
		{ 0.1667, 1667, 1141 }, { 1.0 / 6.0, 1667, 1141 }, { 0.25, 2500, 761 },
		{ 0.3333, 3333, 571 },  { 0.5, 5000, 381 },        { 0.6667, 6667, 286 },
		{ 1.0, 10000, 191 },
	};
	for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
		assert_int_equal(lms5xx_step_of_deg(t[i].res), t[i].step);
		assert_int_equal(sim_beam_count(-5, 185, t[i].res), t[i].n);
	}
	/* docs/method.md §2: θ = 90° is −z, θ = 0° is −x. */
	double d[3];
	sim_beam_dir_scanner(90, d);
	assert_true(fabs(d[0]) < 1e-15 && d[1] == 0 && fabs(d[2] + 1) < 1e-15);
	sim_beam_dir_scanner(0, d);
	assert_true(fabs(d[0] + 1) < 1e-15 && fabs(d[2]) < 1e-15);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_full_scene),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_missing_file),
		cmocka_unit_test(test_shipped_scenes),
		cmocka_unit_test(test_rotation_convention),
		cmocka_unit_test(test_angle_round_trip),
		cmocka_unit_test(test_beam_geometry),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
