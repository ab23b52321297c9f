/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results.c — the durable results log (docs/design.md "Results log",
 * docs/results-log.md): the layout of every record, one function per
 * event, and the log's lifetime.
 *
 * Records are formatted into a fixed buffer (results_json.c) and handed
 * to the queue (results_queue.c), which writes them through the files
 * (results_file.c) after whatever waits; results_init reads the highest
 * id of the existing log (results_idscan.c).  Only once a sphere record
 * is synced and still in its file is it durable, and only then does a
 * locked record's cue play.  Callers hand in typed values; nothing
 * allocates after results_init (the opendir of the max-id scan runs
 * inside it).
 */
#include "results_int.h"
#include "config.h"
#include "log.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

/* A repeating problem (a full disk) prints at most one line per this
 * many seconds per kind, with the count of lines held back. */
#define RESULTS_LIMIT_S   10.0
/* How often the loop's results_retry tries the disk again while records
 * wait: often enough that a freed disk is used within a scan or two of
 * the operator's next move, rare enough that a dead disk costs nothing. */
#define RESULTS_RETRY_S 0.25

_Static_assert(RESULTS_SCANNER_MAX > CFG_NAME_MAX, "a queued record keeps its scanner's whole name");

double results_mono_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* 1 when a line of this kind may be printed now; *held receives how many
 * were held back since the last one. */
int results_limit_ok(struct results_limit *l, unsigned *held)
{
	double now = results_mono_s();
	if (now < l->next_s) {
		l->suppressed++;
		return 0;
	}
	l->next_s = now + RESULTS_LIMIT_S;
	*held = l->suppressed;
	l->suppressed = 0;
	return 1;
}

/* Finishes a formatted record in r->scratch: '}' '\n', length, day. */
static int finish_record(struct results *r, struct results_out *o, const struct timespec *now,
                         const char *event)
{
	unsigned held;
	results_out_add(o, "}\n");
	if (o->overflow) {
		r->n_refused++;
		if (results_limit_ok(&r->lim_value, &held))
			log_msg(LOG_ERR, TAG, "%s record longer than %d bytes, not written "
			        "(a bug upstream; %u more held back)", event, RESULTS_RECORD_MAX, held);
		errno = EMSGSIZE;
		return -1;
	}
	r->scratch.len = (uint32_t)o->n;
	r->scratch.day = results_day_of(now);
	return 0;
}

static int check_ready(const struct results *r)
{
	if (!r->initialised) {
		log_msg(LOG_ERR, TAG, "record after results_fini or before results_init");
		errno = EBADF;
		return -1;
	}
	return 0;
}

int results_sphere(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, uint64_t id, const struct track_event *ev)
{
	struct timespec t;
	const char *state, *end = NULL;
	if (check_ready(r) != 0)
		return -1;
	if (!ev) {
		errno = EINVAL;
		return -1;
	}
	if (!now_realtime) {
		clock_gettime(CLOCK_REALTIME, &t);
		now_realtime = &t;
	}
	switch (ev->kind) {
	case TRACK_LOCKED: state = "locked"; break;
	case TRACK_UPDATE: state = "update"; break;
	case TRACK_FINAL:  state = "final"; break;
	default:
		r->n_refused++;
		log_msg(LOG_ERR, TAG, "sphere %" PRIu64 ": unknown event kind %d, not written "
		        "(a bug upstream)", id, (int)ev->kind);
		errno = EINVAL;
		return -1;
	}
	if (ev->kind == TRACK_FINAL) {
		switch (ev->end) {
		case TRACK_END_ABSENT:   end = "absent"; break;
		case TRACK_END_SHUTDOWN: end = "shutdown"; break;
		case TRACK_END_MOVED:    end = "moved"; break;
		case TRACK_END_NONE:     break;
		default:
			log_msg(LOG_ERR, TAG, "sphere %" PRIu64 ": unknown end %d, \"end\" left out",
			        id, (int)ev->end);
			break;
		}
	}
	const struct track_fix *f = &ev->fix;
	struct results_out o = { r->scratch.buf + 1, RESULTS_RECORD_MAX, 0, 0 };
	results_out_head(&o, now_realtime, "sphere", scanner);
	results_out_add(&o, ",\"id\":%" PRIu64 ",\"state\":\"%s\"", id, state);
	results_out_num(r, &o, "x", f->x_m, 7, scanner, id);
	results_out_num(r, &o, "y", f->y_m, 7, scanner, id);
	results_out_num(r, &o, "z", f->z_m, 7, scanner, id);
	results_out_num(r, &o, "r", f->r_m, 7, scanner, id);
	results_out_num(r, &o, "s", f->s_m, 7, scanner, id);
	results_out_num(r, &o, "sigma_x", f->sigma_x_m, 7, scanner, id);
	results_out_num(r, &o, "sigma_y", f->sigma_y_m, 7, scanner, id);
	results_out_num(r, &o, "sigma_z", f->sigma_z_m, 7, scanner, id);
	results_out_add(&o, ",\"scans\":%" PRIu32, f->scans);
	results_out_num(r, &o, "points", f->points_mean, 1, scanner, id);
	results_out_num(r, &o, "rms", f->rms_m, 7, scanner, id);
	results_out_add(&o, ",\"first_scan\":%" PRIu64 ",\"last_scan\":%" PRIu64,
	        f->first_scan, f->last_scan);
	const char *q = track_quality_str(f->quality);
	if (!q)
		q = "poor";
	results_out_str(&o, "quality", q);
	if (f->quality != TRACK_GOOD) {
		const char *why = track_quality_reason(f->quality);
		results_out_str(&o, "reason", why && *why ? why : "unknown");
	}
	/* Optional fields of the detector (track.h): present only when they say something. */
	if (f->occluded)
		results_out_add(&o, ",\"occluded\":true");
	if (f->standing)
		results_out_add(&o, ",\"standing\":true");
	if (f->sigma_range_m > 0.0)
		results_out_num(r, &o, "sigma_range", f->sigma_range_m, 7, scanner, f->id);
	if (end)
		results_out_add(&o, ",\"end\":\"%s\"", end);
	if (finish_record(r, &o, now_realtime, "sphere") != 0)
		return -1;
	r->scratch.is_sphere = 1;
	r->scratch.announced = 0;
	/* a lock is heard once durable (cue_locked), with the standing cue
	 * after it when the sphere stood in view since the stream began */
	r->scratch.lock_quality = (int8_t)(ev->kind == TRACK_LOCKED ? (int)f->quality : -1);
	r->scratch.standing = (uint8_t)(ev->kind == TRACK_LOCKED && f->standing);
	r->scratch.sphere_id = id;
	r->scratch.made_s = results_mono_s();
	memset(r->scratch.scanner, 0, sizeof r->scratch.scanner);
	if (scanner)
		snprintf(r->scratch.scanner, sizeof r->scratch.scanner, "%s", scanner);
	return results_submit(r, &r->scratch);
}

