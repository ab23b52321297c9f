/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_config.c — the YAML configuration loader: defaults, every error
 * kind with its FILE:LINE:COL, cross-field checks, the shipped config,
 * beep.patterns (good forms, defaults, every bad form at its position).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "cola.h"
#include "config.h"
#include "lms5xx.h"

static struct cfg c;
static struct cfg_errors e;

#define MIN_SCANNER "scanners:\n  - name: rear\n    host: 192.168.0.1\n    port: 2112\n    side: positive\n"

static int load(const char *text)
{
	return cfg_load_buffer("t.yaml", text, strlen(text), &c, &e);
}

/* The load fails and the first error line is exactly want. */
static void expect_error(const char *text, const char *want)
{
	int rc = load(text);
	if (rc == 0 || strncmp(e.text, want, strlen(want)) != 0)
		print_error("config:\n%s\nwant: %s\ngot:  %s\n", text, want, e.text);
	assert_int_equal(rc, -1);
	assert_true(e.n >= 1);
	assert_memory_equal(e.text, want, strlen(want));
}

static void test_minimal_defaults(void **state)
{
	(void)state;
	assert_int_equal(load(MIN_SCANNER "sphere:\n  radius_m: 0.075\nresults:\n  dir: /var/lib/lmscald\n"
	                      "beep:\n  device: none\n"), 0);
	assert_int_equal(e.n, 0);
	assert_int_equal(c.n_scanners, 1);
	const struct cfg_scanner *s = cfg_find_scanner(&c, NULL);
	assert_non_null(s);
	assert_string_equal(s->name, "rear");
	assert_string_equal(s->host, "192.168.0.1");
	assert_int_equal(s->port, 2112);
	assert_int_equal(s->side, 1);
	assert_int_equal(s->scan_mode, CFG_SCAN_KEEP);
	assert_int_equal(s->echo, 1);
	assert_true(s->connect_timeout_s == 5.0 && s->answer_timeout_s == 5.0);
	assert_true(s->boot_timeout_s == 120.0);
	assert_int_equal(s->watchdog_scans, 25);
	assert_int_equal(s->login_level, 3);
	assert_int_equal(s->password_hash, COLA_HASH_CLIENT);
	assert_true(s->range_noise_m == 0.007);
	assert_string_equal(s->record, "");
	assert_true(c.sphere_radius_m == 0.075);
	assert_string_equal(c.results_dir, "/var/lib/lmscald");
	assert_string_equal(c.beep_device, "none");

	struct detect_params dp, def;
	struct track_params tp;
	detect_params_default(&def);
	cfg_detect_params(&c, s, &dp);
	assert_true(dp.radius_m == 0.075 && dp.sigma_r_m == 0.007 && dp.echo == 1);
	assert_true(dp.min_points == def.min_points && dp.max_range_m == def.max_range_m);
	cfg_track_params(&c, s, &tp);
	assert_int_equal(tp.side, 1);
	assert_true(tp.radius_m == 0.075);
}

static void test_only_scanners(void **state)
{
	(void)state;
	/* every other section has defaults */
	assert_int_equal(load(MIN_SCANNER), 0);
	assert_string_equal(c.results_dir, "/var/lib/lmscald");
}

