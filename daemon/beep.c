/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * beep.c — operator tones on an evdev EV_SND/SND_TONE device (the PC
 * speaker, /dev/input/by-path/platform-pcspkr-event-spkr).
 *
 * A pattern is a list of steps (a tone or a silence with a duration).
 * beep_tick switches tones on and off as the poll loop's clock passes the
 * step deadlines; nothing sleeps.  Each tone is one struct input_event
 * {EV_SND, SND_TONE, Hz} and is ended by the same event with value 0: the
 * pcspkr driver acts on EV_SND alone, so no EV_SYN follows, and each write
 * either switches the speaker or fails.  Not a mixer: one pattern at a
 * time, the rest queued.
 */
#include "beep.h"
#include "log.h"

#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#define TAG "beep"

/* Pitches.  The operator stands a few metres away beside a running van:
 * 2 kHz sits where the ear is most sensitive and above engine rumble, so
 * it carries the good news; 400 Hz is a low, unmistakably different
 * warning; 1 kHz between them for "locked, but move it". */
#define BEEP_HIGH_HZ 2000
#define BEEP_MID_HZ  1000
#define BEEP_LOW_HZ  400
#define BEEP_ALT_HZ  800   /* the upper tone of the disconnected alarm: an octave up */
/* "Standing since the start" follows the lock cue as a rising pair, a
 * shape no other cue has: the sphere (or a pole) was there before the
 * daemon saw the room empty. */
#define BEEP_RISE_LOW_HZ  700
#define BEEP_RISE_HIGH_HZ 1400
#define BEEP_RISE_MS      120

/* Durations.  150 ms is short enough to read as "ok, done" and long enough
 * to hear; the poor-lock triple of 100 ms tones with 100 ms gaps is
 * clearly three; 500 ms reads as a long complaint; the alarm alternates
 * 400 ms tones twice, like a siren, so it is never taken for a lock. */
#define BEEP_SHORT_MS   150
#define BEEP_TRIPLE_MS  100
#define BEEP_TRIPLE_GAP_MS 100
#define BEEP_LONG_MS    500
#define BEEP_ALT_MS     400
/* "Not saved" falls twice from the middle pitch to the low one: the only
 * falling figure, never heard as a lock (high or middle, short) nor as the
 * disconnected siren (rising).  It tells the operator to leave the sphere
 * where it is: the fix exists but is not on the disk yet. */
#define BEEP_FALL_MS     300
#define BEEP_FALL_GAP_MS 200
/* Silence between two patterns, so that two locks sound as two beeps. */
#define BEEP_PATTERN_GAP_MS 250

/* The built-in patterns: what beep_init starts with, and the defaults of
 * the configuration keys beep.patterns.*. */
static const struct {
	const char *name;
	int n;
	struct beep_step step[BEEP_MAX_STEPS];
} patterns[BEEP_N_PATTERNS] = {
	[BEEP_LOCKED_GOOD] = { "locked-good", 1, { { BEEP_HIGH_HZ, BEEP_SHORT_MS } } },
	[BEEP_LOCKED_POOR] = { "locked-poor", 5, {
		{ BEEP_MID_HZ, BEEP_TRIPLE_MS }, { 0, BEEP_TRIPLE_GAP_MS },
		{ BEEP_MID_HZ, BEEP_TRIPLE_MS }, { 0, BEEP_TRIPLE_GAP_MS },
		{ BEEP_MID_HZ, BEEP_TRIPLE_MS } } },
	[BEEP_LOST] = { "lost", 1, { { BEEP_LOW_HZ, BEEP_LONG_MS } } },
	[BEEP_DISCONNECTED] = { "disconnected", 4, {
		{ BEEP_LOW_HZ, BEEP_ALT_MS }, { BEEP_ALT_HZ, BEEP_ALT_MS },
		{ BEEP_LOW_HZ, BEEP_ALT_MS }, { BEEP_ALT_HZ, BEEP_ALT_MS } } },
	[BEEP_NOT_SAVED] = { "not-saved", 5, {
		{ BEEP_MID_HZ, BEEP_FALL_MS }, { BEEP_LOW_HZ, BEEP_FALL_MS }, { 0, BEEP_FALL_GAP_MS },
		{ BEEP_MID_HZ, BEEP_FALL_MS }, { BEEP_LOW_HZ, BEEP_FALL_MS } } },
	[BEEP_STANDING] = { "standing", 2, { { BEEP_RISE_LOW_HZ, BEEP_RISE_MS }, { BEEP_RISE_HIGH_HZ, BEEP_RISE_MS } } },
};

