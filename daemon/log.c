/*
 * log.c — "<N>tag: text" diagnostic lines on stderr, and a rate limiter.
 * Not the results log; nothing here allocates.
 */
#include "log.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static int log_level = LOG_INFO;

void log_set_level(int max_prio) { log_level = max_prio; }
int  log_get_level(void) { return log_level; }

void log_msg(int prio, const char *tag, const char *fmt, ...)
{
	/* A diagnostic line longer than this is cut: enough for a config error
	 * with a path and a message, and bounded so nothing allocates. */
	char line[1024];
	int saved_errno = errno;
	if (prio > log_level)
		return;
	int n = snprintf(line, sizeof line, "<%d>%s: ", prio, tag);
	if (n < 0)
		n = 0;
	if ((size_t)n < sizeof line) {
		va_list ap;
		va_start(ap, fmt);
		int m = vsnprintf(line + n, sizeof line - (size_t)n, fmt, ap);
		va_end(ap);
		if (m > 0)
			n += m;
	}
	if ((size_t)n >= sizeof line - 1)
		n = (int)sizeof line - 2;
	line[n++] = '\n';
	/* One write so that lines of concurrent writers never interleave. */
	ssize_t w = write(STDERR_FILENO, line, (size_t)n);
	(void)w;
	errno = saved_errno;
}

int log_limit_ok(struct log_limit *l, double now_s, int burst, double window_s,
                 unsigned *suppressed_out)
{
	if (now_s - l->window_start_s >= window_s || now_s < l->window_start_s) {
		l->window_start_s = now_s;
		l->in_window = 0;
	}
	if (l->in_window >= burst) {
		l->suppressed++;
		return 0;
	}
	l->in_window++;
	if (suppressed_out)
		*suppressed_out = l->suppressed;
	l->suppressed = 0;
	return 1;
}
