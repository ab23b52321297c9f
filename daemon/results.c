/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results.c — the durable results log (docs/design.md "Results log",
 * docs/results-log.md).
 *
 * Records are formatted with snprintf into fixed buffers and go out with
 * one write(2) each on an O_APPEND file: a file per UTC day in a
 * directory, or one fixed file.  Sphere records are fdatasync'ed before
 * results_sphere returns; a torn last line left by a crash is fenced off
 * with a '\n' carried in the same write.  Records the disk refuses wait in
 * a bounded queue and are retried in order.  Before each write the path is
 * checked to still name the open file (a removed or replaced file is
 * reopened, a removed directory made again), and after a sphere record's
 * sync once more: only then is the record durable, and only then does a
 * locked record's tone play (a not-saved tone when it went to the queue).
 * Not a JSON library: the record layouts are fixed here, callers hand in
 * typed values, and nothing allocates after results_init (the opendir of
 * the max-id scan runs inside it).
 */
#include "results.h"
#include "cue.h"
#include "log.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define TAG "results"

/* Files are readable by the depot tools run as another user; the results
 * are measurements, not secrets.  umask still applies. */
#define RESULTS_FILE_MODE 0644
#define RESULTS_DIR_MODE  0755
/* A repeating problem (a full disk) prints at most one line per this
 * many seconds per kind, with the count of lines held back. */
#define RESULTS_LIMIT_S   10.0
/* A coordinate this large (m) cannot come from an 80 m scanner; like a
 * non-finite value it is a bug upstream, written as null.  It also
 * bounds the width of every number, hence the record length. */
#define RESULTS_ABS_MAX   1e9
/* How often the loop's results_retry tries the disk again while records
 * wait: often enough that a freed disk is used within a scan or two of
 * the operator's next move, rare enough that a dead disk costs nothing. */
#define RESULTS_RETRY_S 0.25
/* Read size of the max-id scan, and the longest line it considers: every
 * line this daemon writes is under RESULTS_RECORD_MAX. */
#define RESULTS_SCAN_CHUNK    16384
#define RESULTS_SCAN_LINE_MAX (4 * RESULTS_RECORD_MAX)

static double mono_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* 1 when a line of this kind may be printed now; *held receives how many
 * were held back since the last one. */
static int limit_ok(struct results_limit *l, unsigned *held)
{
	double now = mono_s();
	if (now < l->next_s) {
		l->suppressed++;
		return 0;
	}
	l->next_s = now + RESULTS_LIMIT_S;
	*held = l->suppressed;
	l->suppressed = 0;
	return 1;
}

/* ---- time ------------------------------------------------------------ */

/* Rounds to the nearest microsecond (half up), normalising tv_nsec, so
 * that 23:59:59.9999996 belongs to the next second and the next day. */
static void time_round_us(const struct timespec *ts, int64_t *sec, long *us)
{
	int64_t s = (int64_t)ts->tv_sec;
	long ns = ts->tv_nsec;
	s += ns / 1000000000L;
	ns %= 1000000000L;
	if (ns < 0) {
		ns += 1000000000L;
		s--;
	}
	long u = (ns + 500) / 1000;
	if (u >= 1000000) {
		u -= 1000000;
		s++;
	}
	*sec = s;
	*us = u;
}

/* UTC day number; POSIX time has exactly 86400 s a day (a leap second
 * repeats a second of CLOCK_REALTIME, it never shows as :60). */
static int64_t day_of_sec(int64_t sec)
{
	return sec >= 0 ? sec / 86400 : -((-sec + 86399) / 86400);
}

/* Broken-down UTC time of sec, 0, or -1 outside the years RFC 3339 can
 * write (0000–9999). */
static int utc_tm(int64_t sec, struct tm *tm)
{
	time_t t = (time_t)sec;
	if ((int64_t)t != sec || !gmtime_r(&t, tm))
		return -1;
	if (tm->tm_year < -1900 || tm->tm_year > 9999 - 1900)
		return -1;
	return 0;
}

void results_format_time(const struct timespec *ts, char *buf, size_t cap)
{
	int64_t sec;
	long us;
	struct tm tm;
	if (cap == 0)
		return;
	time_round_us(ts, &sec, &us);
	if (utc_tm(sec, &tm) != 0) {
		/* An empty time keeps the record valid JSON; the clock is broken. */
		buf[0] = '\0';
		return;
	}
	snprintf(buf, cap, "%04d-%02d-%02dT%02d:%02d:%02d.%06ldZ",
	         tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
	         tm.tm_hour, tm.tm_min, tm.tm_sec, us);
}

