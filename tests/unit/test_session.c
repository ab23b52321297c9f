/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_session.c — the per-scanner CoLa-B state machine against a fake
 * device on loopback inside the test (answers from the simulator's device
 * model, sim_device.h, or scripted): the request sequence, status bytes,
 * sFA handling, answer timeout, scan watchdog, backoff bounds, orderly
 * stop, mLMPsetscancfg answered asynchronously (sMA).  Time is passed explicitly, so timeouts need no waiting.
 *
 * Runs against the clock (sockets, threads, timeouts): tools/run-tests.sh
 * never runs it niced.
 */
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cmocka.h>

#include "cola.h"
#include "config.h"
#include "log.h"
#include "pipe.h"
#include "pipe_state.h"
#include "results.h"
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
	int hold_index;           /* never answer request number hold_index (0 = first; -1 none) */
	uint8_t hold_req[256];    /* that request's payload */
	size_t hold_req_len;
	int cola_a;               /* answer only CoLa-A (ASCII) telegrams, as a CoLa-A port does */
	const char *ident;        /* DeviceIdent name to answer instead of the model's */
	const char *firmware;     /* FirmwareVersion to answer instead of the model's */
	const char *serial;       /* SerialNumber to answer instead of the model's */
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
	f->hold_index = -1;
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
	if (f->cola_a) {
		/* CoLa-B frames are not answered at all; an ASCII request is */
		static const char probe[] = "\x02sRN DeviceIdent\x03";
		static const char answer[] = "\x02sRA DeviceIdent E LMS111-10100 7 V1.04.1\x03";
		if (memmem(buf, (size_t)r, probe, sizeof probe - 1)) {
			if (f->n_req < MAX_REQ)
				snprintf(f->req[f->n_req++], sizeof f->req[0], "CoLa-A sRN DeviceIdent");
			fake_send(f, (const uint8_t *)answer, sizeof answer - 1);
		}
		return;
	}
	cola_deframer_feed(&f->d, buf, (size_t)r);
	const uint8_t *pl;
	size_t len;
	while (cola_deframer_next(&f->d, &pl, &len) == 1) {
		struct cola_msg m;
		assert_int_equal(cola_parse(pl, len, &m), 0);
		int idx = f->n_req;
		if (f->n_req < MAX_REQ)
			snprintf(f->req[f->n_req++], sizeof f->req[0], "%s %s", cola_kind_str(m.kind), m.name);
		if (f->silent_for && !strcmp(m.name, f->silent_for))
			continue;
		if (idx == f->hold_index) {
			assert_true(len <= sizeof f->hold_req);
			memcpy(f->hold_req, pl, len);
			f->hold_req_len = len;
			continue;
		}
		uint8_t out[8192];
		ssize_t n;
		if (f->sfa_for && !strcmp(m.name, f->sfa_for))
			n = sim_dev_sfa(out, sizeof out, 5);
		else if (f->ident && !strcmp(m.name, "DeviceIdent")) {
			struct cola_writer w;
			uint8_t pay[128];
			cola_writer_init(&w, pay, sizeof pay);
			cola_put_str(&w, "sRA DeviceIdent ");
			cola_put_flexstr(&w, f->ident);
			cola_put_flexstr(&w, "V1.0");
			n = cola_frame_encode(out, sizeof out, pay, w.pos);
		} else if ((f->firmware && !strcmp(m.name, "FirmwareVersion")) ||
		           (f->serial && !strcmp(m.name, "SerialNumber"))) {
			struct cola_writer w;
			uint8_t pay[128];
			int fw = !strcmp(m.name, "FirmwareVersion");
			cola_writer_init(&w, pay, sizeof pay);
			cola_put_str(&w, fw ? "sRA FirmwareVersion " : "sRA SerialNumber ");
			cola_put_flexstr(&w, fw ? f->firmware : f->serial);
			n = cola_frame_encode(out, sizeof out, pay, w.pos);
		}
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

static int pump_wait_ms = 20;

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
		poll(pf, (nfds_t)n, pump_wait_ms);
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
	session_init(&ses, &sc, &pipe_, NULL, now_s);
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
		"sMN SetAccessMode", "sRN FirmwareVersion", "sRN DeviceIdent", "sRN SerialNumber",
		"sRN LMPscancfg", "sWN LMPoutputRange", "sWN LMDscandatacfg", "sWN FREchoFilter",
		"sMN LMCstartmeas", "sMN Run", "sRN LMPscancfg", "sRN LMPoutputRange",
		"sRN LMDscandatacfg", "sEN LMDscandata",
	};
	expect_requests(want, 14);
	assert_int_equal(fk.n_req, 14);
	assert_string_equal(ses.ident, "LMS511-10100 PRO");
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
		"sMN SetAccessMode", "sRN FirmwareVersion", "sRN DeviceIdent", "sRN SerialNumber",
		"sMN mLMPsetscancfg", "sWN LMPoutputRange", "sWN LMDscandatacfg", "sWN FREchoFilter",
		"sMN LMCstartmeas", "sMN Run", "sRN LMPscancfg", "sRN LMPoutputRange",
		"sRN LMDscandatacfg", "sEN LMDscandata",
	};
	expect_requests(want, 14);
	stream_scans(3);
	/* orderly stop: sEN LMDscandata 0, login, LMCstopmeas, then closed
	 * once answered */
	int n0 = fk.n_req;
	session_stop(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_STOPPING);
	pump(100, SESSION_STOPPED);
	assert_int_equal(ses.st, SESSION_STOPPED);
	assert_int_equal(fk.n_req, n0 + 3);
	assert_string_equal(fk.req[n0], "sEN LMDscandata");
	assert_string_equal(fk.req[n0 + 1], "sMN SetAccessMode");
	assert_string_equal(fk.req[n0 + 2], "sMN LMCstopmeas");
	assert_int_equal(sim_dev_streaming(&dev), 0);   /* unsubscribed */
	assert_int_equal(dev.meas_on, 0);               /* measurement stopped */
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
			"sMN SetAccessMode", "sRN FirmwareVersion", "sRN DeviceIdent", "sRN SerialNumber",
			"sMN mLMPsetscancfg", "sWN LMPoutputRange", "sWN LMDscandatacfg", "sWN FREchoFilter",
			"sMN LMCstartmeas", "sMN Run", "sRN LMPscancfg", "sRN LMPoutputRange",
			"sRN LMDscandatacfg", "sEN LMDscandata",
		};
		expect_requests(want, 14);
		assert_int_equal(fk.n_req, 14);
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
	/* sAN: the device applies the config at Run all the same, so it is
	 * read after Run, and the new config is what the session keeps. */
	fake_listen(&fk);
	setup_session(CFG_SCAN_SET);
	ses.cfg.frequency_hz = 50.0;
	ses.cfg.resolution_deg = 0.3333;
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.setcfg_async, 0);
	assert_int_equal(ses.device_cfg_known, 1);
	assert_int_equal(ses.device_cfg.freq_hz100, 5000);
	assert_int_equal(ses.device_cfg.sector[0].resolution_1e4deg, 3333);
	assert_string_equal(fk.req[4], "sMN mLMPsetscancfg");
	assert_string_equal(fk.req[9], "sMN Run");
	assert_string_equal(fk.req[10], "sRN LMPscancfg");
	assert_int_equal(fk.n_req, 14);
	assert_non_null(strstr(ses.applied, "50.00 Hz 0.3333"));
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
	assert_string_equal(fk.req[10], "sRN LMPscancfg");
	teardown();
	/* sMA to a read (here where no set was asked for): not an answer to
	 * it, a clear error instead of a wait for the timeout. */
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
	pump(20, SESSION_IDLE);
	assert_int_equal(ses.st, SESSION_IDLE);
	assert_int_equal(ses.setcfg_async, 0);
	assert_string_equal(ses.last_fail,
	                    "unexpected answer 'sMA SerialNumber' (0 argument bytes) to sRN SerialNumber");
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

