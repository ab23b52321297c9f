/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_results.c — the results log (daemon/results*.c) against the
 * contract of docs/design.md "Results log" and docs/results-log.md: exact
 * bytes of records, RFC 3339 times, one write(2) per record, torn-line
 * fencing, short writes, day rotation, the retry queue under ENOSPC,
 * EBADF and failed syncs, eviction order, and the max-id scan over
 * garbage.  Every line written is checked by a small JSON syntax checker.
 *
 * Like chrony's tests, this includes the module that writes the files
 * (results_file.c), with write(2) and fdatasync(2) routed through hooks
 * that can cut a write short or fail a call; everything else is the real
 * system.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

ssize_t results_test_write(int fd, const void *buf, size_t n);
int results_test_fdatasync(int fd);
#define write results_test_write
#define fdatasync results_test_fdatasync
#include "results_file.c"
#undef write
#undef fdatasync
#include "beep.h"
#include "cue.h"

/* ---- hooks ------------------------------------------------------------- */

#define HOOK_LOG 512
static struct {
	int    n_calls;              /* write calls seen */
	size_t len[HOOK_LOG];        /* bytes asked of each */
	char   first[HOOK_LOG];      /* first byte of each */
	size_t short_next;           /* > 0: the next write writes only this much */
	int    fail_next;            /* != 0: the next write fails with it */
	int    fail_after_short;     /* != 0: the write after the short one fails */
	int    sync_fail;            /* != 0: the next fdatasync fails with it */
	int    n_syncs;
} hook;

ssize_t results_test_write(int fd, const void *buf, size_t n)
{
	if (hook.n_calls < HOOK_LOG) {
		hook.len[hook.n_calls] = n;
		hook.first[hook.n_calls] = n ? *(const char *)buf : 0;
	}
	hook.n_calls++;
	if (hook.fail_next) {
		errno = hook.fail_next;
		hook.fail_next = 0;
		return -1;
	}
	if (hook.short_next && n > hook.short_next) {
		size_t k = hook.short_next;
		hook.short_next = 0;
		hook.fail_next = hook.fail_after_short;
		hook.fail_after_short = 0;
		return write(fd, buf, k);
	}
	return write(fd, buf, n);
}

int results_test_fdatasync(int fd)
{
	hook.n_syncs++;
	if (hook.sync_fail) {
		errno = hook.sync_fail;
		hook.sync_fail = 0;
		return -1;
	}
	return fdatasync(fd);
}

/* ---- a JSON syntax checker (RFC 8259), independent of results.c --------- */

struct js {
	const unsigned char *p, *e;
	int depth;
};

static int js_value(struct js *s);

static void js_ws(struct js *s)
{
	while (s->p < s->e && (*s->p == ' ' || *s->p == '\t' || *s->p == '\n' || *s->p == '\r'))
		s->p++;
}

static int js_lit(struct js *s, const char *lit)
{
	size_t n = strlen(lit);
	if ((size_t)(s->e - s->p) < n || memcmp(s->p, lit, n) != 0)
		return -1;
	s->p += n;
	return 0;
}

static int js_string(struct js *s)
{
	if (s->p >= s->e || *s->p != '"')
		return -1;
	s->p++;
	while (s->p < s->e) {
		unsigned c = *s->p++;
		if (c == '"')
			return 0;
		if (c < 0x20)
			return -1;
		if (c == '\\') {
			if (s->p >= s->e)
				return -1;
			c = *s->p++;
			if (c == 'u') {
				for (int i = 0; i < 4; i++, s->p++)
					if (s->p >= s->e || !strchr("0123456789abcdefABCDEF", *s->p) || !*s->p)
						return -1;
			} else if (!strchr("\"\\/bfnrt", (int)c) || c == 0)
				return -1;
		}
	}
	return -1;
}

static int js_digits(struct js *s)
{
	const unsigned char *b = s->p;
	while (s->p < s->e && *s->p >= '0' && *s->p <= '9')
		s->p++;
	return s->p > b ? 0 : -1;
}

static int js_number(struct js *s)
{
	if (s->p < s->e && *s->p == '-')
		s->p++;
	if (s->p < s->e && *s->p == '0')
		s->p++;
	else if (js_digits(s) != 0)
		return -1;
	if (s->p < s->e && *s->p == '.') {
		s->p++;
		if (js_digits(s) != 0)
			return -1;
	}
	if (s->p < s->e && (*s->p == 'e' || *s->p == 'E')) {
		s->p++;
		if (s->p < s->e && (*s->p == '+' || *s->p == '-'))
			s->p++;
		if (js_digits(s) != 0)
			return -1;
	}
	return 0;
}

static int js_container(struct js *s, char close, int object)
{
	if (++s->depth > 32)
		return -1;
	s->p++;
	js_ws(s);
	if (s->p < s->e && *s->p == close) {
		s->p++;
		s->depth--;
		return 0;
	}
	for (;;) {
		js_ws(s);
		if (object) {
			if (js_string(s) != 0)
				return -1;
			js_ws(s);
			if (s->p >= s->e || *s->p++ != ':')
				return -1;
		}
		if (js_value(s) != 0)
			return -1;
		js_ws(s);
		if (s->p >= s->e)
			return -1;
		if (*s->p == ',') {
			s->p++;
			continue;
		}
		if (*s->p++ != close)
			return -1;
		s->depth--;
		return 0;
	}
}

static int js_value(struct js *s)
{
	js_ws(s);
	if (s->p >= s->e)
		return -1;
	switch (*s->p) {
	case '{': return js_container(s, '}', 1);
	case '[': return js_container(s, ']', 0);
	case '"': return js_string(s);
	case 't': return js_lit(s, "true");
	case 'f': return js_lit(s, "false");
	case 'n': return js_lit(s, "null");
	default:  return js_number(s);
	}
}

/* 1 when line[0..n) is one JSON object and nothing else. */
static int json_object_ok(const char *line, size_t n)
{
	struct js s = { (const unsigned char *)line, (const unsigned char *)line + n, 0 };
	js_ws(&s);
	if (s.p >= s.e || *s.p != '{')
		return 0;
	if (js_value(&s) != 0)
		return 0;
	js_ws(&s);
	return s.p == s.e;
}

static void test_json_checker(void **state)
{
	(void)state;
	static const char *good[] = {
		"{}", "{\"a\":1}", "{\"a\":-0.5e+3,\"b\":[true,false,null,\"x\\u00e9\\n\"]}",
		"{\"a\":{\"b\":{}}}",
	};
	static const char *bad[] = {
		"", "[]", "{", "{\"a\":nan}", "{\"a\":inf}", "{\"a\":01}", "{\"a\":1.}",
		"{\"a\":\"x\ny\"}", "{\"a\":1,}", "{\"a\" 1}", "{\"a\":\"\\x\"}", "{} {}",
		"{\"a\":-}", "{\"a\":\"\\u12\"}",
	};
	for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
		assert_true(json_object_ok(good[i], strlen(good[i])));
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		assert_false(json_object_ok(bad[i], strlen(bad[i])));
}

/* ---- helpers ------------------------------------------------------------- */

static struct results R;   /* ~270 KiB: not on the stack */
static char tmpdir[256];

static void make_tmpdir(void)
{
	const char *t = getenv("TMPDIR");
	snprintf(tmpdir, sizeof tmpdir, "%s/test_results.XXXXXX", t && *t ? t : "/tmp");
	assert_non_null(mkdtemp(tmpdir));
}

static void remove_tree(const char *dir)
{
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *de;
	while ((de = readdir(d)) != NULL) {
		if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, ".."))
			continue;
		char p[512];
		snprintf(p, sizeof p, "%s/%s", dir, de->d_name);
		struct stat st;
		if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
			remove_tree(p);
		else
			unlink(p);
	}
	closedir(d);
	rmdir(dir);
}

