/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * pipe_state.h — the fields of struct pipe (pipe.h), private to pipe.c.
 * Only pipe.c and the unit tests that look inside a pipe include it; the
 * daemon's pipes live in pipe.c (pipe_slot), everyone else holds a
 * pointer and calls pipe.h.
 */
#ifndef LMSCAL_PIPE_STATE_H
#define LMSCAL_PIPE_STATE_H

#include "pipe.h"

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

#endif
