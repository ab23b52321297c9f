/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_beep.c — the beeper (daemon/beep.c): the exact struct input_event
 * records written for each pattern, with the clock stepped through
 * beep_tick's deadlines; tone-off after every tone, at init and at fini;
 * queueing, dropping, late ticks that stretch but never swallow a tone;
 * device checks; "none" and "stderr"; a device that fails mid-pattern;
 * configured patterns (beep_set_pattern, beep.patterns through config.c)
 * writing exactly their records.
 * A regular file stands in for the evdev device (allow_regular).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "beep.h"
#include "config.h"

/* A tone switch as seen in the device file, with the clock of the tick
 * (or play) that wrote it. */
struct seen {
	double t_s;
	int hz;
};

#define MAX_SEEN 128
static struct beep B;
static char devpath[256];
static off_t dev_off;
static struct seen seen[MAX_SEEN];
static int n_seen;

/* Reads the records written since the last call and stamps them with t. */
static void collect(double t_s)
{
	int fd = open(devpath, O_RDONLY);
	assert_true(fd >= 0);
	struct input_event ev;
	for (;;) {
		ssize_t got = pread(fd, &ev, sizeof ev, dev_off);
		if (got == 0)
			break;
		assert_int_equal(got, (ssize_t)sizeof ev);
		dev_off += (off_t)sizeof ev;
		/* Exactly {time 0, EV_SND, SND_TONE, Hz}: nothing else is sent. */
		assert_int_equal(ev.input_event_sec, 0);
		assert_int_equal(ev.input_event_usec, 0);
		assert_int_equal(ev.type, EV_SND);
		assert_int_equal(ev.code, SND_TONE);
		assert_true(n_seen < MAX_SEEN);
		seen[n_seen].t_s = t_s;
		seen[n_seen].hz = ev.value;
		n_seen++;
	}
	close(fd);
}

static int setup(void **state)
{
	(void)state;
	const char *t = getenv("TMPDIR");
	snprintf(devpath, sizeof devpath, "%s/test_beep.XXXXXX", t && *t ? t : "/tmp");
	int fd = mkstemp(devpath);
	assert_true(fd >= 0);
	close(fd);
	dev_off = 0;
	n_seen = 0;
	char err[256];
	assert_int_equal(beep_init(&B, devpath, 1, err, sizeof err), 0);
	assert_string_equal(err, "");
	collect(0.0);
	/* init silences whatever a killed predecessor left sounding */
	assert_int_equal(n_seen, 1);
	assert_int_equal(seen[0].hz, 0);
	n_seen = 0;
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	beep_fini(&B);
	unlink(devpath);
	return 0;
}

/* Plays from t0, ticking at each returned deadline until idle. */
static double run_until_idle(double now_s)
{
	double d = beep_tick(&B, now_s);
	int guard = 0;
	collect(now_s);
	while (d >= 0.0) {
		assert_true(d >= now_s);
		now_s = d;
		d = beep_tick(&B, now_s);
		collect(now_s);
		assert_true(++guard < 100);
	}
	return now_s;
}

static void expect(const struct seen *want, int n)
{
	assert_int_equal(n_seen, n);
	for (int i = 0; i < n; i++) {
		assert_int_equal(seen[i].hz, want[i].hz);
		assert_true(fabs(seen[i].t_s - want[i].t_s) < 1e-9);
	}
}

static void play_one(enum beep_pattern p, double t0)
{
	beep_play(&B, p, t0);
	collect(t0);
	run_until_idle(t0);
}

static void test_locked_good(void **state)
{
	(void)state;
	play_one(BEEP_LOCKED_GOOD, 100.0);
	static const struct seen want[] = { { 100.0, 2000 }, { 100.15, 0 } };
	expect(want, 2);
}

static void test_locked_poor(void **state)
{
	(void)state;
	play_one(BEEP_LOCKED_POOR, 100.0);
	static const struct seen want[] = {
		{ 100.0, 1000 }, { 100.1, 0 }, { 100.2, 1000 }, { 100.3, 0 },
		{ 100.4, 1000 }, { 100.5, 0 },
	};
	expect(want, 6);
}

static void test_lost(void **state)
{
	(void)state;
	play_one(BEEP_LOST, 100.0);
	static const struct seen want[] = { { 100.0, 400 }, { 100.5, 0 } };
	expect(want, 2);
}