/* Opens a non-sphere record in r->scratch. */
static int other_begin(struct results *r, struct results_out *o, const struct timespec **now,
                       struct timespec *tmp, const char *event, const char *scanner)
{
	if (check_ready(r) != 0)
		return -1;
	if (!*now) {
		clock_gettime(CLOCK_REALTIME, tmp);
		*now = tmp;
	}
	o->p = r->scratch.buf + 1;
	o->cap = RESULTS_RECORD_MAX;
	o->n = 0;
	o->overflow = 0;
	results_out_head(o, *now, event, scanner);
	return 0;
}

static int other_end(struct results *r, struct results_out *o, const struct timespec *now,
                     const char *event)
{
	if (finish_record(r, o, now, event) != 0)
		return -1;
	r->scratch.is_sphere = 0;
	r->scratch.announced = 0;
	r->scratch.lock_quality = -1;
	r->scratch.standing = 0;
	r->scratch.sphere_id = 0;
	r->scratch.made_s = results_mono_s();
	memset(r->scratch.scanner, 0, sizeof r->scratch.scanner);
	return results_submit(r, &r->scratch);
}

int results_event(struct results *r, const struct timespec *now_realtime,
                  const char *event, const char *scanner, const char *members)
{
	struct timespec t;
	struct results_out o;
	if (check_ready(r) != 0)
		return -1;
	if (members) {
		/* A raw control byte would be invalid JSON, a raw newline would
		 * split the record in two. */
		for (const unsigned char *m = (const unsigned char *)members; *m; m++)
			if (*m < 0x20) {
				r->n_refused++;
				log_msg(LOG_ERR, TAG, "%s record: members contain the control byte "
				        "0x%02x, not written (a bug upstream)", event, *m);
				errno = EINVAL;
				return -1;
			}
	}
	if (other_begin(r, &o, &now_realtime, &t, event, scanner) != 0)
		return -1;
	if (members && *members) {
		/* Bytes that are not UTF-8 (a device string escaped elsewhere
		 * for control bytes only) would make the line invalid JSON:
		 * they become U+FFFD, as in every string written here. */
		results_out_add(&o, ",");
		for (const unsigned char *m = (const unsigned char *)members; *m && !o.overflow;) {
			int len = *m < 0x80 ? 1 : (int)log_utf8_len(m);
			if (len > 0) {
				results_out_add(&o, "%.*s", len, (const char *)m);
				m += len;
			} else {
				results_out_add(&o, "\\ufffd");
				m++;
			}
		}
	}
	return other_end(r, &o, now_realtime, event);
}

int results_start(struct results *r, const struct timespec *now_realtime,
                  const char *version, const char *mode, const char *config, int scanners)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "start", NULL) != 0)
		return -1;
	results_out_str(&o, "version", version);
	results_out_str(&o, "mode", mode);
	results_out_str(&o, "config", config);
	results_out_add(&o, ",\"scanners\":%d", scanners);
	return other_end(r, &o, now_realtime, "start");
}

int results_stop(struct results *r, const struct timespec *now_realtime)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "stop", NULL) != 0)
		return -1;
	return other_end(r, &o, now_realtime, "stop");
}

