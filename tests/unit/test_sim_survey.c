/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_survey.c — the simulated total-station survey and the truth
 * JSON: noiseless points equal the transformed truth (computed here with
 * an independent writing of docs/method.md §3) to 1e-9 m, through the CSV too;
 * noise has the scene's sigma; a scene without roof is refused.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "sim_scene.h"
#include "sim_survey.h"

static struct sim_scene sc;
static struct sim_survey_point pts[SIM_SURVEY_MAX];
static char err[512];

static void load(const char *path)
{
	int rc = sim_scene_load(path, &sc, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
}

/* p_t = t + R3(γ)R2(β)R1(α) p_s, multiplied out step by step. */
static void transform(const double six[6], const double in[3], double out[3])
{
	double a = six[3] * M_PI / 180, b = six[4] * M_PI / 180, g = six[5] * M_PI / 180;
	double x = in[0], y = in[1], z = in[2];
	double y1 = cos(a) * y + sin(a) * z, z1 = -sin(a) * y + cos(a) * z;   /* R1 */
	double x2 = cos(b) * x - sin(b) * z1, z2 = sin(b) * x + cos(b) * z1;  /* R2 */
	double x3 = cos(g) * x2 + sin(g) * y1, y3 = -sin(g) * x2 + cos(g) * y1; /* R3 */
	out[0] = six[0] + x3;
	out[1] = six[1] + y3;
	out[2] = six[2] + z2;
}

static void expected(const char *id, double want[3])
{
	if (id[0] == 'C' && id[1] >= '1' && id[1] <= '6' && id[2] == '\0') {
		transform(sc.vehicle_to_ts, sc.roof_m[id[1] - '1'], want);
		return;
	}
	if (strcmp(id, sc.feature_id) == 0) {
		double v[3];
		transform(sc.scanner.pose, sc.feature_scanner_m, v);
		transform(sc.vehicle_to_ts, v, want);
		return;
	}
	for (unsigned i = 0; i < sc.n_spheres; i++)
		if (strcmp(id, sc.spheres[i].id) == 0) {
			transform(sc.vehicle_to_ts, sc.spheres[i].centre_m, want);
			return;
		}
	fail_msg("unexpected point id %s", id);
}

static void test_noiseless_equals_truth(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");   /* sigma_m: 0 */
	int n = sim_survey_points(&sc, 1, pts, err, sizeof err);
	assert_int_equal(n, 6 + 1 + 1);
	assert_string_equal(pts[0].id, "C1");
	assert_string_equal(pts[5].id, "C6");
	assert_string_equal(pts[6].id, "201");
	assert_string_equal(pts[7].id, "S1");
	for (int i = 0; i < n; i++) {
		double want[3];
		expected(pts[i].id, want);
		for (int k = 0; k < 3; k++)
			assert_true(fabs(pts[i].p_ts[k] - want[k]) < 1e-9);
	}

	/* and through the CSV as written to the file */
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	assert_int_equal(sim_survey_write_csv(f, pts, n), 0);
	fclose(f);
	char *save = NULL, *line = strtok_r(buf, "\n", &save);
	assert_string_equal(line, "id,x,y,z");
	int rows = 0;
	while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
		char id[40];
		double p[3], want[3];
		assert_int_equal(sscanf(line, "%39[^,],%lf,%lf,%lf", id, &p[0], &p[1], &p[2]), 4);
		expected(id, want);
		for (int k = 0; k < 3; k++)
			assert_true(fabs(p[k] - want[k]) < 1e-9);
		rows++;
	}
	assert_int_equal(rows, n);
	free(buf);
}

