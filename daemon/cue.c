/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cue.c — events to tones (cue.h).  Holds only the beeper's address: the
 * patterns, their queue and their timing are the beeper's (beep.c).
 */
#include "cue.h"

#include <stddef.h>
#include "beep.h"

static struct beep *cue_beep;

void cue_set_beep(struct beep *b)
{
	cue_beep = b;
}

static void play(enum beep_pattern p, double now_s)
{
	if (cue_beep)
		beep_play(cue_beep, p, now_s);
}

void cue_locked(enum track_quality q, int standing, double now_s)
{
	play(q == TRACK_GOOD ? BEEP_LOCKED_GOOD : BEEP_LOCKED_POOR, now_s);
	if (standing)
		play(BEEP_STANDING, now_s);
}

void cue_not_saved(double now_s)
{
	play(BEEP_NOT_SAVED, now_s);
}

void cue_final(enum track_end end, double now_s)
{
	if (end == TRACK_END_ABSENT || end == TRACK_END_MOVED)
		play(BEEP_LOST, now_s);
}

void cue_disconnected(double now_s)
{
	play(BEEP_DISCONNECTED, now_s);
}