static void test_disconnected(void **state)
{
	(void)state;
	play_one(BEEP_DISCONNECTED, 100.0);
	static const struct seen want[] = {
		{ 100.0, 400 }, { 100.4, 0 }, { 100.4, 800 }, { 100.8, 0 },
		{ 100.8, 400 }, { 101.2, 0 }, { 101.2, 800 }, { 101.6, 0 },
	};
	expect(want, 8);
}

/* Falls twice, middle to low: the one figure that goes down. */
static void test_not_saved(void **state)
{
	(void)state;
	play_one(BEEP_NOT_SAVED, 100.0);
	static const struct seen want[] = {
		{ 100.0, 1000 }, { 100.3, 0 }, { 100.3, 400 }, { 100.6, 0 },
		{ 100.8, 1000 }, { 101.1, 0 }, { 101.1, 400 }, { 101.4, 0 },
	};
	expect(want, 8);
	assert_string_equal(beep_pattern_name(BEEP_NOT_SAVED), "not-saved");
}

static void test_intermediate_ticks_do_nothing(void **state)
{
	(void)state;
	beep_play(&B, BEEP_LOST, 10.0);
	collect(10.0);
	for (double t = 10.0; t < 10.5 - 1e-9; t += 0.05) {
		double d = beep_tick(&B, t);
		assert_true(fabs(d - 10.5) < 1e-9);
		collect(t);
	}
	assert_int_equal(n_seen, 1);
	assert_true(beep_tick(&B, 10.5) < 0);
	collect(10.5);
	static const struct seen want[] = { { 10.0, 400 }, { 10.5, 0 } };
	expect(want, 2);
}

static void test_queue_plays_in_order_with_gap(void **state)
{
	(void)state;
	beep_play(&B, BEEP_LOCKED_GOOD, 100.0);
	beep_play(&B, BEEP_LOST, 100.0);
	beep_play(&B, BEEP_LOCKED_GOOD, 100.0);
	collect(100.0);
	run_until_idle(100.0);
	/* 250 ms of silence between patterns. */
	static const struct seen want[] = {
		{ 100.0, 2000 }, { 100.15, 0 },
		{ 100.4, 400 }, { 100.9, 0 },
		{ 101.15, 2000 }, { 101.3, 0 },
	};
	expect(want, 6);
	/* A new pattern within the gap waits for it, one after it starts now. */
	n_seen = 0;
	beep_play(&B, BEEP_LOCKED_GOOD, 101.4);
	collect(101.4);
	assert_int_equal(n_seen, 0);
	assert_true(fabs(beep_tick(&B, 101.4) - 101.55) < 1e-9);
	run_until_idle(101.4);
	beep_play(&B, BEEP_LOCKED_GOOD, 200.0);
	collect(200.0);
	run_until_idle(200.0);
	static const struct seen want2[] = {
		{ 101.55, 2000 }, { 101.7, 0 }, { 200.0, 2000 }, { 200.15, 0 },
	};
	expect(want2, 4);
}

static void test_full_queue_drops_oldest(void **state)
{
	(void)state;
	beep_play(&B, BEEP_LOCKED_GOOD, 0.0);     /* playing, not queued */
	beep_play(&B, BEEP_LOST, 0.0);            /* queued, then dropped */
	for (int i = 0; i < BEEP_QUEUE_LEN; i++)
		beep_play(&B, BEEP_LOCKED_POOR, 0.0);
	assert_int_equal(B.n_dropped, 1);
	collect(0.0);
	run_until_idle(0.0);
	int n400 = 0, n1000 = 0, n2000 = 0, n0 = 0;
	for (int i = 0; i < n_seen; i++) {
		n400 += seen[i].hz == 400;
		n1000 += seen[i].hz == 1000;
		n2000 += seen[i].hz == 2000;
		n0 += seen[i].hz == 0;
	}
	assert_int_equal(n400, 0);
	assert_int_equal(n2000, 1);
	assert_int_equal(n1000, 3 * BEEP_QUEUE_LEN);
	assert_int_equal(n0, 1 + 3 * BEEP_QUEUE_LEN);   /* every tone ended */
}

