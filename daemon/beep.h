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
	BEEP_N_PATTERNS
};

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

#endif