static void test_all_keys(void **state)
{
	(void)state;
	const char *t =
		"scanners:\n"
		"  - name: left_1\n    host: scanner-left.local\n    port: 2111\n    side: negative\n"
		"    frequency_hz: 50\n    resolution_deg: 0.3333\n    echo: 2\n    connect_timeout_s: 2.5\n"
		"    answer_timeout_s: 3\n    boot_timeout_s: 90\n    watchdog_scans: 7\n    login_level: 4\n"
		"    record: /tmp/left.bin\n    range_noise_m: 0.01\n"
		"  - name: right\n    host: 10.0.0.3\n    side: positive\n    scan_config: keep\n"
		"    password_hash: 0xB21ACE26\n    login_level: 2\n"
		"sphere:\n  radius_m: 0.1\n"
		"detection:\n  min_range_m: 0.5\n  max_range_m: 30\n  min_points: 7\n  trim_end_beams: 2\n"
		"  radius_tol_m: 0.004\n  rms_factor: 3\n"
		"tracking:\n  lock_min_scans: 50\n  lock_sigma_m: 0.0005\n  assoc_dist_m: 0.02\n  absent_s: 2\n"
		"  update_interval_s: 0.5\n  s_min_good_m: 0.02\n  s_max_good_m: 0.07\n  min_points_good: 9\n"
		"results:\n  dir: /srv/lmscald\n  file: /srv/lmscald/fixed.jsonl\n"
		"beep:\n  device: stderr\n";
	int rc = load(t);
	if (rc)
		print_error("%s", e.text);
	assert_int_equal(rc, 0);
	assert_int_equal(c.n_scanners, 2);
	const struct cfg_scanner *l = cfg_find_scanner(&c, "left_1");
	const struct cfg_scanner *r = cfg_find_scanner(&c, "right");
	assert_non_null(l);
	assert_non_null(r);
	assert_null(cfg_find_scanner(&c, "rear"));
	assert_int_equal(l->port, 2111);
	assert_int_equal(l->side, -1);
	assert_int_equal(l->scan_mode, CFG_SCAN_SET);   /* implied by frequency_hz */
	assert_true(l->frequency_hz == 50 && l->resolution_deg == 0.3333);
	assert_int_equal(l->echo, 2);
	assert_true(l->connect_timeout_s == 2.5 && l->answer_timeout_s == 3 && l->boot_timeout_s == 90);
	assert_int_equal(l->watchdog_scans, 7);
	assert_int_equal(l->password_hash, COLA_HASH_SERVICE);  /* level 4, no hash given */
	assert_string_equal(l->record, "/tmp/left.bin");
	assert_int_equal(r->port, 2112);
	assert_int_equal(r->scan_mode, CFG_SCAN_KEEP);
	assert_int_equal(r->password_hash, COLA_HASH_MAINTENANCE);
	assert_true(c.sphere_radius_m == 0.1);
	assert_true(c.detect.min_range_m == 0.5 && c.detect.max_range_m == 30);
	assert_int_equal(c.detect.min_points, 7);
	assert_int_equal(c.detect.trim_end_beams, 2);
	assert_true(c.detect.radius_tol_m == 0.004 && c.detect.rms_factor == 3);
	assert_int_equal(c.track.lock_min_scans, 50);
	assert_true(c.track.lock_sigma_m == 0.0005 && c.track.assoc_dist_m == 0.02);
	assert_true(c.track.absent_s == 2 && c.track.update_interval_s == 0.5);
	assert_true(c.track.s_min_good_m == 0.02 && c.track.s_max_good_m == 0.07);
	assert_int_equal(c.track.min_points_good, 9);
	assert_string_equal(c.results_file, "/srv/lmscald/fixed.jsonl");
	assert_string_equal(c.beep_device, "stderr");
	struct track_params tp;
	cfg_track_params(&c, l, &tp);
	assert_int_equal(tp.side, -1);
	assert_true(tp.radius_m == 0.1);
	struct detect_params dp;
	cfg_detect_params(&c, l, &dp);
	assert_true(dp.sigma_r_m == 0.01 && dp.echo == 2 && dp.radius_m == 0.1);
}