/* ---- JSON strings ------------------------------------------------------ */

int results_json_escape(char *dst, size_t cap, const char *src)
{
	static const char hex[] = "0123456789abcdef";
	const unsigned char *s = (const unsigned char *)src;
	size_t n = 0;
	if (cap == 0)
		return -1;
	while (*s) {
		char tmp[8];
		size_t k = 1, adv = 1;
		unsigned c = *s;
		if (c == '"' || c == '\\') {
			tmp[0] = '\\';
			tmp[1] = (char)c;
			k = 2;
		} else if (c < 0x20) {
			const char *e = NULL;
			switch (c) {
			case '\n': e = "\\n"; break;
			case '\r': e = "\\r"; break;
			case '\t': e = "\\t"; break;
			case '\b': e = "\\b"; break;
			case '\f': e = "\\f"; break;
			default: break;
			}
			if (e) {
				memcpy(tmp, e, 2);
				k = 2;
			} else {
				memcpy(tmp, "\\u00", 4);
				tmp[4] = hex[c >> 4];
				tmp[5] = hex[c & 15];
				k = 6;
			}
		} else if (c < 0x80) {
			tmp[0] = (char)c;
		} else {
			int len = (int)log_utf8_len(s);
			if (len > 0) {
				memcpy(tmp, s, (size_t)len);
				k = adv = (size_t)len;
			} else {
				/* Not UTF-8: the log stays valid, the byte shows as U+FFFD. */
				memcpy(tmp, "\\ufffd", 6);
				k = 6;
			}
		}
		if (n + k >= cap) {
			dst[n] = '\0';
			return -1;
		}
		memcpy(dst + n, tmp, k);
		n += k;
		s += adv;
	}
	dst[n] = '\0';
	return (int)n;
}

void results_json_escape_cut(char *dst, size_t cap, const char *src)
{
	if (cap < 4) {
		if (cap)
			dst[0] = '\0';
		return;
	}
	/* An overflowing escape leaves whole escapes and whole UTF-8
	 * sequences, so the cut lands on a character boundary. */
	if (results_json_escape(dst, cap - 3, src) < 0)
		strcat(dst, "...");
}

/* ---- record formatting ------------------------------------------------- */

struct out {
	char  *p;
	size_t cap;
	size_t n;
	int    overflow;
};

__attribute__((format(printf, 2, 3)))
static void out_add(struct out *o, const char *fmt, ...)
{
	va_list ap;
	if (o->overflow)
		return;
	va_start(ap, fmt);
	int m = vsnprintf(o->p + o->n, o->cap - o->n, fmt, ap);
	va_end(ap);
	if (m < 0 || (size_t)m >= o->cap - o->n) {
		o->overflow = 1;
		return;
	}
	o->n += (size_t)m;
}

static void out_num(struct results *r, struct out *o, const char *key, double v,
                    int decimals, const char *scanner, uint64_t id)
{
	unsigned held;
	if (isfinite(v) && fabs(v) < RESULTS_ABS_MAX) {
		out_add(o, ",\"%s\":%.*f", key, decimals, v);
		return;
	}
	r->n_nonfinite++;
	if (limit_ok(&r->lim_value, &held))
		log_msg(LOG_ERR, TAG, "sphere %" PRIu64 " of %s: %s = %g is not a "
		        "measurement (a bug upstream), written as null (%u more held back)",
		        id, scanner ? scanner : "-", key, v, held);
	out_add(o, ",\"%s\":null", key);
}

/* ,"key":"value" with value escaped; a string from outside that is too
 * long is cut (marked "...") rather than the record refused. */
static void out_str(struct out *o, const char *key, const char *value)
{
	char e[256];
	results_json_escape_cut(e, sizeof e, value ? value : "");
	out_add(o, ",\"%s\":\"%s\"", key, e);
}

/* Starts a record: {"event":"E","time":"T"[,"scanner":"S"] */
static void out_head(struct out *o, const struct timespec *now,
                     const char *event, const char *scanner)
{
	char t[40], e[128], s[256];
	results_format_time(now, t, sizeof t);
	if (results_json_escape(e, sizeof e, event) < 0)
		o->overflow = 1;
	out_add(o, "{\"event\":\"%s\",\"time\":\"%s\"", e, t);
	if (scanner) {
		if (results_json_escape(s, sizeof s, scanner) < 0)
			o->overflow = 1;
		out_add(o, ",\"scanner\":\"%s\"", s);
	}
}

