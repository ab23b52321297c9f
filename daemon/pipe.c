/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * pipe.c — bytes to fixes for one scanner (pipe.h).
 *
 * The same function runs for live sessions and for --replay, so a replay
 * of a recording exercises exactly what the van runs.  Counter rules
 * (docs/cola-b.md §5.3): telegram-counter step 1 ok, 0 duplicate (dropped),
 * >1 a gap of step-1 telegrams; all modulo 2^16.  Ticks wrap at 2^32 µs
 * and are extended with modulo differences.
 */
#include "pipe.h"
#include "pipe_state.h"
#include "cue.h"

#include <assert.h>
#include <errno.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define TAG "pipe"

/* A backward telegram-counter step this small is a stale retransmission
 * (treated like a duplicate); a larger one means the counters restarted. */
#define PIPE_STALE_STEP 16u

void pipe_init(struct pipe *p, const char *name, const struct detect_params *dp,
               const struct track_params *tp, struct pipe_ctx *ctx,
               pipe_msg_fn on_msg, void *user)
{
	/* Only control state is cleared here.  The deframer's buffer, the
	 * decoded scan and the detection scratch are written before they are
	 * read (cola_deframer_init, lmd_decode, detect_scan), and the tracker
	 * clears what it reads (track_init).  Zeroing them all would touch
	 * ~350 KiB of BSS pages per scanner at start, the bulk of the
	 * daemon's own share of its 4 MiB peak RSS target. */
	memset(p, 0, offsetof(struct pipe, def));
	memset(&p->det, 0, offsetof(struct pipe, trk) - offsetof(struct pipe, det));
	memset(p->ev, 0, sizeof *p - offsetof(struct pipe, ev));
	snprintf(p->name, sizeof p->name, "%s", name);
	p->dp = *dp;
	p->tp = *tp;
	p->ctx = ctx;
	p->on_msg = on_msg;
	p->user = user;
	cola_deframer_init(&p->def);
	detect_work_init(&p->work);
	track_init(&p->trk, &p->tp, 1);
	p->period_s = 0.04;
}

void pipe_on_answer(struct pipe *p, pipe_msg_fn on_msg, void *user)
{
	p->on_msg = on_msg;
	p->user = user;
}

void pipe_use_device_time(struct pipe *p, double mono0_s, const struct timespec *rt0)
{
	p->synth = 1;
	p->synth_mono0_s = mono0_s;
	p->synth_rt0 = *rt0;
	p->synth_have0 = 0;
}

static struct timespec ts_add(struct timespec t, double dt_s)
{
	long long ns = (long long)(dt_s * 1e9 + 0.5);
	t.tv_sec += (time_t)(ns / 1000000000LL);
	t.tv_nsec += (long)(ns % 1000000000LL);
	if (t.tv_nsec >= 1000000000L) {
		t.tv_nsec -= 1000000000L;
		t.tv_sec++;
	}
	return t;
}

static uint64_t global_id(struct pipe *p, uint32_t local, int create)
{
	for (int i = 0; i < p->n_idmap; i++)
		if (p->idmap[i].local == local)
			return p->idmap[i].global;
	uint64_t g = p->ctx->next_id++;
	/* one entry per locked track, and the tracker holds no more tracks
	 * than that: a full map would give a fix two ids */
	assert(!create || p->n_idmap < TRACK_MAX_TRACKS);
	if (create && p->n_idmap < TRACK_MAX_TRACKS) {
		p->idmap[p->n_idmap].local = local;
		p->idmap[p->n_idmap].global = g;
		p->n_idmap++;
	}
	return g;
}

static void drop_id(struct pipe *p, uint32_t local)
{
	for (int i = 0; i < p->n_idmap; i++)
		if (p->idmap[i].local == local) {
			p->idmap[i] = p->idmap[--p->n_idmap];
			return;
		}
}

