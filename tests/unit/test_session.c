/*
 * test_session.c — the per-scanner CoLa-B state machine against a fake
 * device on loopback inside the test (answers from the simulator's device
 * model, sim_device.h, or scripted): the request sequence, status bytes,
 * sFA handling, answer timeout, scan watchdog, backoff bounds, orderly
 * stop, mLMPsetscancfg answered asynchronously (sMA).  Time is passed explicitly, so timeouts need no waiting.
 */
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cmocka.h>

#include "cola.h"
#include "config.h"
#include "pipe.h"
#include "session.h"
#include "sim_device.h"
#include "sim_scene.h"

#define MAX_REQ 64

struct fake {
	int lfd, cfd;
	uint16_t port;
	struct cola_deframer d;
	char req[MAX_REQ][COLA_NAME_MAX + 8];   /* "sMN SetAccessMode" … */
	int n_req;
	const char *sfa_for;      /* answer this request name with sFA 00 05 */
	const char *silent_for;   /* never answer this request name */
	int refuse_login;
	int accepted;
	/* 1: answer mLMPsetscancfg with sMA (the device model still takes the
	 * config, to apply at Run); 2: also send its sAN after the Run answer,
	 * as a device completing the method late would. */
	int sma_setcfg;
	uint8_t held[512];        /* that late sAN */
	size_t held_len;
};

static struct fake fk;
static struct sim_scene scene;
static struct sim_device dev;
static struct pipe pipe_;
static struct pipe_ctx ctx;
static struct session ses;
static struct cfg_scanner sc;

static const char scene_yaml[] =
	"scanner:\n  name: rear\n  pose: [0, 0, 0, 0, 0, 0]\n  frequency_hz: 25\n  resolution_deg: 0.1667\n"
	"spheres:\n  - {id: S1, centre_m: [0.0, 0.03, -3.0], radius_m: 0.075}\n";

static void fake_listen(struct fake *f)
{
	memset(f, 0, sizeof *f);
	f->cfd = -1;
	f->lfd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
	assert_true(f->lfd >= 0);
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
	assert_int_equal(bind(f->lfd, (struct sockaddr *)&a, sizeof a), 0);
	assert_int_equal(listen(f->lfd, 4), 0);
	socklen_t l = sizeof a;
	assert_int_equal(getsockname(f->lfd, (struct sockaddr *)&a, &l), 0);
	f->port = ntohs(a.sin_port);
	cola_deframer_init(&f->d);
	char err[256];
	assert_int_equal(sim_scene_parse("scene", scene_yaml, strlen(scene_yaml), &scene, err, sizeof err), 0);
	sim_dev_init(&dev, &scene, 1, 0);
}

static void fake_close(struct fake *f)
{
	if (f->cfd >= 0)
		close(f->cfd);
	if (f->lfd >= 0)
		close(f->lfd);
	f->cfd = f->lfd = -1;
}

static void fake_send(struct fake *f, const uint8_t *p, size_t n)
{
	while (n > 0) {
		ssize_t w = send(f->cfd, p, n, MSG_NOSIGNAL);
		if (w < 0 && errno == EAGAIN) {
			struct pollfd pf = { f->cfd, POLLOUT, 0 };
			poll(&pf, 1, 100);
			continue;
		}
		assert_true(w > 0);
		p += w;
		n -= (size_t)w;
	}
}

