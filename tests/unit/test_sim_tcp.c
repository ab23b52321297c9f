/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_tcp.c — the real lms511-sim binary over loopback: the start-up
 * handshake of docs/cola-b.md §2.3 with a small client made of the proto
 * builders and deframer, reconnection, one-client-at-a-time, and every
 * socket-level fault (refuse-login, sfa, slowstart, drop, stall, split with
 * frame faults).  Every wait is bounded; the simulator is killed on exit.
 * Finds the binary as $BUILDDIR/lms511-sim (default build/).
 *
 * Runs against the clock (sockets, threads, timeouts): tools/run-tests.sh
 * never runs it niced.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <cmocka.h>

#include "cola.h"
#include "lmd.h"
#include "sim_device.h"
#include "sim_scene.h"

static pid_t sim_pid = -1;
static int sim_port;
static double t_spawn;

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void stop_sim(void)
{
	if (sim_pid <= 0)
		return;
	kill(sim_pid, SIGTERM);
	for (int i = 0; i < 200; i++) {          /* up to 2 s, then force */
		if (waitpid(sim_pid, NULL, WNOHANG) == sim_pid) {
			sim_pid = -1;
			return;
		}
		usleep(10000);
	}
	kill(sim_pid, SIGKILL);
	waitpid(sim_pid, NULL, 0);
	sim_pid = -1;
}

/* Starts the simulator on an ephemeral port and reads its "port N" line. */
static void start_sim(const char *faults, const char *speed)
{
	const char *bd = getenv("BUILDDIR");
	char bin[512];
	snprintf(bin, sizeof bin, "%s/lms511-sim", bd && *bd ? bd : "build");
	int pfd[2];
	assert_int_equal(pipe(pfd), 0);
	sim_pid = fork();
	assert_true(sim_pid >= 0);
	if (sim_pid == 0) {
		dup2(pfd[1], 1);
		close(pfd[0]);
		close(pfd[1]);
		if (!getenv("SIM_VERBOSE")) {
			int nul = open("/dev/null", O_WRONLY);
			dup2(nul, 2);
		}
		execl(bin, bin, "--scene", "etc/demo/scene.yaml", "--port", "0", "--duration", "60",
		      "--speed", speed, "--seed", "3", "--faults", faults, (char *)NULL);
		_exit(127);
	}
	close(pfd[1]);
	char line[64];
	size_t n = 0;
	double t0 = now_s();
	while (n < sizeof line - 1 && (n == 0 || line[n - 1] != '\n') && now_s() - t0 < 10) {
		struct pollfd p = { pfd[0], POLLIN, 0 };
		if (poll(&p, 1, 200) <= 0)
			continue;
		ssize_t r = read(pfd[0], line + n, 1);
		if (r <= 0)
			break;
		n += (size_t)r;
	}
	line[n] = '\0';
	close(pfd[0]);
	if (sscanf(line, "port %d", &sim_port) != 1) {
		stop_sim();
		fail_msg("no 'port N' line from %s (got '%s')", bin, line);
	}
	t_spawn = now_s();
}

struct client {
	int fd;
	struct cola_deframer *d;
	uint8_t payload[COLA_MAX_PAYLOAD];
	size_t len;
	int eof;
};

static struct client *connect_client(void)
{
	struct client *c = test_calloc(1, sizeof *c);
	c->d = test_malloc(sizeof *c->d);
	cola_deframer_init(c->d);
	c->fd = socket(AF_INET, SOCK_STREAM, 0);
	assert_true(c->fd >= 0);
	struct sockaddr_in sa = { .sin_family = AF_INET, .sin_port = htons((uint16_t)sim_port) };
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_int_equal(connect(c->fd, (struct sockaddr *)&sa, sizeof sa), 0);
	return c;
}

static void close_client(struct client *c)
{
	close(c->fd);
	test_free(c->d);
	test_free(c);
}

