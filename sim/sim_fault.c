/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_fault.c — fault SPEC parsing and frame corruption.  Corruptions are
 * chosen to exercise a resynchronising deframer (docs/cola-b.md §1.2): garbage
 * sometimes contains a false 02 02 02 02 header, truncation leaves a frame
 * whose LEN promises bytes that belong to the next frame.
 */
#include "sim_fault.h"

#include <errno.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cola.h"

const char sim_fault_help[] =
	"Faults (--faults name[=value],...; random choices follow --seed):\n"
	"  garbage=P      1..64 random bytes before a scan frame with probability P\n"
	"                 (a quarter of them hold a false 02 02 02 02 header)\n"
	"  badcrc=P       scan frame with a wrong checksum byte, probability P\n"
	"  truncate=P     scan frame cut short (header kept), probability P\n"
	"  dup=P          scan frame sent twice, probability P\n"
	"  skip=P         scan not sent (the telegram counter jumps), probability P\n"
	"  sfa=P          a request is answered with sFA 00 06, probability P\n"
	"  split          every socket write is 1..64 bytes\n"
	"  drop=T         close the connection after T s of streaming\n"
	"  stall=T        stop sending scans after T s of streaming, keep the socket\n"
	"  slowstart=T    no answers at all for the first T s after start (booting)\n"
	"  refuse-login   SetAccessMode always answers 00\n"
	"  cola-a         the port speaks CoLa-A (ASCII): CoLa-B requests go unanswered,\n"
	"                 an ASCII sRN DeviceIdent is answered\n"
	"  tim            DeviceIdent names a TiM781S instead of the LMS511\n"
	"P is a probability 0..1, T seconds of wall time (> 0).  drop and stall count\n"
	"from the start of streaming in each connection, so they recur after every\n"
	"reconnection.  --capture takes only garbage, badcrc, truncate, dup and skip.\n";

struct fault_def {
	const char *name;
	int kind;          /* 0 flag, 1 probability, 2 seconds */
	size_t offset;
};

#define F(field) offsetof(struct sim_faults, field)
static const struct fault_def defs[] = {
	{ "garbage", 1, F(garbage_p) },   { "badcrc", 1, F(badcrc_p) },
	{ "truncate", 1, F(truncate_p) }, { "dup", 1, F(dup_p) },
	{ "skip", 1, F(skip_p) },         { "sfa", 1, F(sfa_p) },
	{ "split", 0, F(split) },         { "drop", 2, F(drop_s) },
	{ "stall", 2, F(stall_s) },       { "slowstart", 2, F(slowstart_s) },
	{ "refuse-login", 0, F(refuse_login) },
	{ "cola-a", 0, F(cola_a) },       { "tim", 0, F(tim) },
};
#undef F

