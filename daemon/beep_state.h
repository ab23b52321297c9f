/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * beep_state.h — the state behind struct beep (beep.h).
 *
 * Public only so that callers can embed the struct; the fields are private
 * to beep.c.  An all-zero struct is a disabled beeper, safe to beep_fini.
 * Included from beep.h after struct beep_step and BEEP_MAX_STEPS.
 */
#ifndef LMSCAL_BEEP_STATE_H
#define LMSCAL_BEEP_STATE_H

#include <stddef.h>   /* size_t in beep.h */

/* Patterns waiting to play.  Cues come a few a minute; eight is several
 * seconds of tones, and a cue older than that describes a past state, so
 * the oldest is dropped (and counted) when it is full. */
#define BEEP_QUEUE_LEN 8
/* Kept for messages only; longer device paths are cut in them. */
#define BEEP_PATH_MAX  256

enum beep_mode {
	BEEP_MODE_NONE = 0,      /* disabled: "none", or after a write error */
	BEEP_MODE_STDERR,        /* a "<6>beep: NAME" line per pattern */
	BEEP_MODE_DEVICE,        /* an evdev EV_SND device */
};

/* The steps of one pattern, a fixed-size copy (beep_set_pattern). */
struct beep_steps {
	int n;
	struct beep_step step[BEEP_MAX_STEPS];
};

struct beep {
	enum beep_mode mode;
	int      fd;                      /* the device, BEEP_MODE_DEVICE only */
	char     path[BEEP_PATH_MAX];
	int      queue[BEEP_QUEUE_LEN];   /* ring of enum beep_pattern */
	int      q_head, q_n;
	int      playing;                 /* pattern now playing, -1: none */
	int      step;                    /* its step now playing */
	int      tone_on;                 /* a tone is sounding */
	double   step_end_s;              /* CLOCK_MONOTONIC s the step ends */
	double   next_start_s;            /* no pattern starts before this */
	unsigned long n_played, n_dropped, n_write_errors;
	struct beep_steps pattern[BEEP_N_PATTERNS];
};

#endif
