/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_pipe.c — the scan pipeline shared by live sessions and --replay:
 * the real recordings give their documented figures, counters (gaps,
 * duplicates, 16-bit and 2^32 µs wraps) are handled on edited telegrams,
 * chunking does not change anything, and simulated spheres become fixes
 * at the right places with daemon-wide unique ids.
 */
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "cola.h"
#include "config.h"
#include "lmd.h"
#include "pipe.h"
#include "pipe_state.h"
#include "results.h"
#include "sim_device.h"
#include "sim_scene.h"

#define CAPTURES "tests/data/captures"

static struct pipe pa, pb;
static struct pipe_ctx ctx;
static struct results res;
static struct lmd_scan scan0, scan_edit;
static uint8_t payload[COLA_MAX_PAYLOAD], frame[COLA_MAX_FRAME];
static struct detect_params dp;
static struct track_params tp;

static void params(void)
{
	detect_params_default(&dp);
	track_params_default(&tp);
}

static const char *captures_dir(void)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	return d ? d : CAPTURES;
}

static size_t read_file(const char *name, uint8_t **out)
{
	char path[512];
	snprintf(path, sizeof path, "%s/%s", captures_dir(), name);
	FILE *f = fopen(path, "rb");
	if (!f) {
		print_error("cannot open %s\n", path);
		fail();
	}
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fseek(f, 0, SEEK_SET);
	*out = malloc((size_t)n);
	assert_non_null(*out);
	assert_int_equal(fread(*out, 1, (size_t)n, f), (size_t)n);
	fclose(f);
	return (size_t)n;
}

static void replay_whole(struct pipe *p, const char *name)
{
	char path[512];
	snprintf(path, sizeof path, "%s/%s", captures_dir(), name);
	int fd = open(path, O_RDONLY);
	assert_true(fd >= 0);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(p, 100.0, &rt0);
	assert_int_equal(pipe_replay_fd(p, fd), 0);
	close(fd);
}

static void test_replay_lms511(void **state)
{
	(void)state;
	params();
	memset(&ctx, 0, sizeof ctx);
	ctx.next_id = 1;
	pipe_init(&pa, "rear", &dp, &tp, &ctx, NULL, NULL);
	replay_whole(&pa, "lms511-20210302-device.bin");
	/* captures/README.md: 228 frames, 49 answers, 174 scans, 5 other sSN,
	 * counters step 1 throughout, one scan with device status 01 00. */
	assert_int_equal(pa.st.frames, 228);
	assert_int_equal(pa.st.bad_frames, 0);
	assert_int_equal(pa.st.scans, 174);
	assert_int_equal(pa.st.answers, 49);
	assert_int_equal(pa.st.other_ssn, 5);
	assert_int_equal(pa.st.gaps, 0);
	assert_int_equal(pa.st.duplicates, 0);
	assert_int_equal(pa.st.status_not_ok, 1);
	assert_int_equal(pa.last.telegram_counter, 54271);
	/* scan counter 54484 … 54657: extended from its first value */
	assert_int_equal(pa.last.scan_no, 54657);
	/* ticks 4 101 310 801 … 4 108 230 912 µs: 6.92 s of device time */
	assert_int_equal(pa.last.gen_tick_us, 4108230912ull);
	assert_true(fabs(pa.last.mono_s - (100.0 + (4108230912.0 - 4101310801.0) * 1e-6)) < 1e-6);
	/* transmit - generation 40.2 … 41.0 ms (docs/cola-b.md §3) */
	assert_in_range(pa.last.tx_minus_gen_us, 40000, 41100);
	/* no sphere stands in front of the scanner in that recording */
	assert_int_equal(pa.st.fixes, 0);
	assert_int_equal(pa.st.locks, 0);
}

static void test_replay_tim(void **state)
{
	(void)state;
	params();
	memset(&ctx, 0, sizeof ctx);
	ctx.next_id = 1;
	pipe_init(&pa, "tim", &dp, &tp, &ctx, NULL, NULL);
	replay_whole(&pa, "tim7xx-device.bin");
	assert_int_equal(pa.st.frames, 16);
	assert_int_equal(pa.st.bad_frames, 0);
	assert_int_equal(pa.st.scans, 16);
	assert_int_equal(pa.st.gaps, 0);
	assert_int_equal(pa.st.answers, 0);
}

