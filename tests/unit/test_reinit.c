/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_reinit.c — pipe_init, track_init and results_init clear only their
 * control state (the big buffers are left untouched to keep the daemon's
 * peak RSS down), so they must behave the same on garbage memory, on
 * zeroed memory and on memory already used by an earlier run (a SIGHUP
 * restart of a slot): a simulated stream gives byte-identical results
 * logs and equal counters in all three, and records queued while the
 * disk refuses them come out whole.
 */
#include <fcntl.h>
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
#include "pipe.h"
#include "pipe_state.h"
#include "results.h"
#include "sim_device.h"
#include "sim_scene.h"

static const char scene_yaml[] =
	"scanner:\n  name: rear\n  pose: [0, 0, 0, 0, 0, 0]\n  frequency_hz: 25\n  resolution_deg: 0.1667\n"
	"  rssi: 8\n"
	"spheres:\n"
	"  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075}\n"
	"  - {id: S2, centre_m: [0.0, 0.04, -3.0], radius_m: 0.075}\n"
	"  - {id: S3, centre_m: [1.5, 0.02, -2.0], radius_m: 0.075}\n"
	"planes:\n  - {name: ground, point: [0, 0, -4], normal: [0, 0, 1]}\n";

#define N_SCANS 150   /* 6 s at 25 Hz: every sphere locks */

static struct sim_scene scene;
static struct sim_device dev;
static uint8_t *stream;
static size_t stream_len;