/* ---- files ------------------------------------------------------------- */

static int copy_path(char *dst, const char *src)
{
	size_t n = strlen(src);
	if (n == 0 || n >= RESULTS_PATH_MAX) {
		errno = n ? ENAMETOOLONG : EINVAL;
		return -1;
	}
	memcpy(dst, src, n + 1);
	return 0;
}

/* Makes the record's new directory entry durable: fsync of the directory
 * that holds path. */
static void parent_of(const char *path, char *dir)
{
	const char *slash = strrchr(path, '/');
	if (!slash)
		strcpy(dir, ".");
	else if (slash == path)
		strcpy(dir, "/");
	else {
		size_t n = (size_t)(slash - path);
		memcpy(dir, path, n);
		dir[n] = '\0';
	}
}

static void sync_parent_dir(const char *path)
{
	char dir[RESULTS_PATH_MAX];
	parent_of(path, dir);
	int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0 || fsync(fd) != 0)
		log_msg(LOG_WARNING, TAG, "%s: fsync of the directory: %s "
		        "(a crash may lose the new file's name)", dir, strerror(errno));
	if (fd >= 0)
		close(fd);
}

static void close_fd(struct results *r, int sync)
{
	if (r->fd < 0)
		return;
	if (sync && r->fd_regular && fdatasync(r->fd) != 0) {
		r->n_sync_errors++;
		log_msg(LOG_ERR, TAG, "%s: fdatasync before close: %s", r->path, strerror(errno));
	}
	close(r->fd);
	r->fd = -1;
	r->fence = 0;
}

static int make_dir(const char *dir, int *made);

/* Opens path for appending; creates it (and syncs its directory) when
 * missing, and its directory too when that was removed; notes whether its
 * last byte is a torn line's. */
static int open_file(struct results *r, const char *path)
{
	int fd = -1, created = 0, made_dir = 0;
	/* Rounds: the file may vanish between the EEXIST and the open, and
	 * the directory may have to be made again first. */
	for (int round = 0; round < 3 && fd < 0; round++) {
		fd = open(path, O_RDWR | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, RESULTS_FILE_MODE);
		if (fd >= 0) {
			created = 1;
			break;
		}
		if (errno == ENOENT && !made_dir) {
			/* The directory went away under the running daemon (an
			 * operator's rm -r, a cleanup job): make it again rather
			 * than lose every later record. */
			char dir[RESULTS_PATH_MAX];
			int made = 0;
			parent_of(path, dir);
			made_dir = 1;
			if (make_dir(dir, &made) != 0)
				return -1;
			if (made) {
				r->n_dir_made++;
				log_msg(LOG_WARNING, TAG, "%s: the directory was gone: made it again", dir);
			}
			continue;
		}
		if (errno != EEXIST)
			return -1;
		/* Read access lets us look at the last byte; a write-only file
		 * still works, fenced blindly. */
		fd = open(path, O_RDWR | O_APPEND | O_CLOEXEC);
		if (fd < 0 && errno == EACCES)
			fd = open(path, O_WRONLY | O_APPEND | O_CLOEXEC);
		if (fd < 0 && errno != ENOENT)
			return -1;
	}
	if (fd < 0)
		return -1;
	struct stat st;
	if (fstat(fd, &st) != 0) {
		int e = errno;
		close(fd);
		errno = e;
		return -1;
	}
	r->fd = fd;
	r->fd_regular = S_ISREG(st.st_mode);
	r->fd_dev = st.st_dev;
	r->fd_ino = st.st_ino;
	r->fence = 0;
	if (r->fd_regular && st.st_size > 0) {
		char c;
		/* When the last byte cannot be read, fence anyway: an empty line
		 * at worst, which readers skip. */
		if (pread(fd, &c, 1, st.st_size - 1) != 1 || c != '\n')
			r->fence = 1;
	}
	if (path != r->path)
		strcpy(r->path, path);
	if (created)
		sync_parent_dir(path);
	return 0;
}

/* 1 when the path still names the open file.  A file removed (or
 * replaced by a rename) under the daemon would take every later record
 * into an inode no directory holds. */
static int path_is_fd(const struct results *r)
{
	struct stat st;
	if (!r->fd_regular)
		return 1;   /* a device or pipe given with -o: nothing to compare */
	if (stat(r->path, &st) != 0)
		return 0;
	return st.st_dev == r->fd_dev && st.st_ino == r->fd_ino;
}

