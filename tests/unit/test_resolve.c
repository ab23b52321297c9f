/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_resolve.c — host names resolved off the loop (daemon/resolve.c):
 * literals at once, names through a child process, a lookup that hangs
 * ended at its timeout while other names still resolve, and no process
 * left behind.  getaddrinfo is routed through a hook (it runs in the
 * child) that answers a fixed address, fails, or blocks until a flag file
 * appears; fork, pipes and signals are the real thing.
 *
 * Runs against the clock (sockets, threads, timeouts): tools/run-tests.sh
 * never runs it niced.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int resolve_test_getaddrinfo(const char *node, const char *service,
                             const struct addrinfo *hints, struct addrinfo **res);
#define getaddrinfo resolve_test_getaddrinfo
#include "resolve.c"
#undef getaddrinfo

static char flag[64];

/* "hang.test" blocks until the flag file exists, then is 192.0.2.9;
 * "bad.test" does not exist; other names are 192.0.2.7; literals go to
 * the real parser (in the caller: no lookup process for them). */
int resolve_test_getaddrinfo(const char *node, const char *service,
                             const struct addrinfo *hints, struct addrinfo **res)
{
	if (hints->ai_flags & AI_NUMERICHOST)
		return getaddrinfo(node, service, hints, res);
	if (!strcmp(node, "hang.test"))
		while (access(flag, F_OK) != 0)
			usleep(5000);
	if (!strcmp(node, "bad.test"))
		return EAI_NONAME;
	struct addrinfo h = *hints;
	h.ai_flags = AI_NUMERICHOST | AI_NUMERICSERV;
	return getaddrinfo(!strcmp(node, "hang.test") ? "192.0.2.9" : "192.0.2.7", service, &h, res);
}

/* Asks until the answer is not "pending" (bounded in real time; the
 * hook answers at once for these names). */
static int ask_until_done(const char *host, double now_s, struct sockaddr_storage *ss,
                          socklen_t *len, char *err, size_t cap)
{
	for (int i = 0; i < 4000; i++) {
		int rc = resolve_get(host, 2112, 5.0, now_s, ss, len, err, cap);
		if (rc != 0)
			return rc;
		usleep(1000);
	}
	return 0;
}

static int wait_reaped(void)
{
	for (int i = 0; i < 2000 && resolve_busy(); i++)
		usleep(1000);
	return resolve_busy();
}

static const char *addr_str(const struct sockaddr_storage *ss, char *buf)
{
	const struct sockaddr_in *in = (const struct sockaddr_in *)ss;
	inet_ntop(AF_INET, &in->sin_addr, buf, INET_ADDRSTRLEN);
	return buf;
}

static void test_literal_needs_no_lookup(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], a[INET_ADDRSTRLEN];
	assert_int_equal(resolve_get("127.0.0.1", 2112, 1.0, 0.0, &ss, &len, err, sizeof err), 1);
	assert_int_equal(ss.ss_family, AF_INET);
	assert_string_equal(addr_str(&ss, a), "127.0.0.1");
	assert_int_equal(ntohs(((struct sockaddr_in *)&ss)->sin_port), 2112);
	assert_int_equal(resolve_get("::1", 2112, 1.0, 0.0, &ss, &len, err, sizeof err), 1);
	assert_int_equal(ss.ss_family, AF_INET6);
	assert_int_equal(resolve_busy(), 0);
}

static void test_name_resolved_then_cached(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], a[INET_ADDRSTRLEN];
	/* The first call only starts the lookup. */
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(resolve_busy(), 1);
	assert_int_equal(ask_until_done("ok.test", 10.0, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.7");
	assert_int_equal(ntohs(((struct sockaddr_in *)&ss)->sin_port), 2112);
	assert_int_equal(wait_reaped(), 0);
	/* Within the TTL the answer is reused without a lookup, after it a
	 * new lookup runs. */
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0 + RESOLVE_TTL_S - 1, &ss, &len, err, sizeof err), 1);
	assert_int_equal(resolve_busy(), 0);
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0 + RESOLVE_TTL_S + 1, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("ok.test", 10.0 + RESOLVE_TTL_S + 1, &ss, &len, err, sizeof err), 1);
	assert_int_equal(wait_reaped(), 0);
}

static void test_unknown_name_fails_then_retries(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128];
	assert_int_equal(resolve_get("bad.test", 2112, 5.0, 0.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("bad.test", 0.0, &ss, &len, err, sizeof err), -1);
	assert_string_equal(err, gai_strerror(EAI_NONAME));
	/* The failure is not cached: the next call asks again. */
	assert_int_equal(resolve_get("bad.test", 2112, 5.0, 0.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("bad.test", 0.0, &ss, &len, err, sizeof err), -1);
	assert_int_equal(wait_reaped(), 0);
}

static void test_hung_lookup_ended_others_go_on(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], a[INET_ADDRSTRLEN];
	snprintf(flag, sizeof flag, "/tmp/test_resolve.%ld", (long)getpid());
	unlink(flag);
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 100.0, &ss, &len, err, sizeof err), 0);
	/* Pending until the timeout (the clock is the caller's). */
	usleep(20000);
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 101.9, &ss, &len, err, sizeof err), 0);
	/* Another name resolves meanwhile. */
	assert_int_equal(resolve_get("other.test", 2112, 5.0, 101.9, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("other.test", 101.9, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.7");
	/* At the timeout: ended, with the reason, and no process left. */
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 102.1, &ss, &len, err, sizeof err), -1);
	assert_string_equal(err, "no answer within 2.1 s");
	assert_int_equal(wait_reaped(), 0);
	/* The next try is a new lookup; once the name server answers, used. */
	FILE *f = fopen(flag, "w");
	assert_non_null(f);
	fclose(f);
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 103.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("hang.test", 103.0, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.9");
	unlink(flag);
	assert_int_equal(wait_reaped(), 0);
}

static void test_slots_run_out(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], name[32];
	snprintf(flag, sizeof flag, "/tmp/test_resolve.%ld", (long)getpid());
	unlink(flag);
	/* Every slot taken by a hanging lookup (one name, many ports). */
	for (int i = 0; i < RESOLVE_SLOTS; i++)
		assert_int_equal(resolve_get("hang.test", 3000 + (unsigned)i, 9.0, 0.0, &ss, &len, err, sizeof err), 0);
	snprintf(name, sizeof name, "ok.test");
	assert_int_equal(resolve_get(name, 2112, 5.0, 200.0 + RESOLVE_TTL_S * 10, &ss, &len, err, sizeof err), -1);
	assert_non_null(strstr(err, "lookups already running"));
	/* They end at their timeout and free the slots. */
	for (int i = 0; i < RESOLVE_SLOTS; i++)
		assert_int_equal(resolve_get("hang.test", 3000 + (unsigned)i, 9.0, 10.0, &ss, &len, err, sizeof err), -1);
	assert_int_equal(wait_reaped(), 0);
}

static void test_too_long_name(void **state)
{
	(void)state;
	char host[RESOLVE_HOST_MAX + 8];
	memset(host, 'a', sizeof host - 1);
	host[sizeof host - 1] = '\0';
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128];
	assert_int_equal(resolve_get(host, 2112, 1.0, 0.0, &ss, &len, err, sizeof err), -1);
	assert_string_equal(err, "host name too long");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_literal_needs_no_lookup),
		cmocka_unit_test(test_name_resolved_then_cached),
		cmocka_unit_test(test_unknown_name_fails_then_retries),
		cmocka_unit_test(test_hung_lookup_ended_others_go_on),
		cmocka_unit_test(test_slots_run_out),
		cmocka_unit_test(test_too_long_name),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