static int setup(void **state)
{
	(void)state;
	memset(&hook, 0, sizeof hook);
	make_tmpdir();
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	results_fini(&R);
	remove_tree(tmpdir);
	return 0;
}

static char *path_in(const char *name)
{
	static char p[4][512];
	static int k;
	k = (k + 1) % 4;
	snprintf(p[k], sizeof p[k], "%s/%s", tmpdir, name);
	return p[k];
}

/* The fixed file NAME in the test's directory, opened as the results log. */
static char *open_log(const char *name)
{
	char *f = path_in(name);
	assert_int_equal(results_init(&R, NULL, f), 0);
	return f;
}

/* Whole file into a static buffer; returns its length. */
static char filebuf[1 << 20];
static size_t slurp(const char *path)
{
	int fd = open(path, O_RDONLY);
	assert_true(fd >= 0);
	size_t n = 0;
	for (;;) {
		ssize_t got = read(fd, filebuf + n, sizeof filebuf - 1 - n);
		assert_true(got >= 0);
		if (got == 0)
			break;
		n += (size_t)got;
	}
	close(fd);
	filebuf[n] = '\0';
	return n;
}

static void put_file(const char *path, const char *data, size_t n)
{
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	assert_true(fd >= 0);
	assert_int_equal(write(fd, data, n), (ssize_t)n);
	close(fd);
}

/* Lines of the file that are complete and valid JSON objects; *torn
 * receives those that are not. */
static int json_lines(const char *path, int *bad)
{
	size_t n = slurp(path);
	int good = 0;
	*bad = 0;
	const char *p = filebuf, *e = filebuf + n;
	while (p < e) {
		const char *nl = memchr(p, '\n', (size_t)(e - p));
		size_t k = (size_t)((nl ? nl : e) - p);
		if (nl && json_object_ok(p, k))
			good++;
		else
			(*bad)++;
		p += k + (nl ? 1 : 0);
	}
	return good;
}

static int count_files(const char *dir)
{
	DIR *d = opendir(dir);
	int n = 0;
	struct dirent *de;
	assert_non_null(d);
	while ((de = readdir(d)) != NULL)
		if (de->d_name[0] != '.')
			n++;
	closedir(d);
	return n;
}

/* 2026-12-14T20:07:55.123456Z */
#define T0_SEC 1797278875
static struct timespec ts(int64_t sec, long nsec)
{
	struct timespec t;
	t.tv_sec = (time_t)sec;
	t.tv_nsec = nsec;
	return t;
}

static struct track_event paper_event(void)
{
	struct track_event ev;
	memset(&ev, 0, sizeof ev);
	ev.kind = TRACK_FINAL;
	ev.end = TRACK_END_ABSENT;
	ev.fix.id = 3;
	ev.fix.x_m = -1.65361236;     /* 0.1 µm digit rounds up */
	ev.fix.y_m = 0.0329;
	ev.fix.z_m = -0.7833;
	ev.fix.r_m = 0.0674;
	ev.fix.s_m = 0.0329;
	ev.fix.sigma_x_m = 0.0004;
	ev.fix.sigma_y_m = 0.0011;
	ev.fix.sigma_z_m = 0.0005;
	ev.fix.scans = 250;
	ev.fix.points_mean = 17.24;
	ev.fix.rms_m = 0.0068;
	ev.fix.first_scan = 54098;
	ev.fix.last_scan = 54347;
	ev.fix.quality = TRACK_GOOD;
	return ev;
}

static const char golden_final[] =
	"{\"event\":\"sphere\",\"time\":\"2026-12-14T20:07:55.123456Z\",\"scanner\":\"rear\","
	"\"id\":3,\"state\":\"final\",\"x\":-1.6536124,\"y\":0.0329000,\"z\":-0.7833000,"
	"\"r\":0.0674000,\"s\":0.0329000,\"sigma_x\":0.0004000,\"sigma_y\":0.0011000,"
	"\"sigma_z\":0.0005000,\"scans\":250,\"points\":17.2,\"rms\":0.0068000,"
	"\"first_scan\":54098,\"last_scan\":54347,\"quality\":\"good\",\"end\":\"absent\"}\n";

/* ---- time and strings ------------------------------------------------------ */

static void test_format_time(void **state)
{
	(void)state;
	static const struct {
		int64_t sec;
		long nsec;
		const char *want;
	} c[] = {
		{ T0_SEC, 123456000, "2026-12-14T20:07:55.123456Z" },
		{ T0_SEC, 123456499, "2026-12-14T20:07:55.123456Z" },   /* rounds down */
		{ T0_SEC, 123456500, "2026-12-14T20:07:55.123457Z" },   /* half up */
		{ T0_SEC, 999999499, "2026-12-14T20:07:55.999999Z" },
		{ T0_SEC, 999999500, "2026-12-14T20:07:56.000000Z" },   /* carries a second */
		{ 1798761599, 999999600, "2027-01-01T00:00:00.000000Z" }, /* and a year */
		{ 1709208000, 0, "2024-02-29T12:00:00.000000Z" },       /* leap day */
		{ 951782399, 999999999, "2000-02-29T00:00:00.000000Z" },  /* 2000 is leap */
		{ 4107542399, 999999999, "2100-03-01T00:00:00.000000Z" }, /* 2100 is not */
		{ 0, 0, "1970-01-01T00:00:00.000000Z" },
		{ -1, 0, "1969-12-31T23:59:59.000000Z" },
		{ T0_SEC, -1, "2026-12-14T20:07:55.000000Z" },          /* -1 ns normalised */
		{ T0_SEC, 1000000001, "2026-12-14T20:07:56.000000Z" },  /* > 1 s of ns */
	};
	for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
		char buf[40];
		struct timespec t = ts(c[i].sec, c[i].nsec);
		results_format_time(&t, buf, sizeof buf);
		assert_string_equal(buf, c[i].want);
	}
	/* The day of a record is the day of its rounded time. */
	struct timespec t = ts(1798761599, 999999600);
	assert_int_equal(results_day_of(&t), 20819);        /* 2027-01-01 */
	t = ts(-1, 0);
	assert_int_equal(results_day_of(&t), -1);
	t = ts(-86400, 0);
	assert_int_equal(results_day_of(&t), -1);
	t = ts(-86401, 0);
	assert_int_equal(results_day_of(&t), -2);
	/* A cut buffer stays a string. */
	char small[8];
	t = ts(T0_SEC, 0);
	results_format_time(&t, small, sizeof small);
	assert_string_equal(small, "2026-12");
}