static void note_gone(struct results *r)
{
	unsigned held;
	r->n_file_gone++;
	if (limit_ok(&r->lim_gone, &held))
		log_msg(LOG_WARNING, TAG, "%s: removed or replaced while open: writing "
		        "to a new file of that name (%u more such lines held back)", r->path, held);
}

static int day_path(const struct results *r, int64_t day, char *buf, size_t cap)
{
	struct tm tm;
	if (utc_tm(day * 86400, &tm) != 0) {
		errno = ERANGE;
		return -1;
	}
	int n = snprintf(buf, cap, "%s/lmscald-%04d-%02d-%02d.jsonl", r->dir,
	                 tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday);
	if (n < 0 || (size_t)n >= cap) {
		errno = ENAMETOOLONG;
		return -1;
	}
	return 0;
}

/* Makes fd the file for a record of this day. */
static int file_for(struct results *r, int64_t day)
{
	if (r->file[0]) {
		if (r->fd >= 0)
			return 0;
		return open_file(r, r->file);
	}
	if (r->fd >= 0 && r->fd_day == day)
		return 0;
	close_fd(r, 1);
	char path[RESULTS_PATH_MAX];
	if (day_path(r, day, path, sizeof path) != 0)
		return -1;
	if (open_file(r, path) != 0) {
		/* Name the file in the error even though it did not open. */
		strcpy(r->path, path);
		return -1;
	}
	r->fd_day = day;
	return 0;
}

/* ---- writing and the queue ------------------------------------------- */

static void note_failure(struct results *r, const char *what, int e)
{
	unsigned held;
	r->failing = 1;
	if (limit_ok(&r->lim_write, &held))
		log_msg(LOG_ERR, TAG, "%s: %s: %s; kept for retry (%d records were "
		        "already queued; %u more such lines held back)",
		        r->path[0] ? r->path : "(no file)", what, strerror(e), r->q_n, held);
}

/* Writes one record (with the fence when due) and syncs a sphere record.
 * 0, or -1 with errno; on -1 the caller keeps the record. */
static int emit(struct results *r, struct results_slot *rec)
{
	int ok = file_for(r, rec->day) == 0;
	if (ok && !path_is_fd(r)) {
		note_gone(r);
		close_fd(r, 0);
		ok = file_for(r, rec->day) == 0;
	}
	if (!ok) {
		int e = errno;
		r->n_write_errors++;
		note_failure(r, "open", e);
		errno = e;
		return -1;
	}
	char *p = rec->buf + 1;
	size_t n = rec->len, done = 0;
	int fenced = r->fence;
	if (fenced) {
		rec->buf[0] = '\n';
		p--;
		n++;
	}
	while (done < n) {
		ssize_t w = write(r->fd, p + done, n - done);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			int e = w < 0 ? errno : EIO;
			r->n_write_errors++;
			/* Part of it may be in the file now: fence what we left. */
			if (done > 0)
				r->fence = p[done - 1] != '\n';
			note_failure(r, "write", e);
			/* A full disk keeps the file; anything else (the disk went
			 * away, EBADF, EIO) reopens it on the next attempt. */
			if (e != ENOSPC && e != EDQUOT)
				close_fd(r, 0);
			errno = e;
			return -1;
		}
		if ((size_t)w < n - done)
			r->n_short_writes++;
		done += (size_t)w;
	}
	r->fence = 0;
	if (fenced)
		r->n_fenced++;
	if (rec->is_sphere && r->fd_regular && fdatasync(r->fd) != 0) {
		/* Not known to be on the disk: write it again later (a reader
		 * may then see the same record twice, which is harmless). */
		int e = errno;
		r->n_sync_errors++;
		note_failure(r, "fdatasync", e);
		close_fd(r, 0);
		errno = e;
		return -1;
	}
	if (rec->is_sphere && !path_is_fd(r)) {
		/* Synced, but into a file that was removed meanwhile: not in
		 * the log.  Written again into the new file. */
		note_gone(r);
		close_fd(r, 0);
		r->n_write_errors++;
		note_failure(r, "file removed during the write", ENOENT);
		errno = ENOENT;
		return -1;
	}
	r->n_written++;
	if (r->failing) {
		r->failing = 0;
		log_msg(LOG_NOTICE, TAG, "%s: writing again (%d records queued)",
		        r->path, r->q_n);
	}
	return 0;
}

