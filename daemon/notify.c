/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * notify.c — the service manager's notification protocol (notify.h),
 * spoken directly: one datagram of "KEY=value" lines to the AF_UNIX socket
 * named by $NOTIFY_SOCKET (a path, or "@name" for the abstract namespace),
 * and the watchdog from $WATCHDOG_USEC / $WATCHDOG_PID, as sd_notify(3)
 * and sd_watchdog_enabled(3) document them.
 *
 * Not libsystemd: linking it for these three calls loaded it and its
 * compression and crypto libraries into the daemon, about 1 MiB of its
 * 4 MiB peak RSS target.  Failures are ignored, as they were with
 * sd_notify: a service manager that does not listen must not stop the
 * daemon.
 */
#include "notify.h"

#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>

/* Sends the concatenation of the n pieces as one datagram; 0 without
 * $NOTIFY_SOCKET, 1 when sent, -1 otherwise. */
static int send_pieces(const struct iovec *iov, int n)
{
	const char *path = getenv("NOTIFY_SOCKET");
	if (!path || !path[0])
		return 0;
	struct sockaddr_un sa = { .sun_family = AF_UNIX };
	size_t len = strlen(path);
	if ((path[0] != '/' && path[0] != '@') || len >= sizeof sa.sun_path)
		return -1;
	memcpy(sa.sun_path, path, len);
	socklen_t sa_len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len);
	if (path[0] == '@')
		sa.sun_path[0] = '\0';   /* abstract: the name is exactly len bytes */
	else
		sa_len++;                /* a path: with its terminating NUL */
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	if (fd < 0)
		return -1;
	struct msghdr mh = {
		.msg_name = &sa, .msg_namelen = sa_len,
		.msg_iov = (struct iovec *)iov, .msg_iovlen = (size_t)n,
	};
	ssize_t r;
	do
		r = sendmsg(fd, &mh, MSG_NOSIGNAL);
	while (r < 0 && errno == EINTR);
	close(fd);
	return r < 0 ? -1 : 1;
}

static void send_text(const char *a, const char *b)
{
	struct iovec iov[2] = {
		{ .iov_base = (void *)a, .iov_len = strlen(a) },
		{ .iov_base = (void *)b, .iov_len = b ? strlen(b) : 0 },
	};
	(void)send_pieces(iov, b ? 2 : 1);
}

double notify_init(void)
{
	const char *us = getenv("WATCHDOG_USEC");
	if (!us || !us[0])
		return 0.0;
	char *end;
	errno = 0;
	unsigned long long usec = strtoull(us, &end, 10);
	if (errno || *end || us[0] == '-' || usec == 0)
		return 0.0;
	/* Set by the manager for the main process: a child that inherited
	 * the environment is not the one it watches. */
	const char *pid = getenv("WATCHDOG_PID");
	if (pid && pid[0]) {
		errno = 0;
		long long p = strtoll(pid, &end, 10);
		if (errno || *end || p != (long long)getpid())
			return 0.0;
	}
	/* Ping at half the timeout: one missed loop turn is not a restart. */
	return (double)usec * 1e-6 / 2.0;
}

void notify_ready(const char *status)
{
	send_text(status ? "READY=1\nSTATUS=" : "READY=1", status);
}

void notify_status(const char *status)
{
	send_text("STATUS=", status);
}

void notify_watchdog(void)
{
	send_text("WATCHDOG=1", NULL);
}

void notify_reloading(void)
{
	send_text("RELOADING=1", NULL);
}

void notify_stopping(void)
{
	send_text("STOPPING=1", NULL);
}