static void test_json_escape(void **state)
{
	(void)state;
	static const struct {
		const char *in, *want;
	} c[] = {
		{ "rear", "rear" },
		{ "a\"b\\c", "a\\\"b\\\\c" },
		{ "l1\nl2\r\t\b\f", "l1\\nl2\\r\\t\\b\\f" },
		{ "\x01\x1f", "\\u0001\\u001f" },
		{ "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80", "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80" },
		{ "\xff", "\\ufffd" },                    /* never UTF-8 */
		{ "\xc0\x80", "\\ufffd\\ufffd" },         /* overlong NUL */
		{ "\xed\xa0\x80", "\\ufffd\\ufffd\\ufffd" }, /* a surrogate */
		{ "\xe2\x82", "\\ufffd\\ufffd" },         /* cut sequence */
		{ "\xf4\x90\x80\x80", "\\ufffd\\ufffd\\ufffd\\ufffd" }, /* > U+10FFFF */
		{ "", "" },
	};
	char buf[128];
	for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
		int n = results_json_escape(buf, sizeof buf, c[i].in);
		assert_string_equal(buf, c[i].want);
		assert_int_equal(n, (int)strlen(c[i].want));
		char line[200];
		snprintf(line, sizeof line, "{\"s\":\"%s\"}", buf);
		assert_true(json_object_ok(line, strlen(line)));
	}
	/* Too small: -1 and a prefix that never ends inside an escape. */
	assert_int_equal(results_json_escape(buf, 5, "ab\"cd"), -1);
	assert_string_equal(buf, "ab\\\"");
	assert_int_equal(results_json_escape(buf, 4, "ab\"cd"), -1);
	assert_string_equal(buf, "ab");
	assert_int_equal(results_json_escape(buf, 3, "abc"), -1);
	assert_string_equal(buf, "ab");
	assert_int_equal(results_json_escape(buf, 4, "abc"), 3);
	assert_int_equal(results_json_escape(buf, 0, "abc"), -1);
}

/* ---- records ----------------------------------------------------------------- */

static void test_sphere_golden(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_int_equal(results_max_id(&R), 0);
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);

	/* locked, poor: the reason follows quality; no "end" */
	ev.kind = TRACK_LOCKED;
	ev.end = TRACK_END_NONE;
	ev.fix.id = 4294967295u;
	ev.fix.quality = TRACK_POOR_SHORT_ARC;
	ev.fix.first_scan = UINT64_MAX;
	ev.fix.last_scan = UINT64_MAX;
	assert_int_equal(results_sphere(&R, &t, "left", ev.fix.id, &ev), 0);
	/* update, shutdown final */
	ev.kind = TRACK_UPDATE;
	ev.fix.quality = TRACK_GOOD;
	assert_int_equal(results_sphere(&R, &t, "left", ev.fix.id, &ev), 0);
	ev.kind = TRACK_FINAL;
	ev.end = TRACK_END_SHUTDOWN;
	assert_int_equal(results_sphere(&R, &t, "left", ev.fix.id, &ev), 0);
	results_fini(&R);

	char reason[256], want[4096];
	results_json_escape(reason, sizeof reason, track_quality_reason(TRACK_POOR_SHORT_ARC));
	const char *tail_left =
		",\"x\":-1.6536124,\"y\":0.0329000,\"z\":-0.7833000,"
		"\"r\":0.0674000,\"s\":0.0329000,\"sigma_x\":0.0004000,\"sigma_y\":0.0011000,"
		"\"sigma_z\":0.0005000,\"scans\":250,\"points\":17.2,\"rms\":0.0068000,"
		"\"first_scan\":18446744073709551615,\"last_scan\":18446744073709551615,";
	const char *head_left =
		"{\"event\":\"sphere\",\"time\":\"2026-12-14T20:07:55.123456Z\",\"scanner\":\"left\","
		"\"id\":4294967295,\"state\":";
	snprintf(want, sizeof want,
	         "%s"
	         "%s\"locked\"%s\"quality\":\"poor\",\"reason\":\"%s\"}\n"
	         "%s\"update\"%s\"quality\":\"good\"}\n"
	         "%s\"final\"%s\"quality\":\"good\",\"end\":\"shutdown\"}\n",
	         golden_final, head_left, tail_left, reason, head_left, tail_left,
	         head_left, tail_left);
	size_t n = slurp(path_in("lmscald-2026-12-14.jsonl"));
	assert_string_equal(filebuf, want);
	assert_int_equal(n, strlen(want));
	int bad;
	assert_int_equal(json_lines(path_in("lmscald-2026-12-14.jsonl"), &bad), 4);
	assert_int_equal(bad, 0);
	/* Every record is synced before results_sphere returns. */
	assert_true(hook.n_syncs >= 4);
	assert_true(strlen(want) / 4 < RESULTS_RECORD_MAX);
}

static void test_event_records(void **state)
{
	(void)state;
	char *f = open_log("fixed.jsonl");
	struct timespec t = ts(T0_SEC, 5000);
	char host[64], members[256];
	results_json_escape(host, sizeof host, "van \"7\"");
	snprintf(members, sizeof members, "\"host\":\"%s\",\"port\":2112", host);
	assert_int_equal(results_event(&R, &t, "connected", "rear", members), 0);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	assert_int_equal(results_event(&R, &t, "start", NULL, ""), 0);
	/* Refused, nothing written: a raw newline, and an overlong record. */
	errno = 0;
	assert_int_equal(results_event(&R, &t, "error", NULL, "\"m\":\"a\nb\""), -1);
	assert_int_equal(errno, EINVAL);
	static char big[RESULTS_RECORD_MAX + 16];
	memset(big, 'x', sizeof big - 1);
	memcpy(big, "\"m\":\"", 5);
	big[sizeof big - 2] = '"';
	assert_int_equal(results_event(&R, &t, "error", NULL, big), -1);
	assert_int_equal(errno, EMSGSIZE);
	assert_int_equal(R.n_refused, 2);
	assert_int_equal(R.q_n, 0);
	/* The longest record that fits is written whole. */
	const char *head = "{\"event\":\"error\",\"time\":\"2026-12-14T20:07:55.000005Z\",";
	size_t room = RESULTS_RECORD_MAX - 1 - strlen(head) - 2;   /* '}' '\n' NUL */
	memset(big, 'y', room);
	memcpy(big, "\"m\":\"", 5);
	big[room - 1] = '"';
	big[room] = '\0';
	assert_int_equal(results_event(&R, &t, "error", NULL, big), 0);
	results_fini(&R);

	size_t n = slurp(f);
	const char *want =
		"{\"event\":\"connected\",\"time\":\"2026-12-14T20:07:55.000005Z\",\"scanner\":\"rear\","
		"\"host\":\"van \\\"7\\\"\",\"port\":2112}\n"
		"{\"event\":\"start\",\"time\":\"2026-12-14T20:07:55.000005Z\"}\n"
		"{\"event\":\"start\",\"time\":\"2026-12-14T20:07:55.000005Z\"}\n";
	assert_true(n > strlen(want));
	assert_memory_equal(filebuf, want, strlen(want));
	assert_int_equal(n - strlen(want), RESULTS_RECORD_MAX - 1);
	int bad;
	assert_int_equal(json_lines(f, &bad), 4);
	assert_int_equal(bad, 0);
}

static void test_nonfinite_written_as_null(void **state)
{
	(void)state;
	char *f = open_log("nan.jsonl");
	struct track_event ev = paper_event();
	ev.fix.x_m = NAN;
	ev.fix.sigma_y_m = INFINITY;
	ev.fix.points_mean = -INFINITY;
	ev.fix.z_m = 3e300;   /* finite, but no scanner measures that */
	struct timespec t = ts(T0_SEC, 123456000);
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	assert_int_equal(R.n_nonfinite, 4);
	results_fini(&R);
	slurp(f);
	assert_non_null(strstr(filebuf, "\"x\":null,\"y\":0.0329000,\"z\":null,"));
	assert_non_null(strstr(filebuf, "\"sigma_y\":null,"));
	assert_non_null(strstr(filebuf, "\"points\":null,"));
	int bad;
	assert_int_equal(json_lines(f, &bad), 1);
	assert_int_equal(bad, 0);
}

static void test_unknown_kind_refused(void **state)
{
	(void)state;
	char *f = open_log("kind.jsonl");
	struct track_event ev = paper_event();
	ev.kind = (enum track_event_kind)7;
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(errno, EINVAL);
	/* An unknown end keeps the fix, without "end". */
	ev.kind = TRACK_FINAL;
	ev.end = (enum track_end)9;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	results_fini(&R);
	size_t n = slurp(f);
	assert_true(n > 0);
	assert_null(strstr(filebuf, "\"end\""));
	assert_non_null(strstr(filebuf, "\"state\":\"final\""));
}

