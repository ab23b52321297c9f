/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_inject.c — the sphere injector (tests/support/sim_inject.c) on the real
 * recordings: without objects the rewrite is byte-identical; with a sphere
 * exactly the beams whose ray meets it nearer than the recorded range
 * change, to the sphere's range within the noise, every frame's checksum
 * verifies, and looped passes continue the counters and ticks.
 *
 * The captures are read from tests/data/captures (LMSCAL_CAPTURES
 * overrides), as in test_captures.c.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cola.h"
#include "lmd.h"
#include "sim_inject.h"

#define MAX_FILE (1u << 20)
#define MAX_SCANS 200
#define LOOPS 3
/* Unit vector of telegram angle 150° (x, z) = (−cos θ, −sin θ), where the
 * LMS511 recording sees its room 2.4–2.8 m away. */
#define UX 0.86602540378
#define UZ (-0.5)

static uint8_t lms_bytes[MAX_FILE];
static size_t lms_len;
static uint8_t out[LOOPS * MAX_FILE];
static struct lmd_scan orig[MAX_SCANS], got[LOOPS * MAX_SCANS];

static size_t load(const char *name, uint8_t *buf, size_t cap)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	char path[1024];
	snprintf(path, sizeof path, "%s/%s", d && *d ? d : "tests/data/captures", name);
	FILE *fp = fopen(path, "rb");
	if (!fp)
		fail_msg("cannot open %s (run from the repository root or set LMSCAL_CAPTURES)", path);
	size_t n = fread(buf, 1, cap, fp);
	fclose(fp);
	return n;
}

static int setup(void **state)
{
	(void)state;
	lms_len = load("lms511-20210302-device.bin", lms_bytes, sizeof lms_bytes);
	return lms_len > 0 ? 0 : -1;
}

/* Every frame of out deframes with a valid checksum. */
static unsigned count_frames(const uint8_t *p, size_t n)
{
	static struct cola_deframer d;
	cola_deframer_init(&d);
	unsigned k = 0;
	size_t fed = 0;
	while (fed < n) {
		fed += cola_deframer_feed(&d, p + fed, n - fed);
		const uint8_t *pl;
		size_t len;
		while (cola_deframer_next(&d, &pl, &len) == 1)
			k++;
	}
	assert_int_equal(d.bad_checksum, 0);
	assert_int_equal(d.skipped_bytes, 0);
	return k;
}

static void test_no_objects_identical(void **state)
{
	(void)state;
	struct sim_inject inj;
	sim_inject_init(&inj, 1);
	struct sim_inject_stats st;
	size_t n;
	char err[256];
	if (sim_inject_stream(&inj, lms_bytes, lms_len, 1, out, sizeof out, &n, &st, err, sizeof err) < 0)
		fail_msg("%s", err);
	assert_int_equal(n, lms_len);
	assert_memory_equal(out, lms_bytes, n);
	assert_int_equal(st.frames_in, 228);
	assert_int_equal(st.scans_in, 174);
	assert_int_equal(st.beams_changed, 0);
}

static void test_sphere_beams(void **state)
{
	(void)state;
	/* 2 m away at telegram 150°: the recording's room is 2.4–2.8 m
	 * there in every scan. */
	const double sigma = 0.004, R = 0.075, S = 0.03;
	struct sim_inject inj;
	sim_inject_init(&inj, 7);
	inj.sigma_r_m = sigma;
	assert_int_equal(sim_inject_add(&inj, SIM_INJECT_SPHERE, 2.0 * UX, S, 2.0 * UZ, R, 0.0, 1e9), 0);
	struct sim_inject_stats st;
	size_t n;
	char err[256];
	if (sim_inject_stream(&inj, lms_bytes, lms_len, LOOPS, out, sizeof out, &n, &st, err,
	                      sizeof err) < 0)
		fail_msg("%s", err);
	assert_int_equal(st.scans_out, LOOPS * 174);
	/* handshake frames once, scans LOOPS times */
	assert_int_equal(st.frames_out, 228 - 174 + LOOPS * 174);
	assert_int_equal(count_frames(out, n), st.frames_out);
	int no = sim_inject_read_scans(lms_bytes, lms_len, orig, MAX_SCANS, err, sizeof err);
	int ng = sim_inject_read_scans(out, n, got, LOOPS * MAX_SCANS, err, sizeof err);
	assert_int_equal(no, 174);
	assert_int_equal(ng, LOOPS * 174);
	unsigned long changed = 0;
	double sum_e2 = 0.0;
	for (int i = 0; i < ng; i++) {
		const struct lmd_scan *a = &orig[i % no], *b = &got[i];
		/* counters continue across passes, ticks by the recorded period */
		assert_int_equal(b->scan_counter, (uint16_t)(orig[0].scan_counter + i));
		assert_int_equal(b->telegram_counter, (uint16_t)(orig[0].telegram_counter + i));
		assert_int_equal(b->gen_tick_us - a->gen_tick_us,
		                 (uint32_t)(i / no) * (orig[no - 1].gen_tick_us - orig[0].gen_tick_us + 40000));
		const struct lmd_channel *ca = lmd_channel(a, "DIST1"), *cb = lmd_channel(b, "DIST1");
		assert_non_null(cb);
		assert_memory_equal(lmd_channel(a, "RSSI1")->data, lmd_channel(b, "RSSI1")->data,
		                    ca->count * sizeof ca->data[0]);
		for (unsigned k = 0; k < ca->count; k++) {
			double t = sim_inject_true_range(&inj, 0.0, lmd_angle_deg(ca, k));
			double rec = ca->data[k] >= 16 ? ca->data[k] * 1e-3 : 0.0;
			int hit = t > 0.0 && (rec == 0.0 || t < rec);
			if (!hit) {
				assert_int_equal(cb->data[k], ca->data[k]);
				continue;
			}
			changed++;
			double e = cb->data[k] * 1e-3 - t;
			/* 6σ plus half the 1 mm quantum: never reached by chance here */
			assert_true(fabs(e) <= 6.0 * sigma + 0.0005);
			sum_e2 += e * e;
		}
	}
	assert_int_equal(changed, st.beams_changed);
	/* a sphere cut of r' = 69 mm at 2 m spans 2·asin(r'/D) = 3.95° = 23.7 beams */
	assert_in_range(changed / ng, 22, 25);
	/* the noise is the one asked for: σ² + 1/12 mm² of quantisation, ±10 % */
	double rms = sqrt(sum_e2 / changed), want = sqrt(sigma * sigma + 1e-6 / 12.0);
	assert_true(fabs(rms / want - 1.0) < 0.1);
}

