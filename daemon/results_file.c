/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_file.c — the files of the results log: a file per UTC day in a
 * directory, or one fixed file, opened O_APPEND; one write(2) per record
 * with the fence of a torn last line carried in it; fdatasync of sphere
 * records; before each write (and after a sphere record's sync) a check
 * that the path still names the open file, which is reopened, with its
 * directory made again, when it was removed or replaced.  Also lmscald
 * -n's check of the place.  What to do with a record that failed is the
 * queue's (results_queue.c).
 */
#include "results_int.h"
#include "log.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Files are readable by the depot tools run as another user; the results
 * are measurements, not secrets.  umask still applies. */
#define RESULTS_FILE_MODE 0644
#define RESULTS_DIR_MODE  0755

int results_copy_path(char *dst, const char *src)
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
void results_parent_of(const char *path, char *dir)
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
	results_parent_of(path, dir);
	int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0 || fsync(fd) != 0)
		log_msg(LOG_WARNING, TAG, "%s: fsync of the directory: %s "
		        "(a crash may lose the new file's name)", dir, strerror(errno));
	if (fd >= 0)
		close(fd);
}

void results_close_fd(struct results *r, int sync)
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

/* Opens path for appending; creates it (and syncs its directory) when
 * missing, and its directory too when that was removed; notes whether its
 * last byte is a torn line's. */
int results_open_file(struct results *r, const char *path)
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
			results_parent_of(path, dir);
			made_dir = 1;
			if (results_make_dir(dir, &made) != 0)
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
	if (results_limit_ok(&r->lim_gone, &held))
		log_msg(LOG_WARNING, TAG, "%s: removed or replaced while open: writing "
		        "to a new file of that name (%u more such lines held back)", r->path, held);
}

static int day_path(const struct results *r, int64_t day, char *buf, size_t cap)
{
	struct tm tm;
	if (results_utc_tm(day * 86400, &tm) != 0) {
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
		return results_open_file(r, r->file);
	}
	if (r->fd >= 0 && r->fd_day == day)
		return 0;
	results_close_fd(r, 1);
	char path[RESULTS_PATH_MAX];
	if (day_path(r, day, path, sizeof path) != 0)
		return -1;
	if (results_open_file(r, path) != 0) {
		/* Name the file in the error even though it did not open. */
		strcpy(r->path, path);
		return -1;
	}
	r->fd_day = day;
	return 0;
}

static void note_failure(struct results *r, const char *what, int e)
{
	unsigned held;
	r->failing = 1;
	if (results_limit_ok(&r->lim_write, &held))
		log_msg(LOG_ERR, TAG, "%s: %s: %s; kept for retry (%d records were "
		        "already queued; %u more such lines held back)",
		        r->path[0] ? r->path : "(no file)", what, strerror(e), r->q_n, held);
}

/* Writes one record (with the fence when due) and syncs a sphere record.
 * 0, or -1 with errno; on -1 the caller keeps the record. */
int results_emit(struct results *r, struct results_slot *rec)
{
	int ok = file_for(r, rec->day) == 0;
	if (ok && !path_is_fd(r)) {
		note_gone(r);
		results_close_fd(r, 0);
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
				results_close_fd(r, 0);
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
		results_close_fd(r, 0);
		errno = e;
		return -1;
	}
	if (rec->is_sphere && !path_is_fd(r)) {
		/* Synced, but into a file that was removed meanwhile: not in
		 * the log.  Written again into the new file. */
		note_gone(r);
		results_close_fd(r, 0);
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

/* mkdir -p: each missing component, its parent synced so that the new
 * name survives a power loss, then checks that it is a writable
 * directory.  *made: a component was created. */
int results_make_dir(const char *dir, int *made)
{
	char buf[RESULTS_PATH_MAX];
	*made = 0;
	if (results_copy_path(buf, dir) != 0)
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
	if (results_copy_path(buf, path) != 0)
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
		results_parent_of(file, parent);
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