static void handle_events(struct pipe *p, int n, const struct timespec *rt, double mono_s)
{
	for (int i = 0; i < n; i++) {
		const struct track_event *ev = &p->ev[i];
		uint64_t id = global_id(p, ev->fix.id, ev->kind != TRACK_FINAL);
		const struct track_fix *f = &ev->fix;
		if (ev->kind == TRACK_FINAL)
			drop_id(p, ev->fix.id);
		/* The journal line first: it says what was measured, whatever
		 * the disk does next (results.c says whether it was saved). */
		switch (ev->kind) {
		case TRACK_LOCKED:
			p->st.locks++;
			log_msg(LOG_NOTICE, TAG, "[%s] sphere %" PRIu64 " locked, %s%s%s: x %.4f y %.4f z %.4f m, %u scans",
			        p->name, id, track_quality_str(f->quality),
			        f->quality == TRACK_GOOD ? "" : " — ", track_quality_reason(f->quality),
			        f->x_m, f->y_m, f->z_m, (unsigned)f->scans);
			/* in view since the stream began: a sphere left in place, or a pole */
			if (f->standing)
				log_msg(LOG_NOTICE, TAG, "[%s] sphere %" PRIu64 " stood there since the stream began",
				        p->name, id);
			/* Without a log nothing can be saved: the cue is the only
			 * output (tests).  With one, it plays once the record is
			 * durable (results.h). */
			if (!p->ctx->results)
				cue_locked(f->quality, f->standing, mono_s);
			break;
		case TRACK_UPDATE:
			log_msg(LOG_DEBUG, TAG, "[%s] sphere %" PRIu64 " update, %u scans", p->name, id, (unsigned)f->scans);
			break;
		case TRACK_FINAL:
			p->st.fixes++;
			log_msg(LOG_INFO, TAG, "[%s] sphere %" PRIu64 " final (%s), %s: x %.4f y %.4f z %.4f m, %u scans",
			        p->name, id,
			        ev->end == TRACK_END_ABSENT ? "left" : ev->end == TRACK_END_MOVED ? "moved" : "stopped",
			        track_quality_str(f->quality), f->x_m, f->y_m, f->z_m, (unsigned)f->scans);
			cue_final(ev->end, mono_s);
			break;
		}
		if (p->ctx->results && results_sphere(p->ctx->results, rt, p->name, id, ev) < 0) {
			unsigned sup = 0;   /* results.c reports the cause; this says which fix */
			if (log_limit_ok(&p->lim_res, mono_s, 3, 60.0, &sup))
				log_msg(LOG_WARNING, TAG, "[%s] sphere %" PRIu64 " record queued for retry%s",
				        p->name, id, sup ? " (more suppressed)" : "");
		}
	}
}

static void log_bad(struct pipe *p, double now_s, const char *what, const char *why)
{
	unsigned sup = 0;
	if (log_limit_ok(&p->lim_bad, now_s, 5, 60.0, &sup))
		log_msg(LOG_WARNING, TAG, "[%s] %s: %s (%" PRIu64 " bad so far%s)", p->name, what, why,
		        p->st.bad_frames, sup ? ", some messages suppressed" : "");
}

static void event_gap(struct pipe *p, const struct timespec *rt, double now_s,
                      uint16_t from, uint16_t to, unsigned lost)
{
	p->st.gaps++;
	p->st.lost_scans += lost;
	unsigned sup = 0;
	if (log_limit_ok(&p->lim_gap, now_s, 5, 60.0, &sup))
		log_msg(LOG_WARNING, TAG, "[%s] telegram counter %u -> %u: %u scan(s) lost%s", p->name,
		        from, to, lost, sup ? " (earlier gap messages suppressed)" : "");
	if (p->ctx->results)
		results_gap(p->ctx->results, rt, p->name, lost, from, to);
}