static void test_late_tick_stretches(void **state)
{
	(void)state;
	beep_play(&B, BEEP_DISCONNECTED, 100.0);
	collect(100.0);
	/* The loop was stuck for 5 s: the first tone ends late, the second
	 * still gets its full 400 ms. */
	double d = beep_tick(&B, 105.0);
	collect(105.0);
	assert_true(fabs(d - 105.4) < 1e-9);
	run_until_idle(105.0);
	static const struct seen want[] = {
		{ 100.0, 400 }, { 105.0, 0 }, { 105.0, 800 }, { 105.4, 0 },
		{ 105.4, 400 }, { 105.8, 0 }, { 105.8, 800 }, { 106.2, 0 },
	};
	expect(want, 8);
}

static void test_fini_silences_and_is_idempotent(void **state)
{
	(void)state;
	beep_play(&B, BEEP_LOST, 1.0);
	collect(1.0);
	beep_fini(&B);          /* mid-tone */
	collect(1.1);
	beep_fini(&B);
	collect(1.2);
	static const struct seen want[] = { { 1.0, 400 }, { 1.1, 0 } };
	expect(want, 2);
	/* After fini: nothing plays, nothing is written. */
	beep_play(&B, BEEP_LOST, 2.0);
	assert_true(beep_tick(&B, 2.0) < 0);
	collect(2.0);
	assert_int_equal(n_seen, 2);
	/* Idle at fini still ends with a tone-off (a fresh file: the device
	 * is opened without O_APPEND, as an evdev node needs none). */
	char err[128];
	int fd = open(devpath, O_WRONLY | O_TRUNC);
	assert_true(fd >= 0);
	close(fd);
	dev_off = 0;
	assert_int_equal(beep_init(&B, devpath, 1, err, sizeof err), 0);
	collect(3.0);
	beep_fini(&B);
	collect(3.1);
	static const struct seen want2[] = {
		{ 1.0, 400 }, { 1.1, 0 }, { 3.0, 0 }, { 3.1, 0 },
	};
	expect(want2, 4);
}

static void test_silence_signal_safe(void **state)
{
	(void)state;
	beep_play(&B, BEEP_LOCKED_GOOD, 5.0);
	beep_silence(&B);
	collect(5.0);
	static const struct seen want[] = { { 5.0, 2000 }, { 5.0, 0 } };
	expect(want, 2);
}

static void test_unknown_pattern_ignored(void **state)
{
	(void)state;
	beep_play(&B, (enum beep_pattern)BEEP_N_PATTERNS, 1.0);
	beep_play(&B, (enum beep_pattern)-1, 1.0);
	assert_true(beep_tick(&B, 1.0) < 0);
	collect(1.0);
	assert_int_equal(n_seen, 0);
	assert_string_equal(beep_pattern_name(BEEP_LOCKED_GOOD), "locked-good");
	assert_string_equal(beep_pattern_name(BEEP_LOCKED_POOR), "locked-poor");
	assert_string_equal(beep_pattern_name(BEEP_LOST), "lost");
	assert_string_equal(beep_pattern_name(BEEP_DISCONNECTED), "disconnected");
	assert_string_equal(beep_pattern_name((enum beep_pattern)42), "unknown");
}

static void test_device_fails_mid_pattern(void **state)
{
	(void)state;
	beep_play(&B, BEEP_DISCONNECTED, 0.0);
	/* Unplugged: writes now fail. */
	int full = open("/dev/full", O_WRONLY);
	assert_true(full >= 0);
	assert_int_equal(dup2(full, B.fd), B.fd);
	close(full);
	assert_true(beep_tick(&B, 0.4) < 0);   /* disabled on the failed write */
	assert_int_equal(B.n_write_errors, 1);
	beep_play(&B, BEEP_LOST, 1.0);
	assert_true(beep_tick(&B, 1.0) < 0);
	assert_int_equal(B.n_write_errors, 1);  /* reported once, then silent */
	beep_fini(&B);
	assert_int_equal(B.n_write_errors, 1);
}

/* ---- configured patterns ---- */

