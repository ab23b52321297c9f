/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * pipe.h — the per-scanner processing chain of lmscald, shared by live
 * sessions and --replay: bytes -> deframer -> LMDscandata decode ->
 * counters (gaps, duplicates, 64-bit extension) -> detect -> track ->
 * results log and cues (a lock's cue comes from the results log once
 * its record is durable; only without a log does the pipe give it).
 * Non-scan telegrams go to a callback (the session's answer handler).
 * No I/O of its own besides the results and cue modules; nothing here
 * allocates.  The session sees the pipe only through these functions.
 */
#ifndef LMSCAL_PIPE_H
#define LMSCAL_PIPE_H

#include <stdint.h>
#include <time.h>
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

/* One scanner's chain; its fields are private to pipe.c (pipe_state.h). */
struct pipe;

/* The daemon's pipes, one per scanner slot k in 0 .. CFG_MAX_SCANNERS-1:
 * static storage (about 350 KiB each), so that nothing allocates. */
struct pipe *pipe_slot(int k);


void pipe_init(struct pipe *p, const char *name, const struct detect_params *dp,
               const struct track_params *tp, struct pipe_ctx *ctx,
               pipe_msg_fn on_msg, void *user);
/* Hands later answer telegrams to on_msg(user, ...) instead (the session
 * that drives this pipe; NULL: dropped). */
void pipe_on_answer(struct pipe *p, pipe_msg_fn on_msg, void *user);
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
/* The counters so far (they only grow, also across pipe_restart). */
const struct pipe_stats *pipe_stats(const struct pipe *p);
/* Bytes the deframer skipped outside frames (stray or garbage bytes). */
uint64_t pipe_stray_bytes(const struct pipe *p);
/* The scan period of the last scan's frequency field (0.04 s before one). */
double pipe_scan_period_s(const struct pipe *p);
/* The last decoded scan (valid once pipe_stats(p)->scans > 0). */
const struct lmd_scan *pipe_last_scan(const struct pipe *p);

/* Reads fd to its end through the pipe (replay).  0, or -1 on a read
 * error (errno set).  Calls pipe_restart at the end so open fixes are
 * final. */
int pipe_replay_fd(struct pipe *p, int fd);

#endif
