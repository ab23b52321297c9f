/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_results.c — what a durable record costs the daemon's loop: the
 * time results_sphere takes (format, one write(2), fdatasync, the check
 * that the path still names the file) against results_gap (the same
 * without the sync), on the file system of LMSCAL_BENCH_DIR (default: a
 * new directory under the current one, i.e. the disk the build is on).
 * Prints median, 99th percentile and maximum in ms.  Sphere records come a
 * few a minute, so the figure to compare is the maximum with the loop's
 * budget: one scan period (40 ms at 25 Hz) before the socket buffer has
 * to hold a scan, and half the watchdog interval.  No pass/fail on timing.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "results.h"

#define N_RECORDS 200

static struct results R;
static double t_sphere[N_RECORDS], t_gap[N_RECORDS];

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static void report(const char *what, double *t)
{
	qsort(t, N_RECORDS, sizeof *t, cmp);
	printf("bench_results: %-28s median %7.3f ms  p99 %7.3f ms  max %7.3f ms\n", what,
	       1e3 * t[N_RECORDS / 2], 1e3 * t[N_RECORDS * 99 / 100], 1e3 * t[N_RECORDS - 1]);
}

int main(void)
{
	char dir[512];
	const char *base = getenv("LMSCAL_BENCH_DIR");
	snprintf(dir, sizeof dir, "%s/bench-results.%ld", base && *base ? base : ".", (long)getpid());
	if (results_init(&R, dir, NULL) != 0) {
		fprintf(stderr, "bench_results: %s: %s\n", dir, strerror(errno));
		return 1;
	}
	struct track_event ev;
	memset(&ev, 0, sizeof ev);
	ev.kind = TRACK_UPDATE;
	ev.fix.x_m = 1.5;
	ev.fix.y_m = 0.03;
	ev.fix.z_m = -2.0;
	ev.fix.r_m = 0.069;
	ev.fix.s_m = 0.03;
	ev.fix.sigma_x_m = ev.fix.sigma_y_m = ev.fix.sigma_z_m = 0.0005;
	ev.fix.scans = 100;
	ev.fix.points_mean = 20;
	ev.fix.rms_m = 0.006;
	for (int i = 0; i < N_RECORDS; i++) {
		double t0 = now_s();
		if (results_sphere(&R, NULL, "rear", (uint64_t)i + 1, &ev) != 0) {
			fprintf(stderr, "bench_results: sphere record %d not written\n", i);
			return 1;
		}
		double t1 = now_s();
		if (results_gap(&R, NULL, "rear", 1, (unsigned)i, (unsigned)i + 2) != 0) {
			fprintf(stderr, "bench_results: gap record %d not written\n", i);
			return 1;
		}
		double t2 = now_s();
		t_sphere[i] = t1 - t0;
		t_gap[i] = t2 - t1;
	}
	results_fini(&R);
	printf("bench_results: %d records each in %s\n", N_RECORDS, dir);
	report("sphere (write + fdatasync)", t_sphere);
	report("gap (write only)", t_gap);
	/* Leave nothing behind. */
	char cmd[600];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "bench_results: could not remove %s\n", dir);
	return 0;
}