const char *beep_pattern_name(enum beep_pattern p)
{
	if ((int)p < 0 || p >= BEEP_N_PATTERNS)
		return "unknown";
	assert(patterns[p].name != NULL);   /* every pattern has its row */
	return patterns[p].name;
}

int beep_default_pattern(enum beep_pattern p, struct beep_step *steps)
{
	if ((int)p < 0 || p >= BEEP_N_PATTERNS)
		return 0;
	memcpy(steps, patterns[p].step, sizeof patterns[p].step);
	return patterns[p].n;
}

int beep_set_pattern(struct beep *b, enum beep_pattern p, const struct beep_step *steps, int n)
{
	if ((int)p < 0 || p >= BEEP_N_PATTERNS || n < 1 || n > BEEP_MAX_STEPS || !steps)
		return -1;
	for (int i = 0; i < n; i++) {
		const struct beep_step *s = &steps[i];
		if ((s->hz != 0 && (s->hz < BEEP_HZ_MIN || s->hz > BEEP_HZ_MAX)) ||
		    s->ms < BEEP_STEP_MS_MIN || s->ms > BEEP_STEP_MS_MAX)
			return -1;
	}
	struct beep_steps *d = &b->pattern[p];
	memset(d, 0, sizeof *d);
	memcpy(d->step, steps, (size_t)n * sizeof *steps);
	d->n = n;
	return 0;
}

static void set_err(char *err, size_t errcap, const char *fmt, const char *path, const char *why)
{
	if (err && errcap > 0)
		snprintf(err, errcap, fmt, path, why);
}

/* Writes one tone event; on failure reports once and disables the
 * beeper (the device was unplugged or never was a speaker). */
static void tone(struct beep *b, int hz)
{
	if (b->mode != BEEP_MODE_DEVICE) {
		b->tone_on = hz > 0;
		return;
	}
	struct input_event ev;
	memset(&ev, 0, sizeof ev);
	ev.type = EV_SND;
	ev.code = SND_TONE;
	ev.value = hz;
	ssize_t w;
	do
		w = write(b->fd, &ev, sizeof ev);
	while (w < 0 && errno == EINTR);
	if (w == (ssize_t)sizeof ev) {
		b->tone_on = hz > 0;
		return;
	}
	b->n_write_errors++;
	log_msg(LOG_ERR, TAG, "%s: write: %s; beeper disabled", b->path,
	        w < 0 ? strerror(errno) : "short write");
	close(b->fd);
	b->fd = -1;
	b->mode = BEEP_MODE_NONE;
	b->tone_on = 0;
	b->playing = -1;
	b->q_n = 0;
}

static void start_step(struct beep *b, double now_s)
{
	const struct beep_step *s = &b->pattern[b->playing].step[b->step];
	b->step_end_s = now_s + s->ms * 1e-3;
	if (s->hz > 0)
		tone(b, s->hz);
}

int beep_init(struct beep *b, const char *path, int allow_regular, char *err, size_t errcap)
{
	memset(b, 0, sizeof *b);
	b->fd = -1;
	b->playing = -1;
	b->mode = BEEP_MODE_NONE;
	for (int p = 0; p < BEEP_N_PATTERNS; p++)
		b->pattern[p].n = beep_default_pattern((enum beep_pattern)p, b->pattern[p].step);
	if (err && errcap > 0)
		err[0] = '\0';
	if (!path || !*path || strcmp(path, "none") == 0)
		return 0;
	snprintf(b->path, sizeof b->path, "%s", path);
	if (strcmp(path, "stderr") == 0) {
		b->mode = BEEP_MODE_STDERR;
		return 0;
	}
	int fd = open(path, O_WRONLY | O_CLOEXEC | O_NONBLOCK);
	if (fd < 0) {
		set_err(err, errcap, "%s: %s", path, strerror(errno));
		return -1;
	}
	struct stat st;
	if (fstat(fd, &st) != 0) {
		set_err(err, errcap, "%s: %s", path, strerror(errno));
		close(fd);
		return -1;
	}
	if (S_ISCHR(st.st_mode)) {
		/* A character device must be an evdev node that can play tones;
		 * anything else would take our events as garbage. */
		unsigned long bits[SND_MAX / (8 * sizeof(unsigned long)) + 1];
		memset(bits, 0, sizeof bits);
		if (ioctl(fd, EVIOCGBIT(EV_SND, sizeof bits), bits) < 0) {
			set_err(err, errcap, "%s: not an evdev input device (%s)", path, strerror(errno));
			close(fd);
			return -1;
		}
		const size_t w = 8 * sizeof(unsigned long);
		if (!(bits[SND_TONE / w] & (1UL << (SND_TONE % w)))) {
			set_err(err, errcap, "%s: %s", path, "the device cannot play tones (no SND_TONE)");
			close(fd);
			return -1;
		}
	} else if (!(allow_regular && S_ISREG(st.st_mode))) {
		set_err(err, errcap, "%s: %s", path, "not a character device");
		close(fd);
		return -1;
	}
	b->fd = fd;
	b->mode = BEEP_MODE_DEVICE;
	/* A daemon killed mid-tone leaves the speaker sounding: silence it. */
	tone(b, 0);
	if (b->mode != BEEP_MODE_DEVICE) {
		set_err(err, errcap, "%s: %s", path, "the first write failed");
		return -1;
	}
	return 0;
}

