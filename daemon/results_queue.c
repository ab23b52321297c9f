/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_queue.c — records the disk refused: a bounded queue of fixed
 * slots, written again in order before any new record, evicting the least
 * valuable record when full (other events first, then sphere records a
 * later one of the same id supersedes).  It also decides when a lock is
 * heard: its cue once the record is durable, the not-saved cue when it
 * had to wait (cue.h plays them).
 */
#include "results_int.h"
#include "cue.h"
#include "log.h"

#include <assert.h>
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

_Static_assert(RESULTS_QUEUE_LEN <= UINT16_MAX + 1, "order[] and free_list[] hold slot numbers as uint16_t");

/* The record is durable: a locked one now gets its tone.  late: it
 * waited in the queue (the operator heard "not saved" before). */
static void saved_lock(struct results *r, const struct results_slot *s, int late)
{
	if (s->lock_quality < 0)
		return;
	if (late) {
		r->n_late_saved++;
		log_msg(LOG_NOTICE, TAG, "[%s] sphere %" PRIu64 " locked: saved %.1f s late in %s",
		        s->scanner, s->sphere_id, results_mono_s() - s->made_s, r->path);
	} else
		log_msg(LOG_INFO, TAG, "[%s] sphere %" PRIu64 " locked: saved in %s",
		        s->scanner, s->sphere_id, r->path);
	cue_locked((enum track_quality)s->lock_quality, s->standing, results_mono_s());
}

/* A locked record went to the queue: the operator must know at once that
 * the fix is not yet saved (and keep the sphere in place). */
static void unsaved_lock(struct results *r, struct results_slot *s, int e)
{
	if (s->lock_quality < 0 || s->announced)
		return;
	s->announced = 1;
	r->n_not_saved++;
	log_msg(LOG_CRIT, TAG, "[%s] sphere %" PRIu64 " locked but NOT SAVED (%s: %s): kept in "
	        "memory and retried; the locked tone plays once it is on the disk",
	        s->scanner, s->sphere_id, r->path[0] ? r->path : "(no file)", strerror(e));
	cue_not_saved(results_mono_s());
}

static void queue_remove(struct results *r, int k)
{
	uint16_t i = r->order[k];
	memmove(&r->order[k], &r->order[k + 1], (size_t)(r->q_n - k - 1) * sizeof r->order[0]);
	r->q_n--;
	r->free_list[r->n_free++] = i;
}

/* The queue is full: drops the oldest non-sphere record; failing that the
 * oldest sphere record that a later queued record of the same scanner and
 * id supersedes; failing that the oldest sphere record, printed whole in
 * the journal so that it survives there. */
static void queue_evict(struct results *r)
{
	unsigned held;
	int victim = -1;
	for (int k = 0; k < r->q_n && victim < 0; k++)
		if (!r->slot[r->order[k]].is_sphere)
			victim = k;
	if (victim >= 0) {
		r->n_evicted++;
		if (results_limit_ok(&r->lim_evict, &held))
			log_msg(LOG_WARNING, TAG, "retry queue full: dropped the oldest "
			        "non-sphere record (%" PRIu64 " so far)", r->n_evicted);
		queue_remove(r, victim);
		return;
	}
	for (int k = 0; k < r->q_n && victim < 0; k++) {
		const struct results_slot *s = &r->slot[r->order[k]];
		for (int j = k + 1; j < r->q_n; j++) {
			const struct results_slot *t = &r->slot[r->order[j]];
			if (t->sphere_id == s->sphere_id && strcmp(t->scanner, s->scanner) == 0) {
				victim = k;
				/* The later record carries the locked tone on. */
				if (s->lock_quality >= 0 && r->slot[r->order[j]].lock_quality < 0) {
					r->slot[r->order[j]].lock_quality = s->lock_quality;
					r->slot[r->order[j]].standing = s->standing;
				}
				break;
			}
		}
	}
	if (victim >= 0) {
		r->n_evicted_superseded++;
		if (results_limit_ok(&r->lim_evict, &held))
			log_msg(LOG_WARNING, TAG, "retry queue full: dropped a sphere record "
			        "superseded by a later one (%" PRIu64 " so far)",
			        r->n_evicted_superseded);
		queue_remove(r, victim);
		return;
	}
	const struct results_slot *s = &r->slot[r->order[0]];
	r->n_evicted_sphere++;
	log_msg(LOG_CRIT, TAG, "retry queue full, sphere record not in the log: %.*s",
	        (int)(s->len - 1), s->buf + 1);
	queue_remove(r, 0);
}

static struct results_slot *queue_push(struct results *r, const struct results_slot *rec)
{
	if (r->n_free == 0)
		queue_evict(r);
	/* every slot is either queued or free; eviction freed one */
	assert(r->n_free > 0 && r->q_n + r->n_free == RESULTS_QUEUE_LEN);
	uint16_t i = r->free_list[--r->n_free];
	struct results_slot *s = &r->slot[i];
	s->len = rec->len;
	s->day = rec->day;
	s->is_sphere = rec->is_sphere;
	s->announced = rec->announced;
	s->lock_quality = rec->lock_quality;
	s->standing = rec->standing;
	s->sphere_id = rec->sphere_id;
	s->made_s = rec->made_s;
	memcpy(s->scanner, rec->scanner, sizeof s->scanner);
	memcpy(s->buf + 1, rec->buf + 1, rec->len);
	r->order[r->q_n++] = i;
	r->n_queued++;
	return s;
}

void results_queue_flush(struct results *r)
{
	while (r->q_n > 0) {
		struct results_slot *s = &r->slot[r->order[0]];
		if (results_emit(r, s) != 0)
			return;
		saved_lock(r, s, 1);
		queue_remove(r, 0);
	}
}

/* Writes rec after what is queued, or queues it.  0 when written. */
int results_submit(struct results *r, struct results_slot *rec)
{
	int e = EAGAIN;
	if (r->q_n > 0) {
		results_queue_flush(r);
		e = errno;   /* why the queue is still there, when it is */
	}
	if (r->q_n == 0) {
		if (results_emit(r, rec) == 0) {
			saved_lock(r, rec, 0);
			return 0;
		}
		e = errno;
	}
	unsaved_lock(r, queue_push(r, rec), e);
	errno = e;
	return -1;
}

int results_retry(struct results *r)
{
	if (!r->initialised || r->q_n == 0)
		return 0;
	double now = results_mono_s();
	if (now < r->next_retry_s)
		return r->q_n;
	results_queue_flush(r);
	if (r->q_n > 0)
		r->next_retry_s = now + r->retry_interval_s;
	return r->q_n;
}

int results_queued(const struct results *r)
{
	return r->q_n;
}