/* ---- every state x every answer kind ------------------------------------ */

enum answer_kind { ANS_SAN, ANS_SRA, ANS_SWA, ANS_SEA, ANS_SMA, ANS_SFA, ANS_GARBAGE, ANS_NONE,
                   N_ANS };
static const char *const answer_names[N_ANS] = { "sAN", "sRA", "sWA", "sEA", "sMA", "sFA",
                                                 "garbage", "none" };

struct state_row {
	enum session_state st;
	int index;               /* request number in the handshake (scan_config set, echo 2) */
	enum answer_kind expected;
	int optional;            /* sFA moves on */
	int method;              /* sMA means "accepted, wait for sAN" */
	enum session_state next;
};

/* Request 4 is mLMPsetscancfg with scan_config: set, LMPscancfg with keep. */
static const struct state_row rows[] = {
	{ SESSION_LOGIN,     0, ANS_SAN, 0, 1, SESSION_FIRMWARE },
	{ SESSION_FIRMWARE,  1, ANS_SRA, 1, 0, SESSION_IDENT },
	{ SESSION_IDENT,     2, ANS_SRA, 1, 0, SESSION_SERIAL },
	{ SESSION_SERIAL,    3, ANS_SRA, 1, 0, SESSION_SETCFG },
	{ SESSION_SETCFG,    4, ANS_SAN, 0, 1, SESSION_SETRANGE },
	{ SESSION_READCFG,   4, ANS_SRA, 1, 0, SESSION_SETRANGE },
	{ SESSION_SETRANGE,  5, ANS_SWA, 0, 0, SESSION_SETDATA },
	{ SESSION_SETDATA,   6, ANS_SWA, 0, 0, SESSION_ECHO },
	{ SESSION_ECHO,      7, ANS_SWA, 1, 0, SESSION_STARTMEAS },
	{ SESSION_STARTMEAS, 8, ANS_SAN, 0, 1, SESSION_RUN },
	{ SESSION_RUN,       9, ANS_SAN, 0, 1, SESSION_READBACK },
	{ SESSION_READBACK, 10, ANS_SRA, 1, 0, SESSION_READRANGE },
	{ SESSION_READRANGE, 11, ANS_SRA, 1, 0, SESSION_READDATA },
	{ SESSION_READDATA, 12, ANS_SRA, 1, 0, SESSION_SUBSCRIBE },
	{ SESSION_SUBSCRIBE, 13, ANS_SEA, 0, 0, SESSION_STREAMING },
	/* the orderly stop: whatever comes, it goes on */
	{ SESSION_STOPPING,  14, ANS_SEA, 1, 0, SESSION_STOP_LOGIN },
	{ SESSION_STOP_LOGIN, 15, ANS_SAN, 1, 1, SESSION_STOP_MEAS },
	{ SESSION_STOP_MEAS, 16, ANS_SAN, 1, 1, SESSION_STOPPED },
};