/* The record is durable: a locked one now gets its tone.  late: it
 * waited in the queue (the operator heard "not saved" before). */
static void saved_lock(struct results *r, const struct results_slot *s, int late)
{
	if (s->lock_quality < 0)
		return;
	if (late) {
		r->n_late_saved++;
		log_msg(LOG_NOTICE, TAG, "[%s] sphere %" PRIu64 " locked: saved %.1f s late in %s",
		        s->scanner, s->sphere_id, mono_s() - s->made_s, r->path);
	} else
		log_msg(LOG_INFO, TAG, "[%s] sphere %" PRIu64 " locked: saved in %s",
		        s->scanner, s->sphere_id, r->path);
	cue_locked((enum track_quality)s->lock_quality, s->standing, mono_s());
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
	cue_not_saved(mono_s());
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
		if (limit_ok(&r->lim_evict, &held))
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
		if (limit_ok(&r->lim_evict, &held))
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

static void queue_flush(struct results *r)
{
	while (r->q_n > 0) {
		struct results_slot *s = &r->slot[r->order[0]];
		if (emit(r, s) != 0)
			return;
		saved_lock(r, s, 1);
		queue_remove(r, 0);
	}
}

/* Writes rec after what is queued, or queues it.  0 when written. */
static int submit(struct results *r, struct results_slot *rec)
{
	int e = EAGAIN;
	if (r->q_n > 0) {
		queue_flush(r);
		e = errno;   /* why the queue is still there, when it is */
	}
	if (r->q_n == 0) {
		if (emit(r, rec) == 0) {
			saved_lock(r, rec, 0);
			return 0;
		}
		e = errno;
	}
	unsaved_lock(r, queue_push(r, rec), e);
	errno = e;
	return -1;
}

/* Finishes a formatted record in r->scratch: '}' '\n', length, day. */
static int finish_record(struct results *r, struct out *o, const struct timespec *now,
                         const char *event)
{
	unsigned held;
	out_add(o, "}\n");
	if (o->overflow) {
		r->n_refused++;
		if (limit_ok(&r->lim_value, &held))
			log_msg(LOG_ERR, TAG, "%s record longer than %d bytes, not written "
			        "(a bug upstream; %u more held back)", event, RESULTS_RECORD_MAX, held);
		errno = EMSGSIZE;
		return -1;
	}
	int64_t sec;
	long us;
	time_round_us(now, &sec, &us);
	r->scratch.len = (uint32_t)o->n;
	r->scratch.day = day_of_sec(sec);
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
	struct out o = { r->scratch.buf + 1, RESULTS_RECORD_MAX, 0, 0 };
	out_head(&o, now_realtime, "sphere", scanner);
	out_add(&o, ",\"id\":%" PRIu64 ",\"state\":\"%s\"", id, state);
	out_num(r, &o, "x", f->x_m, 7, scanner, id);
	out_num(r, &o, "y", f->y_m, 7, scanner, id);
	out_num(r, &o, "z", f->z_m, 7, scanner, id);
	out_num(r, &o, "r", f->r_m, 7, scanner, id);
	out_num(r, &o, "s", f->s_m, 7, scanner, id);
	out_num(r, &o, "sigma_x", f->sigma_x_m, 7, scanner, id);
	out_num(r, &o, "sigma_y", f->sigma_y_m, 7, scanner, id);
	out_num(r, &o, "sigma_z", f->sigma_z_m, 7, scanner, id);
	out_add(&o, ",\"scans\":%" PRIu32, f->scans);
	out_num(r, &o, "points", f->points_mean, 1, scanner, id);
	out_num(r, &o, "rms", f->rms_m, 7, scanner, id);
	out_add(&o, ",\"first_scan\":%" PRIu64 ",\"last_scan\":%" PRIu64,
	        f->first_scan, f->last_scan);
	const char *q = track_quality_str(f->quality);
	if (!q)
		q = "poor";
	out_str(&o, "quality", q);
	if (f->quality != TRACK_GOOD) {
		const char *why = track_quality_reason(f->quality);
		out_str(&o, "reason", why && *why ? why : "unknown");
	}
	/* Optional fields of the detector (track.h): present only when they say something. */
	if (f->occluded)
		out_add(&o, ",\"occluded\":true");
	if (f->standing)
		out_add(&o, ",\"standing\":true");
	if (f->sigma_range_m > 0.0)
		out_num(r, &o, "sigma_range", f->sigma_range_m, 7, scanner, f->id);
	if (end)
		out_add(&o, ",\"end\":\"%s\"", end);
	if (finish_record(r, &o, now_realtime, "sphere") != 0)
		return -1;
	r->scratch.is_sphere = 1;
	r->scratch.announced = 0;
	/* a lock is heard once durable (cue_locked), with the standing cue
	 * after it when the sphere stood in view since the stream began */
	r->scratch.lock_quality = (int8_t)(ev->kind == TRACK_LOCKED ? (int)f->quality : -1);
	r->scratch.standing = (uint8_t)(ev->kind == TRACK_LOCKED && f->standing);
	r->scratch.sphere_id = id;
	r->scratch.made_s = mono_s();
	memset(r->scratch.scanner, 0, sizeof r->scratch.scanner);
	if (scanner)
		snprintf(r->scratch.scanner, sizeof r->scratch.scanner, "%s", scanner);
	return submit(r, &r->scratch);
}

/* Opens a non-sphere record in r->scratch. */
static int other_begin(struct results *r, struct out *o, const struct timespec **now,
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
	out_head(o, *now, event, scanner);
	return 0;
}

static int other_end(struct results *r, struct out *o, const struct timespec *now,
                     const char *event)
{
	if (finish_record(r, o, now, event) != 0)
		return -1;
	r->scratch.is_sphere = 0;
	r->scratch.announced = 0;
	r->scratch.lock_quality = -1;
	r->scratch.standing = 0;
	r->scratch.sphere_id = 0;
	r->scratch.made_s = mono_s();
	memset(r->scratch.scanner, 0, sizeof r->scratch.scanner);
	return submit(r, &r->scratch);
}

int results_event(struct results *r, const struct timespec *now_realtime,
                  const char *event, const char *scanner, const char *members)
{
	struct timespec t;
	struct out o;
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
		out_add(&o, ",");
		for (const unsigned char *m = (const unsigned char *)members; *m && !o.overflow;) {
			int len = *m < 0x80 ? 1 : (int)log_utf8_len(m);
			if (len > 0) {
				out_add(&o, "%.*s", len, (const char *)m);
				m += len;
			} else {
				out_add(&o, "\\ufffd");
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
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "start", NULL) != 0)
		return -1;
	out_str(&o, "version", version);
	out_str(&o, "mode", mode);
	out_str(&o, "config", config);
	out_add(&o, ",\"scanners\":%d", scanners);
	return other_end(r, &o, now_realtime, "start");
}

int results_stop(struct results *r, const struct timespec *now_realtime)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "stop", NULL) != 0)
		return -1;
	return other_end(r, &o, now_realtime, "stop");
}

