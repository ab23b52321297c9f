/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_inject.c — the sphere injector (tests/support/sim_inject.c) as a tool,
 * and its speed as a bench.
 *
 *   bench_inject IN.bin OUT.bin [--sphere X,Y,Z[,APPEAR_S]]... [--pole X,Z,RADIUS]...
 *                [--radius-m R] [--sigma-mm S] [--spot-mrad M] [--loops N] [--seed N]
 *
 * writes OUT.bin: the recording IN.bin (concatenated CoLa-B frames) with
 * reference spheres of radius R centred at (X, Y, Z) and y-axis poles put
 * in, in the scanner frame (docs/method.md §2), the scans repeated N times;
 * every beam the objects do not hide keeps its recorded value.  Without
 * arguments it prints how fast it injects (make bench).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sim_inject.h"

#define MAX_IN (1u << 24)    /* 16 MiB: the recordings are < 1 MiB */
#define MAX_LOOPS 100

static uint8_t in_buf[MAX_IN];

static int usage(void)
{
	fprintf(stderr, "usage: bench_inject IN.bin OUT.bin [--sphere X,Y,Z[,APPEAR_S]]... "
	                "[--pole X,Z,RADIUS]...\n"
	                "                    [--radius-m R] [--sigma-mm S] [--spot-mrad M] "
	                "[--loops N] [--seed N]\n");
	return 2;
}

static int number(const char *opt, const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	if (errno || end == s || *end) {
		fprintf(stderr, "bench_inject: %s: not a number: '%s'\n", opt, s);
		return -1;
	}
	return 0;
}