static int stop_row(const struct state_row *r)
{
	return r->st == SESSION_STOPPING || r->st == SESSION_STOP_LOGIN || r->st == SESSION_STOP_MEAS;
}

/* The frame of kind k for the held request: the device model's own answer
 * when k is what the request is answered with, else a bare "sXX name ". */
static size_t answer_frame(const struct state_row *r, enum answer_kind k, uint8_t *out, size_t cap)
{
	struct cola_msg req;
	assert_int_equal(cola_parse(fk.hold_req, fk.hold_req_len, &req), 0);
	if (k == r->expected) {
		ssize_t n = sim_dev_request(&dev, fk.hold_req, fk.hold_req_len, out, cap);
		assert_true(n > 0);
		return (size_t)n;
	}
	if (k == ANS_SFA)
		return (size_t)sim_dev_sfa(out, cap, 5);
	if (k == ANS_GARBAGE) {
		/* bytes that are no CoLa-B frame: some text and a lone STX */
		static const uint8_t g[] = "\x02\x02\x02\x01hello\x02 world";
		memcpy(out, g, sizeof g - 1);
		return sizeof g - 1;
	}
	char pay[COLA_NAME_MAX + 8];
	int n = snprintf(pay, sizeof pay, "%s %s ", answer_names[k], req.name);
	ssize_t f = cola_frame_encode(out, cap, (const uint8_t *)pay, (size_t)n);
	assert_true(f > 0);
	return (size_t)f;
}

