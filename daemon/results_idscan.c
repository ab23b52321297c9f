/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_idscan.c — the highest sphere id in the existing log, read once
 * at results_init so that a restarted daemon never reuses an id.  Lines
 * are read in chunks into a bounded buffer; overlong, torn and foreign
 * lines cost nothing and break nothing, and ids at or above
 * RESULTS_ID_MAX are ignored (counted).
 */
#include "results_int.h"
#include "log.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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

void results_scan_file(struct results *r, const char *path)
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

void results_scan_dir(struct results *r)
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
		results_scan_file(r, path);
	}
	closedir(d);
}