static void test_set_pattern_plays_exactly(void **state)
{
	(void)state;
	/* A tone, a silence (no record: the previous tone-off ends it), two
	 * tones back to back (off, then on, at the same instant). */
	static const struct beep_step steps[] = { { 3000, 50 }, { 0, 20 }, { 1500, 30 }, { 20000, 10 } };
	assert_int_equal(beep_set_pattern(&B, BEEP_LOST, steps, 4), 0);
	play_one(BEEP_LOST, 10.0);
	static const struct seen want[] = {
		{ 10.0, 3000 }, { 10.05, 0 }, { 10.07, 1500 }, { 10.1, 0 }, { 10.1, 20000 }, { 10.11, 0 },
	};
	expect(want, 6);
	/* The other patterns are untouched. */
	n_seen = 0;
	play_one(BEEP_LOCKED_GOOD, 20.0);
	static const struct seen good[] = { { 20.0, 2000 }, { 20.15, 0 } };
	expect(good, 2);
}

static void test_set_pattern_rejects(void **state)
{
	(void)state;
	struct beep_step st[BEEP_MAX_STEPS + 1];
	for (int i = 0; i <= BEEP_MAX_STEPS; i++)
		st[i] = (struct beep_step){ 600, 100 };
	assert_int_equal(beep_set_pattern(&B, BEEP_LOST, st, 0), -1);
	assert_int_equal(beep_set_pattern(&B, BEEP_LOST, st, BEEP_MAX_STEPS + 1), -1);
	assert_int_equal(beep_set_pattern(&B, (enum beep_pattern)BEEP_N_PATTERNS, st, 1), -1);
	assert_int_equal(beep_set_pattern(&B, (enum beep_pattern)-1, st, 1), -1);
	assert_int_equal(beep_set_pattern(&B, BEEP_LOST, NULL, 1), -1);
	static const struct beep_step bad[][1] = {
		{ { 19, 100 } }, { { 20001, 100 } }, { { -5, 100 } }, { { 400, 9 } }, { { 400, 5001 } }, { { 0, 0 } },
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		assert_int_equal(beep_set_pattern(&B, BEEP_LOST, bad[i], 1), -1);
	/* A rejected call changed nothing: the built-in lost tone plays. */
	play_one(BEEP_LOST, 1.0);
	static const struct seen want[] = { { 1.0, 400 }, { 1.5, 0 } };
	expect(want, 2);
	/* The full eight steps are accepted. */
	assert_int_equal(beep_set_pattern(&B, BEEP_LOST, st, BEEP_MAX_STEPS), 0);
	n_seen = 0;
	play_one(BEEP_LOST, 2.0);
	assert_int_equal(n_seen, 2 * BEEP_MAX_STEPS);
	assert_true(fabs(seen[n_seen - 1].t_s - (2.0 + 0.1 * BEEP_MAX_STEPS)) < 1e-9);
}

static void test_init_restores_builtin(void **state)
{
	(void)state;
	static const struct beep_step one[] = { { 5000, 10 } };
	assert_int_equal(beep_set_pattern(&B, BEEP_LOCKED_GOOD, one, 1), 0);
	beep_fini(&B);
	/* the new descriptor writes from offset 0: start the file afresh */
	assert_int_equal(truncate(devpath, 0), 0);
	dev_off = 0;
	char err[256];
	assert_int_equal(beep_init(&B, devpath, 1, err, sizeof err), 0);
	collect(0.0);
	n_seen = 0;
	play_one(BEEP_LOCKED_GOOD, 3.0);
	static const struct seen want[] = { { 3.0, 2000 }, { 3.15, 0 } };
	expect(want, 2);
}

static void test_change_while_playing(void **state)
{
	(void)state;
	/* The disconnected alarm is replaced during its first step: that step
	 * finishes as started, then the new steps go on from step 1. */
	beep_play(&B, BEEP_DISCONNECTED, 0.0);
	collect(0.0);
	static const struct beep_step two[] = { { 1200, 100 }, { 900, 200 } };
	assert_int_equal(beep_set_pattern(&B, BEEP_DISCONNECTED, two, 2), 0);
	run_until_idle(0.0);
	static const struct seen want[] = { { 0.0, 400 }, { 0.4, 0 }, { 0.4, 900 }, { 0.6, 0 } };
	expect(want, 4);
	/* Shortened under a later step: the pattern just ends. */
	n_seen = 0;
	static const struct beep_step four[] = { { 400, 100 }, { 500, 100 }, { 600, 100 }, { 700, 100 } };
	assert_int_equal(beep_set_pattern(&B, BEEP_DISCONNECTED, four, 4), 0);
	beep_play(&B, BEEP_DISCONNECTED, 10.0);
	collect(10.0);
	assert_true(fabs(beep_tick(&B, 10.1) - 10.2) < 1e-9);   /* step 1 (500 Hz) runs */
	collect(10.1);
	assert_int_equal(beep_set_pattern(&B, BEEP_DISCONNECTED, two, 2), 0);
	run_until_idle(10.1);
	static const struct seen want2[] = { { 10.0, 400 }, { 10.1, 0 }, { 10.1, 500 }, { 10.2, 0 } };
	expect(want2, 4);
}

static void test_patterns_from_config(void **state)
{
	(void)state;
	/* beep.patterns as the daemon applies them (cfg_apply_beep_patterns
	 * after beep_init): each pattern writes exactly its steps. */
	static const char yaml[] =
		"scanners:\n  - {name: rear, host: 127.0.0.1, side: positive}\n"
		"beep:\n  patterns:\n"
		"    locked_good: [[2500, 0.08]]\n"
		"    locked_poor: [[700, 0.05], [0, 0.05], [700, 0.05]]\n"
		"    disconnected: [[300, 0.25], [600, 0.25]]\n";
	static struct cfg c;
	static struct cfg_errors e;
	int rc = cfg_load_buffer("t.yaml", yaml, strlen(yaml), &c, &e);
	if (rc)
		print_error("%s", e.text);
	assert_int_equal(rc, 0);
	cfg_apply_beep_patterns(&c, &B);
	beep_play(&B, BEEP_LOCKED_GOOD, 0.0);
	beep_play(&B, BEEP_LOCKED_POOR, 0.0);
	beep_play(&B, BEEP_LOST, 0.0);
	beep_play(&B, BEEP_DISCONNECTED, 0.0);
	collect(0.0);
	run_until_idle(0.0);
	/* 250 ms gap between patterns; lost keeps its built-in 400 Hz, 0.5 s */
	static const struct seen want[] = {
		{ 0.0, 2500 }, { 0.08, 0 },
		{ 0.33, 700 }, { 0.38, 0 }, { 0.43, 700 }, { 0.48, 0 },
		{ 0.73, 400 }, { 1.23, 0 },
		{ 1.48, 300 }, { 1.73, 0 }, { 1.73, 600 }, { 1.98, 0 },
	};
	expect(want, 12);
}

/* ---- init without the fixture ---- */

static void test_device_checks(void **state)
{
	(void)state;
	char path[256], err[256];
	const char *t = getenv("TMPDIR");
	snprintf(path, sizeof path, "%s/test_beep_reg.XXXXXX", t && *t ? t : "/tmp");
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
	struct beep b;

	assert_int_equal(beep_init(&b, path, 0, err, sizeof err), -1);
	assert_non_null(strstr(err, "not a character device"));
	assert_non_null(strstr(err, path));
	struct stat st;
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_size, 0);           /* refused before writing */
	beep_fini(&b);

	/* A character device that is not an evdev speaker. */
	assert_int_equal(beep_init(&b, "/dev/null", 0, err, sizeof err), -1);
	assert_non_null(strstr(err, "not an evdev input device"));
	beep_fini(&b);

	assert_int_equal(beep_init(&b, "/nonexistent/beeper", 1, err, sizeof err), -1);
	assert_non_null(strstr(err, "No such file"));
	beep_fini(&b);

	/* A directory is neither. */
	const char *d = t && *t ? t : "/tmp";
	assert_int_equal(beep_init(&b, d, 1, err, sizeof err), -1);
	beep_fini(&b);
	unlink(path);

	/* An all-zero struct is a disabled beeper. */
	memset(&b, 0, sizeof b);
	beep_fini(&b);
	assert_true(beep_tick(&b, 0.0) < 0);
}

