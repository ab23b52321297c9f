/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_lms5xx.c — the LMS5xx model table (proto/lms5xx.c) against the
 * facts of docs/cola-b.md §4, and the CoLa-A probe (proto/cola_a.c): its
 * request, and its answer read from a table of byte strings, good,
 * garbage-prefixed and malformed (no ETX, cut, empty), each also cut at
 * every offset.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cola_a.h"
#include "lmd.h"
#include "lms5xx.h"

/* ---- the model table --------------------------------------------------- */

static void test_table_invariants(void **state)
{
	(void)state;
	assert_int_equal(lms5xx.max_points, LMS5XX_MAX_POINTS);
	assert_int_equal(lms5xx.max_echoes, LMS5XX_MAX_ECHOES);
	assert_int_equal(LMD_MAX_POINTS, LMS5XX_MAX_POINTS);
	assert_true(lms5xx.n_modes > 0 && lms5xx.n_known_steps > 0 && lms5xx.n_ident_prefixes > 0);
	/* modes ordered by frequency, then step, each step a known one */
	unsigned finest = UINT16_MAX;
	for (size_t i = 0; i < lms5xx.n_modes; i++) {
		const struct lms5xx_mode *m = &lms5xx.modes[i];
		assert_true(lms5xx_step_known(m->step_1e4deg));
		assert_true(lms5xx_frequency_known(m->freq_hz100));
		if (i > 0) {
			const struct lms5xx_mode *p = &lms5xx.modes[i - 1];
			assert_true(p->freq_hz100 < m->freq_hz100 ||
			            (p->freq_hz100 == m->freq_hz100 && p->step_1e4deg < m->step_1e4deg));
		}
		if (m->step_1e4deg < finest)
			finest = m->step_1e4deg;
		/* no mode gives a line longer than the buffers hold */
		assert_true(lms5xx_points(m->step_1e4deg) <= LMS5XX_MAX_POINTS);
	}
	/* the longest line is the buffers' size, not less */
	assert_int_equal(lms5xx_points(finest), LMS5XX_MAX_POINTS);
	/* the default is one of the modes */
	assert_true(lms5xx.default_mode >= lms5xx.modes &&
	            lms5xx.default_mode < lms5xx.modes + lms5xx.n_modes);
	assert_true(lms5xx.fov_start_1e4deg < lms5xx.fov_stop_1e4deg);
	assert_true(lms5xx.range_noise_m > 0.0 && lms5xx.max_range_m > 0.0);
}

/* The facts themselves, as docs/cola-b.md §4 states them. */
static void test_table_facts(void **state)
{
	(void)state;
	assert_true(lms5xx_fov_start_deg() == -5.0 && lms5xx_fov_stop_deg() == 185.0);
	assert_int_equal(lms5xx.default_mode->freq_hz100, 2500);
	assert_int_equal(lms5xx.default_mode->step_1e4deg, 1667);
	assert_true(lms5xx_mode_hz(lms5xx.default_mode) == 25.0);
	assert_true(lms5xx_mode_deg(lms5xx.default_mode) == 0.1667);
	assert_true(lms5xx.range_noise_m == 0.007 && lms5xx.max_range_m == 80.0);
	assert_int_equal(lms5xx.port_cola_b, 2112);
	assert_int_equal(lms5xx.channel_mask, 0x01);
	assert_int_equal(lms5xx.rssi_16bit, 0);
	/* §4 item 3: N per step */
	const struct { uint32_t step; unsigned n; } pts[] = {
		{ 1667, 1141 }, { 2500, 761 }, { 3333, 571 }, { 5000, 381 }, { 6667, 286 }, { 10000, 191 },
		{ 0, 0 },
	};
	for (size_t i = 0; i < sizeof pts / sizeof pts[0]; i++)
		assert_int_equal(lms5xx_points(pts[i].step), pts[i].n);
	/* §4 item 6: 54 kHz at 25 Hz and 0.1667° */
	assert_int_equal(lms5xx_shot_rate_100hz(2500, 1667), 540);
	assert_int_equal(lms5xx_shot_rate_100hz(10000, 6667), 540);
	assert_int_equal(lms5xx_shot_rate_100hz(2500, 0), 0);
	/* §4 item 4: the first echo alone, or all of them */
	assert_int_equal(lms5xx_echo_filter_for(1), 0);
	for (int k = 2; k <= LMS5XX_MAX_ECHOES; k++)
		assert_int_equal(lms5xx_echo_filter_for(k), 1);
}

/* Every pair of the operating instructions' table, and what is not in it:
 * the mLMPsetscancfg status byte the device would answer. */