/* "a,b,c[,d]" into v; returns the count (min..max) or -1. */
static int numbers(const char *opt, const char *s, double *v, int min, int max)
{
	char tmp[256];
	snprintf(tmp, sizeof tmp, "%s", s);
	int n = 0;
	for (char *save = NULL, *tok = strtok_r(tmp, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		if (n == max || number(opt, tok, &v[n]) < 0) {
			if (n == max)
				fprintf(stderr, "bench_inject: %s: at most %d numbers\n", opt, max);
			return -1;
		}
		n++;
	}
	if (n < min) {
		fprintf(stderr, "bench_inject: %s: want %d to %d numbers, got %d\n", opt, min, max, n);
		return -1;
	}
	return n;
}

static size_t read_all(const char *path)
{
	FILE *fp = fopen(path, "rb");
	if (!fp) {
		fprintf(stderr, "bench_inject: %s: %s\n", path, strerror(errno));
		return 0;
	}
	size_t n = fread(in_buf, 1, sizeof in_buf, fp);
	int big = n == sizeof in_buf && fgetc(fp) != EOF;
	fclose(fp);
	if (big) {
		fprintf(stderr, "bench_inject: %s: larger than %u bytes\n", path, MAX_IN);
		return 0;
	}
	return n;
}

static int tool(int argc, char **argv)
{
	static struct sim_inject inj;
	if (argc < 3)
		return usage();
	const char *in = argv[1], *out = argv[2];
	double R = 0.075, sigma_mm = 7.0, spot = 0.0, loops = 1, seed = 1;
	struct { double v[4]; int n; int pole; } obj[SIM_INJECT_MAX_OBJECTS];
	int n_obj = 0;
	for (int i = 3; i < argc; i++) {
		const char *o = argv[i];
		if (i + 1 >= argc)
			return usage();
		const char *a = argv[++i];
		int is_sphere = !strcmp(o, "--sphere"), is_pole = !strcmp(o, "--pole");
		if (is_sphere || is_pole) {
			if (n_obj == SIM_INJECT_MAX_OBJECTS) {
				fprintf(stderr, "bench_inject: at most %d objects\n", SIM_INJECT_MAX_OBJECTS);
				return 2;
			}
			int n = numbers(o, a, obj[n_obj].v, 3, is_sphere ? 4 : 3);
			if (n < 0)
				return 2;
			obj[n_obj].n = n;
			obj[n_obj].pole = is_pole;
			n_obj++;
		} else if (!strcmp(o, "--radius-m")) {
			if (number(o, a, &R) < 0)
				return 2;
		} else if (!strcmp(o, "--sigma-mm")) {
			if (number(o, a, &sigma_mm) < 0)
				return 2;
		} else if (!strcmp(o, "--spot-mrad")) {
			if (number(o, a, &spot) < 0)
				return 2;
		} else if (!strcmp(o, "--loops")) {
			if (number(o, a, &loops) < 0)
				return 2;
		} else if (!strcmp(o, "--seed")) {
			if (number(o, a, &seed) < 0)
				return 2;
		} else {
			fprintf(stderr, "bench_inject: unknown option '%s'\n", o);
			return usage();
		}
	}
	if (!(sigma_mm >= 0.0) || !(spot >= 0.0) || !(loops >= 1 && loops <= MAX_LOOPS) ||
	    loops != (int)loops || !(seed >= 0)) {
		fprintf(stderr, "bench_inject: --sigma-mm and --spot-mrad must be >= 0, --loops 1..%d\n",
		        MAX_LOOPS);
		return 2;
	}
	sim_inject_init(&inj, (uint64_t)seed);
	inj.sigma_r_m = sigma_mm * 1e-3;
	inj.spot_mrad = spot;
	for (int k = 0; k < n_obj; k++) {
		const double *v = obj[k].v;
		int rc = obj[k].pole
		             ? sim_inject_add(&inj, SIM_INJECT_POLE, v[0], 0.0, v[1], v[2], 0.0, 1e300)
		             : sim_inject_add(&inj, SIM_INJECT_SPHERE, v[0], v[1], v[2], R,
		                              obj[k].n == 4 ? v[3] : 0.0, 1e300);
		if (rc < 0) {
			fprintf(stderr, "bench_inject: object %d: radius must be > 0, numbers finite\n", k + 1);
			return 2;
		}
	}
	size_t n_in = read_all(in);
	if (!n_in)
		return 1;
	size_t cap = n_in * (size_t)loops + 4096;
	uint8_t *buf = malloc(cap);
	if (!buf) {
		fprintf(stderr, "bench_inject: out of memory\n");
		return 1;
	}
	size_t n_out;
	struct sim_inject_stats st;
	char err[256];
	if (sim_inject_stream(&inj, in_buf, n_in, (int)loops, buf, cap, &n_out, &st, err, sizeof err) < 0) {
		fprintf(stderr, "bench_inject: %s: %s\n", in, err);
		free(buf);
		return 1;
	}
	FILE *fp = fopen(out, "wb");
	if (!fp || fwrite(buf, 1, n_out, fp) != n_out || fclose(fp) != 0) {
		fprintf(stderr, "bench_inject: %s: %s\n", out, strerror(errno));
		free(buf);
		return 1;
	}
	free(buf);
	printf("{\"frames\":%u,\"scans\":%u,\"beams_changed\":%lu}\n", st.frames_out, st.scans_out,
	       st.beams_changed);
	return 0;
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int bench(void)
{
	static struct lmd_scan scans[200], s;
	static struct sim_inject inj;
	const char *d = getenv("LMSCAL_CAPTURES");
	char path[1024], err[256];
	snprintf(path, sizeof path, "%s/lms511-20210302-device.bin", d && *d ? d : "tests/data/captures");
	size_t n_in = read_all(path);
	int n = n_in ? sim_inject_read_scans(in_buf, n_in, scans, 200, err, sizeof err) : -1;
	if (n <= 0) {
		printf("injector: cannot read %s\n", path);
		return 1;
	}
	for (int spot = 0; spot <= 5; spot += 5) {
		sim_inject_init(&inj, 1);
		inj.spot_mrad = spot;
		sim_inject_add(&inj, SIM_INJECT_SPHERE, 1.732, 0.03, -1.0, 0.075, 0.0, 1e300);
		sim_inject_add(&inj, SIM_INJECT_SPHERE, -0.6, 0.02, -0.6, 0.075, 0.0, 1e300);
		long beams = 0;
		const int N = 2000;
		double t0 = now_s();
		for (int k = 0; k < N; k++) {
			s = scans[k % n];
			beams += sim_inject_scan(&inj, k * 0.04, &s);
		}
		double dt = now_s() - t0;
		printf("injector, 2 spheres into the LMS511 recording, %s: %.0f scans/s (%.1f beams changed per scan)\n",
		       spot ? "5 mrad spot (19 rays a beam)" : "thin beam", N / dt, (double)beams / N);
	}
	return 0;
}

int main(int argc, char **argv)
{
	return argc > 1 ? tool(argc, argv) : bench();
}
