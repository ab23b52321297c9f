/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cue.h — the operator's cues: which event of the daemon plays which
 * pattern of the beeper.  The one module that asks for tones (beep.h
 * plays them against deadlines); the daemon has one beeper, named here
 * by cue_set_beep, and until then every cue is silent.
 *
 * When a lock is heard is the results log's rule (results.h): once its
 * record is durable it calls cue_locked, and cue_not_saved when it is
 * not.  Without a log (tests) the pipe calls cue_locked at once.
 */
#ifndef LMSCAL_CUE_H
#define LMSCAL_CUE_H

#include "track.h"

struct beep;

/* The beeper that plays every cue, or NULL for none (replay, tests). */
void cue_set_beep(struct beep *b);
/* A fix locked: locked_good or locked_poor by its quality, followed by
 * the standing cue when it stood in view since the stream began. */
void cue_locked(enum track_quality q, int standing, double now_s);
/* A locked fix that is not on the disk yet. */
void cue_not_saved(double now_s);
/* A track ended: the lost cue when the sphere left or moved, none when
 * the stream stopped under it. */
void cue_final(enum track_end end, double now_s);
/* A scanner that had streamed in this connection went away. */
void cue_disconnected(double now_s);

#endif
