/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results.h — the durable results log (docs/design.md "Results log").
 *
 * JSON Lines, one record per write(2) on an O_APPEND|O_CLOEXEC file, a
 * file per UTC day in a directory (or one fixed file for -o).  Sphere
 * records are fdatasync'ed before the call returns; a torn last line left
 * by a crash is fenced off with a newline before the first new record.
 * Write errors are kept in a bounded queue and retried, never dropped
 * silently.  No allocation after results_init.
 */
#ifndef LMSCAL_RESULTS_H
#define LMSCAL_RESULTS_H

#include <stdint.h>
#include <time.h>
#include "track.h"

struct results;   /* defined in results_state.h */
#include "results_state.h"

/* dir: directory for per-day files (created if missing), or NULL;
 * file: fixed path (the -o option), or NULL.  One of them is set.
 * Returns 0, or -1 with errno (reported by the caller before READY). */
int  results_init(struct results *r, const char *dir, const char *file);
/* Flushes and syncs what is pending, closes the file. */
void results_fini(struct results *r);
/* Closes the file so that the next record reopens it (SIGHUP, rotation). */
void results_reopen(struct results *r);

/* Sphere ids are below 2^53 so that every JSON reader (doubles included)
 * reads them exactly; a larger id in a log cannot be this daemon's. */
#define RESULTS_ID_MAX (UINT64_C(1) << 53)

/* The durability cues (cue.h): a "locked" record's lock cue plays only
 * once the record is durable; one that is not gets the "not saved" cue
 * and a crit line at once, and its lock cue when a later retry writes it. */

/* A sphere record: event "sphere", the daemon-wide id, state from
 * ev->kind, every measured member from ev->fix (the one place that turns
 * a fix into a record).  Returns 0 when written, synced and still named
 * by its path (durable), -1 when queued for retry or refused. */
int results_sphere(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, uint64_t id, const struct track_event *ev);

/* The other records.  Strings from outside (host names, device strings,
 * reasons) are escaped here; callers pass them raw.  scanner may be NULL
 * where a record does not concern one.  Each returns 0 when written, -1
 * when queued or refused. */
int results_start(struct results *r, const struct timespec *now_realtime,
                  const char *version, const char *mode, const char *config, int scanners);
int results_stop(struct results *r, const struct timespec *now_realtime);
int results_connected(struct results *r, const struct timespec *now_realtime,
                      const char *scanner, const char *host, unsigned port);
int results_disconnected(struct results *r, const struct timespec *now_realtime,
                         const char *scanner, const char *reason, const char *state);
/* host may be NULL (then neither host nor port is written). */
int results_error(struct results *r, const struct timespec *now_realtime,
                  const char *scanner, const char *reason, const char *host, unsigned port);
int results_gap(struct results *r, const struct timespec *now_realtime,
                const char *scanner, unsigned lost, unsigned telegram_from, unsigned telegram_to);
struct results_device {
	const char *firmware, *serial;   /* strings from the device, raw */
	uint32_t scan_serial;
	double   frequency_hz;
	unsigned points;
	double   start_deg, step_deg;
};
int results_device(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, const struct results_device *d);

/* A record of any event name with pre-formatted JSON members without the
 * braces, or NULL.  The daemon's own records all have a function above,
 * which is where their members are escaped: this one is for records no
 * function covers yet (tests of the queue use it), never for strings
 * from outside.  Members with raw control bytes are refused.  Returns
 * 0 / -1 as above. */
int results_event(struct results *r, const struct timespec *now_realtime,
                  const char *event, const char *scanner, const char *members);
/* Retries queued records, at most every retry_interval_s; call from the
 * loop.  Returns records still queued. */
int results_retry(struct results *r);
/* Records waiting in the queue. */
int results_queued(const struct results *r);
/* The highest sphere id found in the current log files at init (ids
 * above RESULTS_ID_MAX ignored), so that a restarted daemon does not
 * reuse ids. */
uint64_t results_max_id(const struct results *r);

/* What results_init would refuse, without creating or opening anything
 * (lmscald -n): the directory, or the nearest existing ancestor it would
 * be created in, must be a writable, searchable directory; a fixed file
 * must be writable, or creatable in its directory.  0, or -1 with a
 * reason in err. */
int results_check(const char *dir, const char *file, char *err, size_t errcap);

/* RFC 3339 UTC with microseconds, e.g. 2026-12-14T20:07:55.123456Z. */
void results_format_time(const struct timespec *ts, char *buf, size_t cap);

/* Escapes src as the inside of a JSON string (quotes, backslash, control
 * bytes; bytes that are not UTF-8 become \ufffd), for members passed to
 * results_event.  Returns the length written, or -1 when it did not fit
 * (dst then holds a NUL-terminated prefix that never ends mid-escape). */
int results_json_escape(char *dst, size_t cap, const char *src);
/* The same into a fixed buffer that always ends whole: an overlong string
 * is cut at a character boundary and ends in "..." (never refused). */
void results_json_escape_cut(char *dst, size_t cap, const char *src);

#endif
