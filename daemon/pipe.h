/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * pipe.h — the per-scanner processing chain of lmscald, shared by live
 * sessions and --replay: bytes -> deframer -> LMDscandata decode ->
 * counters (gaps, duplicates, 64-bit extension) -> detect -> track ->
 * results log and beeper (a lock's tone comes from the results log once
 * its record is durable; only without a log does the pipe play it).
 * Non-scan telegrams go to a callback (the session's answer handler).
 * No I/O of its own besides the results and beeper modules; nothing here
 * allocates.
 */
#ifndef LMSCAL_PIPE_H
#define LMSCAL_PIPE_H

#include <stdint.h>
#include <time.h>
#include "beep.h"
#include "cola.h"
#include "config.h"
#include "detect.h"
#include "lmd.h"
#include "log.h"
#include "results.h"
#include "track.h"

/* Shared by every pipe of the daemon. */
struct pipe_ctx {
	struct results *results;  /* NULL: no results log (tests) */
	struct beep    *beep;     /* NULL: no beeper */
	uint64_t next_id;         /* next sphere id, unique across scanners */
};

struct pipe_stats {
	uint64_t frames;          /* verified CoLa-B frames */
	uint64_t bad_frames;      /* rejected by the deframer, cola_parse or lmd_decode */
	uint64_t scans;           /* scans processed (duplicates excluded) */
	uint64_t gaps;            /* telegram-counter jumps */
	uint64_t lost_scans;      /* telegrams missing in those jumps */
	uint64_t duplicates;      /* telegram step 0 (or a small step back): dropped */
	uint64_t counter_resets;  /* large backward jumps: counters restarted */
	uint64_t status_not_ok;   /* scans with a non-zero device-status byte */
	uint64_t other_ssn;       /* sSN telegrams other than LMDscandata, skipped */
	uint64_t answers;         /* other telegrams handed to the callback */
	uint64_t locks;           /* LOCKED events */
	uint64_t fixes;           /* FINAL events */
	uint64_t fits;            /* accepted per-scan circle fits */
};

/* Called for every telegram that is not a scan nor an sSN event. */
typedef void (*pipe_msg_fn)(void *user, const struct cola_msg *m, double now_mono_s);

/* A scan's time stamps and counters, as the pipe saw them. */
struct pipe_scan_info {
	struct timespec rt;       /* host CLOCK_REALTIME at receipt (or synthesised) */
	double   mono_s;          /* host CLOCK_MONOTONIC at receipt (or synthesised) */
	uint64_t scan_no;         /* scan counter extended to 64 bits */
	uint64_t gen_tick_us;     /* generation tick extended over 2^32 wraps */
	uint32_t tx_minus_gen_us; /* transmission - generation, modulo 2^32 */
	uint16_t telegram_counter;
};

struct pipe {
	char name[CFG_NAME_MAX + 1];
	struct pipe_ctx *ctx;
	struct detect_params dp;
	struct track_params tp;
	pipe_msg_fn on_msg;
	void *user;

	struct cola_deframer def;
	struct lmd_scan scan;
	struct detect_work work;
	struct detect_result det;
	struct tracker trk;
	struct track_event ev[TRACK_MAX_EVENTS];
	/* tracker id -> daemon id of the locked tracks */
	struct { uint32_t local; uint64_t global; } idmap[TRACK_MAX_TRACKS];
	int n_idmap;

	/* counter continuity */
	int have_last;            /* a scan has been seen since init */
	int resync;               /* next scan starts a new stream (reconnection) */
	uint16_t last_tc, last_sc;
	uint32_t last_gen_tick;
	struct pipe_scan_info last;
	double period_s;          /* from the last scan's frequency field */

	/* replay: host time synthesised from device ticks */
	int synth;
	double synth_mono0_s;
	struct timespec synth_rt0;
	uint64_t synth_tick0_us;
	int synth_have0;

	struct pipe_stats st;
	struct log_limit lim_bad, lim_gap, lim_status, lim_ssn, lim_res;
};

void pipe_init(struct pipe *p, const char *name, const struct detect_params *dp,
               const struct track_params *tp, struct pipe_ctx *ctx,
               pipe_msg_fn on_msg, void *user);
/* Replay: stamp scans with mono0 + elapsed device ticks (and rt0 + the
 * same) instead of the arrival time, so time-based tracking rules work at
 * any replay speed. */
void pipe_use_device_time(struct pipe *p, double mono0_s, const struct timespec *rt0);
/* Processes n received bytes; now_* are the receipt times (ignored for
 * scans under pipe_use_device_time). */
void pipe_feed(struct pipe *p, const uint8_t *data, size_t n, double now_mono_s,
               const struct timespec *now_rt);
/* Ends every track (FINAL records for locked ones) and marks the stream
 * as restarting: the deframer is emptied, counters resynchronise. */
void pipe_restart(struct pipe *p, const struct timespec *now_rt, double now_mono_s);
/* Tracks alive and locked, for the status line. */
int pipe_tracks(const struct pipe *p, int *locked);

/* Reads fd to its end through the pipe (replay).  0, or -1 on a read
 * error (errno set).  Calls pipe_restart at the end so open fixes are
 * final. */
int pipe_replay_fd(struct pipe *p, int fd);

#endif