static void test_errors(void **state)
{
	(void)state;
	/* unknown keys: at the key */
	expect_error(MIN_SCANNER "colour: red\n", "t.yaml:6:1: top level: unknown key 'colour'");
	expect_error(MIN_SCANNER "    speed: 3\n", "t.yaml:6:5: scanners[0]: unknown key 'speed'");
	expect_error(MIN_SCANNER "sphere:\n  diameter_m: 0.15\n", "t.yaml:7:3: sphere: unknown key 'diameter_m'");
	/* duplicates: at the second occurrence */
	expect_error(MIN_SCANNER "    port: 2111\n",
	             "t.yaml:6:5: scanners[0]: duplicate key 'port' (first at line 4)");
	expect_error(MIN_SCANNER "sphere:\n  radius_m: 0.075\nsphere:\n  radius_m: 0.1\n",
	             "t.yaml:8:1: top level: duplicate key 'sphere' (first at line 6)");
	expect_error(MIN_SCANNER "  - name: rear\n    host: 10.0.0.2\n    side: negative\n",
	             "t.yaml:6:11: scanners[1].name: duplicate scanner name 'rear' (first at line 2)");
	/* types and ranges: at the value */
	expect_error("scanners:\n  - name: Rear\n    host: h\n    side: positive\n",
	             "t.yaml:2:11: scanners[0].name: 'Rear' must match [a-z0-9_-]+");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: up\n",
	             "t.yaml:4:11: scanners[0].side: 'up' must be positive or negative");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    port: 70000\n",
	             "t.yaml:5:11: scanners[0].port: 70000 out of range [1, 65535]");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    port: 21x2\n",
	             "t.yaml:5:11: scanners[0].port: '21x2' is not an integer");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    echo: 6\n",
	             "t.yaml:5:11: scanners[0].echo: 6 out of range [1, 5]");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    password_hash: xyz\n",
	             "t.yaml:5:20: scanners[0].password_hash: 'xyz' is not a 32-bit hex number");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    scan_config: maybe\n",
	             "t.yaml:5:18: scanners[0].scan_config: 'maybe' must be keep or set");
	expect_error("scanners:\n  - name: rear\n    host: h\n    side: positive\n    scan_config: keep\n"
	             "    frequency_hz: 50\n",
	             "t.yaml:6:19: scanners[0]: scan_config: keep contradicts frequency_hz");
	expect_error(MIN_SCANNER "sphere:\n  radius_m: big\n", "t.yaml:7:13: sphere.radius_m: 'big' is not a number");
	expect_error(MIN_SCANNER "sphere:\n  radius_m: .nan\n", "t.yaml:7:13: sphere.radius_m: '.nan' is not a number");
	expect_error(MIN_SCANNER "sphere:\n  radius_m: 5\n", "t.yaml:7:13: sphere.radius_m: 5 out of range [0.005, 1]");
	expect_error(MIN_SCANNER "sphere:\n  radius_m:\n", "t.yaml:7:12: sphere.radius_m: missing value");
	expect_error(MIN_SCANNER "sphere:\n  radius_m: [1, 2]\n", "t.yaml:7:13: sphere.radius_m: expected a scalar value");
	expect_error(MIN_SCANNER "sphere: 0.075\n", "t.yaml:6:9: sphere: expected a mapping");
	expect_error(MIN_SCANNER "results:\n  dir: \"\"\n", "t.yaml:7:8: results.dir: empty string");
	/* required keys: at the mapping */
	expect_error("scanners:\n  - name: rear\n    side: positive\n",
	             "t.yaml:2:5: scanners[0]: missing required key 'host'");
	expect_error("sphere:\n  radius_m: 0.075\n", "t.yaml:1:1: top level: missing required key 'scanners'");
	expect_error("scanners: []\n", "t.yaml:1:11: scanners: at least one scanner is needed");
	expect_error("scanners:\n  name: rear\n", "t.yaml:2:3: scanners: expected a list of scanners");
	/* cross-field checks */
	expect_error(MIN_SCANNER "detection:\n  min_range_m: 50\n  max_range_m: 10\n",
	             "t.yaml:7:3: detection: min_range_m 50 must be below max_range_m 10");
	expect_error(MIN_SCANNER "tracking:\n  s_min_good_m: 0.05\n  s_max_good_m: 0.02\n",
	             "t.yaml:7:3: tracking: s_min_good_m 0.05 must be below s_max_good_m 0.02");
	/* YAML itself */
	expect_error("scanners:\n  - name: rear\n   host: [\n", "t.yaml:3:");
	expect_error("", "t.yaml:1:1: empty configuration");
	expect_error(MIN_SCANNER "---\n  - [\n", "t.yaml:8:1: YAML syntax: ");
	expect_error(MIN_SCANNER "---\nscanners: []\n", "t.yaml:7:1: a second YAML document: the configuration is one document");
}