/* Next frame into c->payload: 1, or 0 on timeout, -1 at end of stream. */
static int next_frame(struct client *c, int timeout_ms)
{
	double end = now_s() + timeout_ms / 1000.0;
	for (;;) {
		const uint8_t *p;
		size_t len;
		if (cola_deframer_next(c->d, &p, &len) == 1) {
			memcpy(c->payload, p, len);
			c->len = len;
			return 1;
		}
		if (c->eof)
			return -1;
		int left = (int)((end - now_s()) * 1000.0);
		if (left <= 0)
			return 0;
		struct pollfd pf = { c->fd, POLLIN, 0 };
		if (poll(&pf, 1, left) <= 0)
			continue;
		uint8_t buf[8192];
		ssize_t n = recv(c->fd, buf, sizeof buf, 0);
		if (n <= 0) {
			c->eof = 1;
			continue;
		}
		size_t off = 0;
		while (off < (size_t)n) {
			off += cola_deframer_feed(c->d, buf + off, (size_t)n - off);
			/* keep room: frames are copied out by the caller's loop */
			if (off < (size_t)n && cola_deframer_next(c->d, &p, &len) == 1) {
				/* cannot happen with an 8 KiB read into a 128 KiB buffer */
				fail_msg("deframer full");
			}
		}
	}
}

static void send_frame(struct client *c, const uint8_t *f, ssize_t n)
{
	assert_true(n > 0);
	assert_int_equal(send(c->fd, f, (size_t)n, MSG_NOSIGNAL), n);
}

/* The next frame that is not a scan (answers come between scans). */
static int next_answer(struct client *c, int timeout_ms, struct cola_msg *m)
{
	double end = now_s() + timeout_ms / 1000.0;
	for (;;) {
		int left = (int)((end - now_s()) * 1000.0);
		if (left < 0)
			left = 0;
		int r = next_frame(c, left);
		if (r != 1)
			return r;
		assert_int_equal(cola_parse(c->payload, c->len, m), 0);
		if (!(m->kind == COLA_SSN && strcmp(m->name, "LMDscandata") == 0))
			return 1;
	}
}

static void ask(struct client *c, const uint8_t *f, ssize_t n, enum cola_kind kind,
                const char *name, const char *args, size_t args_len)
{
	struct cola_msg m;
	send_frame(c, f, n);
	int r = next_answer(c, 5000, &m);
	if (r != 1)
		fail_msg("no answer to a request for %s", name);
	if (m.kind != kind || strcmp(m.name, name) != 0)
		fail_msg("got %s %s, want %s %s", cola_kind_str(m.kind), m.name, cola_kind_str(kind), name);
	assert_int_equal(m.args_len, args_len);
	if (args_len)
		assert_memory_equal(m.args, args, args_len);
}

static uint8_t req[256];

static void handshake(struct client *c)
{
	ask(c, req, cola_req_set_access_mode(req, sizeof req, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT),
	    COLA_SAN, "SetAccessMode", "\x01", 1);
	ask(c, req, cola_req_set_host_cola(req, sizeof req, 1), COLA_SWA, "EIHstCola", NULL, 0);
	struct cola_scancfg cfg = { 2500, 1, { { 1667, -50000, 1850000 } } };
	send_frame(c, req, cola_req_set_scancfg(req, sizeof req, &cfg));
	struct cola_msg m;
	assert_int_equal(next_answer(c, 5000, &m), 1);
	assert_int_equal(m.kind, COLA_SAN);
	uint8_t status;
	struct cola_scancfg back;
	assert_int_equal(cola_parse_scancfg(m.args, m.args_len, &status, &back), 0);
	assert_int_equal(status, 0);
	struct cola_sector s = { 1667, -50000, 1850000 };
	ask(c, req, cola_req_set_output_range(req, sizeof req, &s), COLA_SWA, "LMPoutputRange", NULL, 0);
	struct cola_scandatacfg dc = { .channel_mask = 1, .remission = 1, .time = 1,
	                               .output_interval = 1 };
	ask(c, req, cola_req_set_scandatacfg(req, sizeof req, &dc), COLA_SWA, "LMDscandatacfg", NULL, 0);
	ask(c, req, cola_req_set_echo_filter(req, sizeof req, 2), COLA_SWA, "FREchoFilter", NULL, 0);
	ask(c, req, cola_req_method(req, sizeof req, "LMCstartmeas"), COLA_SAN, "LMCstartmeas", "\x00", 1);
	ask(c, req, cola_req_method(req, sizeof req, "Run"), COLA_SAN, "Run", "\x01", 1);
	ask(c, req, cola_req_scandata_events(req, sizeof req, 1), COLA_SEA, "LMDscandata", "\x01", 1);
}

static struct lmd_scan scan;

