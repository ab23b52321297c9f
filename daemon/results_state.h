/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_state.h — the state behind struct results (results.h).
 *
 * Public only so that callers can embed the struct without allocation;
 * every field is private to results.c (tests may peek, e.g. at fd).
 * The retry queue dominates the size: RESULTS_QUEUE_LEN slots of
 * RESULTS_RECORD_MAX bytes, about 270 KiB in all.
 */
#ifndef LMSCAL_RESULTS_STATE_H
#define LMSCAL_RESULTS_STATE_H

#include <stddef.h>
#include <stdint.h>
#include <limits.h>
#include <sys/types.h>

/* Longest record, newline included.  A sphere record with a 31-character
 * scanner name, every number at its widest and a poor-quality reason is
 * under 600 bytes; other events carry a few short members.  Longer
 * records are refused (counted, reported), never cut. */
#define RESULTS_RECORD_MAX 1024
/* Records kept while the disk refuses them.  Sphere records come a few a
 * minute and gap/connection events in bursts: 256 holds many minutes of a
 * full or vanished disk before anything has to be evicted. */
#define RESULTS_QUEUE_LEN  256
/* Scanner names are [a-z0-9_-]{1,31} (config.h); kept per queued sphere
 * record to tell which later record supersedes it. */
#define RESULTS_SCANNER_MAX 32
#define RESULTS_PATH_MAX   PATH_MAX

struct results_slot {
	uint32_t len;            /* record bytes, trailing '\n' included */
	int64_t  day;            /* UTC day number (days since 1970-01-01) */
	uint8_t  is_sphere;
	uint8_t  announced;      /* the "not saved" cue was given for it */
	int8_t   lock_quality;   /* a lock heard once durable (enum track_quality), -1: none */
	uint8_t  standing;       /* ... followed by the standing cue (cue.h) */
	uint64_t sphere_id;
	double   made_s;         /* CLOCK_MONOTONIC s when it was made */
	char     scanner[RESULTS_SCANNER_MAX];
	/* buf[0] is room for a fencing '\n' so that fence and record go out
	 * in one write(2); the record itself starts at buf[1]. */
	char     buf[1 + RESULTS_RECORD_MAX];
};

/* A small rate limiter for repeating diagnostics (one per kind). */
struct results_limit {
	double   next_s;         /* CLOCK_MONOTONIC s when the next line may go */
	unsigned suppressed;
};

struct results {
	char     dir[RESULTS_PATH_MAX];   /* per-day files here, or "" */
	char     file[RESULTS_PATH_MAX];  /* fixed file (-o), or "" */
	char     path[RESULTS_PATH_MAX];  /* the file open on fd */
	int      fd;                      /* -1: closed, reopened on demand */
	int      fd_regular;              /* fdatasync only regular files */
	int64_t  fd_day;                  /* day of the open per-day file */
	dev_t    fd_dev;                  /* what path named when fd was opened: */
	ino_t    fd_ino;                  /* a mismatch means removed or replaced */
	int      fence;                   /* the file does not end in '\n' */
	int      failing;                 /* the last attempt failed */
	int      initialised;

	uint64_t max_id;                  /* highest sphere id seen at init */
	double   retry_interval_s;        /* results_retry tries at most this often */
	double   next_retry_s;            /* CLOCK_MONOTONIC s */

	struct results_slot scratch;      /* the record being formatted */
	struct results_slot slot[RESULTS_QUEUE_LEN];
	uint16_t order[RESULTS_QUEUE_LEN];   /* queued slots, oldest first */
	uint16_t free_list[RESULTS_QUEUE_LEN];
	int      q_n;                     /* records queued */
	int      n_free;

	/* Counters, for the status line and the tests. */
	uint64_t n_written;               /* records written (first try or retry) */
	uint64_t n_queued;                /* records that went through the queue */
	uint64_t n_short_writes;          /* write(2) returned less than asked */
	uint64_t n_write_errors;
	uint64_t n_sync_errors;
	uint64_t n_evicted;               /* non-sphere records dropped, queue full */
	uint64_t n_evicted_superseded;    /* sphere records with a later one queued */
	uint64_t n_evicted_sphere;        /* sphere records dropped outright */
	uint64_t n_refused;               /* too long or malformed, never written */
	uint64_t n_nonfinite;             /* non-finite numbers written as null */
	uint64_t n_fenced;                /* torn lines fenced off */
	uint64_t scan_lines;              /* lines read by the max-id scan */
	uint64_t scan_bad_lines;          /* overlong lines skipped by it */
	uint64_t scan_bad_ids;            /* ids beyond RESULTS_ID_MAX ignored by it */
	uint64_t n_not_saved;             /* locked records not durable at once */
	uint64_t n_late_saved;            /* ... and written from the queue later */
	uint64_t n_file_gone;             /* the open file was removed or replaced */
	uint64_t n_dir_made;              /* the directory was (re)created */

	struct results_limit lim_write, lim_evict, lim_value, lim_gone;
};

#endif