/* Drives a fresh session to the row's state (its request held back by the
 * fake), sends one answer of kind k and checks what the session does. */
static void one_case(const struct state_row *r, enum answer_kind k)
{
	fake_listen(&fk);
	fk.hold_index = r->index;
	setup_session(r->st == SESSION_READCFG ? CFG_SCAN_KEEP : CFG_SCAN_SET);
	ses.cfg.echo = 2;
	if (stop_row(r)) {
		pump(300, SESSION_STREAMING);
		assert_int_equal(ses.st, SESSION_STREAMING);
		session_stop(&ses, now_s, &rt);
	}
	for (int i = 0; i < 300 && !(ses.st == r->st && fk.hold_req_len > 0); i++)
		pump(1, SESSION_N_STATES);
	if (ses.st != r->st)
		print_error("%s: stuck in %s\n", session_state_name(r->st), session_state_name(ses.st));
	assert_int_equal(ses.st, r->st);
	uint64_t f0 = ses.failures;
	double due = ses.deadline_s;
	uint8_t out[COLA_MAX_FRAME];
	if (k != ANS_NONE)
		fake_send(&fk, out, answer_frame(r, k, out, sizeof out));
	pump(30, r->next);

	enum { ADVANCE, FAIL, WAIT, TIMEOUT } want;
	if (k == ANS_SRA && (r->st == SESSION_SUBSCRIBE || r->st == SESSION_STOPPING))
		want = TIMEOUT;   /* "sRA LMDscandata" is a polled scan: without a body the pipe
		                   * rejects it as a bad scan telegram, it is no answer */
	else if (stop_row(r))
		want = k == ANS_NONE || k == ANS_GARBAGE ? TIMEOUT : ADVANCE;
	else if (k == r->expected)
		want = ADVANCE;
	else if (k == ANS_SFA)
		want = r->optional ? ADVANCE : FAIL;
	else if (k == ANS_SMA && r->method)
		want = r->st == SESSION_SETCFG ? ADVANCE : WAIT;
	else if (k == ANS_NONE || k == ANS_GARBAGE)
		want = TIMEOUT;
	else
		want = FAIL;

	const char *what = session_state_name(r->st);
	switch (want) {
	case ADVANCE:
		if (ses.st != r->next)
			print_error("%s + %s: in %s, want %s\n", what, answer_names[k],
			            session_state_name(ses.st), session_state_name(r->next));
		assert_int_equal(ses.st, r->next);
		assert_int_equal(ses.failures, f0);
		break;
	case FAIL:
		/* at once, with the reason: no waiting for a timeout */
		if (ses.st != SESSION_IDLE)
			print_error("%s + %s: in %s, want a failure\n", what, answer_names[k],
			            session_state_name(ses.st));
		assert_int_equal(ses.st, SESSION_IDLE);
		assert_int_equal(ses.failures, f0 + 1);
		assert_true(now_s < due);
		if (k == ANS_SFA)
			assert_non_null(strstr(ses.last_fail, "sFA 5 (INVALID_DATA)"));
		else
			assert_non_null(strstr(ses.last_fail, "unexpected answer"));
		{
			/* the reason names the request it answered */
			struct cola_msg req;
			assert_int_equal(cola_parse(fk.hold_req, fk.hold_req_len, &req), 0);
			assert_non_null(strstr(ses.last_fail, req.name));
		}
		break;
	case WAIT:
		/* accepted asynchronously: the deadline moves, the state stays */
		assert_int_equal(ses.st, r->st);
		assert_int_equal(ses.failures, f0);
		assert_true(ses.deadline_s > due);
		break;
	case TIMEOUT:
		assert_int_equal(ses.st, r->st);
		now_s = ses.deadline_s + 1e-3;
		session_timer(&ses, now_s, &rt);
		if (stop_row(r)) {
			assert_int_equal(ses.st, SESSION_STOPPED);
		} else if (r->st == SESSION_LOGIN && k == ANS_NONE) {
			/* a silent port: probed in CoLa-A before giving up */
			assert_int_equal(ses.st, SESSION_PROBE_COLA_A);
		} else {
			assert_int_equal(ses.st, SESSION_IDLE);
			assert_non_null(strstr(ses.last_fail, "no answer to"));
			if (k == ANS_GARBAGE || k == ANS_SRA)
				assert_non_null(strstr(ses.last_fail, "not CoLa-B"));
		}
		break;
	}
	teardown();
}

