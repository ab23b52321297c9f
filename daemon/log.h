/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * log.h — diagnostics of lmscald on stderr.
 *
 * One line per message, "<N>tag: text", N the syslog priority, so that
 * journald files it at the right level.  Diagnostics only: results go to
 * the results log (results.h).  A rate limiter keeps a repeating problem
 * (a scanner that stays unreachable) from flooding the journal.
 */
#ifndef LMSCAL_LOG_H
#define LMSCAL_LOG_H

#include <stddef.h>
#include <syslog.h>

/* Messages below this priority (numerically greater) are dropped;
 * LOG_INFO by default, LOG_DEBUG with -v. */
void log_set_level(int max_prio);
int  log_get_level(void);

/* Copies src into dst with every control byte escaped (\n, \r, \t,
 * other controls as \xNN) and every byte that is not part of well-formed
 * UTF-8 as \xNN, cut to fit cap, NUL-terminated.  Returns the length
 * written. */
size_t log_sanitize(char *dst, size_t cap, const char *src);
/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlong
 * forms, no surrogates, at most U+10FFFF), 0 when it is not one.  The
 * journal's sanitiser and the results log's JSON escaper both use it. */
size_t log_utf8_len(const unsigned char *s);

/* Writes one diagnostic line with a single write(2).  Control bytes in the
 * text (strings from a scanner, say) are escaped: no message can make a
 * second journal line or choose its priority. */
void log_msg(int prio, const char *tag, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Token bucket per message source: at most burst lines per window_s. */
struct log_limit {
	double   window_start_s;
	int      in_window;
	unsigned suppressed;   /* lines dropped since the last printed one */
};

/* 1 when a line may be printed now (and then *suppressed_out receives how
 * many were dropped before it), 0 when it must be dropped (and counted). */
int log_limit_ok(struct log_limit *l, double now_s, int burst, double window_s,
                 unsigned *suppressed_out);

#endif