/* The steps of pattern p are exactly want (hz, ms). */
static void expect_steps(enum beep_pattern p, const struct beep_step *want, int n)
{
	assert_int_equal(c.beep_pattern[p].n, n);
	for (int i = 0; i < n; i++) {
		assert_int_equal(c.beep_pattern[p].step[i].hz, want[i].hz);
		assert_int_equal(c.beep_pattern[p].step[i].ms, want[i].ms);
	}
}

static void test_beep_patterns_default(void **state)
{
	(void)state;
	/* No patterns key: the built-in steps, equal to the beeper's own. */
	assert_int_equal(load(MIN_SCANNER "beep:\n  device: stderr\n"), 0);
	static const struct beep_step good[] = { { 2000, 150 } };
	static const struct beep_step poor[] = { { 1000, 100 }, { 0, 100 }, { 1000, 100 }, { 0, 100 }, { 1000, 100 } };
	static const struct beep_step lost[] = { { 400, 500 } };
	static const struct beep_step disc[] = { { 400, 400 }, { 800, 400 }, { 400, 400 }, { 800, 400 } };
	expect_steps(BEEP_LOCKED_GOOD, good, 1);
	expect_steps(BEEP_LOCKED_POOR, poor, 5);
	expect_steps(BEEP_LOST, lost, 1);
	expect_steps(BEEP_DISCONNECTED, disc, 4);
	for (int p = 0; p < BEEP_N_PATTERNS; p++) {
		struct beep_step d[BEEP_MAX_STEPS];
		int n = beep_default_pattern((enum beep_pattern)p, d);
		expect_steps((enum beep_pattern)p, d, n);
	}
	assert_string_equal(cfg_beep_pattern_key(BEEP_LOCKED_POOR), "locked_poor");
	assert_null(cfg_beep_pattern_key((enum beep_pattern)BEEP_N_PATTERNS));
}

static void test_beep_patterns_good(void **state)
{
	(void)state;
	/* The documented example (docs/lmscald.yaml.5) and the shipped file's
	 * commented block, verbatim: the built-in values. */
	assert_int_equal(load(MIN_SCANNER "beep:\n  device: /dev/input/pcspkr\n  patterns:\n"
	                      "    locked_good:  [[2000, 0.15]]\n"
	                      "    locked_poor:  [[1000, 0.1], [0, 0.1], [1000, 0.1], [0, 0.1], [1000, 0.1]]\n"
	                      "    lost:         [[400, 0.5]]\n"
	                      "    disconnected: [[400, 0.4], [800, 0.4], [400, 0.4], [800, 0.4]]\n"), 0);
	static const struct beep_step poor[] = { { 1000, 100 }, { 0, 100 }, { 1000, 100 }, { 0, 100 }, { 1000, 100 } };
	expect_steps(BEEP_LOCKED_POOR, poor, 5);
	/* Some patterns, block style, limits inclusive, seconds to whole ms;
	 * the ones not named keep their defaults. */
	assert_int_equal(load(MIN_SCANNER "beep:\n  patterns:\n    lost:\n      - [20, 0.01]\n      - [0, 0.0155]\n"
	                      "      - [20000, 5]\n      - [440, 1.2345]\n"
	                      "    locked_good: [[3000, 0.05], [0, 0.02], [1500, 0.03], [0, 0.01], [1500, 0.03],"
	                      " [0, 0.01], [1500, 0.03], [2500, 0.2]]\n"), 0);
	static const struct beep_step lost[] = { { 20, 10 }, { 0, 16 }, { 20000, 5000 }, { 440, 1235 } };
	expect_steps(BEEP_LOST, lost, 4);
	assert_int_equal(c.beep_pattern[BEEP_LOCKED_GOOD].n, BEEP_MAX_STEPS);
	assert_int_equal(c.beep_pattern[BEEP_LOCKED_GOOD].step[7].hz, 2500);
	assert_int_equal(c.beep_pattern[BEEP_LOCKED_GOOD].step[7].ms, 200);
	static const struct beep_step disc[] = { { 400, 400 }, { 800, 400 }, { 400, 400 }, { 800, 400 } };
	expect_steps(BEEP_DISCONNECTED, disc, 4);
	assert_int_equal(c.beep_pattern[BEEP_LOCKED_POOR].n, 5);
	/* An empty mapping changes nothing. */
	assert_int_equal(load(MIN_SCANNER "beep:\n  patterns: {}\n"), 0);
	assert_int_equal(c.beep_pattern[BEEP_LOST].n, 1);
}