/* Accepts, reads requests, answers them. */
static void fake_step(struct fake *f)
{
	if (f->cfd < 0) {
		f->cfd = accept4(f->lfd, NULL, NULL, SOCK_NONBLOCK);
		if (f->cfd < 0)
			return;
		f->accepted++;
		cola_deframer_init(&f->d);
		sim_dev_connect(&dev);
	}
	uint8_t buf[4096];
	ssize_t r = read(f->cfd, buf, sizeof buf);
	if (r == 0) {
		close(f->cfd);
		f->cfd = -1;
		sim_dev_disconnect(&dev);
		return;
	}
	if (r < 0)
		return;
	cola_deframer_feed(&f->d, buf, (size_t)r);
	const uint8_t *pl;
	size_t len;
	while (cola_deframer_next(&f->d, &pl, &len) == 1) {
		struct cola_msg m;
		assert_int_equal(cola_parse(pl, len, &m), 0);
		if (f->n_req < MAX_REQ)
			snprintf(f->req[f->n_req++], sizeof f->req[0], "%s %s", cola_kind_str(m.kind), m.name);
		if (f->silent_for && !strcmp(m.name, f->silent_for))
			continue;
		uint8_t out[8192];
		ssize_t n;
		if (f->sfa_for && !strcmp(m.name, f->sfa_for))
			n = sim_dev_sfa(out, sizeof out, 5);
		else
			n = sim_dev_request(&dev, pl, len, out, sizeof out);
		assert_true(n > 0);
		if (f->sma_setcfg && !strcmp(m.name, "mLMPsetscancfg")) {
			assert_true((size_t)n <= sizeof f->held);
			memcpy(f->held, out, (size_t)n);
			f->held_len = f->sma_setcfg == 2 ? (size_t)n : 0;
			static const char sma[] = "sMA mLMPsetscancfg ";
			n = cola_frame_encode(out, sizeof out, (const uint8_t *)sma, sizeof sma - 1);
			assert_true(n > 0);
		}
		fake_send(f, out, (size_t)n);
		if (f->held_len && !strcmp(m.name, "Run")) {
			fake_send(f, f->held, f->held_len);
			f->held_len = 0;
		}
	}
}

static double now_s;   /* the test's clock, advanced by hand */
static const struct timespec rt = { 1700000000, 0 };

/* Runs device and session for up to rounds turns of a 20 ms poll. */
static void pump(int rounds, enum session_state until)
{
	for (int i = 0; i < rounds && ses.st != until; i++) {
		struct pollfd pf[3];
		int n = 0, si = -1;
		short ev;
		int fd = session_pollfd(&ses, &ev);
		if (fd >= 0) {
			pf[n] = (struct pollfd){ fd, ev, 0 };
			si = n++;
		}
		pf[n++] = (struct pollfd){ fk.cfd >= 0 ? fk.cfd : fk.lfd, POLLIN, 0 };
		poll(pf, (nfds_t)n, 20);
		now_s += 0.001;
		if (si >= 0 && pf[si].revents)
			session_io(&ses, pf[si].revents, now_s, &rt);
		fake_step(&fk);
		session_timer(&ses, now_s, &rt);
	}
}

static void setup_session(enum cfg_scan_mode mode)
{
	struct cfg c;
	struct cfg_errors e;
	const char *t = "scanners:\n  - {name: rear, host: 127.0.0.1, port: 1, side: positive}\n";
	assert_int_equal(cfg_load_buffer("t", t, strlen(t), &c, &e), 0);
	sc = c.scanner[0];
	sc.port = fk.port;
	sc.scan_mode = mode;
	sc.answer_timeout_s = 2.0;
	struct detect_params dp;
	struct track_params tp;
	cfg_detect_params(&c, &sc, &dp);
	cfg_track_params(&c, &sc, &tp);
	memset(&ctx, 0, sizeof ctx);
	ctx.next_id = 1;
	pipe_init(&pipe_, "rear", &dp, &tp, &ctx, NULL, NULL);
	now_s = 1000.0;
	session_init(&ses, &sc, &pipe_, now_s);
}

static void teardown(void)
{
	session_fini(&ses);
	fake_close(&fk);
}

static void expect_requests(const char *const *want, int n)
{
	if (fk.n_req < n)
		print_error("only %d requests\n", fk.n_req);
	assert_true(fk.n_req >= n);
	for (int i = 0; i < n; i++)
		assert_string_equal(fk.req[i], want[i]);
}

static void stream_scans(int n)
{
	uint8_t out[COLA_MAX_FRAME];
	for (int i = 0; i < n; i++) {
		ssize_t k = sim_dev_next_scan(&dev, 1, out, sizeof out);
		assert_true(k > 0);
		fake_send(&fk, out, (size_t)k);
		for (int j = 0; j < 3; j++)
			pump(1, SESSION_STOPPED);
		now_s += 0.04;
	}
}