/* ---- durability ---------------------------------------------------------------- */

static void test_torn_line_fenced(void **state)
{
	(void)state;
	const char *old = "{\"event\":\"start\",\"time\":\"2026-12-14T19:00:00.000000Z\"}\n"
	                  "{\"event\":\"sphere\",\"time\":\"2026-12-14T19:00:01.000000Z\","
	                  "\"scanner\":\"rear\",\"id\":7,\"state\":\"upd";
	char *f = path_in("lmscald-2026-12-14.jsonl");
	put_file(f, old, strlen(old));
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_int_equal(results_max_id(&R), 7);   /* the torn line's id is taken */
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	hook.n_calls = 0;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	assert_int_equal(R.n_fenced, 1);
	/* Fence and record went out in one write, the next record alone. */
	assert_int_equal(hook.n_calls, 2);
	assert_int_equal(hook.len[0], strlen(golden_final) + 1);
	assert_int_equal(hook.first[0], '\n');
	assert_int_equal(hook.len[1], strlen(golden_final));
	results_fini(&R);

	char want[4096];
	snprintf(want, sizeof want, "%s\n%s%s", old, golden_final, golden_final);
	slurp(f);
	assert_string_equal(filebuf, want);
	int bad;
	assert_int_equal(json_lines(f, &bad), 3);
	assert_int_equal(bad, 1);                 /* the torn one, and only it */

	/* A file that ends in '\n' gets no fence. */
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_int_equal(results_max_id(&R), 7);  /* the new records have id 3 */
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	assert_int_equal(R.n_fenced, 0);
	results_fini(&R);
	size_t n = slurp(f);
	assert_int_equal(n, strlen(want) + strlen(golden_final));
}

static void test_one_write_per_record(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	hook.n_calls = 0;
	const int n_rec = 50;
	for (int i = 0; i < n_rec; i++) {
		ev.fix.id = (uint32_t)i;
		if (i % 2)
			assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
		else
			assert_int_equal(results_event(&R, &t, "gap", "rear", "\"missing\":3"), 0);
	}
	results_fini(&R);
	assert_int_equal(hook.n_calls, n_rec);
	size_t n = slurp(path_in("lmscald-2026-12-14.jsonl"));
	/* Call k wrote exactly line k. */
	const char *p = filebuf;
	for (int i = 0; i < n_rec; i++) {
		const char *nl = strchr(p, '\n');
		assert_non_null(nl);
		assert_int_equal(hook.len[i], (size_t)(nl - p + 1));
		assert_int_equal(hook.first[i], '{');
		assert_true(json_object_ok(p, (size_t)(nl - p)));
		p = nl + 1;
	}
	assert_int_equal((size_t)(p - filebuf), n);
	assert_int_equal(R.n_written, (uint64_t)n_rec);
}

static void test_short_write_completed(void **state)
{
	(void)state;
	char *f = open_log("short.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	hook.n_calls = 0;
	hook.short_next = 100;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	assert_int_equal(R.n_short_writes, 1);
	assert_int_equal(hook.n_calls, 2);
	assert_int_equal(hook.len[1], strlen(golden_final) - 100);
	results_fini(&R);
	slurp(f);
	assert_string_equal(filebuf, golden_final);
}

static void test_short_write_then_error(void **state)
{
	(void)state;
	char *f = open_log("torn.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	size_t before = slurp(f);
	/* 100 bytes go out, then the disk fails: the record is kept. */
	hook.short_next = 100;
	hook.fail_after_short = EIO;
	errno = 0;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(errno, EIO);
	assert_int_equal(R.q_n, 1);
	assert_int_equal(R.fd, -1);                 /* EIO: reopened next time */
	assert_int_equal(slurp(f), before + 100);
	/* The retry reopens, sees the torn tail and fences it. */
	assert_int_equal(results_retry(&R), 0);
	assert_int_equal(R.n_fenced, 1);
	results_fini(&R);
	size_t n = slurp(f);
	assert_int_equal(n, before + 100 + 1 + strlen(golden_final));
	assert_memory_equal(filebuf + before, golden_final, 100);
	assert_int_equal(filebuf[before + 100], '\n');
	assert_string_equal(filebuf + before + 101, golden_final);
	int bad;
	assert_int_equal(json_lines(f, &bad), 2);  /* start and the full record */
	assert_int_equal(bad, 1);                  /* the torn copy */
}

static void test_day_rotation(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	struct timespec a = ts(1797292799, 500000000);   /* 2026-12-14T23:59:59.5 */
	struct timespec b = ts(1797292799, 999999600);   /* rounds to the 15th */
	struct timespec c = ts(1797292800 + 3600, 0);    /* 2026-12-15T01:00 */
	assert_int_equal(results_event(&R, &a, "gap", "rear", "\"missing\":1"), 0);
	assert_int_equal(results_event(&R, &b, "gap", "rear", "\"missing\":2"), 0);
	assert_int_equal(results_event(&R, &c, "gap", "rear", "\"missing\":3"), 0);
	/* A late record of the earlier day goes back to its own file. */
	assert_int_equal(results_event(&R, &a, "gap", "rear", "\"missing\":4"), 0);
	results_fini(&R);
	assert_int_equal(count_files(tmpdir), 2);
	slurp(path_in("lmscald-2026-12-14.jsonl"));
	assert_string_equal(filebuf,
		"{\"event\":\"gap\",\"time\":\"2026-12-14T23:59:59.500000Z\",\"scanner\":\"rear\",\"missing\":1}\n"
		"{\"event\":\"gap\",\"time\":\"2026-12-14T23:59:59.500000Z\",\"scanner\":\"rear\",\"missing\":4}\n");
	slurp(path_in("lmscald-2026-12-15.jsonl"));
	assert_string_equal(filebuf,
		"{\"event\":\"gap\",\"time\":\"2026-12-15T00:00:00.000000Z\",\"scanner\":\"rear\",\"missing\":2}\n"
		"{\"event\":\"gap\",\"time\":\"2026-12-15T01:00:00.000000Z\",\"scanner\":\"rear\",\"missing\":3}\n");
	/* A fixed file (-o) takes every day. */
	char *f = path_in("all.jsonl");
	assert_int_equal(results_init(&R, tmpdir, f), 0);
	assert_int_equal(results_event(&R, &a, "gap", NULL, NULL), 0);
	assert_int_equal(results_event(&R, &c, "gap", NULL, NULL), 0);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(f, &bad), 2);
	assert_int_equal(bad, 0);
	assert_int_equal(count_files(tmpdir), 3);
}

static void test_trailing_slash_and_nested_dir(void **state)
{
	(void)state;
	char d[600];
	snprintf(d, sizeof d, "%s/a/b/", tmpdir);
	assert_int_equal(results_init(&R, d, NULL), 0);
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(path_in("a/b/lmscald-2026-12-14.jsonl"), &bad), 1);
	struct stat st;
	assert_int_equal(stat(path_in("a/b/lmscald-2026-12-14.jsonl"), &st), 0);
	assert_true(S_ISREG(st.st_mode));
	assert_int_equal(st.st_mode & 0133, 0);
}

/* /dev/full under the log's descriptor: real ENOSPC from the kernel. */
static void make_disk_full(void)
{
	int full = open("/dev/full", O_WRONLY);
	assert_true(full >= 0);
	assert_true(R.fd >= 0);
	assert_int_equal(dup2(full, R.fd), R.fd);
	close(full);
}