static void test_occluder_and_timing(void **state)
{
	(void)state;
	struct sim_inject inj;
	sim_inject_init(&inj, 3);
	inj.sigma_r_m = 0.0;
	/* sphere at 2 m from t = 1 s; a 3 cm pole 0.5 m in front of one half */
	const double px = 1.5 * UX + 0.04 * UZ, pz = 1.5 * UZ - 0.04 * UX;
	assert_int_equal(sim_inject_add(&inj, SIM_INJECT_SPHERE, 2.0 * UX, 0.02, 2.0 * UZ, 0.075, 1.0, 1e9), 0);
	assert_int_equal(sim_inject_add(&inj, SIM_INJECT_POLE, px, 0.0, pz, 0.03, 0.0, 1e9), 0);
	static struct lmd_scan s;
	s = orig[0];
	struct lmd_channel *c = &s.ch16[0];
	assert_string_equal(c->content, "DIST1");
	int n0 = sim_inject_scan(&inj, 0.5, &s);   /* pole only */
	s = orig[0];
	int n1 = sim_inject_scan(&inj, 1.5, &s);   /* pole and sphere */
	assert_true(n0 > 0 && n1 > n0);
	int on_pole = 0, on_sphere = 0;
	for (unsigned k = 0; k < c->count; k++) {
		double th = lmd_angle_deg(c, k) * M_PI / 180.0;
		double x = -cos(th), z = -sin(th), r = c->data[k] * 1e-3;
		if (c->data[k] == orig[0].ch16[0].data[k])
			continue;
		/* a changed beam ends on the pole's or the sphere's surface (thin beam, no noise) */
		double dp = hypot(r * x - px, r * z - pz) - 0.03;
		double ds = hypot(r * x - 2.0 * UX, r * z - 2.0 * UZ) - sqrt(0.075 * 0.075 - 0.02 * 0.02);
		if (fabs(dp) <= 0.001)
			on_pole++;
		else if (fabs(ds) <= 0.001)
			on_sphere++;
		else
			fail_msg("beam %u at %.4f m on neither object", k, r);
	}
	assert_true(on_pole == n0 && on_sphere == n1 - n0);
	assert_int_equal(sim_inject_add(&inj, SIM_INJECT_SPHERE, 0, 0, 0, -1.0, 0, 1), -1);
	assert_int_equal(sim_inject_add(&inj, SIM_INJECT_SPHERE, 0, 0, 0, 0.07, 2, 1), -1);
}

static void test_bad_stream(void **state)
{
	(void)state;
	static uint8_t bad[8192];
	memcpy(bad, lms_bytes, sizeof bad);
	bad[100] ^= 0x55; /* inside frame 0's payload: its checksum fails */
	struct sim_inject inj;
	sim_inject_init(&inj, 1);
	struct sim_inject_stats st;
	size_t n;
	char err[256] = "";
	assert_int_equal(sim_inject_stream(&inj, bad, sizeof bad, 1, out, sizeof out, &n, &st, err,
	                                   sizeof err), -1);
	assert_non_null(strstr(err, "checksum"));
	assert_int_equal(sim_inject_stream(&inj, lms_bytes, lms_len, 1, out, 1000, &n, &st, err,
	                                   sizeof err), -1);
	assert_non_null(strstr(err, "full"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_objects_identical),
		cmocka_unit_test(test_sphere_beams),
		cmocka_unit_test(test_occluder_and_timing),
		cmocka_unit_test(test_bad_stream),
	};
	return cmocka_run_group_tests_name("inject", tests, setup, NULL);
}
