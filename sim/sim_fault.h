/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_fault.h — the faults lms511-sim can inject (--faults SPEC), parsed
 * from "name[=value],…", and the per-frame corruption shared by the TCP
 * session and --capture: garbage before a frame, a bad checksum, a frame
 * cut short, a duplicate, a skipped scan.  Random choices come from the
 * caller's sim_rng (seeded from --seed), so a run is reproducible.
 */
#ifndef LMSCAL_SIM_FAULT_H
#define LMSCAL_SIM_FAULT_H

#include <stddef.h>
#include <stdint.h>

#include "sim_rng.h"

struct sim_faults {
	double garbage_p;     /* random bytes before a scan frame */
	double badcrc_p;      /* scan frame with a wrong XOR byte */
	double truncate_p;    /* scan frame cut short */
	double dup_p;         /* scan frame sent twice */
	double skip_p;        /* scan not sent, telegram counter still advances */
	double sfa_p;         /* request answered with sFA 00 06 */
	int    split;         /* socket writes of 1..64 bytes */
	double drop_s;        /* close the connection after this much streaming (0: off) */
	double stall_s;       /* stop scans after this much streaming (0: off) */
	double slowstart_s;   /* no answers for this long after start (0: off) */
	int    refuse_login;  /* SetAccessMode always answers 00 */
	int    cola_a;        /* the port speaks CoLa-A: CoLa-B unanswered, ASCII DeviceIdent answered */
	int    tim;           /* DeviceIdent names a TiM781S, not an LMS5xx */
};

struct sim_fault_counts {
	uint64_t garbage_frames, garbage_bytes;
	uint64_t badcrc, truncated, duplicated, skipped, sfa;
};

/* Parses SPEC into f (zeroed first).  Returns 0, or -1 with a message
 * naming the offending item in err. */
int sim_fault_parse(const char *spec, struct sim_faults *f, char *err, size_t err_cap);

/* Where corrupted bytes go: returns 0, or -1 to stop (output full). */
typedef int (*sim_sink_fn)(void *ctx, const uint8_t *p, size_t n);

/* Emits one complete scan frame through the frame faults.  Returns 0, or
 * -1 when the sink refused bytes. */
int sim_fault_emit_scan(const struct sim_faults *f, struct sim_rng *rng, const uint8_t *frame,
                        size_t n, sim_sink_fn sink, void *ctx, struct sim_fault_counts *cnt);

/* Largest write under the split fault. */
#define SIM_SPLIT_MAX 64
/* Bytes to hand to one send() when pending bytes wait: all of them (up to
 * max), or 1..SIM_SPLIT_MAX at random under the split fault. */
size_t sim_fault_write_size(const struct sim_faults *f, struct sim_rng *rng, size_t pending,
                            size_t max);

/* The usage text describing every fault, for --help. */
extern const char sim_fault_help[];

#endif