static void test_dev_full_queues_in_order(void **state)
{
	(void)state;
	char *f = open_log("full.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	make_disk_full();
	errno = 0;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(errno, ENOSPC);
	assert_int_equal(R.q_n, 1);
	assert_true(R.fd >= 0);                       /* a full disk keeps the file */
	for (int i = 0; i < 5; i++) {
		char m[32];
		snprintf(m, sizeof m, "\"seq\":%d", i);
		errno = 0;
		assert_int_equal(results_event(&R, &t, "gap", "rear", m), -1);
		assert_int_equal(errno, ENOSPC);
	}
	assert_int_equal(results_retry(&R), 6);
	assert_int_equal(R.q_n, 6);
	/* Space again (logrotate's SIGHUP path reopens the file). */
	results_reopen(&R);
	assert_int_equal(results_retry(&R), 0);
	ev.fix.id = 9;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	results_fini(&R);
	assert_int_equal(R.n_queued, 6);
	assert_int_equal(R.n_evicted + R.n_evicted_sphere + R.n_evicted_superseded, 0);

	slurp(f);
	const char *p = filebuf;
	assert_int_equal(strncmp(p, "{\"event\":\"start\"", 16), 0);
	p = strchr(p, '\n') + 1;
	assert_int_equal(strncmp(p, golden_final, strlen(golden_final)), 0);
	p += strlen(golden_final);
	for (int i = 0; i < 5; i++) {
		char m[64];
		snprintf(m, sizeof m, "\"seq\":%d}\n", i);
		const char *nl = strchr(p, '\n');
		assert_non_null(nl);
		assert_int_equal(strncmp(nl + 1 - strlen(m), m, strlen(m)), 0);
		p = nl + 1;
	}
	assert_non_null(strstr(p, "\"id\":9,"));
	int bad;
	assert_int_equal(json_lines(f, &bad), 8);
	assert_int_equal(bad, 0);
}

static void test_vanished_descriptor_reopens(void **state)
{
	(void)state;
	char *f = open_log("ebadf.jsonl");
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	close(R.fd);                                 /* the disk went away */
	errno = 0;
	assert_int_equal(results_event(&R, &t, "gap", NULL, "\"n\":1"), -1);
	assert_int_equal(errno, EBADF);
	assert_int_equal(R.fd, -1);
	assert_int_equal(results_retry(&R), 0);      /* reopened, written */
	assert_int_equal(results_event(&R, &t, "gap", NULL, "\"n\":2"), 0);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(f, &bad), 3);
	assert_int_equal(bad, 0);

	/* The directory itself is gone: it is made again, nothing waits. */
	char d[600];
	snprintf(d, sizeof d, "%s/gone", tmpdir);
	assert_int_equal(results_init(&R, d, NULL), 0);
	assert_int_equal(rmdir(d), 0);
	assert_int_equal(results_event(&R, &t, "start", NULL, NULL), 0);
	assert_int_equal(R.n_dir_made, 1);
	assert_int_equal(R.q_n, 0);
	results_fini(&R);
	assert_int_equal(json_lines(path_in("gone/lmscald-2026-12-14.jsonl"), &bad), 1);
	assert_int_equal(bad, 0);
}

static void test_failed_sync_rewrites(void **state)
{
	(void)state;
	char *f = open_log("sync.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	hook.sync_fail = EIO;
	errno = 0;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(errno, EIO);
	assert_int_equal(R.n_sync_errors, 1);
	assert_int_equal(R.q_n, 1);
	assert_int_equal(results_retry(&R), 0);
	results_fini(&R);
	/* Written again: twice the same record, which readers fold by id. */
	char want[2048];
	snprintf(want, sizeof want, "%s%s", golden_final, golden_final);
	slurp(f);
	assert_string_equal(filebuf, want);
}

static void test_eviction_spares_spheres(void **state)
{
	(void)state;
	char *f = open_log("evict.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	make_disk_full();
	ev.fix.id = 1;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	for (int i = 0; i < 300; i++) {
		char m[32];
		snprintf(m, sizeof m, "\"seq\":%d", i);
		assert_int_equal(results_event(&R, &t, "gap", "rear", m), -1);
	}
	ev.fix.id = 2;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	/* 302 records, 256 places: the 46 oldest gaps went. */
	assert_int_equal(R.q_n, RESULTS_QUEUE_LEN);
	assert_int_equal(R.n_evicted, 302 - RESULTS_QUEUE_LEN);
	assert_int_equal(R.n_evicted_sphere, 0);
	results_reopen(&R);
	assert_int_equal(results_retry(&R), 0);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(f, &bad), RESULTS_QUEUE_LEN);
	assert_int_equal(bad, 0);
	const char *p = filebuf;
	assert_non_null(strstr(p, "\"id\":1,"));
	assert_true(strstr(p, "\"id\":1,") < strstr(p, "\"seq\":46}"));
	assert_null(strstr(p, "\"seq\":45}"));
	assert_true(strstr(p, "\"seq\":299}") < strstr(p, "\"id\":2,"));
}

static void test_eviction_superseded_then_oldest(void **state)
{
	(void)state;
	char *f = open_log("evict2.jsonl");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	make_disk_full();
	/* id 1 locked and updated, then 254 other spheres: full. */
	ev.kind = TRACK_LOCKED;
	ev.fix.id = 1;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	ev.kind = TRACK_UPDATE;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	ev.kind = TRACK_FINAL;
	for (uint32_t id = 100; id < 100 + RESULTS_QUEUE_LEN - 2; id++) {
		ev.fix.id = id;
		/* Same id, other scanner: not a supersession. */
		assert_int_equal(results_sphere(&R, &t, id == 100 ? "left" : "rear", ev.fix.id, &ev), -1);
	}
	assert_int_equal(R.q_n, RESULTS_QUEUE_LEN);
	ev.fix.id = 1000;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(R.n_evicted_superseded, 1);      /* the "locked" of id 1 */
	assert_int_equal(R.n_evicted_sphere, 0);
	ev.fix.id = 1001;
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(R.n_evicted_sphere, 1);          /* the oldest: update of id 1 */
	results_reopen(&R);
	assert_int_equal(results_retry(&R), 0);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(f, &bad), RESULTS_QUEUE_LEN);
	assert_null(strstr(filebuf, "\"id\":1,"));
	assert_non_null(strstr(filebuf, "\"scanner\":\"left\",\"id\":100,"));
	assert_non_null(strstr(filebuf, "\"id\":1001,"));
}

static void test_fini_reports_unwritten(void **state)
{
	(void)state;
	open_log("lost.jsonl");
	char *errf = path_in("stderr.txt");
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	make_disk_full();
	assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), -1);
	assert_int_equal(results_event(&R, &t, "gap", NULL, NULL), -1);
	int saved = dup(STDERR_FILENO);
	int e = open(errf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	assert_true(saved >= 0 && e >= 0);
	dup2(e, STDERR_FILENO);
	close(e);
	results_fini(&R);
	dup2(saved, STDERR_FILENO);
	close(saved);
	slurp(errf);
	/* The sphere record survives whole in the journal. */
	char want[2048];
	snprintf(want, sizeof want, "<2>results: not in the log: %.*s\n",
	         (int)strlen(golden_final) - 1, golden_final);
	assert_non_null(strstr(filebuf, want));
	assert_non_null(strstr(filebuf, "2 records unwritten (1 of them not sphere records"));
	/* After fini: refused, and fini again is harmless. */
	assert_int_equal(results_event(&R, &t, "gap", NULL, NULL), -1);
	assert_int_equal(errno, EBADF);
	results_fini(&R);
}

/* ---- the max-id scan ------------------------------------------------------------ */

