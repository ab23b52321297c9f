/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * log.c — "<N>tag: text" diagnostic lines on stderr, and a rate limiter.
 * Not the results log; nothing here allocates.
 *
 * Messages carry strings from outside (a scanner's firmware and serial
 * strings, host names, file names): a newline in one would start a
 * journal line of its own, with a "<N>" priority of the peer's choosing.
 * So every control byte of the text is written as an escape, and a line
 * is always exactly one line.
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

size_t log_utf8_len(const unsigned char *s)
{
	unsigned c = s[0];
	size_t len;
	unsigned lo = 0x80, hi = 0xbf;
	if (c >= 0xc2 && c <= 0xdf)
		len = 2;
	else if (c >= 0xe0 && c <= 0xef) {
		len = 3;
		if (c == 0xe0)
			lo = 0xa0;
		else if (c == 0xed)
			hi = 0x9f;
	} else if (c >= 0xf0 && c <= 0xf4) {
		len = 4;
		if (c == 0xf0)
			lo = 0x90;
		else if (c == 0xf4)
			hi = 0x8f;
	} else
		return 0;
	if (s[1] < lo || s[1] > hi)
		return 0;
	for (size_t i = 2; i < len; i++)
		if (s[i] < 0x80 || s[i] > 0xbf)
			return 0;
	return len;
}

size_t log_sanitize(char *dst, size_t cap, const char *src)
{
	static const char hex[] = "0123456789abcdef";
	size_t n = 0;
	if (cap == 0)
		return 0;
	for (const unsigned char *s = (const unsigned char *)src; *s; s++) {
		char tmp[4];
		size_t k = 1;
		unsigned c = *s;
		size_t u = c >= 0x80 ? log_utf8_len(s) : 0;
		if (u > 1) {
			/* well-formed UTF-8 goes through whole: a journal shows it as text */
			if (n + u >= cap)
				break;
			memcpy(dst + n, s, u);
			n += u;
			s += u - 1;
			continue;
		}
		if (c == '\n' || c == '\r' || c == '\t') {
			tmp[0] = '\\';
			tmp[1] = c == '\n' ? 'n' : c == '\r' ? 'r' : 't';
			k = 2;
		} else if (c < 0x20 || c >= 0x7f) {
			/* controls, and bytes that are not UTF-8 (a journal would
			 * store the whole message as binary data) */
			tmp[0] = '\\';
			tmp[1] = 'x';
			tmp[2] = hex[c >> 4];
			tmp[3] = hex[c & 15];
			k = 4;
		} else
			tmp[0] = (char)c;
		if (n + k >= cap)
			break;
		memcpy(dst + n, tmp, k);
		n += k;
	}
	dst[n] = '\0';
	return n;
}

void log_msg(int prio, const char *tag, const char *fmt, ...)
{
	/* A diagnostic line longer than this is cut: enough for a config error
	 * with a path and a message, and bounded so nothing allocates. */
	char line[1024], text[1024];
	int saved_errno = errno;
	if (prio > log_level)
		return;
	va_list ap;
	va_start(ap, fmt);
	int m = vsnprintf(text, sizeof text, fmt, ap);
	va_end(ap);
	if (m < 0)
		text[0] = '\0';
	int n = snprintf(line, sizeof line, "<%d>", prio);
	if (n < 0)
		n = 0;
	/* The tag is ours, but sanitised all the same: one rule, no trust. */
	n += (int)log_sanitize(line + n, sizeof line - (size_t)n, tag);
	if ((size_t)n + 2 < sizeof line) {
		line[n++] = ':';
		line[n++] = ' ';
	}
	n += (int)log_sanitize(line + n, sizeof line - (size_t)n, text);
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