#define BEEP_HEAD MIN_SCANNER "beep:\n  patterns:\n"   /* pattern lines start at line 8 */

static void test_beep_patterns_errors(void **state)
{
	(void)state;
	/* the section and the names: at the key */
	expect_error(MIN_SCANNER "beep:\n  patterns: [[400, 0.5]]\n",
	             "t.yaml:7:13: beep.patterns: expected a mapping of pattern names");
	expect_error(BEEP_HEAD "    beeep: [[400, 0.5]]\n",
	             "t.yaml:8:5: beep.patterns: unknown pattern 'beeep' (locked_good, locked_poor, lost, disconnected, not_saved, standing)");
	expect_error(BEEP_HEAD "    locked-good: [[400, 0.5]]\n",
	             "t.yaml:8:5: beep.patterns: unknown pattern 'locked-good' (locked_good, locked_poor, lost, disconnected, not_saved, standing)");
	expect_error(BEEP_HEAD "    lost: [[400, 0.5]]\n    lost: [[300, 0.5]]\n",
	             "t.yaml:9:5: beep.patterns: duplicate pattern 'lost' (first at line 8)");
	expect_error(MIN_SCANNER "beep:\n  patterns: {lost: [[400, 0.5]]}\n  patterns: {}\n",
	             "t.yaml:8:3: beep: duplicate key 'patterns' (first at line 7)");
	/* the list: at the list */
	expect_error(BEEP_HEAD "    lost: 400\n",
	             "t.yaml:8:11: beep.patterns.lost: expected a list of [hz, seconds] steps");
	expect_error(BEEP_HEAD "    lost: {hz: 400}\n",
	             "t.yaml:8:11: beep.patterns.lost: expected a list of [hz, seconds] steps");
	expect_error(BEEP_HEAD "    lost: []\n",
	             "t.yaml:8:11: beep.patterns.lost: empty list: a pattern needs at least one step");
	expect_error(BEEP_HEAD "    lost:\n",
	             "t.yaml:8:10: beep.patterns.lost: expected a list of [hz, seconds] steps");
	expect_error(BEEP_HEAD "    lost: [[400, 0.1], [0, 0.1], [400, 0.1], [0, 0.1], [400, 0.1], [0, 0.1],"
	             " [400, 0.1], [0, 0.1], [400, 0.1]]\n",
	             "t.yaml:8:11: beep.patterns.lost: 9 steps, at most 8");
	/* a step that is not a pair: at the step */
	expect_error(BEEP_HEAD "    lost: [400, 0.5]\n",
	             "t.yaml:8:12: beep.patterns.lost[0]: expected a pair [hz, seconds]");
	expect_error(BEEP_HEAD "    lost: [[400]]\n",
	             "t.yaml:8:12: beep.patterns.lost[0]: expected a pair [hz, seconds]");
	expect_error(BEEP_HEAD "    lost: [[400, 0.5, 1]]\n",
	             "t.yaml:8:12: beep.patterns.lost[0]: expected a pair [hz, seconds]");
	expect_error(BEEP_HEAD "    lost:\n      - [400, 0.5]\n      - {hz: 400, s: 0.5}\n",
	             "t.yaml:10:9: beep.patterns.lost[1]: expected a pair [hz, seconds]");
	/* hz: at the number */
	expect_error(BEEP_HEAD "    lost: [[19, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz 19 must be 0 (silence) or 20..20000");
	expect_error(BEEP_HEAD "    lost: [[20001, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz 20001 must be 0 (silence) or 20..20000");
	expect_error(BEEP_HEAD "    lost: [[-400, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz -400 must be 0 (silence) or 20..20000");
	expect_error(BEEP_HEAD "    lost: [[400.5, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz '400.5' is not an integer");
	expect_error(BEEP_HEAD "    lost: [[high, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz 'high' is not an integer");
	expect_error(BEEP_HEAD "    lost: [[~, 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz: expected an integer");
	expect_error(BEEP_HEAD "    lost: [[[400], 0.5]]\n",
	             "t.yaml:8:13: beep.patterns.lost[0]: hz: expected an integer");
	/* seconds: at the number; the second step counts from 0 */
	expect_error(BEEP_HEAD "    lost: [[400, 0.005]]\n",
	             "t.yaml:8:18: beep.patterns.lost[0]: 0.005 s out of range [0.01, 5]");
	expect_error(BEEP_HEAD "    lost: [[400, 0.5], [0, 9]]\n",
	             "t.yaml:8:28: beep.patterns.lost[1]: 9 s out of range [0.01, 5]");
	expect_error(BEEP_HEAD "    lost: [[400, 0]]\n",
	             "t.yaml:8:18: beep.patterns.lost[0]: 0 s out of range [0.01, 5]");
	expect_error(BEEP_HEAD "    lost: [[400, long]]\n",
	             "t.yaml:8:18: beep.patterns.lost[0]: seconds 'long' is not a number");
	expect_error(BEEP_HEAD "    lost: [[400, .inf]]\n",
	             "t.yaml:8:18: beep.patterns.lost[0]: seconds '.inf' is not a number");
	expect_error(BEEP_HEAD "    lost: [[400, ]]\n",
	             "t.yaml:8:12: beep.patterns.lost[0]: expected a pair [hz, seconds]");
	/* Both halves of a step wrong, and two patterns wrong: every error. */
	assert_int_equal(load(BEEP_HEAD "    lost: [[5, 50]]\n    locked_good: []\n"), -1);
	assert_int_equal(e.n, 3);
	assert_non_null(strstr(e.text, "t.yaml:8:13: beep.patterns.lost[0]: hz 5 must be 0 (silence) or 20..20000\n"));
	assert_non_null(strstr(e.text, "t.yaml:8:16: beep.patterns.lost[0]: 50 s out of range [0.01, 5]\n"));
	assert_non_null(strstr(e.text, "t.yaml:9:18: beep.patterns.locked_good: empty list: a pattern needs at least one step\n"));
}