/* Next scan telegram, decoded; 1, or 0 / -1 as next_frame. */
static int next_scan(struct client *c, int timeout_ms)
{
	for (;;) {
		int r = next_frame(c, timeout_ms);
		if (r != 1)
			return r;
		if (c->len > 16 && memcmp(c->payload, "sSN LMDscandata ", 16) == 0) {
			const char *why = NULL;
			if (lmd_decode(c->payload, c->len, &scan, &why) != 0)
				fail_msg("scan does not decode: %s", why);
			return 1;
		}
	}
}

static int teardown(void **state)
{
	(void)state;
	stop_sim();
	return 0;
}

/* The same scene and seed, measured in this process. */
static struct sim_scene ref_scene;
static struct sim_device ref_dev;
static uint8_t ref_frame[COLA_MAX_FRAME];

static void test_handshake_and_stream(void **state)
{
	(void)state;
	char err[512];
	assert_int_equal(sim_scene_load("etc/demo/scene.yaml", &ref_scene, err, sizeof err), 0);
	sim_dev_init(&ref_dev, &ref_scene, 3, 0);
	ref_dev.subscribed = 1;
	ref_dev.fresh_run = 1;   /* the handshake below ends with Run */
	start_sim("", "4");
	struct client *c = connect_client();
	ask(c, req, cola_req_read(req, sizeof req, "FirmwareVersion"), COLA_SRA, "FirmwareVersion",
	    "\x00\x09V1.80    ", 11);
	ask(c, req, cola_req_read(req, sizeof req, "STlms"), COLA_SFA, "", "\x00\x03", 2);
	handshake(c);
	uint16_t tc = 0;
	uint32_t tick = 0;
	for (int i = 0; i < 20; i++) {
		assert_int_equal(next_scan(c, 3000), 1);
		assert_int_equal(lmd_channel(&scan, "DIST1")->count, 1141);
		assert_non_null(lmd_channel(&scan, "RSSI1"));
		assert_int_equal((uint32_t)(scan.tx_tick_us - scan.gen_tick_us), 40500);
		if (i > 0) {
			assert_int_equal((uint16_t)(scan.telegram_counter - tc), 1);
			/* device time advances 40 ms per scan whatever --speed
			 * is, with the device's ±0.2 ms jitter */
			uint32_t step = scan.gen_tick_us - tick;
			assert_true(step >= 40000 - 200 && step <= 40000 + 200);
		} else {
			assert_int_equal(scan.telegram_counter, 54098);   /* scene's first */
		}
		tc = scan.telegram_counter;
		tick = scan.gen_tick_us;
		/* deterministic from --seed: byte for byte what the device
		 * model makes for scene time 0, 40 ms, … */
		ssize_t n = sim_dev_next_scan(&ref_dev, 1, ref_frame, sizeof ref_frame);
		assert_int_equal((size_t)n, c->len + COLA_OVERHEAD);
		assert_memory_equal(ref_frame + COLA_HEADER_LEN, c->payload, c->len);
	}
	/* a second client while the first is served is turned away */
	struct client *other = connect_client();
	assert_int_equal(next_frame(other, 3000), -1);
	close_client(other);

	/* reconnect: accepted again, same scene, counters continue */
	close_client(c);
	c = connect_client();
	handshake(c);
	assert_int_equal(next_scan(c, 3000), 1);
	assert_true((uint16_t)(scan.telegram_counter - tc) >= 1);
	assert_true((uint16_t)(scan.telegram_counter - tc) < 1000);
	/* poll the last scan */
	send_frame(c, req, cola_req_read(req, sizeof req, "LMDscandata"));
	for (;;) {
		assert_int_equal(next_frame(c, 3000), 1);
		if (memcmp(c->payload, "sRA LMDscandata ", 16) == 0)
			break;
	}
	assert_int_equal(lmd_decode(c->payload, c->len, &scan, NULL), 0);
	assert_int_equal(scan.is_poll_answer, 1);
	close_client(c);
}

static void test_refuse_login(void **state)
{
	(void)state;
	start_sim("refuse-login", "1");
	struct client *c = connect_client();
	ask(c, req, cola_req_set_access_mode(req, sizeof req, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT),
	    COLA_SAN, "SetAccessMode", "\x00", 1);
	close_client(c);
}

static void test_sfa(void **state)
{
	(void)state;
	start_sim("sfa=1", "1");
	struct client *c = connect_client();
	ask(c, req, cola_req_set_access_mode(req, sizeof req, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT),
	    COLA_SFA, "", "\x00\x06", 2);
	ask(c, req, cola_req_read(req, sizeof req, "FirmwareVersion"), COLA_SFA, "", "\x00\x06", 2);
	close_client(c);
}