int results_connected(struct results *r, const struct timespec *now_realtime,
                      const char *scanner, const char *host, unsigned port)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "connected", scanner) != 0)
		return -1;
	out_str(&o, "host", host);
	out_add(&o, ",\"port\":%u", port);
	return other_end(r, &o, now_realtime, "connected");
}

int results_disconnected(struct results *r, const struct timespec *now_realtime,
                         const char *scanner, const char *reason, const char *state)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "disconnected", scanner) != 0)
		return -1;
	out_str(&o, "reason", reason);
	if (state)
		out_str(&o, "state", state);
	return other_end(r, &o, now_realtime, "disconnected");
}

int results_error(struct results *r, const struct timespec *now_realtime,
                  const char *scanner, const char *reason, const char *host, unsigned port)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "error", scanner) != 0)
		return -1;
	out_str(&o, "reason", reason);
	if (host) {
		out_str(&o, "host", host);
		out_add(&o, ",\"port\":%u", port);
	}
	return other_end(r, &o, now_realtime, "error");
}

int results_gap(struct results *r, const struct timespec *now_realtime,
                const char *scanner, unsigned lost, unsigned telegram_from, unsigned telegram_to)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "gap", scanner) != 0)
		return -1;
	out_add(&o, ",\"lost\":%u,\"telegram_from\":%u,\"telegram_to\":%u",
	        lost, telegram_from, telegram_to);
	return other_end(r, &o, now_realtime, "gap");
}