static void test_max_id_scan(void **state)
{
	(void)state;
	static char big[40000];
	size_t n = 0;
	/* Garbage, binary bytes, foreign lines, near misses. */
	n += (size_t)sprintf(big + n, "not json at all\n\x01\x02\xff\xfe\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":3,\"state\":\"final\"}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"gap\",\"id\":500}\n");            /* not a sphere */
	/* Ids from 2^53 up cannot be this daemon's: ignored, counted. */
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":9007199254740992}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":18446744073709551615}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":184467440737095516160000}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":-5}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\": 41}\n");
	/* An overlong line is skipped even though it names a high id. */
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":999999,\"pad\":\"");
	memset(big + n, 'p', 5000);
	n += 5000;
	n += (size_t)sprintf(big + n, "\"}\n");
	/* Fill up to just before the 16384-byte read boundary, then a line
	 * that straddles it. */
	while (n < RESULTS_SCAN_CHUNK - 30)
		n += (size_t)sprintf(big + n, "{\"event\":\"start\"}\n");
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"time\":\"x\",\"id\":60,\"state\":\"locked\"}\n");
	assert_true(n > RESULTS_SCAN_CHUNK);
	n += (size_t)sprintf(big + n, "{\"event\":\"sphere\",\"id\":12}\n");
	put_file(path_in("lmscald-2026-12-13.jsonl"), big, n);
	/* A torn last line with a lower id, and a NUL in the middle of a line. */
	const char torn[] = "{\"event\":\"sphere\",\"id\":5\0\",\"x\":1}\n{\"event\":\"sphere\",\"id\":57";
	put_file(path_in("lmscald-2026-12-14.jsonl"), torn, sizeof torn - 1);
	/* Other names are not looked at. */
	const char other[] = "{\"event\":\"sphere\",\"id\":1000}\n";
	put_file(path_in("notes.txt"), other, sizeof other - 1);
	put_file(path_in("x.jsonl.1"), other, sizeof other - 1);
	assert_int_equal(mkdir(path_in("dir.jsonl"), 0755), 0);

	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_int_equal(results_max_id(&R), 60);
	assert_int_equal(R.scan_bad_lines, 1);
	assert_int_equal(R.scan_bad_ids, 3);
	results_fini(&R);

	/* The same content as the -o file. */
	assert_int_equal(results_init(&R, NULL, path_in("lmscald-2026-12-13.jsonl")), 0);
	assert_int_equal(results_max_id(&R), 60);
	results_fini(&R);
	assert_int_equal(results_init(&R, NULL, path_in("lmscald-2026-12-14.jsonl")), 0);
	assert_int_equal(results_max_id(&R), 57);
	results_fini(&R);
	/* A missing -o file is created and has no ids. */
	assert_int_equal(results_init(&R, NULL, path_in("new.jsonl")), 0);
	assert_int_equal(results_max_id(&R), 0);
	results_fini(&R);
}

static void test_max_id_of_written_log(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 123456000);
	for (uint32_t id = 1; id <= 20; id++) {
		ev.fix.id = id * 7 % 23;      /* not in order */
		assert_int_equal(results_sphere(&R, &t, "rear", ev.fix.id, &ev), 0);
	}
	results_fini(&R);
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_int_equal(results_max_id(&R), 22);   /* 19·7 mod 23 */
	results_fini(&R);
}

static void test_init_errors(void **state)
{
	(void)state;
	errno = 0;
	assert_int_equal(results_init(&R, NULL, NULL), -1);
	assert_int_equal(errno, EINVAL);
	assert_int_equal(results_init(&R, "", ""), -1);
	put_file(path_in("plain"), "x", 1);
	assert_int_equal(results_init(&R, path_in("plain"), NULL), -1);
	assert_int_equal(errno, ENOTDIR);
	assert_int_equal(results_init(&R, path_in("plain/sub"), NULL), -1);
	assert_int_equal(results_init(&R, NULL, path_in("plain/file.jsonl")), -1);
	assert_int_equal(errno, ENOTDIR);
	static char longp[RESULTS_PATH_MAX + 10];
	memset(longp, 'a', sizeof longp - 1);
	assert_int_equal(results_init(&R, longp, NULL), -1);
	assert_int_equal(errno, ENAMETOOLONG);
	/* A failed init leaves nothing to write to. */
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_event(&R, &t, "x", NULL, NULL), -1);
	results_fini(&R);
}

/* ---- typed records, removal, durability cues, -n ----------------------- */