static void test_every_state_every_answer(void **state)
{
	(void)state;
	pump_wait_ms = 2;
	for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
		for (int k = 0; k < N_ANS; k++)
			one_case(&rows[i], (enum answer_kind)k);
	pump_wait_ms = 20;
}

/* Every state has its row in session.c's table: a name of its own (a
 * state left out would be "?", or abort where the session enters it). */
static void test_every_state_named(void **state)
{
	(void)state;
	for (int a = 0; a < SESSION_N_STATES; a++) {
		const char *na = session_state_name((enum session_state)a);
		if (strcmp(na, "?") == 0)
			print_error("state %d has no row\n", a);
		assert_string_not_equal(na, "?");
		for (int b = 0; b < a; b++)
			assert_string_not_equal(na, session_state_name((enum session_state)b));
	}
	assert_string_equal(session_state_name((enum session_state)SESSION_N_STATES), "?");
	assert_string_equal(session_state_name((enum session_state)-1), "?");
}

/* A CoLa-A port: the login is not answered, the CoLa-A probe is, and the
 * session halts naming the device and the fix; no reconnect loop. */
static void test_cola_a_port(void **state)
{
	(void)state;
	fake_listen(&fk);
	fk.cola_a = 1;
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_LOGIN);
	assert_int_equal(ses.st, SESSION_LOGIN);
	now_s = ses.deadline_s + 1e-3;
	session_timer(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_PROBE_COLA_A);
	pump(100, SESSION_HALTED);
	assert_int_equal(ses.st, SESSION_HALTED);
	assert_int_equal(session_halted(&ses), 1);
	assert_non_null(strstr(ses.halt_reason, "speaks CoLa-A (ASCII): a 'LMS111-10100'"));
	assert_non_null(strstr(ses.halt_reason, "port (2112)"));
	assert_true(ses.deadline_s < 0);
	assert_int_equal(session_pollfd(&ses, &(short){ 0 }), -1);
	char buf[300];
	session_status(&ses, now_s, buf, sizeof buf);
	assert_non_null(strstr(buf, "rear: halted: "));
	/* nothing more is tried */
	now_s += 100;
	session_timer(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_HALTED);
	assert_int_equal(ses.connects, 1);
	session_stop(&ses, now_s, &rt);
	assert_int_equal(ses.st, SESSION_STOPPED);
	teardown();
}

/* DeviceIdent naming another device (a TiM on the LMS's address) halts;
 * a device refusing DeviceIdent and SerialNumber is taken as it is. */
static void test_device_ident(void **state)
{
	(void)state;
	fake_listen(&fk);
	fk.ident = "TiM781S";
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_HALTED);
	assert_int_equal(ses.st, SESSION_HALTED);
	assert_non_null(strstr(ses.halt_reason, "is a 'TiM781S' (DeviceIdent), not an LMS5xx"));
	assert_non_null(strstr(ses.halt_reason, "scanners[rear].host/port"));
	teardown();

	fake_listen(&fk);
	fk.sfa_for = "DeviceIdent";
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_string_equal(ses.ident, "");
	teardown();
}

/* A device left with a narrowed sector, RSSI and the time block off by a
 * previous client is reconfigured: what it applied after Run is the full
 * field of view with RSSI and time, and the scans say so too. */
