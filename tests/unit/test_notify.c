/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_notify.c — the notification protocol of daemon/notify.c against a
 * datagram socket standing in for the service manager's: each call one
 * datagram with exactly the text sd_notify(3) would send, to a path or an
 * abstract socket; nothing without $NOTIFY_SOCKET; the watchdog interval
 * from $WATCHDOG_USEC and $WATCHDOG_PID.  test_daemon_notify.sh runs the
 * same against the whole daemon.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "notify.h"

static char dir[64];
static int srv = -1;

/* A datagram socket at NAME ("@..." abstract), set as $NOTIFY_SOCKET. */
static void listen_at(const char *name)
{
	struct sockaddr_un sa = { .sun_family = AF_UNIX };
	size_t n = strlen(name);
	memcpy(sa.sun_path, name, n);
	socklen_t len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n + (name[0] != '@'));
	if (name[0] == '@')
		sa.sun_path[0] = '\0';
	srv = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
	assert_true(srv >= 0);
	assert_int_equal(bind(srv, (struct sockaddr *)&sa, len), 0);
	setenv("NOTIFY_SOCKET", name, 1);
}

static int setup(void **state)
{
	(void)state;
	snprintf(dir, sizeof dir, "/tmp/lmscal-notify.XXXXXX");
	assert_non_null(mkdtemp(dir));
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	char p[96];
	snprintf(p, sizeof p, "%s/sock", dir);
	unlink(p);
	rmdir(dir);
	if (srv >= 0)
		close(srv);
	srv = -1;
	unsetenv("NOTIFY_SOCKET");
	return 0;
}

/* The next datagram, "" when there is none. */
static const char *next_msg(void)
{
	static char buf[4096];
	ssize_t r = recv(srv, buf, sizeof buf - 1, 0);
	buf[r > 0 ? r : 0] = '\0';
	return buf;
}

static void check_messages(void)
{
	notify_ready(NULL);
	assert_string_equal(next_msg(), "READY=1");
	notify_ready("rear: connecting");
	assert_string_equal(next_msg(), "READY=1\nSTATUS=rear: connecting");
	notify_status("rear: streaming 25.0 scans/s, 2 spheres (1 locked)");
	assert_string_equal(next_msg(), "STATUS=rear: streaming 25.0 scans/s, 2 spheres (1 locked)");
	notify_watchdog();
	assert_string_equal(next_msg(), "WATCHDOG=1");
	notify_reloading();
	assert_string_equal(next_msg(), "RELOADING=1");
	notify_stopping();
	assert_string_equal(next_msg(), "STOPPING=1");
	assert_string_equal(next_msg(), "");
}

static void test_path_socket(void **state)
{
	(void)state;
	char p[96];
	snprintf(p, sizeof p, "%s/sock", dir);
	listen_at(p);
	check_messages();
	/* a status line as long as the daemon's buffer for it, whole */
	char st[1024];
	memset(st, 'x', sizeof st - 1);
	st[sizeof st - 1] = '\0';
	notify_status(st);
	const char *m = next_msg();
	assert_int_equal(strlen(m), strlen("STATUS=") + sizeof st - 1);
	assert_memory_equal(m + 7, st, sizeof st - 1);
}

static void test_abstract_socket(void **state)
{
	(void)state;
	char name[64];
	snprintf(name, sizeof name, "@lmscal-notify-%ld", (long)getpid());
	listen_at(name);
	check_messages();
}

/* Without $NOTIFY_SOCKET, or with one that is not a socket's name,
 * nothing is sent and nothing fails. */
static void test_no_socket(void **state)
{
	(void)state;
	char p[96];
	snprintf(p, sizeof p, "%s/sock", dir);
	listen_at(p);
	unsetenv("NOTIFY_SOCKET");
	notify_ready("x");
	notify_watchdog();
	setenv("NOTIFY_SOCKET", "relative/sock", 1);
	notify_stopping();
	setenv("NOTIFY_SOCKET", "", 1);
	notify_stopping();
	assert_string_equal(next_msg(), "");
}

static void test_watchdog(void **state)
{
	(void)state;
	char pid[32];
	snprintf(pid, sizeof pid, "%ld", (long)getpid());
	static const struct {
		const char *usec, *pid;
		double want_s;
	} cases[] = {
		{ NULL, NULL, 0.0 },
		{ "1000000", NULL, 0.5 },
		{ "30000000", "self", 15.0 },
		{ "1000000", "1", 0.0 },      /* another process's watchdog */
		{ "0", NULL, 0.0 },
		{ "", NULL, 0.0 },
		{ "-5", NULL, 0.0 },
		{ "12s", NULL, 0.0 },
		{ "1000000", "12x", 0.0 },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		if (cases[i].usec)
			setenv("WATCHDOG_USEC", cases[i].usec, 1);
		else
			unsetenv("WATCHDOG_USEC");
		if (cases[i].pid)
			setenv("WATCHDOG_PID", strcmp(cases[i].pid, "self") ? cases[i].pid : pid, 1);
		else
			unsetenv("WATCHDOG_PID");
		double got = notify_init();
		if (got != cases[i].want_s)
			fail_msg("WATCHDOG_USEC=%s WATCHDOG_PID=%s: %g s, want %g s", cases[i].usec ? cases[i].usec : "(unset)",
			         cases[i].pid ? cases[i].pid : "(unset)", got, cases[i].want_s);
	}
	unsetenv("WATCHDOG_USEC");
	unsetenv("WATCHDOG_PID");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_path_socket, setup, teardown),
		cmocka_unit_test_setup_teardown(test_abstract_socket, setup, teardown),
		cmocka_unit_test_setup_teardown(test_no_socket, setup, teardown),
		cmocka_unit_test(test_watchdog),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