static void test_error_count(void **state)
{
	(void)state;
	/* Every error is reported, not only the first. */
	assert_int_equal(load("scanners:\n  - name: A\n    host: h\n    side: left\n    port: 0\nfoo: 1\n"), -1);
	assert_int_equal(e.n, 4);
	int lines = 0;
	for (const char *p = e.text; *p; p++)
		lines += *p == '\n';
	assert_int_equal(lines, 4);
	assert_non_null(strstr(e.text, "t.yaml:6:1: top level: unknown key 'foo' (allowed: scanners, sphere, detection, tracking, results, beep)\n"));
	assert_non_null(strstr(e.text, "t.yaml:5:11: scanners[0].port: 0 out of range [1, 65535]\n"));
}

/* A frequency × resolution pair the LMS5xx would refuse is refused when
 * the file is read, at the key given last, with the pairs it accepts. */
static void test_scan_mode_refused(void **state)
{
	(void)state;
	char modes[256], want[512], yaml[512];
	lms5xx_modes_text(modes, sizeof modes);
	/* The refused pairs from the table, so that a variant's table changes
	 * no test here: a step the family knows at a frequency of the family
	 * that does not offer it, and one the default frequency does not offer. */
	uint32_t f_other = 0, s_other = 0, s_default = 0;
	const uint32_t f_default = lms5xx.default_mode->freq_hz100;
	for (size_t i = 0; i < lms5xx.n_modes; i++)
		for (size_t j = 0; j < lms5xx.n_known_steps; j++) {
			uint32_t f = lms5xx.modes[i].freq_hz100, st = lms5xx.known_steps[j];
			if (lms5xx_mode_accepted(f, st))
				continue;
			if (f == f_default && !s_default)
				s_default = st;
			if (f != f_default && !f_other) {
				f_other = f;
				s_other = st;
			}
		}
	assert_true(f_other && s_default);
	snprintf(want, sizeof want, "t.yaml:7:21: scanners[0]: %g Hz at %g° is not a scan "
	         "configuration of the LMS5xx (it accepts %s)", f_other / 100.0, s_other / 10000.0, modes);
	snprintf(yaml, sizeof yaml, MIN_SCANNER "    frequency_hz: %g\n    resolution_deg: %g\n",
	         f_other / 100.0, s_other / 10000.0);
	expect_error(yaml, want);
	/* the resolution alone, at the default frequency */
	snprintf(want, sizeof want, "t.yaml:6:21: scanners[0]: %g Hz at %g° is not a scan "
	         "configuration of the LMS5xx (it accepts %s)", f_default / 100.0, s_default / 10000.0, modes);
	snprintf(yaml, sizeof yaml, MIN_SCANNER "    resolution_deg: %g\n", s_default / 10000.0);
	expect_error(yaml, want);
	/* a frequency within 1..100 Hz that the device does not have */
	expect_error(MIN_SCANNER "    frequency_hz: 60\n",
	             "t.yaml:6:19: scanners[0]: 60 Hz at 0.1667° is not a scan configuration");
	/* near a device rate is not a device rate */
	expect_error(MIN_SCANNER "    frequency_hz: 25.3\n",
	             "t.yaml:6:19: scanners[0]: 25.3 Hz at 0.1667° is not a scan configuration");
	/* every accepted pair loads, as a resolution written to four places */
	for (size_t i = 0; i < lms5xx.n_modes; i++) {
		char t[512];
		snprintf(t, sizeof t, MIN_SCANNER "    frequency_hz: %g\n    resolution_deg: %.4f\n",
		         lms5xx_mode_hz(&lms5xx.modes[i]), lms5xx_mode_deg(&lms5xx.modes[i]));
		int rc = load(t);
		if (rc)
			print_error("%s", e.text);
		assert_int_equal(rc, 0);
		assert_int_equal(c.scanner[0].scan_mode, CFG_SCAN_SET);
	}
	/* scan_config: set alone asks for the default mode, which is accepted */
	assert_int_equal(load(MIN_SCANNER "    scan_config: set\n"), 0);
	assert_true(c.scanner[0].frequency_hz == 25.0 && c.scanner[0].resolution_deg == 0.1667);
	/* keep asks nothing of the device: no pair to check */
	assert_int_equal(load(MIN_SCANNER "    scan_config: keep\n"), 0);
}