static void test_reconfigures_device(void **state)
{
	(void)state;
	fake_listen(&fk);
	dev.out.start_1e4deg = 400000;
	dev.out.stop_1e4deg = 1400000;
	dev.out.data.remission = 0;
	dev.out.data.time = 0;
	dev.out.data.output_interval = 3;
	dev.out.echo_filter = SIM_ECHO_LAST;
	setup_session(CFG_SCAN_KEEP);
	pump(200, SESSION_STREAMING);
	assert_int_equal(ses.st, SESSION_STREAMING);
	assert_int_equal(ses.device_range_known, 1);
	assert_int_equal(ses.device_range.start_1e4deg, -50000);
	assert_int_equal(ses.device_range.stop_1e4deg, 1850000);
	assert_int_equal(ses.device_data_known, 1);
	struct cola_scandatacfg want;
	session_wanted_datacfg(&want);
	assert_memory_equal(&ses.device_data, &want, sizeof want);
	assert_int_equal(dev.out.echo_filter, SIM_ECHO_FIRST);
	assert_string_equal(ses.applied, "25.00 Hz 0.1667° -5..185° DIST RSSI8 time");
	char buf[300];
	stream_scans(3);
	session_status(&ses, now_s, buf, sizeof buf);
	assert_non_null(strstr(buf, ", device 25.00 Hz 0.1667° -5..185° DIST RSSI8 time"));
	assert_int_equal(pipe_.st.scans, 3);
	/* what the device now streams */
	static uint8_t fr[COLA_MAX_FRAME];
	static struct lmd_scan sc1;
	ssize_t n = sim_dev_next_scan(&dev, 1, fr, sizeof fr);
	assert_true(n > 0);
	assert_int_equal(lmd_decode(fr + COLA_HEADER_LEN, (size_t)n - COLA_OVERHEAD, &sc1, NULL), 0);
	assert_int_equal(sc1.ch16[0].count, 1141);
	assert_int_equal(sc1.ch16[0].start_1e4deg, -50000);
	assert_int_equal(sc1.n_ch8, 1);
	assert_int_equal(sc1.has_time, 1);
	teardown();
}

/* Runs the session with the results log in a temporary file and the
 * journal (stderr) in another, until the session reaches until, then
 * scans scans and an orderly stop; leaves both, NUL-terminated, in
 * res_log and res_journal, and the STATUS= line at until in res_status. */
static struct results res_;
static char res_log[8192], res_journal[16384], res_status[512];

static void read_all(const char *path, char *dst, size_t cap)
{
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	size_t n = fread(dst, 1, cap - 1, f);
	dst[n] = '\0';
	fclose(f);
	unlink(path);
}

static void run_logged(enum session_state until, int scans)
{
	char lpath[] = "/tmp/test_session_log_XXXXXX", jpath[] = "/tmp/test_session_journal_XXXXXX";
	int lfd = mkstemp(lpath), jfd = mkstemp(jpath);
	assert_true(lfd >= 0 && jfd >= 0);
	close(lfd);
	assert_int_equal(results_init(&res_, NULL, lpath), 0);
	int saved = dup(STDERR_FILENO);
	assert_true(saved >= 0);
	fflush(stderr);
	assert_int_equal(dup2(jfd, STDERR_FILENO), STDERR_FILENO);
	int level = log_get_level();
	log_set_level(LOG_INFO);
	setup_session(CFG_SCAN_KEEP);
	ctx.results = &res_;
	ses.results = &res_;
	pump(200, until);
	enum session_state got = ses.st;
	session_status(&ses, now_s, res_status, sizeof res_status);
	if (scans)
		stream_scans(scans);
	session_stop(&ses, now_s, &rt);
	teardown();
	results_fini(&res_);
	log_set_level(level);
	fflush(stderr);
	dup2(saved, STDERR_FILENO);
	close(saved);
	close(jfd);
	assert_int_equal(got, until);
	read_all(lpath, res_log, sizeof res_log);
	read_all(jpath, res_journal, sizeof res_journal);
}

