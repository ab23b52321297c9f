/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_log.c — diagnostic lines (daemon/log.c): whatever a message holds
 * (a firmware string with a newline and a journal priority, other control
 * bytes), exactly one line reaches stderr, with the priority the daemon
 * chose; long messages are cut, never split.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "log.h"

static char got[4096];

/* Runs log_msg with stderr on a pipe; the bytes written land in got. */
static size_t capture(int prio, const char *tag, const char *text)
{
	int p[2], saved = dup(STDERR_FILENO);
	assert_int_equal(pipe(p), 0);
	dup2(p[1], STDERR_FILENO);
	log_msg(prio, tag, "fw '%s' ok", text);
	dup2(saved, STDERR_FILENO);
	close(saved);
	close(p[1]);
	ssize_t n = read(p[0], got, sizeof got - 1);
	close(p[0]);
	assert_true(n > 0);
	got[n] = '\0';
	return (size_t)n;
}

static void test_sanitize(void **state)
{
	(void)state;
	char d[64];
	assert_int_equal(log_sanitize(d, sizeof d, "plain ü°"), strlen("plain ü°"));
	assert_string_equal(d, "plain ü°");
	log_sanitize(d, sizeof d, "a\nb\rc\td\x01\x1b[31m\x7f");
	assert_string_equal(d, "a\\nb\\rc\\td\\x01\\x1b[31m\\x7f");
	/* Bytes that are not UTF-8 are escaped; well-formed sequences are kept. */
	log_sanitize(d, sizeof d, "fw\xff\xc3(\xe2\x82\xac\xed\xa0\x80\xf0\x9f\x98\x80");
	assert_string_equal(d, "fw\\xff\\xc3(\xe2\x82\xac\\xed\\xa0\\x80\xf0\x9f\x98\x80");
	/* Cut on an escape's boundary, NUL-terminated. */
	log_sanitize(d, 6, "abcd\n");
	assert_string_equal(d, "abcd");
	log_sanitize(d, 1, "x");
	assert_string_equal(d, "");
}

static void test_injection_stays_one_line(void **state)
{
	(void)state;
	log_set_level(LOG_DEBUG);
	size_t n = capture(LOG_NOTICE, "session", "V1.80\n<2>session: disk on fire\r\n");
	assert_string_equal(got, "<5>session: fw 'V1.80\\n<2>session: disk on fire\\r\\n' ok\n");
	assert_int_equal((const char *)memchr(got, '\n', n) - got, (long)n - 1);
}

static void test_long_line_cut_not_split(void **state)
{
	(void)state;
	static char big[3000];
	for (size_t i = 0; i < sizeof big - 1; i++)
		big[i] = i % 50 == 49 ? '\n' : 'x';
	size_t n = capture(LOG_WARNING, "t", big);
	assert_true(n <= 1024);
	assert_int_equal(strncmp(got, "<4>t: fw '", 10), 0);
	assert_int_equal((const char *)memchr(got, '\n', n) - got, (long)n - 1);
}

static void test_level_filters(void **state)
{
	(void)state;
	log_set_level(LOG_INFO);
	int p[2], saved = dup(STDERR_FILENO);
	assert_int_equal(pipe(p), 0);
	fcntl(p[0], F_SETFL, O_NONBLOCK);
	dup2(p[1], STDERR_FILENO);
	log_msg(LOG_DEBUG, "t", "hidden");
	dup2(saved, STDERR_FILENO);
	close(saved);
	close(p[1]);
	assert_true(read(p[0], got, sizeof got) <= 0);
	close(p[0]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sanitize),
		cmocka_unit_test(test_injection_stays_one_line),
		cmocka_unit_test(test_long_line_cut_not_split),
		cmocka_unit_test(test_level_filters),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
