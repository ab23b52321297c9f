/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * beep.h — operator tones through an evdev EV_SND/SND_TONE device (the PC
 * speaker).  Driven by deadlines from the poll loop: nothing sleeps.
 * The tone is switched off after every tone and on every exit path.
 */
#ifndef LMSCAL_BEEP_H
#define LMSCAL_BEEP_H

#include <stdint.h>

enum beep_pattern {
	BEEP_LOCKED_GOOD = 0,  /* sphere locked, good geometry */
	BEEP_LOCKED_POOR,      /* locked but poorly placed: move it */
	BEEP_LOST,             /* a locked sphere left */
	BEEP_DISCONNECTED,     /* a scanner went away */
	BEEP_NOT_SAVED,        /* a locked fix could not be saved (yet) */
	BEEP_STANDING,         /* after a lock cue: the arc stood there since the stream began */
	BEEP_N_PATTERNS
};

/* One step of a pattern: a tone, or a silence when hz is 0. */
struct beep_step {
	int hz;      /* 0: silence, else BEEP_HZ_MIN..BEEP_HZ_MAX */
	int ms;      /* BEEP_STEP_MS_MIN..BEEP_STEP_MS_MAX */
};

/* Limits of a pattern (the configuration keys beep.patterns.* are checked
 * against them).  Eight steps hold every pattern worth telling apart by
 * ear; a step under 10 ms is a click, one over 5 s hides the next cue. */
#define BEEP_MAX_STEPS     8
#define BEEP_HZ_MIN        20
#define BEEP_HZ_MAX        20000
#define BEEP_STEP_MS_MIN   10
#define BEEP_STEP_MS_MAX   5000

struct beep;   /* defined in beep_state.h */
#include "beep_state.h"

/* path: evdev device, "none" (disabled) or "stderr" (each tone printed as
 * a line, for demos without a speaker).  Checks that a device path is a
 * character device (a regular file is accepted when allow_regular is set,
 * for tests).  0, or -1 with a reason in err. */
int  beep_init(struct beep *b, const char *path, int allow_regular, char *err, size_t errcap);
void beep_fini(struct beep *b);              /* tone off, close */
/* Tone off with one write(2) and nothing else: async-signal-safe, for a
 * fatal-signal handler, where beep_fini cannot run. */
void beep_silence(const struct beep *b);
/* Queues a pattern (played after what is queued). */
void beep_play(struct beep *b, enum beep_pattern p, double now_s);
/* Advances the pattern; returns the next deadline (CLOCK_MONOTONIC s) or
 * a negative value when idle. */
double beep_tick(struct beep *b, double now_s);
const char *beep_pattern_name(enum beep_pattern p);
/* The built-in steps of pattern p copied into steps[BEEP_MAX_STEPS];
 * returns their number (0 for an unknown pattern). */
int beep_default_pattern(enum beep_pattern p, struct beep_step *steps);
/* Replaces the steps of pattern p (a fixed-size copy: nothing is
 * allocated).  beep_init restores the built-in patterns, so a caller with
 * configured ones sets them after each init.  A pattern changed while it
 * plays goes on with the new steps after the current one.  0, or -1 (and
 * nothing changed) when p is unknown, n is outside 1..BEEP_MAX_STEPS or a
 * step is outside the limits above. */
int beep_set_pattern(struct beep *b, enum beep_pattern p, const struct beep_step *steps, int n);

#endif