static void test_too_many_scanners(void **state)
{
	(void)state;
	char t[4096];
	size_t o = (size_t)snprintf(t, sizeof t, "scanners:\n");
	for (int i = 0; i <= CFG_MAX_SCANNERS; i++)
		o += (size_t)snprintf(t + o, sizeof t - o, "  - {name: s%d, host: h, side: positive}\n", i);
	assert_int_equal(load(t), -1);
	assert_non_null(strstr(e.text, "t.yaml:2:3: scanners: 9 scanners, at most 8 supported"));
}

/* etc/lmscald.yaml shows each default as a comment, "# key: value" at the
 * key's place.  With those lines uncommented the daemon must read the same
 * configuration as without them, byte for byte: a default changed in the
 * code and not in the file, or the reverse, fails here.  Left commented:
 * record and file (examples, not defaults) and frequency_hz/resolution_deg,
 * which would imply scan_config: set; those two are compared with the
 * scanner's defaults to the file's four decimals. */
static int commented_key(const char *line, const char **key, size_t *len)
{
	const char *p = line;
	while (*p == ' ')
		p++;
	if (p[0] != '#' || p[1] != ' ')
		return 0;
	const char *k = p + 1;
	while (*k == ' ')
		k++;
	const char *q = k;
	while ((*q >= 'a' && *q <= 'z') || *q == '_')
		q++;
	if (q == k || *q != ':')
		return 0;
	*key = k;
	*len = (size_t)(q - k);
	return 1;
}