int sim_fault_parse(const char *spec, struct sim_faults *f, char *err, size_t err_cap)
{
	memset(f, 0, sizeof *f);
	char buf[512];
	if (strlen(spec) >= sizeof buf) {
		snprintf(err, err_cap, "--faults: specification too long");
		return -1;
	}
	snprintf(buf, sizeof buf, "%s", spec);
	char *save = NULL;
	for (char *item = strtok_r(buf, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
		char *eq = strchr(item, '=');
		if (eq)
			*eq = '\0';
		const struct fault_def *d = NULL;
		for (size_t i = 0; i < sizeof defs / sizeof defs[0]; i++)
			if (strcmp(item, defs[i].name) == 0)
				d = &defs[i];
		if (!d) {
			snprintf(err, err_cap, "--faults: unknown fault '%s'", item);
			return -1;
		}
		char *field = (char *)f + d->offset;
		if (d->kind == 0) {
			if (eq) {
				snprintf(err, err_cap, "--faults: '%s' takes no value", item);
				return -1;
			}
			*(int *)(void *)field = 1;
			continue;
		}
		if (!eq || eq[1] == '\0') {
			snprintf(err, err_cap, "--faults: '%s' needs a value (%s=%s)", item, item,
			         d->kind == 1 ? "P" : "T");
			return -1;
		}
		char *end;
		errno = 0;
		double v = strtod(eq + 1, &end);
		if (*end != '\0' || errno || !isfinite(v)) {
			snprintf(err, err_cap, "--faults: %s: '%s' is not a number", item, eq + 1);
			return -1;
		}
		if (d->kind == 1 && (v < 0.0 || v > 1.0)) {
			snprintf(err, err_cap, "--faults: %s: probability %g outside 0..1", item, v);
			return -1;
		}
		if (d->kind == 2 && !(v > 0.0)) {
			snprintf(err, err_cap, "--faults: %s: time %g s must be > 0", item, v);
			return -1;
		}
		*(double *)(void *)field = v;
	}
	return 0;
}

static int emit_garbage(struct sim_rng *rng, sim_sink_fn sink, void *ctx,
                        struct sim_fault_counts *cnt)
{
	uint8_t g[64];
	size_t n = sim_rng_range(rng, 1, sizeof g);
	for (size_t i = 0; i < n; i++)
		g[i] = (uint8_t)sim_rng_next(rng);
	if (n >= 8 && sim_rng_chance(rng, 0.25)) {
		/* a false start: STX and a length that points into the next frame */
		size_t at = sim_rng_range(rng, 0, (uint32_t)(n - 8));
		memset(g + at, COLA_STX_BYTE, 4);
		g[at + 4] = 0;
		g[at + 5] = 0;
		g[at + 6] = (uint8_t)sim_rng_range(rng, 0, 0x20);
		g[at + 7] = (uint8_t)sim_rng_next(rng);
	}
	cnt->garbage_frames++;
	cnt->garbage_bytes += n;
	return sink(ctx, g, n);
}

/* The corrupted copy of a frame (single-threaded simulator: one is enough). */
static uint8_t bad_copy[COLA_MAX_FRAME];

int sim_fault_emit_scan(const struct sim_faults *f, struct sim_rng *rng, const uint8_t *frame,
                        size_t n, sim_sink_fn sink, void *ctx, struct sim_fault_counts *cnt)
{
	if (sim_rng_chance(rng, f->skip_p)) {
		cnt->skipped++;
		return 0;
	}
	if (sim_rng_chance(rng, f->garbage_p) && emit_garbage(rng, sink, ctx, cnt) < 0)
		return -1;
	if (n > COLA_OVERHEAD && sim_rng_chance(rng, f->truncate_p)) {
		/* keep at least the header so that the receiver sees a frame start */
		size_t cut = sim_rng_range(rng, COLA_HEADER_LEN, (uint32_t)(n - 1));
		cnt->truncated++;
		if (sink(ctx, frame, cut) < 0)
			return -1;
	} else if (n > COLA_OVERHEAD && n <= sizeof bad_copy && sim_rng_chance(rng, f->badcrc_p)) {
		/* one sink call per frame, so a full output queue drops the
		 * whole frame rather than leaving it cut short */
		memcpy(bad_copy, frame, n);
		bad_copy[n - 1] ^= (uint8_t)sim_rng_range(rng, 1, 255);
		cnt->badcrc++;
		if (sink(ctx, bad_copy, n) < 0)
			return -1;
	} else if (sink(ctx, frame, n) < 0) {
		return -1;
	}
	if (sim_rng_chance(rng, f->dup_p)) {
		cnt->duplicated++;
		if (sink(ctx, frame, n) < 0)
			return -1;
	}
	return 0;
}

size_t sim_fault_write_size(const struct sim_faults *f, struct sim_rng *rng, size_t pending,
                            size_t max)
{
	size_t n = pending < max ? pending : max;
	if (f->split && n > 0) {
		size_t lim = sim_rng_range(rng, 1, SIM_SPLIT_MAX);
		if (n > lim)
			n = lim;
	}
	return n;
}