static void test_demo_survey_like_paper(void **state)
{
	(void)state;
	/* The demo reproduces the paper's layout (docs/method.md §9): the feature
	 * point 201 and the sphere centres land where the paper's TS saw them,
	 * to the few cm by which the demo's rounded inputs differ. */
	load("etc/demo/scene.yaml");
	sc.ts_sigma_m = 0;
	int n = sim_survey_points(&sc, 1, pts, err, sizeof err);
	assert_int_equal(n, 10);
	const struct { const char *id; double x, y, z; } paper[] = {
		{ "C3", 1.690, 1.377, 0.317 },       { "201", 4.2684, 1.3639, -0.6078 },
		{ "202", 4.1908, -0.2730, -1.4255 }, { "203", 4.1660, 2.9205, -1.4310 },
		{ "204", 4.1458, 3.6051, -1.4314 },
	};
	for (size_t j = 0; j < sizeof paper / sizeof paper[0]; j++) {
		int found = 0;
		for (int i = 0; i < n; i++) {
			if (strcmp(pts[i].id, paper[j].id) != 0)
				continue;
			found = 1;
			assert_true(fabs(pts[i].p_ts[0] - paper[j].x) < 0.03);
			assert_true(fabs(pts[i].p_ts[1] - paper[j].y) < 0.03);
			assert_true(fabs(pts[i].p_ts[2] - paper[j].z) < 0.03);
		}
		assert_true(found);
	}
}

static void test_noise_sigma(void **state)
{
	(void)state;
	load("etc/demo/scene.yaml");          /* sigma_m: 0.001 */
	static struct sim_survey_point clean[SIM_SURVEY_MAX];
	double s = sc.ts_sigma_m;
	sc.ts_sigma_m = 0;
	int n = sim_survey_points(&sc, 1, clean, err, sizeof err);
	sc.ts_sigma_m = s;
	double sum2 = 0;
	int m = 0;
	for (uint64_t seed = 1; seed <= 300; seed++) {
		assert_int_equal(sim_survey_points(&sc, seed, pts, err, sizeof err), n);
		for (int i = 0; i < n; i++)
			for (int k = 0; k < 3; k++) {
				double e = pts[i].p_ts[k] - clean[i].p_ts[k];
				sum2 += e * e;
				m++;
			}
	}
	/* m = 9000 draws: the RMS is within 4·σ/√(2m) = 3 % of σ */
	double rms = sqrt(sum2 / m);
	assert_true(fabs(rms - 0.001) < 4 * 0.001 / sqrt(2.0 * m));
	/* reproducible by seed */
	static struct sim_survey_point again[SIM_SURVEY_MAX];
	sim_survey_points(&sc, 17, pts, err, sizeof err);
	sim_survey_points(&sc, 17, again, err, sizeof err);
	assert_memory_equal(pts, again, sizeof pts[0] * (size_t)n);
}

static void test_needs_roof(void **state)
{
	(void)state;
	load("tests/data/scenes/flat_ground.yaml");
	assert_int_equal(sim_survey_points(&sc, 1, pts, err, sizeof err), -1);
	assert_string_equal(err, "tests/data/scenes/flat_ground.yaml: --survey needs the 'roof' and "
	                         "'total_station' sections");
}

static void test_truth_json(void **state)
{
	(void)state;
	load("etc/demo/scene.yaml");
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_int_equal(sim_truth_write_json(f, &sc), 0);
	fclose(f);
	double x, y, z, a, b, g;
	assert_int_equal(sscanf(buf, "{\"x\":%lf,\"y\":%lf,\"z\":%lf,\"alpha\":%lf,\"beta\":%lf,"
	                             "\"gamma\":%lf}\n", &x, &y, &z, &a, &b, &g), 6);
	assert_true(fabs(x - 2.4884) < 1e-9 && fabs(y) < 1e-9 && fabs(z + 0.6819) < 1e-9);
	assert_true(fabs(a - 358.4226) < 1e-9 && fabs(b - 0.5101) < 1e-9 && fabs(g - 268.7934) < 1e-9);
	free(buf);
	/* negative angles come out in [0, 360) */
	sc.scanner.pose[3] = -10;
	sim_pose_from6(&sc.scanner.vehicle_T_scanner, sc.scanner.pose);
	buf = NULL;
	f = open_memstream(&buf, &len);
	sim_truth_write_json(f, &sc);
	fclose(f);
	assert_int_equal(sscanf(buf, "{\"x\":%lf,\"y\":%lf,\"z\":%lf,\"alpha\":%lf", &x, &y, &z, &a), 4);
	assert_true(fabs(a - 350) < 1e-9);
	free(buf);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_noiseless_equals_truth),
		cmocka_unit_test(test_demo_survey_like_paper),
		cmocka_unit_test(test_noise_sigma),
		cmocka_unit_test(test_needs_roof),
		cmocka_unit_test(test_truth_json),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