static void handle_scan(struct pipe *p, const uint8_t *payload, size_t len,
                        double now_mono_s, const struct timespec *now_rt)
{
	const char *why = NULL;
	struct lmd_scan *s = &p->scan;
	if (lmd_decode(payload, len, s, &why) < 0) {
		p->st.bad_frames++;
		log_bad(p, now_mono_s, "undecodable LMDscandata", why ? why : "?");
		return;
	}
	uint16_t tc = s->telegram_counter, sc = s->scan_counter;
	uint32_t gen = s->gen_tick_us;
	struct pipe_scan_info *in = &p->last;
	int first = !p->have_last || p->resync;

	if (!first) {
		uint16_t step = (uint16_t)(tc - p->last_tc);
		if (step == 0 || (uint16_t)(p->last_tc - tc) <= PIPE_STALE_STEP) {
			p->st.duplicates++;   /* a repeat of what we have: drop it */
			return;
		}
		if (step >= 0x8000u) {
			p->st.counter_resets++;
			log_msg(LOG_WARNING, TAG, "[%s] telegram counter went back %u -> %u: counters restarted",
			        p->name, p->last_tc, tc);
			first = 1;
		} else if (step > 1) {
			struct timespec rt = *now_rt;
			event_gap(p, &rt, now_mono_s, p->last_tc, tc, (unsigned)step - 1u);
		}
	}

	/* 64-bit scan number and tick: continuous across reconnections so that
	 * first_scan/last_scan stay ordered within the daemon's life. */
	if (!p->have_last) {
		in->scan_no = sc;
		in->gen_tick_us = gen;
	} else {
		uint16_t ds = (uint16_t)(sc - p->last_sc);
		in->scan_no += ds ? ds : 1u;
		in->gen_tick_us += (uint32_t)(gen - p->last_gen_tick);
	}
	p->have_last = 1;
	p->resync = 0;
	p->last_tc = tc;
	p->last_sc = sc;
	p->last_gen_tick = gen;
	in->telegram_counter = tc;
	in->tx_minus_gen_us = s->tx_tick_us - gen;
	if (s->scan_freq_hz100 > 0)
		p->period_s = 100.0 / (double)s->scan_freq_hz100;

	if (p->synth) {
		if (!p->synth_have0) {
			p->synth_tick0_us = in->gen_tick_us;
			p->synth_have0 = 1;
		}
		double dt = (double)(in->gen_tick_us - p->synth_tick0_us) * 1e-6;
		in->mono_s = p->synth_mono0_s + dt;
		in->rt = ts_add(p->synth_rt0, dt);
	} else {
		in->mono_s = now_mono_s;
		in->rt = *now_rt;
	}

	if (s->device_status[0] || s->device_status[1]) {
		p->st.status_not_ok++;
		unsigned sup = 0;
		if (log_limit_ok(&p->lim_status, in->mono_s, 3, 60.0, &sup))
			log_msg(LOG_NOTICE, TAG, "[%s] device status %02x %02x in scan %u (kept)", p->name,
			        s->device_status[0], s->device_status[1], sc);
	}

	p->st.scans++;
	detect_scan(&p->dp, s, &p->work, &p->det);
	p->st.fits += (uint64_t)p->det.n_fits;
	int n = track_scan(&p->trk, in->mono_s, in->scan_no, &p->det, p->ev, TRACK_MAX_EVENTS);
	assert(n <= TRACK_MAX_EVENTS);   /* handle_events reads p->ev[0 .. n-1] */
	if (n > 0)
		handle_events(p, n, &in->rt, in->mono_s);
}