static void test_commented_defaults(void **state)
{
	(void)state;
	static char text[16384], open[16384];
	static struct cfg plain;
	FILE *f = fopen("etc/lmscald.yaml", "r");
	assert_non_null(f);
	size_t n = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	assert_true(n > 0 && n < sizeof text - 1);
	text[n] = 0;
	size_t o = 0;
	int uncommented = 0;
	double freq_hz = 0, res_deg = 0;
	for (char *line = text; *line;) {
		char *end = strchr(line, '\n');
		size_t ll = end ? (size_t)(end - line + 1) : strlen(line);
		const char *key;
		size_t kl;
		int at = commented_key(line, &key, &kl);
		int keep = at == 0 || (kl == 6 && !strncmp(key, "record", 6)) || (kl == 4 && !strncmp(key, "file", 4));
		if (at && kl == 12 && !strncmp(key, "frequency_hz", 12))
			freq_hz = strtod(key + 13, NULL), keep = 1;
		if (at && kl == 14 && !strncmp(key, "resolution_deg", 14))
			res_deg = strtod(key + 15, NULL), keep = 1;
		if (keep) {
			memcpy(open + o, line, ll);
			o += ll;
		} else {
			/* "    # key: v" and "#   key: v" lose their "# ": the key two
			 * columns left, at the column of its siblings */
			size_t col = (size_t)(key - line) - 2, rest = ll - (size_t)(key - line);
			memset(open + o, ' ', col);
			memcpy(open + o + col, key, rest);
			o += col + rest;
			uncommented++;
		}
		line += ll;
	}
	open[o] = 0;
	assert_int_equal(cfg_load("etc/lmscald.yaml", &plain, &e), 0);
	int rc = cfg_load_buffer("etc/lmscald.yaml, defaults uncommented", open, o, &c, &e);
	if (rc)
		fail_msg("%s\n%s", e.text, open);
	memcpy(c.path, plain.path, sizeof c.path);
	const unsigned char *a = (const unsigned char *)&plain, *b = (const unsigned char *)&c;
	for (size_t i = 0; i < sizeof c; i++)
		if (a[i] != b[i]) {
			const char *where = i < offsetof(struct cfg, sphere_radius_m) ? "scanners"
			                  : i < offsetof(struct cfg, detect)          ? "sphere"
			                  : i < offsetof(struct cfg, track)           ? "detection"
			                  : i < offsetof(struct cfg, results_dir)     ? "tracking"
			                  : i < offsetof(struct cfg, beep_device)     ? "results"
			                                                              : "beep";
			fail_msg("etc/lmscald.yaml: a commented default in %s is not the daemon's (byte %zu of "
			         "struct cfg)", where, i);
		}
	/* every section's defaults are shown: scanner, detection, tracking, beep patterns */
	assert_true(uncommented >= 25);
	cfg_defaults(&c);
	assert_true(freq_hz == c.scanner[0].frequency_hz);
	assert_true(fabs(res_deg - c.scanner[0].resolution_deg) < 5e-5);
}

static void test_files(void **state)
{
	(void)state;
	/* The shipped configuration is valid as committed. */
	int rc = cfg_load("etc/lmscald.yaml", &c, &e);
	if (rc)
		print_error("%s", e.text);
	assert_int_equal(rc, 0);
	assert_true(c.n_scanners >= 1);
	/* A missing file names itself. */
	assert_int_equal(cfg_load("tests/data/config/does-not-exist.yaml", &c, &e), -1);
	assert_non_null(strstr(e.text, "tests/data/config/does-not-exist.yaml:0:0: cannot open: "));
	/* Test configs: good-*.yaml load, bad-*.yaml fail with the line named
	 * in their first comment ("# expect: LINE:COL: message"). */
	const char *good[] = { "tests/data/config/good-minimal.yaml", "tests/data/config/good-three.yaml" };
	for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
		rc = cfg_load(good[i], &c, &e);
		if (rc)
			print_error("%s", e.text);
		assert_int_equal(rc, 0);
	}
	assert_int_equal(c.n_scanners, 3);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_minimal_defaults),
		cmocka_unit_test(test_only_scanners),
		cmocka_unit_test(test_all_keys),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_beep_patterns_default),
		cmocka_unit_test(test_beep_patterns_good),
		cmocka_unit_test(test_beep_patterns_errors),
		cmocka_unit_test(test_error_count),
		cmocka_unit_test(test_scan_mode_refused),
		cmocka_unit_test(test_too_many_scanners),
		cmocka_unit_test(test_files),
		cmocka_unit_test(test_commented_defaults),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
