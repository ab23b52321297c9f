/*
 * results.h — the durable results log (DESIGN.md "Results log").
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

/* A sphere record: event "sphere", state from ev->kind, side ±1 chosen
 * by the scanner's configuration.  Returns 0 when written and synced,
 * -1 when queued for retry. */
int results_sphere(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, const struct track_event *ev);
/* Any other record: event name plus pre-formatted JSON members without the
 * braces (e.g. "\"host\":\"10.0.0.1\",\"port\":2112"), or NULL.
 * scanner may be NULL.  Returns 0 / -1 as above. */
int results_event(struct results *r, const struct timespec *now_realtime,
                  const char *event, const char *scanner, const char *members);
/* Retries queued records; call from the loop.  Returns records still queued. */
int results_retry(struct results *r);
/* The highest sphere id found in the current log files at init, so that a
 * restarted daemon does not reuse ids. */
uint32_t results_max_id(const struct results *r);

/* RFC 3339 UTC with microseconds, e.g. 2026-12-14T20:07:55.123456Z. */
void results_format_time(const struct timespec *ts, char *buf, size_t cap);

/* Escapes src as the inside of a JSON string (quotes, backslash, control
 * bytes; bytes that are not UTF-8 become \ufffd), for members passed to
 * results_event.  Returns the length written, or -1 when it did not fit
 * (dst then holds a NUL-terminated prefix that never ends mid-escape). */
int results_json_escape(char *dst, size_t cap, const char *src);

#endif