/* Feeding in odd chunks (1 byte … 5000 bytes) changes nothing. */
static void test_chunking(void **state)
{
	(void)state;
	uint8_t *all;
	size_t n = read_file("lms511-20210302-device.bin", &all);
	params();
	memset(&ctx, 0, sizeof ctx);
	ctx.next_id = 1;
	pipe_init(&pa, "rear", &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(&pa, 0.0, &rt0);
	size_t off = 0, k = 0;
	static const size_t sizes[] = { 1, 7, 3553, 2, 5000, 13, 4096, 9 };
	while (off < n) {
		size_t c = sizes[k++ % (sizeof sizes / sizeof sizes[0])];
		if (c > n - off)
			c = n - off;
		pipe_feed(&pa, all + off, c, 0.0, &rt0);
		off += c;
	}
	free(all);
	assert_int_equal(pa.st.frames, 228);
	assert_int_equal(pa.st.scans, 174);
	assert_int_equal(pa.st.bad_frames, 0);
	assert_int_equal(pa.st.gaps, 0);
}

/* Garbage and a corrupted frame cost exactly that frame. */
static void test_corruption(void **state)
{
	(void)state;
	uint8_t *all;
	size_t n = read_file("lms511-20210302-device.bin", &all);
	params();
	memset(&ctx, 0, sizeof ctx);
	pipe_init(&pa, "rear", &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(&pa, 0.0, &rt0);
	/* first scan at byte 1961 (README), 3553 bytes; break the XOR of the
	 * 10th scan frame and put false STX garbage in front of the 11th */
	size_t s10 = 1961;
	for (int i = 0; i < 9; i++) {
		/* walk frames: each frame is 9 + LEN bytes */
		uint32_t len = (uint32_t)all[s10 + 4] << 24 | (uint32_t)all[s10 + 5] << 16 |
		               (uint32_t)all[s10 + 6] << 8 | all[s10 + 7];
		s10 += 9 + len;
	}
	uint32_t len10 = (uint32_t)all[s10 + 6] << 8 | all[s10 + 7];
	all[s10 + 8 + len10] ^= 0x55;
	static const uint8_t garbage[] = { 0x02, 0x02, 0x02, 0x02, 0x00, 0x00, 0x00, 0x05, 'x', 0x02, 0x02 };
	size_t s11 = s10 + 9 + len10;
	pipe_feed(&pa, all, s11, 0.0, &rt0);
	pipe_feed(&pa, garbage, sizeof garbage, 0.0, &rt0);
	pipe_feed(&pa, all + s11, n - s11, 0.0, &rt0);
	free(all);
	assert_int_equal(pa.st.frames, 227);
	assert_true(pa.st.bad_frames >= 1);
	/* the lost frame is a scan (or the LFErec/LIDoutputstate event) */
	assert_true(pa.st.scans + pa.st.other_ssn == 178);
	assert_true(pa.st.gaps <= 1);
}

/* ---- edited telegrams --------------------------------------------------- */

static void load_scan0(void)
{
	uint8_t *all;
	read_file("lms511-20210302-device.bin", &all);
	size_t off = 1961;
	uint32_t len = (uint32_t)all[off + 4] << 24 | (uint32_t)all[off + 5] << 16 |
	               (uint32_t)all[off + 6] << 8 | all[off + 7];
	const char *why = NULL;
	assert_int_equal(lmd_decode(all + off + 8, len, &scan0, &why), 0);
	free(all);
}

static void feed_scan(struct pipe *p, uint16_t tc, uint16_t sc, uint32_t tick)
{
	scan_edit = scan0;
	scan_edit.telegram_counter = tc;
	scan_edit.scan_counter = sc;
	scan_edit.gen_tick_us = tick;
	scan_edit.tx_tick_us = tick + 40500u;
	ssize_t pl = lmd_encode(&scan_edit, payload, sizeof payload);
	assert_true(pl > 0);
	ssize_t fl = cola_frame_encode(frame, sizeof frame, payload, (size_t)pl);
	assert_true(fl > 0);
	struct timespec rt = { 1700000000, 0 };
	pipe_feed(p, frame, (size_t)fl, 0.0, &rt);
}

static void test_counters(void **state)
{
	(void)state;
	load_scan0();
	params();
	memset(&ctx, 0, sizeof ctx);
	char path[] = "/tmp/lmscal-test-pipe-XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
	assert_int_equal(results_init(&res, NULL, path), 0);
	ctx.results = &res;
	pipe_init(&pa, "rear", &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(&pa, 0.0, &rt0);

	const uint32_t P = 40000;          /* 25 Hz */
	uint32_t t = 0xFFFFFFFFu - 2 * P;  /* two periods before the 2^32 µs wrap */
	feed_scan(&pa, 65534, 65533, t);                 /* first */
	feed_scan(&pa, 65535, 65534, t + P);
	feed_scan(&pa, 65535, 65534, t + P);             /* duplicate: dropped */
	feed_scan(&pa, 0, 65535, t + 2 * P);             /* telegram counter wraps */
	feed_scan(&pa, 1, 0, t + 3 * P);                 /* scan counter and tick wrap */
	feed_scan(&pa, 4, 3, t + 6 * P);                 /* 2 telegrams lost */
	feed_scan(&pa, 5, 4, t + 7 * P);
	feed_scan(&pa, 3, 2, t + 5 * P);                 /* stale (small step back): dropped */
	assert_int_equal(pa.st.scans, 6);
	assert_int_equal(pa.st.duplicates, 2);
	assert_int_equal(pa.st.gaps, 1);
	assert_int_equal(pa.st.lost_scans, 2);
	assert_int_equal(pa.st.counter_resets, 0);
	/* 16-bit scan counter extended: 65533 + 7 */
	assert_int_equal(pa.last.scan_no, 65533ull + 7);
	/* tick extended across 2^32 */
	assert_int_equal(pa.last.gen_tick_us, (uint64_t)t + 7ull * P);
	assert_true(fabs(pa.last.mono_s - 7 * 0.04) < 1e-9);
	assert_int_equal(pa.last.rt.tv_sec, 1700000000);
	assert_int_equal(pa.last.rt.tv_nsec, 280000000L);
	assert_int_equal(pa.last.tx_minus_gen_us, 40500);

	/* a large backward jump: counters restarted, not a gap */
	feed_scan(&pa, 1000, 1000, t + 8 * P);           /* gap of 994 */
	feed_scan(&pa, 10, 10, t + 9 * P);               /* back by 990: reset */
	feed_scan(&pa, 11, 11, t + 10 * P);
	assert_int_equal(pa.st.gaps, 2);
	assert_int_equal(pa.st.lost_scans, 2 + 994);
	assert_int_equal(pa.st.counter_resets, 1);
	assert_int_equal(pa.st.scans, 9);

	/* a reconnection: the next stream continues the 64-bit numbers, no gap */
	struct timespec rt = { 1700000001, 0 };
	uint64_t before = pa.last.scan_no;
	pipe_restart(&pa, &rt, 1.0);
	feed_scan(&pa, 500, 800, t + 20 * P);
	assert_int_equal(pa.st.gaps, 2);
	assert_true(pa.last.scan_no > before);
	results_fini(&res);

	/* the gap events are in the results log */
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	char line[2048];
	int gaps = 0, lost2 = 0;
	while (fgets(line, sizeof line, f)) {
		if (strstr(line, "\"event\":\"gap\"")) {
			gaps++;
			if (strstr(line, "\"lost\":2,\"telegram_from\":1,\"telegram_to\":4"))
				lost2++;
			assert_non_null(strstr(line, "\"scanner\":\"rear\""));
		}
	}
	fclose(f);
	unlink(path);
	assert_int_equal(gaps, 2);
	assert_int_equal(lost2, 1);
}

/* ---- simulated spheres --------------------------------------------------- */

static struct sim_scene scene;
static struct sim_device dev;

/* Scanner at the vehicle origin (identity pose: scanner frame = vehicle
 * frame, scan plane x–z, beams towards −z).  Three spheres on the +y side,
 * S = 30 mm (a good placement), put in and taken away at known times.  At
 * 2–2.5 m a sphere locks within about 2.6 s (the centre's standard error
 * along the beam reaches 1 mm); the spans below leave room for that. */
static const char scene_yaml[] =
	"scanner:\n"
	"  name: rear\n"
	"  pose: [0, 0, 0, 0, 0, 0]\n"
	"  frequency_hz: 25\n"
	"  resolution_deg: 0.1667\n"
	"  sigma_r_m: 0.007\n"
	"  first_telegram_counter: 65500\n"
	"  first_scan_counter: 100\n"
	"  first_tick_us: 4294000000\n"
	"spheres:\n"
	"  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075, appear_s: 0, leave_s: 4}\n"
	"  - {id: S2, centre_m: [0.0, 0.03, -2.0], radius_m: 0.075, appear_s: 1, leave_s: 6}\n"
	"  - {id: S3, centre_m: [1.5, 0.03, -2.0], radius_m: 0.075, appear_s: 0}\n";

static void device_streaming(void)
{
	char err[512];
	int rc = sim_scene_parse("scene.yaml", scene_yaml, strlen(scene_yaml), &scene, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
	sim_dev_init(&dev, &scene, 7, 0);
	sim_dev_connect(&dev);
	/* the session's start-up sequence, answers discarded */
	uint8_t req[128], ans[4096];
	ssize_t n;
	struct cola_msg m;
	n = cola_req_set_access_mode(req, sizeof req, 3, COLA_HASH_CLIENT);
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_method(req, sizeof req, "LMCstartmeas");
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_method(req, sizeof req, "Run");
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_scandata_events(req, sizeof req, 1);
	ssize_t a = sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans);
	assert_true(a > 0);
	assert_int_equal(cola_parse(ans + 8, (size_t)a - 9, &m), 0);
	assert_int_equal(m.kind, COLA_SEA);
	assert_int_equal(sim_dev_streaming(&dev), 1);
}

struct fixes {
	int n;
	struct { unsigned id; char state[8]; double x, y, z, sx, sy, sz; unsigned long long first, last; char scanner[8]; } f[64];
};

static double num(const char *line, const char *key)
{
	char k[32];
	snprintf(k, sizeof k, "\"%s\":", key);
	const char *p = strstr(line, k);
	assert_non_null(p);
	return strtod(p + strlen(k), NULL);
}

static void read_finals(const char *path, struct fixes *fx)
{
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	char line[2048];
	fx->n = 0;
	while (fgets(line, sizeof line, f) && fx->n < 64) {
		if (!strstr(line, "\"event\":\"sphere\"") || !strstr(line, "\"state\":\"final\""))
			continue;
		fx->f[fx->n].id = (unsigned)num(line, "id");
		fx->f[fx->n].x = num(line, "x");
		fx->f[fx->n].y = num(line, "y");
		fx->f[fx->n].z = num(line, "z");
		fx->f[fx->n].sx = num(line, "sigma_x");
		fx->f[fx->n].sy = num(line, "sigma_y");
		fx->f[fx->n].sz = num(line, "sigma_z");
		fx->f[fx->n].first = (unsigned long long)num(line, "first_scan");
		fx->f[fx->n].last = (unsigned long long)num(line, "last_scan");
		const char *s = strstr(line, "\"scanner\":\"");
		assert_non_null(s);
		snprintf(fx->f[fx->n].scanner, sizeof fx->f[fx->n].scanner, "%.*s",
		         (int)strcspn(s + 11, "\""), s + 11);
		fx->n++;
	}
	fclose(f);
}

static void test_sim_spheres(void **state)
{
	(void)state;
	device_streaming();
	params();
	memset(&ctx, 0, sizeof ctx);
	char path[] = "/tmp/lmscal-test-pipe-XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
	assert_int_equal(results_init(&res, NULL, path), 0);
	ctx.results = &res;
	ctx.next_id = 41;   /* as if the log already held ids up to 40 */
	pipe_init(&pa, "rear", &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(&pa, 0.0, &rt0);

	/* 8 s at 25 Hz; the device tick wraps 0.97 s in */
	static uint8_t out[COLA_MAX_FRAME];
	for (int i = 0; i < 200; i++) {
		ssize_t n = sim_dev_next_scan(&dev, 1, out, sizeof out);
		assert_true(n > 0);
		pipe_feed(&pa, out, (size_t)n, 0.0, &rt0);
	}
	uint64_t fixes_before_stop = pa.st.fixes;
	pipe_restart(&pa, &pa.last.rt, pa.last.mono_s);
	results_fini(&res);
	assert_int_equal(pa.st.scans, 200);
	assert_int_equal(pa.st.gaps, 0);
	assert_int_equal(pa.st.bad_frames, 0);
	/* S1 and S2 left while streaming, S3 was still there at the stop */
	assert_int_equal(fixes_before_stop, 2);
	assert_int_equal(pa.st.fixes, 3);
	assert_int_equal(pa.st.locks, 3);

	struct fixes fx;
	read_finals(path, &fx);
	unlink(path);
	assert_int_equal(fx.n, 3);
	static const double truth[3][3] = { { -1.5, 0.03, -2.5 }, { 0.0, 0.03, -2.0 }, { 1.5, 0.03, -2.0 } };
	/* scans (scan counter from 100): S1 0…4 s, S2 1…6 s, S3 0…8 s */
	static const double span_s[3][2] = { { 0, 4 }, { 1, 6 }, { 0, 8 } };
	int seen[3] = { 0 };
	for (int i = 0; i < fx.n; i++) {
		/* ids from 41 up, one each */
		assert_in_range(fx.f[i].id, 41, 43);
		int k = -1;
		for (int j = 0; j < 3; j++)
			if (fabs(fx.f[i].x - truth[j][0]) < 0.05 && fabs(fx.f[i].z - truth[j][2]) < 0.05)
				k = j;
		assert_true(k >= 0);
		seen[k]++;
		/* The fix is that sphere's (accuracy against the KCR bound is
		 * detect/track's own test; here: the right sphere, within 15 mm). */
		assert_true(fabs(fx.f[i].x - truth[k][0]) < 0.015);
		assert_true(fabs(fx.f[i].y - truth[k][1]) < 0.015);
		assert_true(fabs(fx.f[i].z - truth[k][2]) < 0.015);
		assert_true(fx.f[i].sx > 0 && fx.f[i].sy > 0 && fx.f[i].sz > 0);
		/* first/last scan within 3 scans of when the sphere was there */
		double first_s = (double)(fx.f[i].first - 100) / 25.0;
		double last_s = (double)(fx.f[i].last - 100) / 25.0;
		assert_true(fabs(first_s - span_s[k][0]) <= 3 / 25.0);
		assert_true(fabs(last_s - (span_s[k][1] - 0.04)) <= 3 / 25.0);
	}
	assert_true(seen[0] == 1 && seen[1] == 1 && seen[2] == 1);
	assert_int_equal(ctx.next_id, 44);
}

/* Two scanners share one id counter: ids never collide. */
static void test_ids_across_scanners(void **state)
{
	(void)state;
	device_streaming();
	params();
	memset(&ctx, 0, sizeof ctx);
	char path[] = "/tmp/lmscal-test-pipe-XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
	assert_int_equal(results_init(&res, NULL, path), 0);
	ctx.results = &res;
	ctx.next_id = 1;
	pipe_init(&pa, "left", &dp, &tp, &ctx, NULL, NULL);
	pipe_init(&pb, "right", &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(&pa, 0.0, &rt0);
	pipe_use_device_time(&pb, 0.0, &rt0);
	static uint8_t out[COLA_MAX_FRAME];
	for (int i = 0; i < 120; i++) {
		ssize_t n = sim_dev_next_scan(&dev, 1, out, sizeof out);
		assert_true(n > 0);
		pipe_feed(&pa, out, (size_t)n, 0.0, &rt0);
		pipe_feed(&pb, out, (size_t)n, 0.0, &rt0);
	}
	pipe_restart(&pa, &pa.last.rt, pa.last.mono_s);
	pipe_restart(&pb, &pb.last.rt, pb.last.mono_s);
	results_fini(&res);
	struct fixes fx;
	read_finals(path, &fx);
	unlink(path);
	/* by 4.8 s all three spheres were locked in both streams */
	assert_int_equal(fx.n, 6);
	for (int i = 0; i < fx.n; i++)
		for (int j = 0; j < i; j++)
			assert_true(fx.f[i].id != fx.f[j].id);
	assert_int_equal(ctx.next_id, 7);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_replay_lms511),
		cmocka_unit_test(test_replay_tim),
		cmocka_unit_test(test_chunking),
		cmocka_unit_test(test_corruption),
		cmocka_unit_test(test_counters),
		cmocka_unit_test(test_sim_spheres),
		cmocka_unit_test(test_ids_across_scanners),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