static void test_scancfg_status(void **state)
{
	(void)state;
	const int32_t a = -50000, b = 1850000;
	static const uint32_t freqs[] = { 2500, 3500, 5000, 7500, 10000 };
	static const uint32_t steps[] = { 1667, 2500, 3333, 5000, 6667, 7500, 10000 };
	/* rows: frequencies; bit j: steps[j] accepted */
	static const unsigned accepted[] = { 0x4b, 0x0a, 0x4c, 0x48, 0x50 };
	unsigned n_accepted = 0;
	for (size_t i = 0; i < 5; i++)
		for (size_t j = 0; j < 7; j++) {
			int want = (int)(accepted[i] >> j & 1u);
			n_accepted += (unsigned)want;
			assert_int_equal(lms5xx_mode_accepted(freqs[i], steps[j]), want);
			assert_int_equal(lms5xx_scancfg_status(freqs[i], steps[j], a, b), want ? 0 : 2);
			assert_int_equal(lms5xx_config_accepted(freqs[i] / 100.0, steps[j] / 10000.0), want);
		}
	assert_int_equal(n_accepted, lms5xx.n_modes);
	assert_int_equal(lms5xx_scancfg_status(3000, 2500, a, b), 1);   /* frequency unknown */
	assert_int_equal(lms5xx_scancfg_status(2500, 2000, a, b), 2);   /* step unknown, frequency known */
	assert_int_equal(lms5xx_scancfg_status(3000, 2000, a, b), 3);   /* both */
	assert_int_equal(lms5xx_scancfg_status(2500, 1667, a - 1, b), 4);
	assert_int_equal(lms5xx_scancfg_status(2500, 1667, a, b + 1), 4);
	assert_int_equal(lms5xx_scancfg_status(2500, 1667, 900000, 900000), 4);
	assert_int_equal(lms5xx_scancfg_status(2500, 1667, 0, 900000), 0);   /* a narrower sector */
}

/* Degrees and hertz as a configuration or a scene writes them. */
static void test_config_units(void **state)
{
	(void)state;
	assert_true(lms5xx_config_accepted(25, 1.0 / 6.0));   /* rounds to 1667 on the wire */
	assert_true(lms5xx_config_accepted(50, 1.0 / 3.0));
	assert_true(lms5xx_config_accepted(100, 2.0 / 3.0));
	assert_true(!lms5xx_config_accepted(25, 0.167));      /* 1670: no step of the device */
	assert_true(!lms5xx_config_accepted(25.3, 0.25));     /* no rate of the device */
	assert_true(!lms5xx_config_accepted(25.001, 0.25));
	assert_true(!lms5xx_config_accepted(60, 0.5));
	assert_true(!lms5xx_config_accepted(0, 0));
	assert_true(!lms5xx_config_accepted(NAN, 0.25) && !lms5xx_config_accepted(25, NAN));
	assert_int_equal(lms5xx_step_of_deg(0.1667), 1667);
	assert_int_equal(lms5xx_step_of_deg(-1), 0);
	assert_int_equal(lms5xx_step_of_deg(7), 0);           /* 70000: beyond the field */
	assert_int_equal(lms5xx_step_of_deg(NAN), 0);
	assert_int_equal(lms5xx_hz100_of_hz(35), 3500);
	assert_int_equal(lms5xx_hz100_of_hz(25.3), 2530);     /* a whole number of 1/100 Hz */
	assert_int_equal(lms5xx_hz100_of_hz(25.001), 0);
	assert_int_equal(lms5xx_hz100_of_hz(1000), 0);
	assert_int_equal(lms5xx_hz100_of_hz(-25), 0);
}

static void test_ident(void **state)
{
	(void)state;
	static const struct { const char *ident; int want; } t[] = {
		{ "LMS511-10100 PRO", 1 }, { "LMS500-20000", 1 }, { "lms5xx", 1 }, { "LMS5", 1 },
		{ "LMS111-10100", 0 }, { "TiM561", 0 }, { "LMS", 0 }, { "", 0 }, { " LMS511", 0 },
	};
	for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
		if (lms5xx_ident_matches(t[i].ident) != t[i].want)
			print_error("ident '%s': want %d\n", t[i].ident, t[i].want);
		assert_int_equal(lms5xx_ident_matches(t[i].ident), t[i].want);
	}
}

static void test_modes_text(void **state)
{
	(void)state;
	char out[256];
	assert_string_equal(lms5xx_modes_text(out, sizeof out),
	                    "25 Hz: 0.1667 0.25 0.5 1°; 35 Hz: 0.25 0.5°; 50 Hz: 0.3333 0.5 1°; "
	                    "75 Hz: 0.5 1°; 100 Hz: 0.6667 1°");
	size_t full = strlen(out);
	/* any smaller buffer: a terminated prefix, never an overrun */
	for (size_t cap = 1; cap <= full; cap++) {
		char small[256];
		memset(small, 'x', sizeof small);
		lms5xx_modes_text(small, cap);
		size_t len = strnlen(small, cap);
		assert_true(len < cap);
		assert_memory_equal(small, out, len);
		assert_int_equal(small[cap], 'x');
	}
	char none = 'x';
	lms5xx_modes_text(&none, 0);
	assert_int_equal(none, 'x');
}