void beep_fini(struct beep *b)
{
	if (b->mode == BEEP_MODE_DEVICE && b->fd >= 0) {
		/* Unconditionally: whatever we believe, the speaker ends silent. */
		tone(b, 0);
		if (b->fd >= 0)
			close(b->fd);
	}
	b->fd = -1;
	b->mode = BEEP_MODE_NONE;
	b->playing = -1;
	b->q_n = 0;
	b->tone_on = 0;
}

void beep_silence(const struct beep *b)
{
	if (b->mode == BEEP_MODE_DEVICE && b->fd >= 0) {
		struct input_event ev;
		memset(&ev, 0, sizeof ev);
		ev.type = EV_SND;
		ev.code = SND_TONE;
		ssize_t w = write(b->fd, &ev, sizeof ev);
		(void)w;
	}
}

void beep_play(struct beep *b, enum beep_pattern p, double now_s)
{
	if (b->mode == BEEP_MODE_NONE)
		return;
	if ((int)p < 0 || p >= BEEP_N_PATTERNS) {
		log_msg(LOG_ERR, TAG, "unknown pattern %d ignored (a bug upstream)", (int)p);
		return;
	}
	if (b->q_n == BEEP_QUEUE_LEN) {
		b->q_head = (b->q_head + 1) % BEEP_QUEUE_LEN;
		b->q_n--;
		b->n_dropped++;
		log_msg(LOG_WARNING, TAG, "%d patterns waiting: dropped the oldest (%lu so far)",
		        BEEP_QUEUE_LEN, b->n_dropped);
	}
	b->queue[(b->q_head + b->q_n) % BEEP_QUEUE_LEN] = (int)p;
	b->q_n++;
	/* Start now when idle: the operator hears the lock when it happens. */
	beep_tick(b, now_s);
}

double beep_tick(struct beep *b, double now_s)
{
	for (;;) {
		if (b->mode == BEEP_MODE_NONE)
			return -1.0;
		if (b->playing >= 0) {
			if (now_s < b->step_end_s)
				return b->step_end_s;
			if (b->tone_on)
				tone(b, 0);
			if (b->mode == BEEP_MODE_NONE)
				return -1.0;
			/* Steps start when the tick comes, not when they were due: a
			 * late loop stretches a pattern, it never swallows a tone. */
			if (++b->step < b->pattern[b->playing].n) {
				start_step(b, now_s);
				continue;
			}
			b->playing = -1;
			b->next_start_s = now_s + BEEP_PATTERN_GAP_MS * 1e-3;
			continue;
		}
		if (b->q_n == 0)
			return -1.0;
		if (now_s < b->next_start_s)
			return b->next_start_s;
		b->playing = b->queue[b->q_head];
		b->q_head = (b->q_head + 1) % BEEP_QUEUE_LEN;
		b->q_n--;
		b->step = 0;
		b->n_played++;
		if (b->mode == BEEP_MODE_STDERR) {
			char line[64];
			int n = snprintf(line, sizeof line, "<6>beep: %s\n", patterns[b->playing].name);
			ssize_t w = write(STDERR_FILENO, line, (size_t)n);
			(void)w;
		}
		start_step(b, now_s);
	}
}
