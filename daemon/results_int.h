/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_int.h — what the modules of the results log share, and no one
 * else: the record builder (results_json.c), the files (results_file.c),
 * the retry queue (results_queue.c), the max-id scan (results_idscan.c)
 * and the records themselves with the log's lifetime (results.c).  The
 * callers' interface is results.h.
 */
#ifndef LMSCAL_RESULTS_INT_H
#define LMSCAL_RESULTS_INT_H

#include <stddef.h>
#include <stdint.h>
#include <time.h>
#include "results.h"

#define TAG "results"

/* Read size of the max-id scan, and the longest line it considers: every
 * line this daemon writes is under RESULTS_RECORD_MAX. */
#define RESULTS_SCAN_CHUNK    16384
#define RESULTS_SCAN_LINE_MAX (4 * RESULTS_RECORD_MAX)

/* ---- results.c ---- */
/* CLOCK_MONOTONIC in seconds. */
double results_mono_s(void);
/* 1 when a line of this kind may be printed now; *held receives how many
 * were held back since the last one. */
int results_limit_ok(struct results_limit *l, unsigned *held);

/* ---- results_json.c: a record in a fixed buffer ---- */
struct results_out {
	char  *p;
	size_t cap;
	size_t n;
	int    overflow;     /* it did not fit: the record is refused */
};
/* The UTC day number of ts rounded to the microsecond, as in its "time". */
int64_t results_day_of(const struct timespec *ts);
/* Broken-down UTC time of sec, 0, or -1 outside the years 0000–9999. */
int  results_utc_tm(int64_t sec, struct tm *tm);
/* Appends printf output (nothing more once it overflowed). */
void results_out_add(struct results_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* ,"key":v with decimals, or null (counted, reported) when v is no measurement. */
void results_out_num(struct results *r, struct results_out *o, const char *key, double v,
                     int decimals, const char *scanner, uint64_t id);
/* ,"key":"value", escaped and cut when too long. */
void results_out_str(struct results_out *o, const char *key, const char *value);
/* {"event":"E","time":"T"[,"scanner":"S"] */
void results_out_head(struct results_out *o, const struct timespec *now,
                      const char *event, const char *scanner);

/* ---- results_file.c: the files, one write(2) per record ---- */
/* Copies a path that fits RESULTS_PATH_MAX; -1 with errno otherwise. */
int  results_copy_path(char *dst, const char *src);
/* The directory part of path ("." or "/" at least) into dir. */
void results_parent_of(const char *path, char *dir);
/* Closes the open file, after an fdatasync when sync is set. */
void results_close_fd(struct results *r, int sync);
/* Opens path for appending (made, with its directory, when missing). */
int  results_open_file(struct results *r, const char *path);
/* mkdir -p with synced parents; *made: a component was created. */
int  results_make_dir(const char *dir, int *made);
/* Writes one record (fenced when due), syncs a sphere record and checks
 * that it is still in the file.  0, or -1 with errno: the caller keeps it. */
int  results_emit(struct results *r, struct results_slot *rec);

/* ---- results_queue.c: records the disk refused, retried in order ---- */
/* Writes rec after what is queued, or queues it.  0 when written. */
int  results_submit(struct results *r, struct results_slot *rec);
/* Writes queued records, oldest first, until one fails. */
void results_queue_flush(struct results *r);

/* ---- results_idscan.c: the highest sphere id of the existing log ---- */
void results_scan_file(struct results *r, const char *path);
void results_scan_dir(struct results *r);

#endif
