/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_survey.c — the simulated total-station survey and the truth
 * JSON: noiseless points equal the transformed truth (computed here with
 * an independent writing of docs/method.md §3) to 1e-9 m, through the CSV too;
 * noise has the scene's sigma; a scene without roof is refused.  The raw
 * survey (sim_survey_raw.h): noiseless face I / face II pairs reduced here
 * (docs/method.md §5.1's equations, turned around) give the truth to
 * 1e-9 m, and to 1e-5 m through the GSI-16 text; face II reads Hz + 180°
 * and 360° − V; the noise of each kind of reading has its sigma; the
 * centring is one offset per set-up and target; the instrument's errors
 * turn the faces apart and leave their mean; bad set-ups are refused.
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
#include "sim_survey_raw.h"
#include "sample.h"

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


/* ---- the raw survey -------------------------------------------------- */

static struct sim_raw_survey raw, raw2;

/* The demo scene with an exact instrument. */
static void load_exact_instrument(void)
{
	load("etc/demo/scene.yaml");
	sc.sigma_hz_arcsec = sc.sigma_v_arcsec = 0;
	sc.sigma_d_mm = sc.sigma_d_ppm = 0;
	sc.centring_mm = 0;
}

static double wrap_pi(double a)
{
	return atan2(sin(a), cos(a));
}

/* The target a face I / face II pair of one set-up sees, from the faces'
 * mean (face II turned back: Hz − 180°, 360° − V), the set-up's mark and
 * height and its orientation: x = I + SD (sin V cos A, sin V sin A, cos V). */
static void reduce_pair(const struct sim_raw_setup *su, double hz1, double v1, double sd1,
                        double hz2, double v2, double sd2, double out[3])
{
	double hz = hz1 + 0.5 * wrap_pi(hz2 - M_PI - hz1);
	double v = 0.5 * (v1 + (2 * M_PI - v2)), sd = 0.5 * (sd1 + sd2);
	double a = hz + su->omega_rad;
	out[0] = su->mark_ts_m[0] + sd * sin(v) * cos(a);
	out[1] = su->mark_ts_m[1] + sd * sin(v) * sin(a);
	out[2] = su->mark_ts_m[2] + su->hi_m + sd * cos(v);
}

/* The face II reading of the same set-up and point as face I reading i. */
static const struct sim_raw_reading *face2_of(const struct sim_raw_survey *s, int i)
{
	const struct sim_raw_reading *r = &s->readings[i];
	for (int j = 0; j < s->n_readings; j++) {
		const struct sim_raw_reading *q = &s->readings[j];
		if (q->face == 2 && q->setup == r->setup && q->point == r->point)
			return q;
	}
	fail_msg("no face II reading of point %d from set-up %d", r->point, r->setup);
	return NULL;
}

/* Face I reading i and its face II pair: the telescope turned over (Hz +
 * 180°, V = 360° − V, to 1e-12 rad: the noise is the same reading's), and
 * the pair reduced minus the scene's point (m) into d. */
static const struct sim_raw_reading *pair_error(const struct sim_raw_survey *s, int i, double d[3])
{
	const struct sim_raw_reading *r = &s->readings[i], *q = face2_of(s, i);
	assert_true(fabs(wrap_pi(q->hz_rad - r->hz_rad - M_PI)) < 1e-12);
	assert_true(fabs(q->v_rad - (2 * M_PI - r->v_rad)) < 1e-12);
	double p[3], want[3];
	reduce_pair(&s->setups[r->setup], r->hz_rad, r->v_rad, r->sd_m, q->hz_rad, q->v_rad, q->sd_m, p);
	expected(s->points[r->point].id, want);
	for (int k = 0; k < 3; k++)
		d[k] = p[k] - want[k];
	return q;
}

static void test_raw_noiseless_reduces_to_truth(void **state)
{
	(void)state;
	load_exact_instrument();
	assert_int_equal(sim_survey_raw(&sc, 5, &raw, err, sizeof err), 0);
	/* The default: two set-ups, the roof, 201 and three spheres, both faces. */
	assert_int_equal(raw.n_setups, 2);
	assert_int_equal(raw.n_points, 10);
	assert_int_equal(raw.n_readings, 2 * 10 * 2);
	assert_string_equal(raw.setups[0].id, "TS1");
	assert_string_equal(raw.setups[1].id, "TS2");
	/* The free set-ups' orientations are random, not zero, and differ. */
	assert_true(fabs(wrap_pi(raw.setups[0].omega_rad - raw.setups[1].omega_rad)) > 1e-3);
	int pairs = 0;
	for (int i = 0; i < raw.n_readings; i++) {
		const struct sim_raw_reading *r = &raw.readings[i];
		if (r->face != 1)
			continue;
		double d[3];
		const struct sim_raw_reading *q = pair_error(&raw, i, d);
		assert_true(fabs(q->sd_m - r->sd_m) < 1e-12);
		assert_true(r->hz_rad >= 0 && r->hz_rad < 2 * M_PI && q->hz_rad >= 0 && q->hz_rad < 2 * M_PI);
		assert_true(r->v_rad > 0 && r->v_rad < M_PI && q->v_rad > M_PI && q->v_rad < 2 * M_PI);
		for (int k = 0; k < 3; k++)
			assert_true(fabs(d[k]) < 1e-9);
		pairs++;
	}
	assert_int_equal(pairs, 20);
	/* The default set-ups stand on either side of the van, 6 m from the
	 * centroid of the roof and the scanner, the instrument at the
	 * scanner's height (as lmscal plan's automatic ones). */
	double c_v[3] = { 0, 0, 0 }, c[3];
	for (int k = 0; k < 3; k++) {
		for (int i = 0; i < SIM_ROOF_POINTS; i++)
			c_v[k] += sc.roof_m[i][k];
		c_v[k] = (c_v[k] + sc.scanner.pose[k]) / 7;
	}
	for (int s = 0; s < 2; s++) {
		double i_v[3] = { c_v[0], c_v[1] + (s ? 6.0 : -6.0), sc.scanner.pose[2] };
		transform(sc.vehicle_to_ts, i_v, c);
		const struct sim_raw_setup *su = &raw.setups[s];
		assert_true(fabs(su->hi_m - 1.6) < 1e-12);
		assert_true(fabs(su->mark_ts_m[0] - c[0]) < 1e-9 && fabs(su->mark_ts_m[1] - c[1]) < 1e-9);
		assert_true(fabs(su->mark_ts_m[2] + su->hi_m - c[2]) < 1e-9);
	}
}

/* Reads the data field of a GSI-16 word "WI info sign data" (docs/
 * survey-formats.md: 2-digit WI, 4 info characters whose last is the unit
 * code, sign, 16 data characters). */
static void gsi_word(const char *w, int *wi, char *unit, char data[17])
{
	assert_int_equal((int)strlen(w), 23);
	assert_true(w[6] == '+');
	char head[3] = { w[0], w[1], '\0' };
	*wi = atoi(head);
	*unit = w[5];
	memcpy(data, w + 7, 16);
	data[16] = '\0';
}

static void test_raw_gsi_text(void **state)
{
	(void)state;
	load_exact_instrument();
	sc.instrument_height_m = 1.5234;   /* written, and read, to the mm */
	assert_int_equal(sim_survey_raw(&sc, 9, &raw, err, sizeof err), 0);
	assert_true(fabs(raw.setups[0].hi_m - 1.523) < 1e-12);
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	assert_int_equal(sim_survey_raw_write_gsi(f, &raw), 0);
	fclose(f);
	const double gon = M_PI / 200;
	int setup = -1, blocks = 0, n = 0;
	char *save = NULL;
	for (char *line = strtok_r(buf, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		assert_true(line[0] == '*');    /* GSI-16 */
		char *ws = NULL, *w = strtok_r(line + 1, " ", &ws);
		int wi;
		char unit, data[17];
		gsi_word(w, &wi, &unit, data);
		blocks++;
		if (wi == 41) {
			/* a free set-up on mark TS<k>, instrument height in mm */
			setup++;
			gsi_word(strtok_r(NULL, " ", &ws), &wi, &unit, data);
			assert_int_equal(wi, 42);
			char id[16];
			snprintf(id, sizeof id, "TS%d", setup + 1);
			assert_int_equal(strlen(data), 16);
			assert_string_equal(data + 16 - strlen(id), id);
			gsi_word(strtok_r(NULL, " ", &ws), &wi, &unit, data);
			assert_int_equal(wi, 43);
			assert_int_equal(unit, '.');
			assert_int_equal(atol(data), 1523);
			assert_null(strtok_r(NULL, " ", &ws));
			continue;
		}
		assert_int_equal(wi, 11);
		const struct sim_raw_reading *r = &raw.readings[n++];
		assert_int_equal(r->setup, setup);
		const char *id = raw.points[r->point].id;
		assert_string_equal(data + 16 - strlen(id), id);
		for (size_t k = 0; k < 16 - strlen(id); k++)
			assert_int_equal(data[k], '0');
		double hz = 0, v = 0, sd = 0, hr = -1;
		for (int k = 0; k < 4; k++) {
			gsi_word(strtok_r(NULL, " ", &ws), &wi, &unit, data);
			double x = (double)atoll(data);
			switch (wi) {
			case 21: assert_int_equal(unit, '2'); hz = x * 1e-5 * gon; break;
			case 22: assert_int_equal(unit, '2'); v = x * 1e-5 * gon; break;
			case 31: assert_int_equal(unit, '8'); sd = x * 1e-5; break;
			case 87: assert_int_equal(unit, '8'); hr = x * 1e-5; break;
			default: fail_msg("unexpected WI %d", wi);
			}
		}
		assert_null(strtok_r(NULL, " ", &ws));
		/* The file's resolution: 1e-5 gon (0.16 µrad), 1e-5 m. */
		assert_true(fabs(wrap_pi(hz - r->hz_rad)) <= 0.5e-5 * gon + 1e-15);
		assert_true(fabs(v - r->v_rad) <= 0.5e-5 * gon + 1e-15);
		assert_true(fabs(sd - r->sd_m) <= 0.5e-5 + 1e-15);
		assert_true(hr == 0);
	}
	assert_int_equal(n, raw.n_readings);
	assert_int_equal(blocks, raw.n_readings + raw.n_setups);
	free(buf);
}

/* The noise of each kind of reading against the same seed's exact ones:
 * the orientations and the centring do not depend on the sigmas, so the
 * differences are the noise alone.  RMS of e/sigma within 4/sqrt(2m). */
static void test_raw_noise_sigma(void **state)
{
	(void)state;
	load("etc/demo/scene.yaml");
	sc.centring_mm = 0;
	const double as = M_PI / (180 * 3600.0);
	double sum2[3] = { 0, 0, 0 };
	int m = 0, seeds = TEST_SEEDS(100);
	for (int seed = 1; seed <= seeds; seed++) {
		struct sim_scene keep = sc;
		sc.sigma_hz_arcsec = sc.sigma_v_arcsec = sc.sigma_d_mm = sc.sigma_d_ppm = 0;
		assert_int_equal(sim_survey_raw(&sc, (uint64_t)seed, &raw2, err, sizeof err), 0);
		sc = keep;
		assert_int_equal(sim_survey_raw(&sc, (uint64_t)seed, &raw, err, sizeof err), 0);
		for (int i = 0; i < raw.n_readings; i++) {
			const struct sim_raw_reading *r = &raw.readings[i], *q = &raw2.readings[i];
			double sd_sigma = (1.0 + 1.5e-3 * q->sd_m) * 1e-3;   /* 1 mm + 1.5 ppm */
			double e[3] = { wrap_pi(r->hz_rad - q->hz_rad) / as, (r->v_rad - q->v_rad) / as,
			                (r->sd_m - q->sd_m) / sd_sigma };
			for (int k = 0; k < 3; k++)
				sum2[k] += e[k] * e[k];
			m++;
		}
	}
	for (int k = 0; k < 3; k++)
		assert_true(fabs(sqrt(sum2[k] / m) - 1) < 4 / sqrt(2.0 * m));
	/* reproducible by seed, and another seed gives other readings */
	assert_int_equal(sim_survey_raw(&sc, 17, &raw, err, sizeof err), 0);
	assert_int_equal(sim_survey_raw(&sc, 17, &raw2, err, sizeof err), 0);
	assert_memory_equal(&raw, &raw2, sizeof raw);
	assert_int_equal(sim_survey_raw(&sc, 18, &raw2, err, sizeof err), 0);
	assert_true(raw.readings[0].hz_rad != raw2.readings[0].hz_rad);
}

/* Centring alone: both faces of one set-up see the target at the same
 * wrong place (one offset for the set-up), by centring_mm per axis. */
static void test_raw_centring(void **state)
{
	(void)state;
	load_exact_instrument();
	sc.centring_mm = 0.5;
	double sum2 = 0;
	int m = 0, seeds = TEST_SEEDS(60);
	for (int seed = 1; seed <= seeds; seed++) {
		assert_int_equal(sim_survey_raw(&sc, (uint64_t)seed, &raw, err, sizeof err), 0);
		for (int i = 0; i < raw.n_readings; i++) {
			const struct sim_raw_reading *r = &raw.readings[i];
			if (r->face != 1)
				continue;
			double d[3];
			pair_error(&raw, i, d);
			for (int k = 0; k < 3; k++) {
				sum2 += d[k] * d[k];
				m++;
			}
		}
	}
	assert_true(fabs(sqrt(sum2 / m) / 0.0005 - 1) < 4 / sqrt(2.0 * m));
}

/* The instrument's errors alone: each face I direction reads c/sin z +
 * i cot z too much and its face II as much too little, both V read k too
 * much, and the mean of the faces is free of all three (so the reduced
 * pair is the truth again). */
static void test_raw_instrument_errors(void **state)
{
	(void)state;
	load_exact_instrument();
	assert_int_equal(sim_survey_raw(&sc, 4, &raw2, err, sizeof err), 0);
	sc.collimation_arcsec = 12;
	sc.tilting_axis_arcsec = -9;
	sc.vertical_index_arcsec = 6;
	assert_int_equal(sim_survey_raw(&sc, 4, &raw, err, sizeof err), 0);
	const double as = M_PI / (180 * 3600.0);
	for (int i = 0; i < raw.n_readings; i++) {
		const struct sim_raw_reading *r = &raw.readings[i], *q = &raw2.readings[i];
		double z = r->face == 1 ? q->v_rad : 2 * M_PI - q->v_rad;   /* the true zenith angle */
		double e = (12 / sin(z) - 9 / tan(z)) * (r->face == 1 ? 1 : -1);
		assert_true(fabs(wrap_pi(r->hz_rad - q->hz_rad) / as - e) < 1e-6);
		assert_true(fabs((r->v_rad - q->v_rad) / as - 6) < 1e-6);
		if (r->face != 1)
			continue;
		const struct sim_raw_reading *f2 = face2_of(&raw, i);
		double p[3], want[3];
		reduce_pair(&raw.setups[r->setup], r->hz_rad, r->v_rad, r->sd_m, f2->hz_rad, f2->v_rad,
		            f2->sd_m, p);
		expected(raw.points[r->point].id, want);
		for (int k = 0; k < 3; k++)
			assert_true(fabs(p[k] - want[k]) < 1e-9);
	}
}

static void test_raw_scene_keys(void **state)
{
	(void)state;
	const char *base =
	        "scanner:\n  pose: [2.4884, 0, -0.6819, 358.4226, 0.5101, 268.7934]\n"
	        "roof:\n  C1: [0.95, -0.5, 0]\n  C2: [-0.03, -0.49, 0]\n  C3: [0, 0, 0.317]\n"
	        "  C4: [-0.015, 0.48, 0]\n  C5: [0.97, 0.47, 0]\n  C6: [2.235, 0, -0.26]\n"
	        "total_station:\n  vehicle_to_ts: [1.7, 1.4, 0, 0, 0, 0]\n";
	char text[2048];
	/* Three set-ups given, one face, two rounds: 3 * 7 * 2 readings. */
	snprintf(text, sizeof text, "%s  setups: [[8, 1, -2], [-4, 1.5, -2], [2, 8, -2.1]]\n"
	         "  faces: 1\n  rounds: 2\n  instrument_height_m: 1.45\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), 0);
	assert_int_equal(sim_survey_raw(&sc, 1, &raw, err, sizeof err), 0);
	assert_int_equal(raw.n_setups, 3);
	assert_int_equal(raw.n_readings, 3 * 7 * 2);
	assert_true(raw.setups[2].mark_ts_m[2] == -2.1);
	for (int i = 0; i < raw.n_readings; i++)
		assert_int_equal(raw.readings[i].face, 1);
	/* the errors name the place */
	snprintf(text, sizeof text, "%s  setups: [[8, 1]]\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), -1);
	assert_non_null(strstr(err, "t.yaml:12:12: total_station.setups[]: expected 3 numbers, found 2"));
	snprintf(text, sizeof text, "%s  faces: 3\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), -1);
	assert_non_null(strstr(err, "t.yaml:12:10:"));
	assert_non_null(strstr(err, "faces"));
	snprintf(text, sizeof text, "%s  setups: []\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), -1);
	assert_non_null(strstr(err, "at least one set-up"));
	/* a set-up standing on a target cannot read it */
	snprintf(text, sizeof text, "%s  setups: [[1.7, 1.4, -1.283]]\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), 0);
	assert_int_equal(sim_survey_raw(&sc, 1, &raw, err, sizeof err), -1);
	assert_non_null(strstr(err, "cannot be read"));
	/* an id GSI-16 would read back as another */
	snprintf(text, sizeof text, "%sspheres:\n  - id: \"0042\"\n    centre_m: [2.4, 1.5, -1.5]\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), 0);
	assert_int_equal(sim_survey_raw(&sc, 1, &raw, err, sizeof err), -1);
	assert_non_null(strstr(err, "'0042' cannot be written in GSI-16"));
	snprintf(text, sizeof text, "%sspheres:\n  - id: TS2\n    centre_m: [2.4, 1.5, -1.5]\n", base);
	assert_int_equal(sim_scene_parse("t.yaml", text, strlen(text), &sc, err, sizeof err), 0);
	assert_int_equal(sim_survey_raw(&sc, 1, &raw, err, sizeof err), -1);
	assert_non_null(strstr(err, "'TS2' is also the id of set-up 2"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_noiseless_equals_truth),
		cmocka_unit_test(test_demo_survey_like_paper),
		cmocka_unit_test(test_noise_sigma),
		cmocka_unit_test(test_needs_roof),
		cmocka_unit_test(test_truth_json),
		cmocka_unit_test(test_raw_noiseless_reduces_to_truth),
		cmocka_unit_test(test_raw_gsi_text),
		cmocka_unit_test(test_raw_noise_sigma),
		cmocka_unit_test(test_raw_centring),
		cmocka_unit_test(test_raw_instrument_errors),
		cmocka_unit_test(test_raw_scene_keys),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