static void test_typed_records_golden(void **state)
{
	(void)state;
	char *f = open_log("typed.jsonl");
	struct timespec t = ts(T0_SEC, 5000);
	assert_int_equal(results_start(&R, &t, "0.1.0", "live", "/etc/a \"b\".yaml", 3), 0);
	assert_int_equal(results_connected(&R, &t, "rear", "lms-rear.van", 2112), 0);
	/* Device strings as a hostile peer sends them: a newline with a
	 * journal priority, a quote, a byte that is not UTF-8. */
	struct results_device d = { "V1.80\n<2>evil \"x\"", "\xff\x31", 18110550, 25.0, 1141, -5.0, 0.1667 };
	assert_int_equal(results_device(&R, &t, "rear", &d), 0);
	assert_int_equal(results_gap(&R, &t, "rear", 3, 65535, 3), 0);
	assert_int_equal(results_disconnected(&R, &t, "rear", "recv: Connection reset", "streaming"), 0);
	/* an orderly stop has no session state to name */
	assert_int_equal(results_disconnected(&R, &t, "rear", "daemon stopping", NULL), 0);
	assert_int_equal(results_error(&R, &t, "rear", "connect: refused", "10.0.0.1", 2111), 0);
	assert_int_equal(results_error(&R, &t, NULL, "reload refused", NULL, 0), 0);
	/* An overlong device string is cut, not the record refused. */
	char big[2000];
	memset(big, 'f', sizeof big - 1);
	big[sizeof big - 1] = '\0';
	d.firmware = big;
	assert_int_equal(results_device(&R, &t, "rear", &d), 0);
	assert_int_equal(results_stop(&R, &t), 0);
	results_fini(&R);
	slurp(f);
	const char *T = "{\"event\":\"%s\",\"time\":\"2026-12-14T20:07:55.000005Z\"";
	char want[8192], h[128];
	size_t n = 0;
#define HEAD(ev) (snprintf(h, sizeof h, T, ev), h)
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"version\":\"0.1.0\",\"mode\":\"live\","
	                      "\"config\":\"/etc/a \\\"b\\\".yaml\",\"scanners\":3}\n", HEAD("start"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"host\":\"lms-rear.van\","
	                      "\"port\":2112}\n", HEAD("connected"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"firmware\":\"V1.80\\n<2>evil "
	                      "\\\"x\\\"\",\"serial\":\"\\ufffd1\",\"scan_serial\":18110550,\"frequency_hz\":25.00,"
	                      "\"points\":1141,\"start_deg\":-5.0000,\"step_deg\":0.1667}\n", HEAD("device"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"lost\":3,"
	                      "\"telegram_from\":65535,\"telegram_to\":3}\n", HEAD("gap"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"reason\":\"recv: Connection "
	                      "reset\",\"state\":\"streaming\"}\n", HEAD("disconnected"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"reason\":\"daemon "
	                      "stopping\"}\n", HEAD("disconnected"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"scanner\":\"rear\",\"reason\":\"connect: refused\","
	                      "\"host\":\"10.0.0.1\",\"port\":2111}\n", HEAD("error"));
	n += (size_t)snprintf(want + n, sizeof want - n, "%s,\"reason\":\"reload refused\"}\n", HEAD("error"));
#undef HEAD
	assert_int_equal(strncmp(filebuf, want, n), 0);
	const char *cut = filebuf + n;
	assert_non_null(strstr(cut, "\"firmware\":\"ffff"));
	assert_non_null(strstr(cut, "fff...\",\"serial\""));
	assert_true(strchr(cut, '\n') - cut < RESULTS_RECORD_MAX);
	int bad;
	assert_int_equal(json_lines(f, &bad), 10);
	assert_int_equal(bad, 0);
}

static void test_event_members_not_utf8(void **state)
{
	(void)state;
	char *f = open_log("members.jsonl");
	struct timespec t = ts(T0_SEC, 0);
	/* Escaped for control bytes only, as an older caller does. */
	assert_int_equal(results_event(&R, &t, "device", "rear", "\"firmware\":\"a\xc3\x28\xe2\x82\xac\""), 0);
	results_fini(&R);
	slurp(f);
	assert_non_null(strstr(filebuf, "\"firmware\":\"a\\ufffd(\xe2\x82\xac\"}"));
	int bad;
	assert_int_equal(json_lines(f, &bad), 1);
	assert_int_equal(bad, 0);
}

static void test_escape_cut(void **state)
{
	(void)state;
	char d[12];
	results_json_escape_cut(d, sizeof d, "short");
	assert_string_equal(d, "short");
	results_json_escape_cut(d, sizeof d, "abcdefghijklmnop");
	assert_string_equal(d, "abcdefgh...");
	/* Never inside an escape or a UTF-8 sequence. */
	results_json_escape_cut(d, sizeof d, "abcdef\n\n");
	assert_string_equal(d, "abcdef\\n...");
	results_json_escape_cut(d, sizeof d, "abcdefg\x01");
	assert_string_equal(d, "abcdefg...");
	results_json_escape_cut(d, sizeof d, "abcdefg\xe2\x82\xac");
	assert_string_equal(d, "abcdefg...");
}

static void test_removed_file_reopened(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_sphere(&R, &t, "rear", 1, &ev), 0);
	char *day = path_in("lmscald-2026-12-14.jsonl");
	assert_int_equal(unlink(day), 0);
	/* The next record notices and goes to a new file of that name. */
	assert_int_equal(results_sphere(&R, &t, "rear", 2, &ev), 0);
	assert_int_equal(R.n_file_gone, 1);
	slurp(day);
	assert_null(strstr(filebuf, "\"id\":1,"));
	assert_non_null(strstr(filebuf, "\"id\":2,"));
	/* Replaced by a rename: the same. */
	put_file(path_in("other"), "{\"event\":\"x\"}\n", 14);
	assert_int_equal(rename(path_in("other"), day), 0);
	assert_int_equal(results_sphere(&R, &t, "rear", 3, &ev), 0);
	assert_int_equal(R.n_file_gone, 2);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(day, &bad), 2);
	assert_int_equal(bad, 0);
	slurp(day);
	assert_non_null(strstr(filebuf, "\"id\":3,"));
}

static void test_removed_dir_made_again(void **state)
{
	(void)state;
	char d[600];
	snprintf(d, sizeof d, "%s/a/b", tmpdir);
	assert_int_equal(results_init(&R, d, NULL), 0);
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_sphere(&R, &t, "rear", 1, &ev), 0);
	remove_tree(path_in("a"));
	assert_int_equal(results_sphere(&R, &t, "rear", 2, &ev), 0);
	assert_int_equal(R.n_dir_made, 1);
	assert_int_equal(R.n_file_gone, 1);
	results_fini(&R);
	int bad;
	assert_int_equal(json_lines(path_in("a/b/lmscald-2026-12-14.jsonl"), &bad), 1);
	assert_int_equal(bad, 0);
}

static struct beep B;

/* The k-th pattern asked of B: the first starts at once (nothing ticks
 * the beeper here, so it is still playing), the others wait. */
static int beep_queued(int k)
{
	return k == 0 ? B.playing : B.queue[(B.q_head + k - 1) % BEEP_QUEUE_LEN];
}

static int beep_asked(void)
{
	return (int)B.n_played + B.q_n;
}

/* The results log in dir or file with the beeper B in stderr mode, where
 * patterns queue and print only when beep_tick runs. */
static void open_beeping_log(const char *dir, const char *file)
{
	char err[128];
	assert_int_equal(beep_init(&B, "stderr", 0, err, sizeof err), 0);
	assert_int_equal(results_init(&R, dir, file), 0);
	cue_set_beep(&B);
}

/* The paper's fix as a lock, still tracked. */
static struct track_event locked_event(void)
{
	struct track_event ev = paper_event();
	ev.kind = TRACK_LOCKED;
	ev.end = TRACK_END_NONE;
	return ev;
}

/* A sphere that stood in view since the stream began: its standing cue
 * follows the lock cue, both only once the record is durable, also when
 * the record waited in the queue. */
static void test_standing_cue_after_lock(void **state)
{
	(void)state;
	open_beeping_log(tmpdir, NULL);
	struct track_event ev = locked_event();
	struct timespec t = ts(T0_SEC, 0);
	ev.fix.quality = TRACK_GOOD;
	ev.fix.standing = 1;
	assert_int_equal(results_sphere(&R, &t, "rear", 1, &ev), 0);
	assert_int_equal(beep_asked(), 2);
	assert_int_equal(beep_queued(0), BEEP_LOCKED_GOOD);
	assert_int_equal(beep_queued(1), BEEP_STANDING);
	/* Not saved: only the not-saved cue; both others once written. */
	hook.fail_next = ENOSPC;
	assert_int_equal(results_sphere(&R, &t, "rear", 2, &ev), -1);
	assert_int_equal(beep_asked(), 3);
	assert_int_equal(beep_queued(2), BEEP_NOT_SAVED);
	R.next_retry_s = 0;
	assert_int_equal(results_retry(&R), 0);
	assert_int_equal(beep_asked(), 5);
	assert_int_equal(beep_queued(3), BEEP_LOCKED_GOOD);
	assert_int_equal(beep_queued(4), BEEP_STANDING);
	results_fini(&R);
	beep_fini(&B);
}

static void test_lock_tone_only_when_durable(void **state)
{
	(void)state;
	open_beeping_log(tmpdir, NULL);
	struct track_event ev = locked_event();
	struct timespec t = ts(T0_SEC, 0);
	/* Written: its lock tone. */
	assert_int_equal(results_sphere(&R, &t, "rear", 1, &ev), 0);
	assert_int_equal(beep_asked(), 1);
	assert_int_equal(beep_queued(0), BEEP_LOCKED_GOOD);
	/* Updates and finals are silent here. */
	ev.kind = TRACK_UPDATE;
	assert_int_equal(results_sphere(&R, &t, "rear", 1, &ev), 0);
	assert_int_equal(beep_asked(), 1);
	/* Not written: the not-saved tone at once, no lock tone. */
	ev.kind = TRACK_LOCKED;
	ev.fix.quality = TRACK_POOR_FEW_POINTS;
	hook.fail_next = ENOSPC;
	assert_int_equal(results_sphere(&R, &t, "rear", 2, &ev), -1);
	assert_int_equal(beep_asked(), 2);
	assert_int_equal(beep_queued(1), BEEP_NOT_SAVED);
	assert_int_equal(R.n_not_saved, 1);
	/* Synced but the sync failed: not durable either. */
	hook.sync_fail = EIO;
	R.next_retry_s = 0;
	ev.fix.quality = TRACK_GOOD;
	assert_int_equal(results_sphere(&R, &t, "rear", 3, &ev), -1);
	assert_int_equal(beep_asked(), 3);
	assert_int_equal(beep_queued(2), BEEP_NOT_SAVED);
	/* The retry writes both, in order: their lock tones now. */
	R.next_retry_s = 0;
	assert_int_equal(results_retry(&R), 0);
	assert_int_equal(R.n_late_saved, 2);
	assert_int_equal(beep_asked(), 5);
	assert_int_equal(beep_queued(3), BEEP_LOCKED_POOR);
	assert_int_equal(beep_queued(4), BEEP_LOCKED_GOOD);
	results_fini(&R);
	slurp(path_in("lmscald-2026-12-14.jsonl"));
	const char *a = strstr(filebuf, "\"id\":2,\"state\":\"locked\"");
	const char *b = strstr(filebuf, "\"id\":3,\"state\":\"locked\"");
	assert_non_null(a);
	assert_non_null(b);
	assert_true(a < b);
	beep_fini(&B);
}

static void test_superseded_lock_passes_its_tone_on(void **state)
{
	(void)state;
	open_beeping_log(NULL, "/dev/full");
	struct track_event ev = locked_event();
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_sphere(&R, &t, "rear", 7, &ev), -1);
	ev.kind = TRACK_UPDATE;
	for (int i = 0; i < RESULTS_QUEUE_LEN; i++)
		assert_int_equal(results_sphere(&R, &t, "rear", 7, &ev), -1);
	/* The locked record was evicted for a later one of the same id,
	 * which now carries the tone. */
	assert_int_equal(R.n_evicted_superseded, 1);
	int carried = 0;
	for (int k = 0; k < R.q_n; k++)
		carried += R.slot[R.order[k]].lock_quality == TRACK_GOOD;
	assert_int_equal(carried, 1);
	R.q_n = 0;   /* nothing of this can be written: leave quietly */
	results_fini(&R);
	beep_fini(&B);
}

static void test_retry_bounded_rate(void **state)
{
	(void)state;
	assert_int_equal(results_init(&R, NULL, "/dev/full"), 0);
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_gap(&R, &t, "rear", 1, 1, 3), -1);
	int calls = hook.n_calls;
	assert_int_equal(results_retry(&R), 1);
	int after_first = hook.n_calls;
	assert_true(after_first > calls);
	/* Straight again: too soon, the disk is not touched. */
	for (int i = 0; i < 100; i++)
		assert_int_equal(results_retry(&R), 1);
	assert_int_equal(hook.n_calls, after_first);
	R.q_n = 0;
	results_fini(&R);
}

