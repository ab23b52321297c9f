/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_proto.c — throughput of the protocol layer alone: the real LMS511
 * recording replayed many times through the deframer (64 KiB reads),
 * cola_parse and lmd_decode.  Prints MB/s and scans/s; the daemon's replay
 * target (docs/design.md: >= 50 000 scans/s on one core, everything included)
 * is the figure to compare with.  No pass/fail on timing; exits non-zero
 * only if the data cannot be read or does not decode.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cola.h"
#include "lmd.h"

#define TARGET_SCANS_PER_S 50000.0

static uint8_t file[1u << 20];
static struct cola_deframer dfr;
static struct lmd_scan scan;
static uint8_t enc[COLA_MAX_PAYLOAD];

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
	const char *dir = getenv("LMSCAL_CAPTURES");
	char path[1024];
	snprintf(path, sizeof path, "%s/lms511-20210302-device.bin",
	         dir && *dir ? dir : "tests/data/captures");
	FILE *fp = fopen(path, "rb");
	if (!fp) {
		fprintf(stderr, "bench_proto: cannot open %s\n", path);
		return 1;
	}
	size_t n = fread(file, 1, sizeof file, fp);
	fclose(fp);

	enum { REPEAT = 200, READ = 65536 };
	unsigned long scans = 0, frames = 0, points = 0;
	double t0 = now_s();
	for (int rep = 0; rep < REPEAT; rep++) {
		cola_deframer_init(&dfr);
		size_t fed = 0;
		while (fed < n) {
			size_t c = n - fed < READ ? n - fed : READ;
			fed += cola_deframer_feed(&dfr, file + fed, c);
			const uint8_t *p;
			size_t len;
			while (cola_deframer_next(&dfr, &p, &len) == 1) {
				struct cola_msg m;
				frames++;
				if (cola_parse(p, len, &m) || m.kind != COLA_SSN ||
				    strcmp(m.name, "LMDscandata") != 0)
					continue;
				const char *why;
				if (lmd_decode(p, len, &scan, &why)) {
					fprintf(stderr, "bench_proto: decode failed: %s\n", why);
					return 1;
				}
				scans++;
				points += scan.ch16[0].count;
			}
		}
	}
	double dt = now_s() - t0;
	double mb = (double)n * REPEAT / 1e6;
	printf("proto deframe+parse+decode: %.0f MB/s, %.0f scans/s (%lu scans, %lu frames, %.3f s)\n",
	       mb / dt, (double)scans / dt, scans, frames, dt);
	printf("  vs daemon replay target %.0f scans/s: protocol layer uses %.1f %% of the budget\n",
	       TARGET_SCANS_PER_S, 100.0 * TARGET_SCANS_PER_S / ((double)scans / dt));

	/* Encoder (the simulator's path): one LMS511 scan re-encoded. */
	enum { NENC = 100000 };
	t0 = now_s();
	size_t bytes = 0;
	for (int i = 0; i < NENC; i++) {
		scan.telegram_counter = (uint16_t)i;
		ssize_t k = lmd_encode(&scan, enc, sizeof enc);
		if (k < 0)
			return 1;
		bytes += (size_t)k;
	}
	dt = now_s() - t0;
	printf("lmd_encode: %.0f scans/s, %.0f MB/s (%lu points per scan)\n",
	       NENC / dt, (double)bytes / 1e6 / dt, points / (scans ? scans : 1));
	return 0;
}