/* ---- CoLa-A ------------------------------------------------------------ */

static void test_cola_a_request(void **state)
{
	(void)state;
	uint8_t b[64];
	static const char want[] = "\x02sRN DeviceIdent\x03";
	assert_int_equal(cola_a_req_ident(b, sizeof b), sizeof want - 1);
	assert_memory_equal(b, want, sizeof want - 1);
	assert_int_equal(cola_a_req_ident(b, sizeof want - 1), sizeof want - 1);
	assert_int_equal(cola_a_req_ident(b, sizeof want - 2), -1);
	assert_int_equal(cola_a_req_ident(b, 0), -1);
}

struct acase {
	const char *name;
	const char *bytes;
	size_t len;
	int found;           /* cola_a_find_answer's result */
	const char *dev;     /* the name it reads */
};

#define A(n, s, f, d) { n, s, sizeof(s) - 1, f, d }

static const struct acase acases[] = {
	A("ident answer", "\x02sRA DeviceIdent 8 LMS511xx 5 V1.80\x03", 1, "LMS511xx"),
	A("after garbage", "\x7f\x02\x02\x00\x02sRA DeviceIdent 8 LMS511xx 5 V1.80\x03", 1, "LMS511xx"),
	A("followed by more", "\x02sRA DeviceIdent 3 LMS 1 V\x03\x02sRA", 1, "LMS"),
	A("another answer", "\x02sFA 1\x03", 1, ""),
	A("ident without a name", "\x02sRA DeviceIdent\x03", 1, ""),
	A("a long length token", "\x02sRA DeviceIdent 123456789 LMS511 5 V1.80\x03", 1, "LMS511"),
	A("unprintable name", "\x02sRA DeviceIdent 4 L\x01\xffS 1 V\x03", 1, "L??S"),
	A("longer than kept", "\x02sRA DeviceIdent 8 LMS511xx "
	  "0123456789012345678901234567890123456789012345678901234567890123456789012345678901\x03",
	  1, "LMS511xx"),
	A("no ETX", "\x02sRA DeviceIdent 8 LMS511xx 5 V1.80", 0, ""),
	A("cut after STX", "\x02s", 0, ""),
	A("STX alone", "\x02", 0, ""),
	A("empty", "", 0, ""),
	A("CoLa-B frame", "\x02\x02\x02\x02\x00\x00\x00\x05sAN x\x1c", 0, ""),
	A("ETX before STX", "\x03\x02sRA DeviceIdent 3 LMS", 0, ""),
	A("STX not followed by s", "\x02RA DeviceIdent 3 LMS 1 V\x03", 0, ""),
};

static void test_cola_a_answers(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof acases / sizeof acases[0]; i++) {
		const struct acase *t = &acases[i];
		const uint8_t *p = (const uint8_t *)t->bytes;
		char dev[48];
		memset(dev, 'x', sizeof dev);
		int got = cola_a_find_answer(p, t->len, dev, sizeof dev);
		if (got != t->found || strcmp(dev, t->dev) != 0)
			print_error("%s: want %d '%s', got %d '%s'\n", t->name, t->found, t->dev, got, dev);
		assert_int_equal(got, t->found);
		assert_string_equal(dev, t->dev);
		/* cut at every offset: nothing is found before the first ETX
		 * that ends a telegram has arrived, and what is found then is
		 * the same answer */
		for (size_t cut = 0; cut < t->len; cut++) {
			memset(dev, 'x', sizeof dev);
			got = cola_a_find_answer(p, cut, dev, sizeof dev);
			assert_true(got == 0 || got == 1);
			assert_true(strlen(dev) < sizeof dev);
			if (got && t->found)
				assert_string_equal(dev, t->dev);
			else if (!t->found)
				assert_int_equal(got, 0);
		}
		/* a short name buffer, and none */
		char tiny[4];
		got = cola_a_find_answer(p, t->len, tiny, sizeof tiny);
		assert_int_equal(got, t->found);
		assert_true(strlen(tiny) < sizeof tiny);
		assert_int_equal(strncmp(tiny, t->dev, sizeof tiny - 1), 0);
		assert_int_equal(cola_a_find_answer(p, t->len, NULL, 0), t->found);
	}
	/* NULL with no bytes */
	assert_int_equal(cola_a_find_answer(NULL, 0, NULL, 0), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table_invariants),
		cmocka_unit_test(test_table_facts),
		cmocka_unit_test(test_scancfg_status),
		cmocka_unit_test(test_config_units),
		cmocka_unit_test(test_ident),
		cmocka_unit_test(test_modes_text),
		cmocka_unit_test(test_cola_a_request),
		cmocka_unit_test(test_cola_a_answers),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