static void handle_frame(struct pipe *p, const uint8_t *payload, size_t len,
                         double now_mono_s, const struct timespec *now_rt)
{
	struct cola_msg m;
	if (cola_parse(payload, len, &m) < 0) {
		p->st.bad_frames++;
		log_bad(p, now_mono_s, "unparsable telegram", "unknown type or long name");
		return;
	}
	if ((m.kind == COLA_SSN || m.kind == COLA_SRA) && !strcmp(m.name, "LMDscandata")) {
		handle_scan(p, payload, len, now_mono_s, now_rt);
		return;
	}
	if (m.kind == COLA_SSN) {
		p->st.other_ssn++;
		unsigned sup = 0;
		if (log_limit_ok(&p->lim_ssn, now_mono_s, 1, 3600.0, &sup))
			log_msg(LOG_INFO, TAG, "[%s] skipping sSN %s events (counted)", p->name, m.name);
		return;
	}
	p->st.answers++;
	if (p->on_msg)
		p->on_msg(p->user, &m, now_mono_s);
}

static uint64_t deframer_rejects(const struct cola_deframer *d)
{
	return d->bad_checksum + d->bad_length + d->bad_payload;
}

void pipe_feed(struct pipe *p, const uint8_t *data, size_t n, double now_mono_s,
               const struct timespec *now_rt)
{
	uint64_t rej0 = deframer_rejects(&p->def);
	while (n > 0) {
		size_t took = cola_deframer_feed(&p->def, data, n);
		data += took;
		n -= took;
		const uint8_t *payload;
		size_t len;
		while (cola_deframer_next(&p->def, &payload, &len) == 1) {
			p->st.frames++;
			handle_frame(p, payload, len, now_mono_s, now_rt);
		}
		if (took == 0 && n > 0) {
			/* Cannot happen with a drained deframer; never spin. */
			log_msg(LOG_ERR, TAG, "[%s] deframer refuses input, %zu bytes dropped", p->name, n);
			cola_deframer_init(&p->def);
			break;
		}
	}
	uint64_t rej = deframer_rejects(&p->def) - rej0;
	if (rej) {
		p->st.bad_frames += rej;
		log_bad(p, now_mono_s, "frame candidates rejected", "checksum, length or payload");
	}
}

void pipe_restart(struct pipe *p, const struct timespec *now_rt, double now_mono_s)
{
	int n = track_finish(&p->trk, p->ev, TRACK_MAX_EVENTS);
	assert(n <= TRACK_MAX_EVENTS);
	if (n > 0)
		handle_events(p, n, now_rt, now_mono_s);
	p->n_idmap = 0;
	track_init(&p->trk, &p->tp, 1);
	cola_deframer_init(&p->def);
	p->resync = 1;
}

int pipe_tracks(const struct pipe *p, int *locked)
{
	return track_count(&p->trk, locked);
}

const struct pipe_stats *pipe_stats(const struct pipe *p)
{
	return &p->st;
}

uint64_t pipe_stray_bytes(const struct pipe *p)
{
	return p->def.skipped_bytes;
}

double pipe_scan_period_s(const struct pipe *p)
{
	return p->period_s;
}

const struct lmd_scan *pipe_last_scan(const struct pipe *p)
{
	return &p->scan;
}

struct pipe *pipe_slot(int k)
{
	static struct pipe slots[CFG_MAX_SCANNERS];
	if (k < 0 || k >= CFG_MAX_SCANNERS)
		return NULL;
	return &slots[k];
}

int pipe_replay_fd(struct pipe *p, int fd)
{
	/* Larger chunks only cost cache; 64 KiB is ~18 LMS511 scans. */
	static uint8_t buf[65536];
	struct timespec rt0;
	clock_gettime(CLOCK_REALTIME, &rt0);
	for (;;) {
		ssize_t r = read(fd, buf, sizeof buf);
		if (r < 0) {
			if (errno == EINTR)
				continue;
			return -1;
		}
		if (r == 0)
			break;
		struct timespec rt = p->synth ? p->last.rt : rt0;
		if (p->synth && !p->synth_have0)
			rt = p->synth_rt0;
		pipe_feed(p, buf, (size_t)r, p->synth ? p->last.mono_s : 0.0, &rt);
	}
	struct timespec end_rt = p->have_last ? p->last.rt : rt0;
	pipe_restart(p, &end_rt, p->last.mono_s);
	return 0;
}