/* The simulated device's telegrams for N_SCANS scans, framed. */
static void make_stream(void)
{
	char err[512];
	int rc = sim_scene_parse("scene.yaml", scene_yaml, strlen(scene_yaml), &scene, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
	sim_dev_init(&dev, &scene, 11, 0);
	sim_dev_connect(&dev);
	uint8_t req[128], ans[4096];
	ssize_t n = cola_req_set_access_mode(req, sizeof req, 3, COLA_HASH_CLIENT);
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_method(req, sizeof req, "LMCstartmeas");
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_method(req, sizeof req, "Run");
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	n = cola_req_scandata_events(req, sizeof req, 1);
	assert_true(sim_dev_request(&dev, req + 8, (size_t)n - 9, ans, sizeof ans) > 0);
	assert_int_equal(sim_dev_streaming(&dev), 1);
	stream = malloc((size_t)N_SCANS * COLA_MAX_FRAME);
	assert_non_null(stream);
	stream_len = 0;
	for (int i = 0; i < N_SCANS; i++) {
		n = sim_dev_next_scan(&dev, 1, stream + stream_len, COLA_MAX_FRAME);
		assert_true(n > 0);
		stream_len += (size_t)n;
	}
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	assert_true(n >= 0);
	fseek(f, 0, SEEK_SET);
	char *b = malloc((size_t)n + 1);
	assert_non_null(b);
	assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
	b[n] = '\0';
	fclose(f);
	*len = (size_t)n;
	return b;
}

static void temp_path(char *path, size_t cap)
{
	snprintf(path, cap, "/tmp/lmscal-test-reinit-XXXXXX");
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
}

/* One replay of the stream through p and r into a fresh file; the log's
 * bytes are returned (malloc'd) and the counters copied to st. */
static char *run(struct pipe *p, struct results *r, struct pipe_stats *st, size_t *len)
{
	char path[64];
	temp_path(path, sizeof path);
	assert_int_equal(results_init(r, NULL, path), 0);
	static struct pipe_ctx ctx;
	memset(&ctx, 0, sizeof ctx);
	ctx.results = r;
	ctx.next_id = 1;
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	pipe_init(p, "rear", &dp, &tp, &ctx, NULL, NULL);
	const struct timespec rt0 = { 1700000000, 0 };
	pipe_use_device_time(p, 0.0, &rt0);
	/* uneven chunks, so that frames straddle feeds */
	for (size_t o = 0; o < stream_len;) {
		size_t n = stream_len - o < 3001 ? stream_len - o : 3001;
		pipe_feed(p, stream + o, n, p->last.mono_s, &p->last.rt);
		o += n;
	}
	pipe_restart(p, &p->last.rt, p->last.mono_s);
	results_fini(r);
	*st = p->st;
	char *log = slurp(path, len);
	unlink(path);
	return log;
}

static void test_garbage_zero_reuse(void **state)
{
	(void)state;
	make_stream();
	struct pipe *pz = calloc(1, sizeof *pz);
	struct results *rz = calloc(1, sizeof *rz);
	struct pipe *pg = malloc(sizeof *pg);
	struct results *rg = malloc(sizeof *rg);
	assert_true(pz && rz && pg && rg);
	memset(pg, 0xa5, sizeof *pg);
	memset(rg, 0x5a, sizeof *rg);

	struct pipe_stats sz, sg, su;
	size_t lz, lg, lu;
	char *logz = run(pz, rz, &sz, &lz);
	char *logg = run(pg, rg, &sg, &lg);
	char *logu = run(pg, rg, &su, &lu);   /* the same memory again */

	/* The stream is worth testing with: every sphere locked and fixed. */
	assert_int_equal(sz.scans, N_SCANS);
	assert_int_equal(sz.bad_frames, 0);
	assert_int_equal(sz.locks, 3);
	assert_int_equal(sz.fixes, 3);
	assert_true(sz.fits >= 3 * 100);
	assert_non_null(strstr(logz, "\"state\":\"final\""));
	const struct pipe_stats *o[2] = { &sg, &su };
	for (int k = 0; k < 2; k++) {
		assert_int_equal(o[k]->frames, sz.frames);
		assert_int_equal(o[k]->scans, sz.scans);
		assert_int_equal(o[k]->fits, sz.fits);
		assert_int_equal(o[k]->locks, sz.locks);
		assert_int_equal(o[k]->fixes, sz.fixes);
		assert_int_equal(o[k]->gaps, 0);
	}
	assert_int_equal(lg, lz);
	assert_int_equal(lu, lz);
	assert_memory_equal(logg, logz, lz);
	assert_memory_equal(logu, logz, lz);
	free(logz);
	free(logg);
	free(logu);
	free(pz);
	free(rz);
	free(pg);
	free(rg);
	free(stream);
}

static void test_queue_over_garbage(void **state)
{
	(void)state;
	/* Records queued while the disk refuses them are written whole once
	 * it takes them again, from slots that init never cleared. */
	struct results *r = malloc(sizeof *r);
	assert_non_null(r);
	memset(r, 0xa5, sizeof *r);
	char path[64];
	temp_path(path, sizeof path);
	assert_int_equal(results_init(r, NULL, path), 0);
	int full = open("/dev/full", O_WRONLY);
	assert_true(full >= 0);
	int saved = dup(r->fd);
	assert_true(saved >= 0);
	assert_int_equal(dup2(full, r->fd), r->fd);
	const struct timespec rt = { 1700000000, 250000000 };
	static const char *const names[] = { "connected", "gap", "disconnected" };
	for (int i = 0; i < 3; i++) {
		char m[64];
		snprintf(m, sizeof m, "\"n\":%d", i);
		assert_int_equal(results_event(r, &rt, names[i], "rear", m), -1);
	}
	assert_int_equal(r->q_n, 3);
	assert_int_equal(dup2(saved, r->fd), r->fd);
	close(saved);
	close(full);
	assert_int_equal(results_retry(r), 0);
	results_fini(r);
	size_t len;
	char *log = slurp(path, &len);
	unlink(path);
	/* three complete lines in order, each exactly its record */
	const char *p = log;
	for (int i = 0; i < 3; i++) {
		while (*p == '\n')   /* a fence line is allowed, nothing else */
			p++;
		char want[160];
		snprintf(want, sizeof want, "{\"event\":\"%s\",\"time\":\"2023-11-14T22:13:20.250000Z\",\"scanner\":\"rear\",\"n\":%d}\n",
		         names[i], i);
		if (strncmp(p, want, strlen(want)) != 0)
			print_error("record %d:\nwant %sgot  %.*s\n", i, want, (int)strcspn(p, "\n") + 1, p);
		assert_memory_equal(p, want, strlen(want));
		p += strlen(want);
	}
	assert_int_equal(*p, '\0');
	free(log);
	free(r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_garbage_zero_reuse),
		cmocka_unit_test(test_queue_over_garbage),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