static void test_handshake_keep(void **state)
{
	(void)state;
	fake_listen(&fk);
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	static const char *const want[] = {
		"sMN SetAccessMode", "sRN FirmwareVersion", "sRN SerialNumber", "sRN LMPscancfg",
		"sMN LMCstartmeas", "sMN Run", "sEN LMDscandata",
	};
	expect_requests(want, 7);
	assert_int_equal(fk.n_req, 7);
	assert_int_equal(sim_dev_streaming(&dev), 1);
	stream_scans(10);
	assert_int_equal(pipe_.st.scans, 10);
	assert_int_equal(ses.streaming_seen, 1);
	/* the scan watchdog follows the scans: watchdog_scans periods of 40 ms
	 * after the last (default 25: 1 s) */
	assert_int_equal(ses.cfg.watchdog_scans, 25);
	assert_true(ses.deadline_s > ses.last_scan_s + 0.99 && ses.deadline_s < ses.last_scan_s + 1.01);
	assert_true(ses.firmware[0] != '\0');
	teardown();
}

static void test_handshake_set_and_stop(void **state)
{
	(void)state;
	fake_listen(&fk);
	setup_session(CFG_SCAN_SET);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	static const char *const want[] = {
		"sMN SetAccessMode", "sRN FirmwareVersion", "sRN SerialNumber", "sMN mLMPsetscancfg",
		"sRN LMPscancfg", "sMN LMCstartmeas", "sMN Run", "sEN LMDscandata",
	};
	expect_requests(want, 8);
	stream_scans(3);
	/* orderly stop: sEN LMDscandata 0, then closed once answered */
	session_stop(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_STOPPING);
	pump(100, SESSION_STOPPED);
	assert_int_equal(ses.st, SESSION_STOPPED);
	assert_string_equal(fk.req[fk.n_req - 1], "sEN LMDscandata");
	assert_int_equal(sim_dev_streaming(&dev), 0);   /* unsubscribed */
	assert_int_equal(session_pollfd(&ses, &(short){ 0 }), -1);
	teardown();
}

static void test_setcfg_async(void **state)
{
	(void)state;
	/* sMA: the config is applied later (at Run in the device model), so
	 * LMPscancfg is read after Run, and that is what the session logs and
	 * keeps; no LMPscancfg before it, which would show the old config. */
	for (int late = 1; late <= 2; late++) {
		fake_listen(&fk);
		fk.sma_setcfg = late;
		setup_session(CFG_SCAN_SET);
		ses.cfg.frequency_hz = 50.0;
		ses.cfg.resolution_deg = 0.3333;
		pump(200, SESSION_STREAMING);
		assert_int_equal(ses.st, SESSION_STREAMING);
		static const char *const want[] = {
			"sMN SetAccessMode", "sRN FirmwareVersion", "sRN SerialNumber", "sMN mLMPsetscancfg",
			"sMN LMCstartmeas", "sMN Run", "sRN LMPscancfg", "sEN LMDscandata",
		};
		expect_requests(want, 8);
		assert_int_equal(fk.n_req, 8);
		assert_int_equal(ses.setcfg_async, 1);
		assert_int_equal(ses.device_cfg_known, 1);
		assert_int_equal(ses.device_cfg.freq_hz100, 5000);
		assert_int_equal(ses.device_cfg.n_sectors, 1);
		assert_int_equal(ses.device_cfg.sector[0].resolution_1e4deg, 3333);
		/* a late sAN is taken as the method's completion, not as an
		 * answer: the stream goes on */
		stream_scans(3);
		assert_int_equal(pipe_.st.scans, 3);
		assert_int_equal(ses.st, SESSION_STREAMING);
		teardown();
	}
	/* sAN as before: LMPscancfg straight after the set, none after Run. */
	fake_listen(&fk);
	setup_session(CFG_SCAN_SET);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.setcfg_async, 0);
	assert_int_equal(ses.device_cfg_known, 1);
	assert_string_equal(fk.req[4], "sRN LMPscancfg");
	assert_string_equal(fk.req[7], "sEN LMDscandata");
	assert_int_equal(fk.n_req, 8);
	teardown();
	/* sMA to a config the device then refuses (60 Hz is no LMS5xx rate):
	 * the read-back shows the device's own 25 Hz, and streaming goes on
	 * at what the device applied. */
	fake_listen(&fk);
	fk.sma_setcfg = 2;
	setup_session(CFG_SCAN_SET);
	ses.cfg.frequency_hz = 60.0;
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_int_equal(ses.device_cfg_known, 1);
	assert_int_equal(ses.device_cfg.freq_hz100, 2500);
	assert_int_equal(ses.device_cfg.sector[0].resolution_1e4deg, 1667);
	stream_scans(2);
	assert_int_equal(pipe_.st.scans, 2);
	teardown();
	/* sMA, then sFA to the read-back: optional, streaming anyway. */
	fake_listen(&fk);
	fk.sma_setcfg = 1;
	fk.sfa_for = "LMPscancfg";
	setup_session(CFG_SCAN_SET);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_int_equal(ses.device_cfg_known, 0);
	assert_string_equal(fk.req[6], "sRN LMPscancfg");
	teardown();
	/* sMA where no set was asked for (scan_config keep): not an answer. */
	fake_listen(&fk);
	fk.sma_setcfg = 1;
	fk.silent_for = "SerialNumber";
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_SERIAL);
	assert_int_equal(ses.st, SESSION_SERIAL);
	static const uint8_t sma[] = "sMA SerialNumber ";
	uint8_t fr[64];
	ssize_t n = cola_frame_encode(fr, sizeof fr, sma, sizeof sma - 1);
	assert_true(n > 0);
	fake_send(&fk, fr, (size_t)n);
	pump(20, SESSION_READCFG);
	assert_int_equal(ses.st, SESSION_SERIAL);
	assert_int_equal(ses.setcfg_async, 0);
	teardown();
}