static void test_check_without_side_effects(void **state)
{
	(void)state;
	char err[256];
	/* A directory that would be created under a writable one. */
	assert_int_equal(results_check(path_in("new/sub"), NULL, err, sizeof err), 0);
	struct stat st;
	assert_int_equal(stat(path_in("new"), &st), -1);   /* nothing made */
	assert_int_equal(results_check(tmpdir, NULL, err, sizeof err), 0);
	put_file(path_in("plain"), "x", 1);
	assert_int_equal(results_check(path_in("plain"), NULL, err, sizeof err), -1);
	assert_non_null(strstr(err, "is not a directory"));
	assert_int_equal(results_check(path_in("plain/sub"), NULL, err, sizeof err), -1);
	assert_int_equal(results_check(NULL, path_in("plain"), err, sizeof err), 0);
	assert_int_equal(results_check(NULL, path_in("nodir/f.jsonl"), err, sizeof err), 0);
	assert_int_equal(results_check(NULL, tmpdir, err, sizeof err), -1);
	assert_non_null(strstr(err, "is a directory"));
	assert_int_equal(results_check(NULL, NULL, err, sizeof err), -1);
	/* What results_check accepts, results_init accepts. */
	assert_int_equal(results_init(&R, path_in("new/sub"), NULL), 0);
	results_fini(&R);
}

static void test_ids_above_32_bits(void **state)
{
	(void)state;
	const char torn[] = "{\"event\":\"sphere\",\"id\":1}\n{\"event\":\"sphere\",\"id\":4294967295";
	put_file(path_in("lmscald-2026-12-14.jsonl"), torn, sizeof torn - 1);
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_true(results_max_id(&R) == UINT64_C(4294967295));
	struct track_event ev = paper_event();
	struct timespec t = ts(T0_SEC, 0);
	assert_int_equal(results_sphere(&R, &t, "rear", results_max_id(&R) + 1, &ev), 0);
	results_fini(&R);
	slurp(path_in("lmscald-2026-12-14.jsonl"));
	assert_non_null(strstr(filebuf, "\n{\"event\":\"sphere\",\"time\":\"2026-12-14T20:07:55.000000Z\","
	                                "\"scanner\":\"rear\",\"id\":4294967296,"));
	assert_int_equal(results_init(&R, tmpdir, NULL), 0);
	assert_true(results_max_id(&R) == UINT64_C(4294967296));
	results_fini(&R);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_json_checker),
		cmocka_unit_test(test_format_time),
		cmocka_unit_test(test_json_escape),
		cmocka_unit_test_setup_teardown(test_sphere_golden, setup, teardown),
		cmocka_unit_test_setup_teardown(test_event_records, setup, teardown),
		cmocka_unit_test_setup_teardown(test_nonfinite_written_as_null, setup, teardown),
		cmocka_unit_test_setup_teardown(test_unknown_kind_refused, setup, teardown),
		cmocka_unit_test_setup_teardown(test_torn_line_fenced, setup, teardown),
		cmocka_unit_test_setup_teardown(test_one_write_per_record, setup, teardown),
		cmocka_unit_test_setup_teardown(test_short_write_completed, setup, teardown),
		cmocka_unit_test_setup_teardown(test_short_write_then_error, setup, teardown),
		cmocka_unit_test_setup_teardown(test_day_rotation, setup, teardown),
		cmocka_unit_test_setup_teardown(test_trailing_slash_and_nested_dir, setup, teardown),
		cmocka_unit_test_setup_teardown(test_dev_full_queues_in_order, setup, teardown),
		cmocka_unit_test_setup_teardown(test_vanished_descriptor_reopens, setup, teardown),
		cmocka_unit_test_setup_teardown(test_failed_sync_rewrites, setup, teardown),
		cmocka_unit_test_setup_teardown(test_eviction_spares_spheres, setup, teardown),
		cmocka_unit_test_setup_teardown(test_eviction_superseded_then_oldest, setup, teardown),
		cmocka_unit_test_setup_teardown(test_fini_reports_unwritten, setup, teardown),
		cmocka_unit_test_setup_teardown(test_max_id_scan, setup, teardown),
		cmocka_unit_test_setup_teardown(test_max_id_of_written_log, setup, teardown),
		cmocka_unit_test_setup_teardown(test_init_errors, setup, teardown),
		cmocka_unit_test_setup_teardown(test_typed_records_golden, setup, teardown),
		cmocka_unit_test_setup_teardown(test_event_members_not_utf8, setup, teardown),
		cmocka_unit_test(test_escape_cut),
		cmocka_unit_test_setup_teardown(test_removed_file_reopened, setup, teardown),
		cmocka_unit_test_setup_teardown(test_removed_dir_made_again, setup, teardown),
		cmocka_unit_test_setup_teardown(test_standing_cue_after_lock, setup, teardown),
		cmocka_unit_test_setup_teardown(test_lock_tone_only_when_durable, setup, teardown),
		cmocka_unit_test_setup_teardown(test_superseded_lock_passes_its_tone_on, setup, teardown),
		cmocka_unit_test_setup_teardown(test_retry_bounded_rate, setup, teardown),
		cmocka_unit_test_setup_teardown(test_check_without_side_effects, setup, teardown),
		cmocka_unit_test_setup_teardown(test_ids_above_32_bits, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