static void test_none_writes_nothing(void **state)
{
	(void)state;
	char dir[256], err[64];
	const char *t = getenv("TMPDIR");
	snprintf(dir, sizeof dir, "%s/test_beep_none.XXXXXX", t && *t ? t : "/tmp");
	assert_non_null(mkdtemp(dir));
	char cwd[4096];
	assert_non_null(getcwd(cwd, sizeof cwd));
	assert_int_equal(chdir(dir), 0);
	/* A file named "none" is not opened. */
	int fd = open("none", O_WRONLY | O_CREAT | O_TRUNC, 0644);
	assert_true(fd >= 0);
	close(fd);
	struct beep b;
	assert_int_equal(beep_init(&b, "none", 1, err, sizeof err), 0);
	beep_play(&b, BEEP_LOCKED_GOOD, 0.0);
	assert_true(beep_tick(&b, 0.0) < 0);
	assert_true(beep_tick(&b, 1.0) < 0);
	beep_fini(&b);
	struct stat st;
	assert_int_equal(stat("none", &st), 0);
	assert_int_equal(st.st_size, 0);
	assert_int_equal(beep_init(&b, NULL, 0, err, sizeof err), 0);
	assert_true(beep_tick(&b, 0.0) < 0);
	beep_fini(&b);
	unlink("none");
	assert_int_equal(chdir(cwd), 0);
	rmdir(dir);
}