int results_connected(struct results *r, const struct timespec *now_realtime,
                      const char *scanner, const char *host, unsigned port)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "connected", scanner) != 0)
		return -1;
	results_out_str(&o, "host", host);
	results_out_add(&o, ",\"port\":%u", port);
	return other_end(r, &o, now_realtime, "connected");
}

int results_disconnected(struct results *r, const struct timespec *now_realtime,
                         const char *scanner, const char *reason, const char *state)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "disconnected", scanner) != 0)
		return -1;
	results_out_str(&o, "reason", reason);
	if (state)
		results_out_str(&o, "state", state);
	return other_end(r, &o, now_realtime, "disconnected");
}

int results_error(struct results *r, const struct timespec *now_realtime,
                  const char *scanner, const char *reason, const char *host, unsigned port)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "error", scanner) != 0)
		return -1;
	results_out_str(&o, "reason", reason);
	if (host) {
		results_out_str(&o, "host", host);
		results_out_add(&o, ",\"port\":%u", port);
	}
	return other_end(r, &o, now_realtime, "error");
}

int results_gap(struct results *r, const struct timespec *now_realtime,
                const char *scanner, unsigned lost, unsigned telegram_from, unsigned telegram_to)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "gap", scanner) != 0)
		return -1;
	results_out_add(&o, ",\"lost\":%u,\"telegram_from\":%u,\"telegram_to\":%u",
	        lost, telegram_from, telegram_to);
	return other_end(r, &o, now_realtime, "gap");
}

int results_device(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, const struct results_device *d)
{
	struct timespec t;
	struct results_out o;
	if (other_begin(r, &o, &now_realtime, &t, "device", scanner) != 0)
		return -1;
	results_out_str(&o, "firmware", d->firmware);
	results_out_str(&o, "serial", d->serial);
	results_out_add(&o, ",\"scan_serial\":%" PRIu32, d->scan_serial);
	results_out_num(r, &o, "frequency_hz", d->frequency_hz, 2, scanner, 0);
	results_out_add(&o, ",\"points\":%u", d->points);
	results_out_num(r, &o, "start_deg", d->start_deg, 4, scanner, 0);
	results_out_num(r, &o, "step_deg", d->step_deg, 4, scanner, 0);
	return other_end(r, &o, now_realtime, "device");
}

int results_init(struct results *r, const char *dir, const char *file)
{
	/* Everything but the queue slots is cleared.  A slot is filled whole
	 * by queue_push before anything reads it, and leaving the ~260 KiB of
	 * slots alone keeps their pages untouched (zero BSS costs no memory
	 * until written): the daemon's peak RSS target is 4 MiB. */
	memset(r, 0, offsetof(struct results, slot));
	memset((char *)r + offsetof(struct results, slot) + sizeof r->slot, 0,
	       sizeof *r - offsetof(struct results, slot) - sizeof r->slot);
	r->fd = -1;
	r->fd_day = INT64_MIN;
	r->n_free = RESULTS_QUEUE_LEN;
	r->retry_interval_s = RESULTS_RETRY_S;
	for (int k = 0; k < RESULTS_QUEUE_LEN; k++)
		r->free_list[k] = (uint16_t)(RESULTS_QUEUE_LEN - 1 - k);
	if (file && *file) {
		/* -o wins over the configured directory. */
		if (results_copy_path(r->file, file) != 0)
			return -1;
		results_scan_file(r, r->file);
		if (results_open_file(r, r->file) != 0)
			return -1;
	} else if (dir && *dir) {
		if (results_copy_path(r->dir, dir) != 0)
			return -1;
		/* "dir/" and "dir" are the same directory; file names are built
		 * as dir + "/" + name. */
		size_t n = strlen(r->dir);
		while (n > 1 && r->dir[n - 1] == '/')
			r->dir[--n] = '\0';
		int made;
		if (results_make_dir(r->dir, &made) != 0)
			return -1;
		results_scan_dir(r);
	} else {
		errno = EINVAL;
		return -1;
	}
	r->initialised = 1;
	return 0;
}

void results_fini(struct results *r)
{
	if (!r->initialised)
		return;
	results_queue_flush(r);
	if (r->q_n > 0) {
		/* The last chance: every sphere record that could not be written
		 * goes to the journal whole. */
		int others = 0;
		for (int k = 0; k < r->q_n; k++) {
			const struct results_slot *s = &r->slot[r->order[k]];
			if (s->is_sphere)
				log_msg(LOG_CRIT, TAG, "not in the log: %.*s", (int)(s->len - 1), s->buf + 1);
			else
				others++;
		}
		log_msg(LOG_CRIT, TAG, "exit with %d records unwritten (%d of them not "
		        "sphere records, lost)", r->q_n, others);
	}
	results_close_fd(r, 1);
	r->initialised = 0;
}

void results_reopen(struct results *r)
{
	results_close_fd(r, 1);
	r->next_retry_s = 0;   /* an operator's SIGHUP: try the queue now */
}

uint64_t results_max_id(const struct results *r)
{
	return r->max_id;
}