int results_device(struct results *r, const struct timespec *now_realtime,
                   const char *scanner, const struct results_device *d)
{
	struct timespec t;
	struct out o;
	if (other_begin(r, &o, &now_realtime, &t, "device", scanner) != 0)
		return -1;
	out_str(&o, "firmware", d->firmware);
	out_str(&o, "serial", d->serial);
	out_add(&o, ",\"scan_serial\":%" PRIu32, d->scan_serial);
	out_num(r, &o, "frequency_hz", d->frequency_hz, 2, scanner, 0);
	out_add(&o, ",\"points\":%u", d->points);
	out_num(r, &o, "start_deg", d->start_deg, 4, scanner, 0);
	out_num(r, &o, "step_deg", d->step_deg, 4, scanner, 0);
	return other_end(r, &o, now_realtime, "device");
}

int results_retry(struct results *r)
{
	if (!r->initialised || r->q_n == 0)
		return 0;
	double now = mono_s();
	if (now < r->next_retry_s)
		return r->q_n;
	queue_flush(r);
	if (r->q_n > 0)
		r->next_retry_s = now + r->retry_interval_s;
	return r->q_n;
}

int results_queued(const struct results *r)
{
	return r->q_n;
}

/* ---- the max-id scan ---------------------------------------------------- */

/* A sphere record's "id":N; anything else on the line is not looked at,
 * so garbage and foreign lines cost nothing and break nothing. */
static void scan_line(struct results *r, const char *line, size_t n)
{
	static const char ev[] = "\"event\":\"sphere\"";
	static const char key[] = "\"id\":";
	if (!memmem(line, n, ev, sizeof ev - 1))
		return;
	const char *p = memmem(line, n, key, sizeof key - 1);
	if (!p)
		return;
	const char *e = line + n;
	p += sizeof key - 1;
	while (p < e && (*p == ' ' || *p == '\t'))
		p++;
	uint64_t v = 0;
	int digits = 0, big = 0;
	while (p < e && *p >= '0' && *p <= '9') {
		if (v > RESULTS_ID_MAX)
			big = 1;   /* stop growing: no overflow, the verdict is known */
		else
			v = v * 10 + (uint64_t)(*p - '0');
		p++;
		digits++;
	}
	if (digits == 0)
		return;
	if (big || v >= RESULTS_ID_MAX) {
		/* Garbage or another writer's: taking it would leave no ids, and
		 * ids this daemon hands out can never reach it. */
		r->scan_bad_ids++;
		return;
	}
	if (v > r->max_id)
		r->max_id = v;
}

static void scan_file(struct results *r, const char *path)
{
	char chunk[RESULTS_SCAN_CHUNK];
	char line[RESULTS_SCAN_LINE_MAX];
	size_t ll = 0;
	int over = 0;
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		if (errno != ENOENT)
			log_msg(LOG_WARNING, TAG, "%s: %s; its sphere ids are not known, "
			        "ids may repeat", path, strerror(errno));
		return;
	}
	struct stat st;
	if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		close(fd);
		return;
	}
	for (;;) {
		ssize_t got = read(fd, chunk, sizeof chunk);
		if (got < 0 && errno == EINTR)
			continue;
		if (got < 0) {
			log_msg(LOG_WARNING, TAG, "%s: read: %s; sphere ids after this point "
			        "are not known", path, strerror(errno));
			break;
		}
		if (got == 0)
			break;
		const char *p = chunk, *e = chunk + got;
		while (p < e) {
			const char *nl = memchr(p, '\n', (size_t)(e - p));
			size_t k = (size_t)((nl ? nl : e) - p);
			if (!over && ll + k <= sizeof line) {
				memcpy(line + ll, p, k);
				ll += k;
			} else
				over = 1;
			if (!nl)
				break;
			r->scan_lines++;
			if (over)
				r->scan_bad_lines++;
			else
				scan_line(r, line, ll);
			ll = 0;
			over = 0;
			p = nl + 1;
		}
	}
	/* A torn last line counts too: its id was handed out, and a higher
	 * maximum is the safe side. */
	if (ll > 0 && !over)
		scan_line(r, line, ll);
	close(fd);
}

static void scan_dir(struct results *r)
{
	DIR *d = opendir(r->dir);
	if (!d) {
		log_msg(LOG_WARNING, TAG, "%s: %s; earlier sphere ids are not known",
		        r->dir, strerror(errno));
		return;
	}
	struct dirent *de;
	while ((de = readdir(d)) != NULL) {
		size_t n = strlen(de->d_name);
		if (n <= 6 || strcmp(de->d_name + n - 6, ".jsonl") != 0)
			continue;
		char path[RESULTS_PATH_MAX];
		int m = snprintf(path, sizeof path, "%s/%s", r->dir, de->d_name);
		if (m < 0 || (size_t)m >= sizeof path)
			continue;
		scan_file(r, path);
	}
	closedir(d);
}

