/*
 * test_resolve.c — host names resolved off the loop (daemon/resolve.c):
 * literals at once, names through a helper thread, a lookup that hangs
 * abandoned at its timeout while other names still resolve, and a slot
 * freed once the hung thread returns.  getaddrinfo is routed through a
 * hook that answers a fixed address or blocks until the test releases it;
 * everything else (threads, the mutex) is the real thing.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int resolve_test_getaddrinfo(const char *node, const char *service,
                             const struct addrinfo *hints, struct addrinfo **res);
#define getaddrinfo resolve_test_getaddrinfo
#include "resolve.c"
#undef getaddrinfo

static pthread_mutex_t hook_lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t hook_cond = PTHREAD_COND_INITIALIZER;
static int hang_released;
static int n_lookups;

/* "hang.test" blocks until released; "ok.test" is 192.0.2.7; "bad.test"
 * does not exist; literals go to the real parser. */
int resolve_test_getaddrinfo(const char *node, const char *service,
                             const struct addrinfo *hints, struct addrinfo **res)
{
	if (hints->ai_flags & AI_NUMERICHOST)
		return getaddrinfo(node, service, hints, res);
	pthread_mutex_lock(&hook_lock);
	n_lookups++;
	if (!strcmp(node, "hang.test"))
		while (!hang_released)
			pthread_cond_wait(&hook_cond, &hook_lock);
	pthread_mutex_unlock(&hook_lock);
	if (!strcmp(node, "bad.test"))
		return EAI_NONAME;
	struct addrinfo h = *hints;
	h.ai_flags = AI_NUMERICHOST | AI_NUMERICSERV;
	return getaddrinfo(!strcmp(node, "hang.test") ? "192.0.2.9" : "192.0.2.7", service, &h, res);
}

static void release_hang(void)
{
	pthread_mutex_lock(&hook_lock);
	hang_released = 1;
	pthread_cond_broadcast(&hook_cond);
	pthread_mutex_unlock(&hook_lock);
}

/* Asks until the answer is not "pending" (bounded by real time: the
 * hook answers at once for these names). */
static int ask_until_done(const char *host, double now_s, struct sockaddr_storage *ss,
                          socklen_t *len, char *err, size_t cap)
{
	for (int i = 0; i < 2000; i++) {
		int rc = resolve_get(host, 2112, 5.0, now_s, ss, len, err, cap);
		if (rc != 0)
			return rc;
		usleep(1000);
	}
	return 0;
}

static const char *addr_str(const struct sockaddr_storage *ss, char *buf)
{
	const struct sockaddr_in *in = (const struct sockaddr_in *)ss;
	inet_ntop(AF_INET, &in->sin_addr, buf, INET_ADDRSTRLEN);
	return buf;
}

static void test_literal_needs_no_thread(void **state)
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
	assert_int_equal(n_lookups, 0);
	assert_int_equal(resolve_busy(), 0);
}

static void test_name_resolved_then_cached(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], a[INET_ADDRSTRLEN];
	int before = n_lookups;
	/* The first call only starts the lookup. */
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("ok.test", 10.0, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.7");
	assert_int_equal(n_lookups, before + 1);
	/* Within the TTL the answer is reused, after it looked up again. */
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0 + RESOLVE_TTL_S - 1, &ss, &len, err, sizeof err), 1);
	assert_int_equal(n_lookups, before + 1);
	assert_int_equal(resolve_get("ok.test", 2112, 5.0, 10.0 + RESOLVE_TTL_S + 1, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("ok.test", 10.0 + RESOLVE_TTL_S + 1, &ss, &len, err, sizeof err), 1);
	assert_int_equal(n_lookups, before + 2);
}

static void test_unknown_name_fails_once_then_retries(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128];
	assert_int_equal(resolve_get("bad.test", 2112, 5.0, 0.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("bad.test", 0.0, &ss, &len, err, sizeof err), -1);
	assert_non_null(strstr(err, gai_strerror(EAI_NONAME)));
	/* The failure is not cached: the next call asks again. */
	assert_int_equal(resolve_get("bad.test", 2112, 5.0, 0.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("bad.test", 0.0, &ss, &len, err, sizeof err), -1);
}

static void test_hung_lookup_abandoned_others_go_on(void **state)
{
	(void)state;
	struct sockaddr_storage ss;
	socklen_t len = 0;
	char err[128], a[INET_ADDRSTRLEN];
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 100.0, &ss, &len, err, sizeof err), 0);
	/* Pending until the timeout (the clock is the caller's). */
	usleep(20000);
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 101.9, &ss, &len, err, sizeof err), 0);
	/* Another name resolves meanwhile. */
	assert_int_equal(resolve_get("other.test", 2112, 5.0, 101.9, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("other.test", 101.9, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.7");
	/* At the timeout: abandoned, with the reason. */
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 102.1, &ss, &len, err, sizeof err), -1);
	assert_non_null(strstr(err, "no answer within 2.1 s"));
	assert_int_equal(resolve_busy(), 1);
	/* While its thread still hangs no second thread is started. */
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 103.0, &ss, &len, err, sizeof err), -1);
	assert_non_null(strstr(err, "still hung"));
	assert_int_equal(resolve_busy(), 1);
	/* The hung thread returns: its late answer is dropped, not used. */
	release_hang();
	for (int i = 0; i < 2000 && resolve_busy(); i++)
		usleep(1000);
	assert_int_equal(resolve_busy(), 0);
	assert_int_equal(resolve_get("hang.test", 2112, 2.0, 104.0, &ss, &len, err, sizeof err), 0);
	assert_int_equal(ask_until_done("hang.test", 104.0, &ss, &len, err, sizeof err), 1);
	assert_string_equal(addr_str(&ss, a), "192.0.2.9");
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
		cmocka_unit_test(test_literal_needs_no_thread),
		cmocka_unit_test(test_name_resolved_then_cached),
		cmocka_unit_test(test_unknown_name_fails_once_then_retries),
		cmocka_unit_test(test_hung_lookup_abandoned_others_go_on),
		cmocka_unit_test(test_too_long_name),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
