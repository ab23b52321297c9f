/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * rec.c — append-only raw stream recording (rec.h).  Bytes go out with
 * write(2) on an O_APPEND descriptor as they came in; no framing is
 * added, so the file is a valid --replay input.
 */
#include "rec.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "log.h"

int rec_open(struct rec *r, const char *path)
{
	r->fd = -1;
	r->bytes = 0;
	snprintf(r->path, sizeof r->path, "%s", path ? path : "");
	if (!path || !path[0])
		return 0;
	r->fd = open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
	return r->fd < 0 ? -1 : 0;
}

void rec_write(struct rec *r, const uint8_t *p, size_t n)
{
	while (r->fd >= 0 && n > 0) {
		ssize_t w = write(r->fd, p, n);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			log_msg(LOG_ERR, "rec", "%s: write failed after %llu bytes: %s; recording stopped",
			        r->path, (unsigned long long)r->bytes, w < 0 ? strerror(errno) : "no progress");
			rec_close(r);
			return;
		}
		r->bytes += (uint64_t)w;
		p += w;
		n -= (size_t)w;
	}
}

void rec_close(struct rec *r)
{
	if (r->fd >= 0)
		close(r->fd);
	r->fd = -1;
}