/* ---- lifetime ------------------------------------------------------------ */

/* mkdir -p: each missing component, its parent synced so that the new
 * name survives a power loss, then checks that it is a writable
 * directory.  *made: a component was created. */
static int make_dir(const char *dir, int *made)
{
	char buf[RESULTS_PATH_MAX];
	*made = 0;
	if (copy_path(buf, dir) != 0)
		return -1;
	for (char *p = buf + 1;; p++) {
		if (*p != '/' && *p != '\0')
			continue;
		char c = *p;
		*p = '\0';
		if (mkdir(buf, RESULTS_DIR_MODE) == 0) {
			*made = 1;
			sync_parent_dir(buf);
		} else if (errno != EEXIST)
			return -1;
		*p = c;
		if (!c)
			break;
	}
	struct stat st;
	if (stat(buf, &st) != 0)
		return -1;
	if (!S_ISDIR(st.st_mode)) {
		errno = ENOTDIR;
		return -1;
	}
	if (access(buf, W_OK | X_OK) != 0)
		return -1;
	return 0;
}

/* The nearest existing ancestor of path (path itself included) in buf. */
static int existing_ancestor(const char *path, char *buf, struct stat *st)
{
	if (copy_path(buf, path) != 0)
		return -1;
	for (;;) {
		if (stat(buf, st) == 0)
			return 0;
		if (errno != ENOENT)
			return -1;
		char *slash = strrchr(buf, '/');
		if (!slash)
			strcpy(buf, ".");
		else if (slash == buf)
			strcpy(buf, "/");
		else
			*slash = '\0';
	}
}

int results_check(const char *dir, const char *file, char *err, size_t errcap)
{
	char buf[RESULTS_PATH_MAX];
	struct stat st;
	const char *what = file && *file ? file : dir;
	if (!what || !*what) {
		snprintf(err, errcap, "no results directory or file configured");
		return -1;
	}
	if (file && *file) {
		if (stat(file, &st) == 0) {
			if (S_ISDIR(st.st_mode)) {
				snprintf(err, errcap, "%s: is a directory", file);
				return -1;
			}
			if (access(file, W_OK) != 0) {
				snprintf(err, errcap, "%s: not writable: %s", file, strerror(errno));
				return -1;
			}
			return 0;
		}
		if (errno != ENOENT) {
			snprintf(err, errcap, "%s: %s", file, strerror(errno));
			return -1;
		}
		char parent[RESULTS_PATH_MAX];
		parent_of(file, parent);
		dir = parent;
		if (existing_ancestor(dir, buf, &st) != 0) {
			snprintf(err, errcap, "%s: %s", dir, strerror(errno));
			return -1;
		}
	} else if (existing_ancestor(dir, buf, &st) != 0) {
		snprintf(err, errcap, "%s: %s", dir, strerror(errno));
		return -1;
	}
	if (!S_ISDIR(st.st_mode)) {
		snprintf(err, errcap, "%s: %s is not a directory", what, buf);
		return -1;
	}
	if (access(buf, W_OK | X_OK) != 0) {
		snprintf(err, errcap, "%s: %s%s is not writable: %s", what,
		         strcmp(buf, what) ? "cannot be made: " : "", buf, strerror(errno));
		return -1;
	}
	return 0;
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
		if (copy_path(r->file, file) != 0)
			return -1;
		scan_file(r, r->file);
		if (open_file(r, r->file) != 0)
			return -1;
	} else if (dir && *dir) {
		if (copy_path(r->dir, dir) != 0)
			return -1;
		/* "dir/" and "dir" are the same directory; file names are built
		 * as dir + "/" + name. */
		size_t n = strlen(r->dir);
		while (n > 1 && r->dir[n - 1] == '/')
			r->dir[--n] = '\0';
		int made;
		if (make_dir(r->dir, &made) != 0)
			return -1;
		scan_dir(r);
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
	queue_flush(r);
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
	close_fd(r, 1);
	r->initialised = 0;
}

void results_reopen(struct results *r)
{
	close_fd(r, 1);
	r->next_retry_s = 0;   /* an operator's SIGHUP: try the queue now */
}

uint64_t results_max_id(const struct results *r)
{
	return r->max_id;
}