static void test_stderr_mode(void **state)
{
	(void)state;
	char path[256], err[64];
	const char *t = getenv("TMPDIR");
	snprintf(path, sizeof path, "%s/test_beep_err.XXXXXX", t && *t ? t : "/tmp");
	int cap = mkstemp(path);
	assert_true(cap >= 0);
	int saved = dup(STDERR_FILENO);
	assert_true(saved >= 0);
	dup2(cap, STDERR_FILENO);

	struct beep b;
	int rc = beep_init(&b, "stderr", 0, err, sizeof err);
	beep_play(&b, BEEP_LOCKED_GOOD, 0.0);
	double d1 = beep_tick(&b, 0.0);        /* tone running: its end */
	double d2 = beep_tick(&b, d1);         /* done: idle */
	beep_play(&b, BEEP_DISCONNECTED, 10.0);
	beep_play(&b, BEEP_LOST, 10.0);
	double now = 10.0, d;
	int guard = 0;
	while ((d = beep_tick(&b, now)) >= 0 && guard++ < 100)
		now = d;
	beep_fini(&b);

	dup2(saved, STDERR_FILENO);
	close(saved);
	assert_int_equal(rc, 0);
	assert_true(fabs(d1 - 0.15) < 1e-9);
	assert_true(d2 < 0);
	/* DISCONNECTED 1.6 s, the gap 0.25 s, LOST 0.5 s */
	assert_true(fabs(now - 12.35) < 1e-9);
	char buf[512];
	ssize_t n = pread(cap, buf, sizeof buf - 1, 0);
	close(cap);
	unlink(path);
	assert_true(n >= 0);
	buf[n] = '\0';
	assert_string_equal(buf, "<6>beep: locked-good\n<6>beep: disconnected\n<6>beep: lost\n");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_locked_good, setup, teardown),
		cmocka_unit_test_setup_teardown(test_locked_poor, setup, teardown),
		cmocka_unit_test_setup_teardown(test_lost, setup, teardown),
		cmocka_unit_test_setup_teardown(test_disconnected, setup, teardown),
		cmocka_unit_test_setup_teardown(test_not_saved, setup, teardown),
		cmocka_unit_test_setup_teardown(test_intermediate_ticks_do_nothing, setup, teardown),
		cmocka_unit_test_setup_teardown(test_queue_plays_in_order_with_gap, setup, teardown),
		cmocka_unit_test_setup_teardown(test_full_queue_drops_oldest, setup, teardown),
		cmocka_unit_test_setup_teardown(test_late_tick_stretches, setup, teardown),
		cmocka_unit_test_setup_teardown(test_fini_silences_and_is_idempotent, setup, teardown),
		cmocka_unit_test_setup_teardown(test_silence_signal_safe, setup, teardown),
		cmocka_unit_test_setup_teardown(test_unknown_pattern_ignored, setup, teardown),
		cmocka_unit_test_setup_teardown(test_device_fails_mid_pattern, setup, teardown),
		cmocka_unit_test_setup_teardown(test_set_pattern_plays_exactly, setup, teardown),
		cmocka_unit_test_setup_teardown(test_set_pattern_rejects, setup, teardown),
		cmocka_unit_test_setup_teardown(test_init_restores_builtin, setup, teardown),
		cmocka_unit_test_setup_teardown(test_change_while_playing, setup, teardown),
		cmocka_unit_test_setup_teardown(test_patterns_from_config, setup, teardown),
		cmocka_unit_test(test_device_checks),
		cmocka_unit_test(test_none_writes_nothing),
		cmocka_unit_test(test_stderr_mode),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
