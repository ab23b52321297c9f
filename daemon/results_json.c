/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * results_json.c — the text of a record: RFC 3339 UTC times, JSON string
 * escaping (every string from outside goes through it), and a builder that
 * appends members into one fixed buffer and notes when they do not fit.
 * Not a JSON library: the record layouts are results.c's; nothing here
 * touches a file.
 */
#include "results_int.h"
#include "log.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* A coordinate this large (m) cannot come from an 80 m scanner; like a
 * non-finite value it is a bug upstream, written as null.  It also
 * bounds the width of every number, hence the record length. */
#define RESULTS_ABS_MAX   1e9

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
int results_utc_tm(int64_t sec, struct tm *tm)
{
	time_t t = (time_t)sec;
	if ((int64_t)t != sec || !gmtime_r(&t, tm))
		return -1;
	if (tm->tm_year < -1900 || tm->tm_year > 9999 - 1900)
		return -1;
	return 0;
}

int64_t results_day_of(const struct timespec *ts)
{
	int64_t sec;
	long us;
	time_round_us(ts, &sec, &us);
	return day_of_sec(sec);
}

void results_format_time(const struct timespec *ts, char *buf, size_t cap)
{
	int64_t sec;
	long us;
	struct tm tm;
	if (cap == 0)
		return;
	time_round_us(ts, &sec, &us);
	if (results_utc_tm(sec, &tm) != 0) {
		/* An empty time keeps the record valid JSON; the clock is broken. */
		buf[0] = '\0';
		return;
	}
	snprintf(buf, cap, "%04d-%02d-%02dT%02d:%02d:%02d.%06ldZ",
	         tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
	         tm.tm_hour, tm.tm_min, tm.tm_sec, us);
}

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

void results_out_add(struct results_out *o, const char *fmt, ...)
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

void results_out_num(struct results *r, struct results_out *o, const char *key, double v,
                    int decimals, const char *scanner, uint64_t id)
{
	unsigned held;
	if (isfinite(v) && fabs(v) < RESULTS_ABS_MAX) {
		results_out_add(o, ",\"%s\":%.*f", key, decimals, v);
		return;
	}
	r->n_nonfinite++;
	if (results_limit_ok(&r->lim_value, &held))
		log_msg(LOG_ERR, TAG, "sphere %" PRIu64 " of %s: %s = %g is not a "
		        "measurement (a bug upstream), written as null (%u more held back)",
		        id, scanner ? scanner : "-", key, v, held);
	results_out_add(o, ",\"%s\":null", key);
}

/* ,"key":"value" with value escaped; a string from outside that is too
 * long is cut (marked "...") rather than the record refused. */
void results_out_str(struct results_out *o, const char *key, const char *value)
{
	char e[256];
	results_json_escape_cut(e, sizeof e, value ? value : "");
	results_out_add(o, ",\"%s\":\"%s\"", key, e);
}

/* Starts a record: {"event":"E","time":"T"[,"scanner":"S"] */
void results_out_head(struct results_out *o, const struct timespec *now,
                     const char *event, const char *scanner)
{
	char t[40], e[128], s[256];
	results_format_time(now, t, sizeof t);
	if (results_json_escape(e, sizeof e, event) < 0)
		o->overflow = 1;
	results_out_add(o, "{\"event\":\"%s\",\"time\":\"%s\"", e, t);
	if (scanner) {
		if (results_json_escape(s, sizeof s, scanner) < 0)
			o->overflow = 1;
		results_out_add(o, ",\"scanner\":\"%s\"", s);
	}
}