static void test_slowstart(void **state)
{
	(void)state;
	start_sim("slowstart=2", "1");
	struct client *c = connect_client();
	struct cola_msg m;
	send_frame(c, req, cola_req_read(req, sizeof req, "SCdevicestate"));
	/* booting: not a byte back; that request is lost for good, so
	 * there is no answer to it even on a slow machine */
	assert_int_equal(next_answer(c, 700, &m), 0);
	/* once booted it answers; requests sent while booting are lost */
	int answered = 0;
	while (!answered && now_s() - t_spawn < 8.0) {
		send_frame(c, req, cola_req_read(req, sizeof req, "SCdevicestate"));
		answered = next_answer(c, 300, &m) == 1;
	}
	assert_true(answered);
	assert_int_equal(m.kind, COLA_SRA);
	assert_string_equal(m.name, "SCdevicestate");
	close_client(c);
}

static void test_drop(void **state)
{
	(void)state;
	start_sim("drop=0.5", "1");
	struct client *c = connect_client();
	handshake(c);
	int scans = 0, r;
	double t0 = now_s();
	while ((r = next_scan(c, 3000)) == 1 && now_s() - t0 < 10)
		scans++;
	/* closed by the device after 0.5 s of streaming at 25 Hz: ~12 scans */
	assert_int_equal(r, -1);
	assert_true(scans >= 3 && scans <= 40);
	close_client(c);
	/* and it takes the next connection */
	c = connect_client();
	handshake(c);
	assert_int_equal(next_scan(c, 3000), 1);
	close_client(c);
}

static void test_stall(void **state)
{
	(void)state;
	start_sim("stall=0.5", "1");
	struct client *c = connect_client();
	handshake(c);
	int scans = 0;
	while (next_scan(c, 1500) == 1 && scans < 100)
		scans++;
	/* scans for ~0.5 s, then 1.5 s of silence on an open socket */
	assert_true(scans >= 3 && scans <= 40);
	assert_int_equal(c->eof, 0);
	ask(c, req, cola_req_read(req, sizeof req, "SCdevicestate"), COLA_SRA, "SCdevicestate", "\x01", 1);
	close_client(c);
}

static void test_split_with_frame_faults(void **state)
{
	(void)state;
	/* At real-time speed: in 1..64-byte writes a sanitized simulator on a
	 * loaded machine cannot send four times the device's rate, drops most
	 * scans on its full queue, and reaches the end of its 60 s of scene
	 * (15 s at --speed 4) before 150 scans have gone through. */
	start_sim("split,garbage=0.3,badcrc=0.1,skip=0.1,dup=0.1", "1");
	struct client *c = connect_client();
	handshake(c);
	int scans = 0, have = 0, dups = 0, jumps = 0;
	uint16_t prev = 0;
	/* 100 scans: each fault below is then missing with a chance of at
	 * most 0.9^100 ≈ 3e-5. */
	while (scans < 100) {
		/* A false header in the garbage promises up to 8 KiB that the
		 * deframer waits for before it resynchronises, so the bound is
		 * generous: it only catches a dead stream. */
		if (next_scan(c, 15000) != 1)
			fail_msg("stream ended after %d scans", scans);
		assert_int_equal(lmd_channel(&scan, "DIST1")->count, 1141);
		if (have) {
			uint16_t step = (uint16_t)(scan.telegram_counter - prev);
			dups += step == 0;
			jumps += step > 1;
		}
		prev = scan.telegram_counter;
		have = 1;
		scans++;
	}
	assert_true(c->d->skipped_bytes > 0);    /* garbage */
	assert_true(c->d->bad_checksum > 0);     /* badcrc */
	assert_true(dups > 0);                   /* dup */
	assert_true(jumps > 0);                  /* skip and badcrc */
	close_client(c);
}

int main(void)
{
	signal(SIGPIPE, SIG_IGN);
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_handshake_and_stream, teardown),
		cmocka_unit_test_teardown(test_refuse_login, teardown),
		cmocka_unit_test_teardown(test_sfa, teardown),
		cmocka_unit_test_teardown(test_slowstart, teardown),
		cmocka_unit_test_teardown(test_drop, teardown),
		cmocka_unit_test_teardown(test_stall, teardown),
		cmocka_unit_test_teardown(test_split_with_frame_faults, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