static void test_sfa_optional_and_fatal(void **state)
{
	(void)state;
	/* sFA to an optional read: carry on */
	fake_listen(&fk);
	fk.sfa_for = "SerialNumber";
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_string_equal(ses.serial, "");
	teardown();

	/* sFA to LMCstartmeas: the session fails and backs off */
	fake_listen(&fk);
	fk.sfa_for = "LMCstartmeas";
	setup_session(CFG_SCAN_KEEP);
	/* (the session starts idle: pump until the first failure) */
	for (int guard = 0; ses.failures == 0 && guard < 300; guard++)
		pump(1, SESSION_STOPPED);
	assert_int_equal(ses.st, SESSION_IDLE);
	assert_string_equal(fk.req[fk.n_req - 1], "sMN LMCstartmeas");
	assert_int_equal(ses.failures, 1);
	assert_int_equal(ses.connects, 1);
	assert_int_equal(session_pollfd(&ses, &(short){ 0 }), -1);
	/* the first backoff is 0.5 s minus up to 25 % jitter */
	double d = ses.deadline_s - now_s;
	assert_true(d >= 0.375 - 1e-9 && d <= 0.5 + 1e-9);
	teardown();
}

static void test_login_refused(void **state)
{
	(void)state;
	fake_listen(&fk);
	sim_dev_init(&dev, &scene, 1, 1);   /* refuses every login */
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_FIRMWARE);
	/* never past the login */
	assert_true(ses.st == SESSION_IDLE || ses.st == SESSION_CONNECTING || ses.st == SESSION_LOGIN);
	assert_true(ses.failures >= 1);
	for (int i = 0; i < fk.n_req; i++)
		assert_string_equal(fk.req[i], "sMN SetAccessMode");
	teardown();
}

static void test_answer_timeout(void **state)
{
	(void)state;
	fake_listen(&fk);
	fk.silent_for = "Run";
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_RUN);
	assert_int_equal(ses.st, SESSION_RUN);
	pump(20, SESSION_IDLE);
	assert_int_equal(ses.st, SESSION_RUN);       /* 2 s not over yet */
	double due = ses.deadline_s;
	assert_true(due - now_s <= 2.0 && due - now_s > 1.9);
	now_s = due + 0.001;
	session_timer(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_IDLE);
	assert_int_equal(ses.failures, 1);
	teardown();
}

static void test_watchdog(void **state)
{
	(void)state;
	fake_listen(&fk);
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_STREAMING);
	stream_scans(5);
	assert_int_equal(ses.st, SESSION_STREAMING);
	/* 24.9 periods without a scan: still streaming; 25 (the default
	 * watchdog_scans): reconnect */
	session_timer(&ses, ses.last_scan_s + 24.9 * 0.04, &rt);
	assert_int_equal(ses.st, SESSION_STREAMING);
	now_s = ses.last_scan_s + 25.0 * 0.04 + 1e-6;
	session_timer(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_IDLE);
	/* after a stream that had scans the backoff starts at its minimum */
	double d = ses.deadline_s - now_s;
	assert_true(d >= 0.375 - 1e-9 && d <= 0.5 + 1e-9);
	/* and it reconnects when the backoff is over */
	now_s = ses.deadline_s;
	pump(300, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_int_equal(ses.connects, 2);
	assert_int_equal(fk.accepted, 2);
	teardown();
}