/* Every journal line is "<N>tag: text" with N one of ours, each on its own line. */
static void assert_journal_lines(const char *j, const char *must)
{
	int found = 0;
	for (const char *l = j; *l;) {
		const char *e = strchr(l, '\n');
		assert_non_null(e);
		assert_true(l[0] == '<' && l[1] >= '0' && l[1] <= '7' && l[2] == '>');
		size_t tag = strspn(l + 3, "abcdefghijklmnopqrstuvwxyz");
		assert_true(tag > 0 && l[3 + tag] == ':');
		if (memmem(l, (size_t)(e - l), must, strlen(must)))
			found = 1;
		l = e + 1;
	}
	if (!found)
		print_error("journal lacks %s:\n%s\n", must, j);
	assert_true(found);
}

/* Device strings with a newline, a "<2>" priority prefix, a quote and a
 * byte that is not UTF-8: escaped (one escaper, \ufffd) in the results
 * log; control bytes and bytes that are not UTF-8 escaped (\xNN) in the
 * journal, so neither gets a line or a priority of the device's choosing. */
static void test_device_strings_escaped(void **state)
{
	(void)state;
	fake_listen(&fk);
	fk.firmware = "V1\n<2>fw \"q\" \xff";
	fk.serial = "S\r\n<0>x\x01";
	run_logged(SESSION_STREAMING, 2);
	const char *drec = strstr(res_log, "{\"event\":\"device\"");
	if (!drec)
		print_error("log:\n%s\n", res_log);
	assert_non_null(drec);
	assert_non_null(strstr(drec, ",\"scanner\":\"rear\",\"firmware\":\"V1\\n<2>fw \\\"q\\\" \\ufffd\","
	                            "\"serial\":\"S\\r\\n<0>x\\u0001\",\"scan_serial\":"));
	/* every record is one line: as many LFs as records */
	int lines = 0, records = 0;
	for (const char *p = res_log; *p; p++)
		lines += *p == '\n';
	for (const char *p = res_log; (p = strstr(p, "{\"event\":")); p++)
		records++;
	assert_int_equal(lines, records);
	assert_non_null(strstr(res_log, "{\"event\":\"connected\""));
	assert_non_null(strstr(res_log, ",\"reason\":\"daemon stopping\"}\n"));
	assert_journal_lines(res_journal, "<5>session: [rear] streaming: firmware 'V1\\n<2>fw \"q\" \\xff'");
	assert_null(strstr(res_journal, "\n<2>"));
	assert_null(strstr(res_journal, "\n<0>"));

	/* a DeviceIdent naming something else: the halt's error record and
	 * journal line quote it, escaped; so does STATUS= */
	fake_listen(&fk);
	fk.ident = "TiM\n<2>id \"q\" \xc3\x28";
	run_logged(SESSION_HALTED, 0);
	const char *err = strstr(res_log, "{\"event\":\"error\"");
	if (!err)
		print_error("log:\n%s\n", res_log);
	assert_non_null(err);
	assert_non_null(strstr(err, ",\"scanner\":\"rear\",\"reason\":\"127.0.0.1:"));
	assert_non_null(strstr(err, " is a 'TiM\\n<2>id \\\"q\\\" \\ufffd(' (DeviceIdent), not an LMS5xx"));
	assert_non_null(strstr(err, "\",\"host\":\"127.0.0.1\",\"port\":"));
	assert_journal_lines(res_journal, "is a 'TiM\\n<2>id \"q\" \\xc3(' (DeviceIdent)");
	assert_non_null(strstr(res_status, "rear: halted: "));
	assert_non_null(strstr(res_status, "is a 'TiM\\n<2>id"));
	assert_null(strchr(res_status, '\n'));
	assert_null(strstr(res_journal, "\n<2>"));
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
		cmocka_unit_test(test_every_state_named),
		cmocka_unit_test(test_every_state_every_answer),
		cmocka_unit_test(test_cola_a_port),
		cmocka_unit_test(test_device_ident),
		cmocka_unit_test(test_reconfigures_device),
		cmocka_unit_test(test_device_strings_escaped),
		cmocka_unit_test(test_log_limit),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