static void test_backoff_bounds(void **state)
{
	(void)state;
	/* nothing listens on the port: every attempt fails at once */
	fake_listen(&fk);
	uint16_t port = fk.port;
	fake_close(&fk);
	fk.lfd = fk.cfd = -1;
	setup_session(CFG_SCAN_KEEP);
	ses.cfg.port = port;
	double b = SESSION_BACKOFF_MIN_S;
	for (int i = 0; i < 12; i++) {
		now_s = ses.deadline_s;
		session_timer(&ses, now_s, &rt);        /* connect */
		for (int k = 0; k < 50 && ses.st == SESSION_CONNECTING; k++) {
			short ev;
			int fd = session_pollfd(&ses, &ev);
			struct pollfd pf = { fd, ev, 0 };
			poll(&pf, 1, 20);
			if (pf.revents)
				session_io(&ses, pf.revents, now_s, &rt);
		}
		assert_int_equal(ses.st, SESSION_IDLE);
		double d = ses.deadline_s - now_s;
		if (d < 0.75 * b - 1e-9 || d > b + 1e-9)
			print_error("attempt %d: delay %.3f outside [%.3f, %.3f]\n", i, d, 0.75 * b, b);
		assert_true(d >= 0.75 * b - 1e-9 && d <= b + 1e-9);
		b = b * 2 > SESSION_BACKOFF_MAX_S ? SESSION_BACKOFF_MAX_S : b * 2;
	}
	/* capped: the last delays are at most 30 s */
	assert_true(ses.deadline_s - now_s <= SESSION_BACKOFF_MAX_S);
	assert_int_equal(ses.failures, 12);
	assert_int_equal(ses.connects, 0);
	session_fini(&ses);
}

static void test_json_escape(void **state)
{
	(void)state;
	char out[64];
	session_json_escape("a\"b\\c\n\x01", out, sizeof out);
	assert_string_equal(out, "a\\\"b\\\\c\\u000a\\u0001");
	session_json_escape("0123456789", out, 8);
	assert_true(strlen(out) < 8);
}

static void test_log_limit(void **state)
{
	(void)state;
	/* 3 lines per 60 s; the 4th and 5th are dropped and counted, and the
	 * first line of the next window reports them */
	struct log_limit l = { 0 };
	unsigned sup = 99;
	assert_int_equal(log_limit_ok(&l, 100.0, 3, 60.0, &sup), 1);
	assert_int_equal(sup, 0);
	assert_int_equal(log_limit_ok(&l, 101.0, 3, 60.0, &sup), 1);
	assert_int_equal(log_limit_ok(&l, 102.0, 3, 60.0, &sup), 1);
	assert_int_equal(log_limit_ok(&l, 103.0, 3, 60.0, &sup), 0);
	assert_int_equal(log_limit_ok(&l, 159.9, 3, 60.0, &sup), 0);
	assert_int_equal(log_limit_ok(&l, 160.0, 3, 60.0, &sup), 1);
	assert_int_equal(sup, 2);
	assert_int_equal(log_limit_ok(&l, 161.0, 3, 60.0, &sup), 1);
	assert_int_equal(sup, 0);
	/* a clock that went back opens a new window instead of muting forever */
	assert_int_equal(log_limit_ok(&l, 10.0, 3, 60.0, &sup), 1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_handshake_keep),
		cmocka_unit_test(test_handshake_set_and_stop),
		cmocka_unit_test(test_setcfg_async),
		cmocka_unit_test(test_sfa_optional_and_fatal),
		cmocka_unit_test(test_login_refused),
		cmocka_unit_test(test_answer_timeout),
		cmocka_unit_test(test_watchdog),
		cmocka_unit_test(test_backoff_bounds),
		cmocka_unit_test(test_json_escape),
		cmocka_unit_test(test_log_limit),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
