/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * session.c — per-scanner CoLa-B state machine (session.h).
 *
 * Failures found while the pipe is delivering telegrams are only noted
 * (pending_fail) and acted on after pipe_feed returns: a failure restarts
 * the pipe, which must not happen under its own feet.
 */
#include "session.h"

#include <assert.h>
#include <errno.h>
#include <inttypes.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include "cue.h"
#include "cola_a.h"
#include "lms5xx.h"
#include "resolve.h"
#include "results.h"

#define TAG "session"

/* ---- the states, one row each ------------------------------------------- */

/* What entering a state sends. */
enum state_req {
	REQ_NONE,         /* nothing: the state waits (backoff, connect, scans, halted, stopped) */
	REQ_LOGIN,        /* sMN SetAccessMode at the configured level */
	REQ_PROBE,        /* sRN DeviceIdent in CoLa-A (cola_a.h) */
	REQ_READ,         /* sRN <var> */
	REQ_METHOD,       /* sMN <var>, without arguments */
	REQ_SETCFG,       /* sMN mLMPsetscancfg: the configured frequency and resolution */
	REQ_SETRANGE,     /* sWN LMPoutputRange: the whole field of view */
	REQ_SETDATA,      /* sWN LMDscandatacfg: session_wanted_datacfg() */
	REQ_ECHO,         /* sWN FREchoFilter: first echo, or all of them */
	REQ_SUBSCRIBE,    /* sEN LMDscandata 1 */
	REQ_UNSUBSCRIBE,  /* sEN LMDscandata 0 */
};

/* What passing the state's deadline means. */
enum state_wait {
	WAIT_NONE,        /* there is no deadline: halted, stopped */
	WAIT_BACKOFF,     /* the backoff is over: connect */
	WAIT_CONNECT,     /* the connect timed out: fail */
	WAIT_ANSWER,      /* the request went unanswered: fail */
	WAIT_SCANS,       /* the stream's watchdog: fail */
	WAIT_STOP,        /* a step of the orderly stop: close */
};

/* What an sMA (accepted, completed later: docs/cola-b.md §2.1) means. */
enum state_method {
	NOT_A_METHOD,     /* an unexpected answer */
	METHOD_WAIT,      /* its sAN follows: wait for it */
	METHOD_AT_RUN,    /* the device applies it at Run: move on (mLMPsetscancfg) */
};

struct state_row {
	const char *name;              /* in the journal and STATUS= */
	enum state_req req;
	const char *var;               /* what the request names, and so its answer */
	enum cola_kind answer;         /* the kind of that answer */
	int optional;                  /* 0: an sFA fails the session; else it does without,
	                                * logging the sFA at this syslog priority */
	enum state_method method;
	enum state_wait wait;
	int probe_if_silent;           /* a port that sent nothing back by the deadline
	                                * is probed in CoLa-A rather than failed */
	enum session_state next;       /* after the answer (states without a request: none) */
	enum session_state next_keep;  /* instead, with scan_config: keep; SESSION_IDLE: next */
	/* Reads the answer: 0 moves on, -1 stays (fail_later or halt_later said why). */
	int (*on_answer)(struct session *s, const struct cola_msg *m);
	void (*on_refused)(struct session *s);   /* after an optional request's sFA */
};

static int answer_login(struct session *s, const struct cola_msg *m);
static int answer_probe(struct session *s, const struct cola_msg *m);
static int answer_firmware(struct session *s, const struct cola_msg *m);
static int answer_ident(struct session *s, const struct cola_msg *m);
static int answer_serial(struct session *s, const struct cola_msg *m);
static int answer_setcfg(struct session *s, const struct cola_msg *m);
static int answer_scancfg(struct session *s, const struct cola_msg *m);
static int answer_readback(struct session *s, const struct cola_msg *m);
static int answer_range(struct session *s, const struct cola_msg *m);
static int answer_data(struct session *s, const struct cola_msg *m);
static int answer_startmeas(struct session *s, const struct cola_msg *m);
static int answer_run(struct session *s, const struct cola_msg *m);
static int answer_subscribe(struct session *s, const struct cola_msg *m);
static void report_applied(struct session *s);

/* The order of session.h's diagram; every state is here (checked below
 * and by row()).  The device applies a new scan configuration at Run (sAN
 * or sMA alike): reading it before would report the old one, so it is
 * read after Run. */
static const struct state_row rows[] = {
	[SESSION_IDLE] = { .name = "idle", .wait = WAIT_BACKOFF },
	[SESSION_CONNECTING] = { .name = "connecting", .wait = WAIT_CONNECT },
	[SESSION_LOGIN] = { .name = "login", .req = REQ_LOGIN, .var = "SetAccessMode",
		.answer = COLA_SAN, .method = METHOD_WAIT, .wait = WAIT_ANSWER, .probe_if_silent = 1,
		.next = SESSION_FIRMWARE, .on_answer = answer_login },
	[SESSION_PROBE_COLA_A] = { .name = "probe-cola-a", .req = REQ_PROBE, .var = "DeviceIdent",
		.answer = COLA_SRA, .wait = WAIT_ANSWER, .on_answer = answer_probe },
	[SESSION_FIRMWARE] = { .name = "firmware", .req = REQ_READ, .var = "FirmwareVersion",
		.answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER, .next = SESSION_IDENT,
		.on_answer = answer_firmware },
	[SESSION_IDENT] = { .name = "deviceident", .req = REQ_READ, .var = "DeviceIdent",
		.answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER, .next = SESSION_SERIAL,
		.on_answer = answer_ident },
	[SESSION_SERIAL] = { .name = "serial", .req = REQ_READ, .var = "SerialNumber",
		.answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER, .next = SESSION_SETCFG,
		.next_keep = SESSION_READCFG, .on_answer = answer_serial },
	[SESSION_SETCFG] = { .name = "setscancfg", .req = REQ_SETCFG, .var = "mLMPsetscancfg",
		.answer = COLA_SAN, .method = METHOD_AT_RUN, .wait = WAIT_ANSWER,
		.next = SESSION_SETRANGE, .on_answer = answer_setcfg },
	[SESSION_READCFG] = { .name = "scancfg", .req = REQ_READ, .var = "LMPscancfg",
		.answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER, .next = SESSION_SETRANGE,
		.on_answer = answer_scancfg },
	[SESSION_SETRANGE] = { .name = "outputrange", .req = REQ_SETRANGE, .var = "LMPoutputRange",
		.answer = COLA_SWA, .wait = WAIT_ANSWER, .next = SESSION_SETDATA },
	[SESSION_SETDATA] = { .name = "scandatacfg", .req = REQ_SETDATA, .var = "LMDscandatacfg",
		.answer = COLA_SWA, .wait = WAIT_ANSWER, .next = SESSION_ECHO },
	/* without it the telegram may lack DIST<echo>: worth a warning */
	[SESSION_ECHO] = { .name = "echofilter", .req = REQ_ECHO, .var = "FREchoFilter",
		.answer = COLA_SWA, .optional = LOG_WARNING, .wait = WAIT_ANSWER,
		.next = SESSION_STARTMEAS },
	[SESSION_STARTMEAS] = { .name = "startmeas", .req = REQ_METHOD, .var = "LMCstartmeas",
		.answer = COLA_SAN, .method = METHOD_WAIT, .wait = WAIT_ANSWER, .next = SESSION_RUN,
		.on_answer = answer_startmeas },
	[SESSION_RUN] = { .name = "run", .req = REQ_METHOD, .var = "Run", .answer = COLA_SAN,
		.method = METHOD_WAIT, .wait = WAIT_ANSWER, .next = SESSION_READBACK,
		.on_answer = answer_run },
	[SESSION_READBACK] = { .name = "scancfg-readback", .req = REQ_READ, .var = "LMPscancfg",
		.answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER, .next = SESSION_READRANGE,
		.on_answer = answer_readback },
	[SESSION_READRANGE] = { .name = "outputrange-readback", .req = REQ_READ,
		.var = "LMPoutputRange", .answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER,
		.next = SESSION_READDATA, .on_answer = answer_range },
	/* the last read-back: what the device applied is reported either way */
	[SESSION_READDATA] = { .name = "scandatacfg-readback", .req = REQ_READ,
		.var = "LMDscandatacfg", .answer = COLA_SRA, .optional = LOG_INFO, .wait = WAIT_ANSWER,
		.next = SESSION_SUBSCRIBE, .on_answer = answer_data, .on_refused = report_applied },
	[SESSION_SUBSCRIBE] = { .name = "subscribe", .req = REQ_SUBSCRIBE, .var = "LMDscandata",
		.answer = COLA_SEA, .wait = WAIT_ANSWER, .next = SESSION_STREAMING,
		.on_answer = answer_subscribe },
	[SESSION_STREAMING] = { .name = "streaming", .wait = WAIT_SCANS },
	/* the orderly stop: whatever the answer, the stop goes on (stop_next) */
	[SESSION_STOPPING] = { .name = "stopping", .req = REQ_UNSUBSCRIBE, .var = "LMDscandata",
		.answer = COLA_SEA, .wait = WAIT_STOP, .next = SESSION_STOP_LOGIN },
	[SESSION_STOP_LOGIN] = { .name = "stop-login", .req = REQ_LOGIN, .var = "SetAccessMode",
		.answer = COLA_SAN, .method = METHOD_WAIT, .wait = WAIT_STOP, .next = SESSION_STOP_MEAS },
	[SESSION_STOP_MEAS] = { .name = "stopmeas", .req = REQ_METHOD, .var = "LMCstopmeas",
		.answer = COLA_SAN, .method = METHOD_WAIT, .wait = WAIT_STOP, .next = SESSION_STOPPED },
	[SESSION_HALTED] = { .name = "halted", .wait = WAIT_NONE },
	[SESSION_STOPPED] = { .name = "stopped", .wait = WAIT_NONE },
};
_Static_assert(sizeof rows / sizeof rows[0] == SESSION_N_STATES,
               "one row per state of enum session_state, the last one included");

/* The row of a state the session is in: a state without one is a
 * programmer's error, not the device's. */
static const struct state_row *row(enum session_state st)
{
	assert((unsigned)st < SESSION_N_STATES && rows[st].name != NULL);
	return &rows[st];
}

const char *session_state_name(enum session_state st)
{
	if ((unsigned)st < SESSION_N_STATES && rows[st].name)
		return rows[st].name;
	return "?";
}

static uint32_t rng_next(struct session *s)
{
	/* xorshift32: jitter only needs to decorrelate scanners. */
	uint32_t x = s->rng ? s->rng : 0x9e3779b9u;
	x ^= x << 13;
	x ^= x >> 17;
	x ^= x << 5;
	s->rng = x;
	return x;
}

/* The session's records, through the results module's typed functions
 * (which escape every string from outside); none when there is no log. */
static struct results *results_of(const struct session *s)
{
	return s->results;
}

static void close_fd(struct session *s)
{
	if (s->fd >= 0)
		close(s->fd);
	s->fd = -1;
	s->tx_len = s->tx_off = 0;
	s->tcp_up = 0;
}

static void set_state(struct session *s, enum session_state st, double now_s)
{
	log_msg(LOG_DEBUG, TAG, "[%s] %s -> %s", s->cfg.name, session_state_name(s->st), session_state_name(st));
	s->st = st;
	s->state_since_s = now_s;
}

static void fail(struct session *s, double now_s, const struct timespec *rt, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

static void fail(struct session *s, double now_s, const struct timespec *rt, const char *fmt, ...)
{
	char reason[256];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(reason, sizeof reason, fmt, ap);
	va_end(ap);
	s->pending_fail[0] = '\0';
	s->pending_halt = 0;
	s->applied[0] = '\0';
	snprintf(s->last_fail, sizeof s->last_fail, "%s", reason);

	int was_up = s->tcp_up, had_scans = s->streaming_seen;
	enum session_state was = s->st;
	close_fd(s);
	s->failures++;
	if (s->outage_since_s < 0)
		s->outage_since_s = now_s;
	double down_s = now_s - s->outage_since_s;
	int booting = down_s < s->cfg.boot_timeout_s && !had_scans;

	unsigned sup = 0;
	if (log_limit_ok(&s->lim_fail, now_s, 3, 60.0, &sup)) {
		if (was_up)
			log_msg(LOG_WARNING, TAG, "[%s] disconnected in %s: %s%s", s->cfg.name,
			        session_state_name(was), reason, sup ? " (repeats suppressed)" : "");
		else
			log_msg(booting ? LOG_NOTICE : LOG_WARNING, TAG, "[%s] %s:%u: %s%s%s", s->cfg.name,
			        s->cfg.host, s->cfg.port, reason,
			        booting ? " (device may be booting)" : "", sup ? " (repeats suppressed)" : "");
	}
	struct results *res = results_of(s);
	if (was_up) {
		if (res)
			results_disconnected(res, rt, s->cfg.name, reason, session_state_name(was));
		if (had_scans)
			cue_disconnected(now_s);
	} else if (s->failures == 1 || down_s == 0.0) {
		/* once per outage: the log already holds the repeats */
		if (res)
			results_error(res, rt, s->cfg.name, reason, s->cfg.host, s->cfg.port);
	}
	pipe_restart(s->pipe, rt, now_s);
	s->streaming_seen = 0;

	/* Jitter only shortens the wait, so the bounds stay [0.75·b, b]. */
	double u = (double)(rng_next(s) >> 8) / (double)(1u << 24);
	double delay = s->backoff_s * (1.0 - 0.25 * u);
	s->backoff_s *= 2.0;
	if (s->backoff_s > SESSION_BACKOFF_MAX_S)
		s->backoff_s = SESSION_BACKOFF_MAX_S;
	set_state(s, SESSION_IDLE, now_s);
	s->deadline_s = now_s + delay;
}

static void fail_later(struct session *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void fail_later(struct session *s, const char *fmt, ...)
{
	if (s->pending_fail[0])
		return;   /* the first reason is the one that matters */
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(s->pending_fail, sizeof s->pending_fail, fmt, ap);
	va_end(ap);
}

/* Stops trying: the port speaks another dialect or the device is not an
 * LMS5xx, so reconnecting cannot help; a new session (restart, or a
 * reload that changes the scanner's entry) tries again. */
static void halt(struct session *s, double now_s, const struct timespec *rt, const char *reason)
{
	s->pending_fail[0] = '\0';
	s->pending_halt = 0;
	s->applied[0] = '\0';
	close_fd(s);
	s->failures++;
	snprintf(s->halt_reason, sizeof s->halt_reason, "%s", reason);
	snprintf(s->last_fail, sizeof s->last_fail, "%s", reason);
	log_msg(LOG_ERR, TAG, "[%s] %s; not reconnecting until lmscald restarts or this scanner's configuration changes", s->cfg.name,
	        reason);
	/* the same record as a connection failure: what halted, and where */
	if (results_of(s))
		results_error(results_of(s), rt, s->cfg.name, reason, s->cfg.host, s->cfg.port);
	pipe_restart(s->pipe, rt, now_s);
	s->streaming_seen = 0;
	set_state(s, SESSION_HALTED, now_s);
	s->deadline_s = -1;
}

/* Acts on a failure noted inside the pipe callback; 1 when there was one. */
static int act_pending(struct session *s, double now_s, const struct timespec *rt)
{
	if (!s->pending_fail[0])
		return 0;
	char why[sizeof s->pending_fail];
	memcpy(why, s->pending_fail, sizeof why);
	if (s->pending_halt)
		halt(s, now_s, rt, why);
	else
		fail(s, now_s, rt, "%s", why);
	return 1;
}

/* Sends what is left of tx; 0, or -1 with pending_fail set. */
static int flush_tx(struct session *s)
{
	while (s->tx_off < s->tx_len) {
		ssize_t w = send(s->fd, s->tx + s->tx_off, s->tx_len - s->tx_off, MSG_NOSIGNAL);
		if (w < 0 && errno == EINTR)
			continue;
		if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
			return 0;     /* POLLOUT will bring us back */
		if (w <= 0) {
			fail_later(s, "send: %s", w < 0 ? strerror(errno) : "no progress");
			return -1;
		}
		s->tx_off += (size_t)w;
	}
	return 0;
}

static void request(struct session *s, ssize_t len, enum cola_kind kind, const char *name, double now_s)
{
	if (len < 0) {
		fail_later(s, "cannot build request %s", name);
		return;
	}
	s->tx_len = (size_t)len;
	s->tx_off = 0;
	s->expect_kind = kind;
	snprintf(s->expect_name, sizeof s->expect_name, "%s", name);
	s->deadline_s = now_s + s->cfg.answer_timeout_s;
	s->bad_frames_at_req = pipe_stats(s->pipe)->bad_frames;
	s->skipped_at_req = pipe_stray_bytes(s->pipe);
	s->rx_at_req = s->rx_bytes;
	flush_tx(s);
}

void session_wanted_datacfg(struct cola_scandatacfg *c)
{
	memset(c, 0, sizeof *c);
	/* LMS5xx firmware selects echoes with FREchoFilter, not with the mask
	 * (docs/cola-b.md §2.2): DIST1 on, echoes follow the filter. */
	c->channel_mask = lms5xx.channel_mask;
	c->remission = 1;
	c->resolution = lms5xx.rssi_16bit;   /* 8-bit RSSI: the only one LMS5xx supports */
	c->time = 1;
	c->output_interval = 1;
}

static uint32_t wanted_resolution(const struct session *s)
{
	if (s->cfg.scan_mode == CFG_SCAN_KEEP && s->device_cfg_known && s->device_cfg.n_sectors > 0)
		return s->device_cfg.sector[0].resolution_1e4deg;
	return (uint32_t)(s->cfg.resolution_deg * 10000.0 + 0.5);
}

/* The request of the row into b; its length, or -1. */
static ssize_t build_request(const struct session *s, const struct state_row *r, uint8_t *b,
                             size_t cap)
{
	switch (r->req) {
	case REQ_NONE:
		break;
	case REQ_LOGIN:
		return cola_req_set_access_mode(b, cap, (int8_t)s->cfg.login_level, s->cfg.password_hash);
	case REQ_PROBE:
		return cola_a_req_ident(b, cap);
	case REQ_READ:
		return cola_req_read(b, cap, r->var);
	case REQ_METHOD:
		return cola_req_method(b, cap, r->var);
	case REQ_SETCFG: {
		struct cola_scancfg c;
		memset(&c, 0, sizeof c);
		c.freq_hz100 = (uint32_t)(s->cfg.frequency_hz * 100.0 + 0.5);
		c.n_sectors = 1;
		c.sector[0].resolution_1e4deg = (uint32_t)(s->cfg.resolution_deg * 10000.0 + 0.5);
		/* The LMS5xx field of view; the sector is cut with LMPoutputRange,
		 * not here (docs/cola-b.md §7). */
		c.sector[0].start_1e4deg = lms5xx.fov_start_1e4deg;
		c.sector[0].stop_1e4deg = lms5xx.fov_stop_1e4deg;
		return cola_req_set_scancfg(b, cap, &c);
	}
	case REQ_SETRANGE: {
		/* The whole field of view: a sector narrowed by a previous
		 * client would hide spheres without any error. */
		struct cola_sector sec = { wanted_resolution(s), lms5xx.fov_start_1e4deg, lms5xx.fov_stop_1e4deg };
		return cola_req_set_output_range(b, cap, &sec);
	}
	case REQ_SETDATA: {
		struct cola_scandatacfg c;
		session_wanted_datacfg(&c);
		return cola_req_set_scandatacfg(b, cap, &c);
	}
	case REQ_ECHO:
		/* first echo, or all of them so that DIST<echo> is in the telegram */
		return cola_req_set_echo_filter(b, cap, lms5xx_echo_filter_for(s->cfg.echo));
	case REQ_SUBSCRIBE:
		return cola_req_scandata_events(b, cap, 1);
	case REQ_UNSUBSCRIBE:
		return cola_req_scandata_events(b, cap, 0);
	}
	return -1;
}

/* Enters st and sends its request. */
static void enter(struct session *s, enum session_state st, double now_s)
{
	const struct state_row *r = row(st);
	set_state(s, st, now_s);
	if (r->req != REQ_NONE) {
		request(s, build_request(s, r, s->tx, sizeof s->tx), r->answer, r->var, now_s);
	} else if (r->wait == WAIT_SCANS) {
		s->expect_name[0] = '\0';
		s->expect_kind = COLA_UNKNOWN;
		s->scans_seen = pipe_stats(s->pipe)->scans;
		/* First scan: the device needs up to a period after sEA (REC:
		 * 223 ms); allow the answer timeout on top of the watchdog. */
		s->deadline_s = now_s + s->cfg.answer_timeout_s + s->cfg.watchdog_scans * pipe_scan_period_s(s->pipe);
	}
}

static enum session_state next_state(const struct session *s, enum session_state st)
{
	const struct state_row *r = row(st);
	if (r->next_keep != SESSION_IDLE && s->cfg.scan_mode != CFG_SCAN_SET)
		return r->next_keep;
	return r->next;
}

static int stop_state(enum session_state st)
{
	return row(st)->wait == WAIT_STOP;
}

static void close_stopped(struct session *s, double now_s)
{
	close_fd(s);
	set_state(s, SESSION_STOPPED, now_s);
	s->deadline_s = -1;
}

/* The next step of an orderly stop, or closed when it is done. */
static void stop_next(struct session *s, double now_s)
{
	enum session_state n = next_state(s, s->st);
	if (n == SESSION_STOPPED || s->fd < 0) {
		close_stopped(s, now_s);
		return;
	}
	double dl = s->deadline_s;     /* one deadline for the whole stop */
	enter(s, n, now_s);
	s->deadline_s = dl;
	if (s->pending_fail[0]) {
		s->pending_fail[0] = '\0';
		close_stopped(s, now_s);
	}
}

static void halt_later(struct session *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void halt_later(struct session *s, const char *fmt, ...)
{
	if (s->pending_fail[0])
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(s->pending_fail, sizeof s->pending_fail, fmt, ap);
	va_end(ap);
	s->pending_halt = 1;
}

static void log_scancfg(const struct session *s, const char *what, const struct cola_scancfg *c)
{
	if (c->n_sectors == 0) {
		log_msg(LOG_INFO, TAG, "[%s] %s: %.2f Hz, no sector", s->cfg.name, what, c->freq_hz100 / 100.0);
		return;
	}
	log_msg(LOG_INFO, TAG, "[%s] %s: %.2f Hz, %.4f° from %.4f° to %.4f°%s", s->cfg.name, what,
	        c->freq_hz100 / 100.0, c->sector[0].resolution_1e4deg / 1e4,
	        c->sector[0].start_1e4deg / 1e4, c->sector[0].stop_1e4deg / 1e4,
	        c->n_sectors > 1 ? " (more sectors)" : "");
}

/* The status byte of an sAN mLMPsetscancfg (its config echo follows). */
static int log_setcfg_answer(struct session *s, const struct cola_msg *m)
{
	struct cola_scancfg c;
	uint8_t status = 0xff;
	if (cola_parse_scancfg(m->args, m->args_len, &status, &c) < 0 && m->args_len < 1)
		return -1;
	if (status != 0)
		log_msg(LOG_WARNING, TAG, "[%s] scan config %.2f Hz / %.4f° refused: %s (%u); keeping the device's",
		        s->cfg.name, s->cfg.frequency_hz, s->cfg.resolution_deg,
		        cola_scancfg_status_name(status), status);
	else
		log_msg(LOG_INFO, TAG, "[%s] scan config %.2f Hz / %.4f° accepted, applied at Run",
		        s->cfg.name, s->cfg.frequency_hz, s->cfg.resolution_deg);
	return 0;
}

/* After Run: the scan config the device applied against what was asked.
 * A device that kept other values streams those; the pipe takes period
 * and geometry from the telegrams, so only the operator needs to know. */
static void check_applied(struct session *s, const struct cola_scancfg *c)
{
	log_scancfg(s, "scan config applied", c);
	if (s->cfg.scan_mode != CFG_SCAN_SET)
		return;
	uint32_t want_f = (uint32_t)(s->cfg.frequency_hz * 100.0 + 0.5);
	uint32_t want_r = (uint32_t)(s->cfg.resolution_deg * 10000.0 + 0.5);
	if (c->freq_hz100 != want_f || c->n_sectors < 1 || c->sector[0].resolution_1e4deg != want_r)
		log_msg(LOG_WARNING, TAG, "[%s] the device applied %.2f Hz / %.4f°, not the requested %.2f Hz / %.4f°",
		        s->cfg.name, c->freq_hz100 / 100.0,
		        c->n_sectors > 0 ? c->sector[0].resolution_1e4deg / 1e4 : 0.0,
		        s->cfg.frequency_hz, s->cfg.resolution_deg);
}

static void check_range(struct session *s, const struct cola_sector *r)
{
	if (r->start_1e4deg > lms5xx.fov_start_1e4deg || r->stop_1e4deg < lms5xx.fov_stop_1e4deg)
		log_msg(LOG_WARNING, TAG, "[%s] the device outputs only %.4f° to %.4f° of the field of view "
		        "(asked %g° to %g°): spheres outside are not seen", s->cfg.name,
		        r->start_1e4deg / 1e4, r->stop_1e4deg / 1e4, lms5xx_fov_start_deg(),
		        lms5xx_fov_stop_deg());
}

static void check_data(struct session *s, const struct cola_scandatacfg *c)
{
	struct cola_scandatacfg w;
	session_wanted_datacfg(&w);
	if (!c->remission)
		log_msg(LOG_WARNING, TAG, "[%s] the device kept RSSI off: fits get no intensity check", s->cfg.name);
	if (!c->time)
		log_msg(LOG_WARNING, TAG, "[%s] the device kept the time block off", s->cfg.name);
	if (c->output_interval != w.output_interval)
		log_msg(LOG_WARNING, TAG, "[%s] the device outputs every %u. scan, not every scan", s->cfg.name,
		        c->output_interval);
	if (!(c->channel_mask & w.channel_mask))
		log_msg(LOG_WARNING, TAG, "[%s] the device kept echo mask 0x%02x: no DIST1", s->cfg.name,
		        c->channel_mask);
}

/* What the device applied, once all read-backs are in: one log line and
 * the STATUS= suffix. */
static void report_applied(struct session *s)
{
	char f[32] = "?", r[48] = "?", d[48] = "?";
	if (s->device_cfg_known && s->device_cfg.n_sectors > 0)
		snprintf(f, sizeof f, "%.2f Hz %.4f°", s->device_cfg.freq_hz100 / 100.0,
		         s->device_cfg.sector[0].resolution_1e4deg / 1e4);
	if (s->device_range_known)
		snprintf(r, sizeof r, "%.4g..%.4g°", s->device_range.start_1e4deg / 1e4,
		         s->device_range.stop_1e4deg / 1e4);
	if (s->device_data_known)
		snprintf(d, sizeof d, "%s%s%s", "DIST", s->device_data.remission ?
		         (s->device_data.resolution ? " RSSI16" : " RSSI8") : " no-RSSI",
		         s->device_data.time ? " time" : "");
	snprintf(s->applied, sizeof s->applied, "%s %s %s%s", f, r, d,
	         s->cfg.echo > 1 ? " all-echoes" : "");
	log_msg(LOG_NOTICE, TAG, "[%s] device applied: %s", s->cfg.name, s->applied);
}

/* The DeviceIdent answer: an LMS5xx, or a halt naming what it is. */
static void check_ident(struct session *s, const struct cola_msg *m)
{
	struct cola_reader r;
	cola_reader_init(&r, m->args, m->args_len);
	if (cola_get_flexstr(&r, s->ident, sizeof s->ident) < 0) {
		s->ident[0] = '\0';
		log_msg(LOG_INFO, TAG, "[%s] DeviceIdent answer of %zu bytes not understood", s->cfg.name,
		        m->args_len);
		return;
	}
	if (!lms5xx_ident_matches(s->ident))
		halt_later(s, "%s:%u is a '%s' (DeviceIdent), not an %s: lmscald drives %s "
		           "scanners only; point scanners[%s].host/port at an LMS511", s->cfg.host,
		           s->cfg.port, s->ident, lms5xx.family, lms5xx.family, s->cfg.name);
	else
		log_msg(LOG_INFO, TAG, "[%s] device '%s'", s->cfg.name, s->ident);
}

/* ---- the answers, one reader per row ------------------------------------ */

static uint8_t status_byte(const struct cola_msg *m)
{
	return m->args_len > 0 ? m->args[0] : 0xff;
}

static int answer_login(struct session *s, const struct cola_msg *m)
{
	uint8_t st8 = status_byte(m);
	if (st8 != 1) {
		fail_later(s, "login at level %d refused (status %u)", s->cfg.login_level, st8);
		return -1;
	}
	return 0;
}

static int answer_probe(struct session *s, const struct cola_msg *m)
{
	(void)m;
	/* a CoLa-B answer to a CoLa-A probe cannot be: this is something
	 * else that frames like CoLa-B */
	fail_later(s, "CoLa-B answer to a CoLa-A probe");
	return -1;
}

static void read_flexstr(const struct cola_msg *m, char *out, size_t cap)
{
	struct cola_reader r;
	cola_reader_init(&r, m->args, m->args_len);
	if (cola_get_flexstr(&r, out, cap) < 0)
		out[0] = '\0';
}

static int answer_firmware(struct session *s, const struct cola_msg *m)
{
	read_flexstr(m, s->firmware, sizeof s->firmware);
	return 0;
}

static int answer_ident(struct session *s, const struct cola_msg *m)
{
	check_ident(s, m);
	return s->pending_fail[0] ? -1 : 0;
}

static int answer_serial(struct session *s, const struct cola_msg *m)
{
	read_flexstr(m, s->serial, sizeof s->serial);
	return 0;
}

static int answer_setcfg(struct session *s, const struct cola_msg *m)
{
	if (log_setcfg_answer(s, m) < 0) {
		fail_later(s, "short mLMPsetscancfg answer");
		return -1;
	}
	return 0;
}

/* LMPscancfg, before Run (what the device has) or after it (what it
 * applied). */
static void read_scancfg(struct session *s, const struct cola_msg *m, int after_run)
{
	struct cola_scancfg c;
	if (cola_parse_scancfg(m->args, m->args_len, NULL, &c) == 0) {
		s->device_cfg = c;
		s->device_cfg_known = 1;
		if (after_run)
			check_applied(s, &c);
		else
			log_scancfg(s, "device scan config", &c);
	} else {
		log_msg(LOG_WARNING, TAG, "[%s] LMPscancfg answer of %zu bytes not understood", s->cfg.name,
		        m->args_len);
	}
}

static int answer_scancfg(struct session *s, const struct cola_msg *m)
{
	read_scancfg(s, m, 0);
	return 0;
}

static int answer_readback(struct session *s, const struct cola_msg *m)
{
	read_scancfg(s, m, 1);
	return 0;
}

static int answer_range(struct session *s, const struct cola_msg *m)
{
	if (cola_parse_output_range(m->args, m->args_len, &s->device_range) == 0) {
		s->device_range_known = 1;
		check_range(s, &s->device_range);
	} else {
		log_msg(LOG_WARNING, TAG, "[%s] LMPoutputRange answer of %zu bytes not understood",
		        s->cfg.name, m->args_len);
	}
	return 0;
}

static int answer_data(struct session *s, const struct cola_msg *m)
{
	if (cola_parse_scandatacfg(m->args, m->args_len, &s->device_data) == 0) {
		s->device_data_known = 1;
		check_data(s, &s->device_data);
	} else {
		log_msg(LOG_WARNING, TAG, "[%s] LMDscandatacfg answer of %zu bytes not understood",
		        s->cfg.name, m->args_len);
	}
	report_applied(s);
	return 0;
}

static int answer_startmeas(struct session *s, const struct cola_msg *m)
{
	uint8_t st8 = status_byte(m);
	if (st8 != 0) {
		fail_later(s, "LMCstartmeas refused (status %u)", st8);
		return -1;
	}
	return 0;
}

static int answer_run(struct session *s, const struct cola_msg *m)
{
	uint8_t st8 = status_byte(m);
	if (st8 != 1)   /* docs/cola-b.md §7: 1 = success; 0 seen in a manual */
		log_msg(LOG_WARNING, TAG, "[%s] Run answered %u; waiting for scans anyway", s->cfg.name, st8);
	return 0;
}

static int answer_subscribe(struct session *s, const struct cola_msg *m)
{
	(void)m;
	log_msg(LOG_INFO, TAG, "[%s] scan stream requested", s->cfg.name);
	return 0;
}

/* The pipe's callback: one answer telegram, classified by the row of the
 * state it came in. */
static void on_msg(void *user, const struct cola_msg *m, double now_s)
{
	struct session *s = user;
	if (s->pending_fail[0] || s->fd < 0)
		return;
	const struct state_row *r = row(s->st);
	if (r->req == REQ_NONE) {
		log_msg(LOG_DEBUG, TAG, "[%s] unsolicited %s %s ignored", s->cfg.name, cola_kind_str(m->kind), m->name);
		return;
	}
	/* The completion of an asynchronous mLMPsetscancfg, whenever it comes. */
	if (s->setcfg_async && m->kind == COLA_SAN && !strcmp(m->name, "mLMPsetscancfg")) {
		if (log_setcfg_answer(s, m) < 0)
			log_msg(LOG_WARNING, TAG, "[%s] short late mLMPsetscancfg answer ignored", s->cfg.name);
		return;
	}
	if (r->wait == WAIT_STOP) {
		/* Whatever the answer, the stop goes on: nothing is left to
		 * protect. */
		stop_next(s, now_s);
		return;
	}
	if (m->kind == COLA_SFA) {
		if (r->optional) {
			log_msg(r->optional, TAG, "[%s] %s not supported: sFA %u %s",
			        s->cfg.name, s->expect_name, m->error_code, cola_error_name(m->error_code));
			if (r->on_refused)
				r->on_refused(s);
			enter(s, next_state(s, s->st), now_s);
			return;
		}
		fail_later(s, "sFA %u (%s) to %s", m->error_code, cola_error_name(m->error_code), s->expect_name);
		return;
	}
	int named = strcmp(m->name, s->expect_name) == 0;
	if (m->kind == COLA_SMA && named && r->method != NOT_A_METHOD) {
		if (r->method == METHOD_AT_RUN) {
			s->setcfg_async = 1;
			log_msg(LOG_INFO, TAG, "[%s] scan config %.2f Hz / %.4f° accepted (sMA): applied at Run, "
			        "read back after it", s->cfg.name, s->cfg.frequency_hz, s->cfg.resolution_deg);
			enter(s, next_state(s, s->st), now_s);
			return;
		}
		/* accepted and running: its sAN follows */
		log_msg(LOG_INFO, TAG, "[%s] %s accepted (sMA), waiting for its completion", s->cfg.name,
		        s->expect_name);
		s->deadline_s = now_s + s->cfg.answer_timeout_s;
		return;
	}
	if (m->kind != s->expect_kind || !named) {
		fail_later(s, "unexpected answer '%s %s' (%zu argument bytes) to %s %s", cola_kind_str(m->kind),
		           m->name, m->args_len, r->req == REQ_PROBE ? "probe" :
		           cola_kind_str(s->expect_kind == COLA_SAN ? COLA_SMN : s->expect_kind == COLA_SWA ?
		           COLA_SWN : s->expect_kind == COLA_SEA ? COLA_SEN : COLA_SRN), s->expect_name);
		return;
	}
	if (r->on_answer && r->on_answer(s, m) < 0)
		return;
	enter(s, next_state(s, s->st), now_s);
}

void session_init(struct session *s, const struct cfg_scanner *c, struct pipe *p,
                  struct results *res, double now_s)
{
	memset(s, 0, sizeof *s);
	s->cfg = *c;
	s->pipe = p;
	s->results = res;
	pipe_on_answer(p, on_msg, s);
	s->fd = -1;
	s->st = SESSION_IDLE;
	s->deadline_s = now_s;
	s->backoff_s = SESSION_BACKOFF_MIN_S;
	s->outage_since_s = -1;
	s->rate_t0_s = now_s;
	uint32_t h = 2166136261u;
	for (const char *q = c->name; *q; q++)
		h = (h ^ (uint8_t)*q) * 16777619u;
	s->rng = h ^ (uint32_t)getpid();
	s->rec.fd = -1;
	if (c->record[0] && rec_open(&s->rec, c->record) < 0)
		log_msg(LOG_ERR, TAG, "[%s] record %s: %s; not recording", c->name, c->record, strerror(errno));
}

void session_fini(struct session *s)
{
	close_fd(s);
	rec_close(&s->rec);
	s->st = SESSION_STOPPED;
	s->deadline_s = -1;
}

static void on_connected(struct session *s, double now_s, const struct timespec *rt)
{
	int one = 1;
	setsockopt(s->fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
	setsockopt(s->fd, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof one);
	s->tcp_up = 1;
	s->connects++;
	s->streaming_seen = 0;
	s->firmware[0] = s->serial[0] = s->ident[0] = s->applied[0] = '\0';
	s->setcfg_async = 0;
	s->device_cfg_known = s->device_range_known = s->device_data_known = 0;
	unsigned sup = 0;
	if (log_limit_ok(&s->lim_conn, now_s, 3, 60.0, &sup))
		log_msg(LOG_INFO, TAG, "[%s] connected to %s:%u%s", s->cfg.name, s->cfg.host, s->cfg.port,
		        sup ? " (repeats suppressed)" : "");
	if (results_of(s))
		results_connected(results_of(s), rt, s->cfg.name, s->cfg.host, s->cfg.port);
	enter(s, SESSION_LOGIN, now_s);
}

static void start_connect(struct session *s, double now_s, const struct timespec *rt)
{
	/* A name is looked up off the loop (resolve.h): until the answer is
	 * there, stay idle and ask again shortly. */
	struct sockaddr_storage sa;
	socklen_t salen = 0;
	char why[128];
	int rc = resolve_get(s->cfg.host, s->cfg.port, s->cfg.connect_timeout_s, now_s,
	                     &sa, &salen, why, sizeof why);
	if (rc == 0) {
		s->deadline_s = now_s + RESOLVE_POLL_S;
		return;
	}
	if (rc < 0) {
		fail(s, now_s, rt, "cannot resolve %s: %s", s->cfg.host, why);
		return;
	}
	s->fd = socket(sa.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (s->fd < 0) {
		fail(s, now_s, rt, "socket: %s", strerror(errno));
		return;
	}
	rc = connect(s->fd, (const struct sockaddr *)&sa, salen);
	int err = errno;
	set_state(s, SESSION_CONNECTING, now_s);
	s->deadline_s = now_s + s->cfg.connect_timeout_s;
	if (rc == 0) {
		on_connected(s, now_s, rt);
	} else if (err != EINPROGRESS) {
		fail(s, now_s, rt, "connect: %s", strerror(err));
	}
	if (s->pending_fail[0])
		fail(s, now_s, rt, "%s", s->pending_fail);
}

int session_pollfd(const struct session *s, short *events)
{
	if (s->fd < 0)
		return -1;
	*events = POLLIN;
	if (s->st == SESSION_CONNECTING || s->tx_off < s->tx_len)
		*events |= POLLOUT;
	return s->fd;
}

static void device_event(struct session *s, const struct timespec *rt)
{
	const struct lmd_scan *sc = pipe_last_scan(s->pipe);
	const struct lmd_channel *d = sc->n_ch16 > 0 ? &sc->ch16[0] : NULL;
	const struct results_device dev = {
		.firmware = s->firmware, .serial = s->serial,
		.scan_serial = sc->serial_number, .frequency_hz = sc->scan_freq_hz100 / 100.0,
		.points = d ? d->count : 0,
		.start_deg = d ? d->start_1e4deg / 1e4 : 0.0, .step_deg = d ? d->step_1e4deg / 1e4 : 0.0,
	};
	if (results_of(s))
		results_device(results_of(s), rt, s->cfg.name, &dev);
	/* log_msg escapes the device's strings (log.h): one journal line whatever they hold */
	log_msg(LOG_NOTICE, TAG, "[%s] streaming: firmware '%s', serial %" PRIu32 ", %.2f Hz, %u points from %.4f° by %.4f°",
	        s->cfg.name, s->firmware, sc->serial_number, sc->scan_freq_hz100 / 100.0,
	        d ? d->count : 0, d ? d->start_1e4deg / 1e4 : 0.0, d ? d->step_1e4deg / 1e4 : 0.0);
}

/* The answer to the CoLa-A probe: any CoLa-A telegram shows the dialect;
 * the name, when there, says which device it is (proto/cola_a.h reads
 * the bytes). */
static void check_cola_a(struct session *s, const uint8_t *p, size_t n)
{
	char dev[48];
	if (!cola_a_find_answer(p, n, dev, sizeof dev))
		return;
	halt_later(s, "%s:%u speaks CoLa-A (ASCII)%s%s%s, lmscald speaks CoLa-B: use the device's "
	           "CoLa-B port (%u) or set its host port to CoLa-B in SOPAS (EIHstCola)", s->cfg.host,
	           s->cfg.port, dev[0] ? ": a '" : "", dev, dev[0] ? "'" : "", (unsigned)lms5xx.port_cola_b);
}

void session_io(struct session *s, short revents, double now_s, const struct timespec *now_rt)
{
	/* One read takes up to ~18 LMS511 scans; a bounded number of reads
	 * per call keeps one busy scanner from starving the others. */
	static uint8_t buf[65536];
	if (s->fd < 0)
		return;
	if (s->st == SESSION_CONNECTING) {
		if (!(revents & (POLLOUT | POLLERR | POLLHUP)))
			return;
		int err = 0;
		socklen_t len = sizeof err;
		if (getsockopt(s->fd, SOL_SOCKET, SO_ERROR, &err, &len) < 0)
			err = errno;
		if (err) {
			fail(s, now_s, now_rt, "connect: %s", strerror(err));
			return;
		}
		on_connected(s, now_s, now_rt);
	} else {
		if ((revents & POLLOUT) && s->tx_off < s->tx_len)
			flush_tx(s);
		if (revents & (POLLIN | POLLERR | POLLHUP)) {
			for (int i = 0; i < 4 && s->fd >= 0 && !s->pending_fail[0]; i++) {
				ssize_t r = read(s->fd, buf, sizeof buf);
				if (r < 0 && errno == EINTR)
					continue;
				if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
					break;
				if (r < 0) {
					fail_later(s, "read: %s", strerror(errno));
					break;
				}
				if (r == 0) {
					if (s->st == SESSION_STOPPING) {
						close_fd(s);
						set_state(s, SESSION_STOPPED, now_s);
						s->deadline_s = -1;
						return;
					}
					fail_later(s, "connection closed by the device");
					break;
				}
				rec_write(&s->rec, buf, (size_t)r);
				s->rx_bytes += (uint64_t)r;
				if (s->st == SESSION_PROBE_COLA_A)
					check_cola_a(s, buf, (size_t)r);
				pipe_feed(s->pipe, buf, (size_t)r, now_s, now_rt);
				if ((size_t)r < sizeof buf)
					break;
			}
		}
	}
	if (act_pending(s, now_s, now_rt))
		return;
	if (s->st == SESSION_STREAMING && pipe_stats(s->pipe)->scans != s->scans_seen) {
		s->scans_seen = pipe_stats(s->pipe)->scans;
		s->last_scan_s = now_s;
		s->deadline_s = now_s + s->cfg.watchdog_scans * pipe_scan_period_s(s->pipe);
		if (!s->streaming_seen) {
			s->streaming_seen = 1;
			s->backoff_s = SESSION_BACKOFF_MIN_S;
			s->outage_since_s = -1;
			device_event(s, now_rt);
		}
	}
}

void session_timer(struct session *s, double now_s, const struct timespec *now_rt)
{
	if (s->deadline_s < 0 || now_s < s->deadline_s)
		return;
	const struct state_row *r = row(s->st);
	switch (r->wait) {
	case WAIT_BACKOFF:
		start_connect(s, now_s, now_rt);
		break;
	case WAIT_CONNECT:
		fail(s, now_s, now_rt, "connect timed out after %.1f s", s->cfg.connect_timeout_s);
		break;
	case WAIT_SCANS:
		if (s->streaming_seen)
			fail(s, now_s, now_rt, "no scan for %d periods (%.2f s): stream stalled",
			     s->cfg.watchdog_scans, now_s - s->last_scan_s);
		else
			fail(s, now_s, now_rt, "no scan within %.1f s of subscribing", now_s - s->state_since_s);
		break;
	case WAIT_STOP:
		close_stopped(s, now_s);
		break;
	case WAIT_NONE:
		s->deadline_s = -1;
		break;
	case WAIT_ANSWER: {
		if (r->probe_if_silent && s->rx_bytes == s->rx_at_req) {
			/* Not a CoLa-B frame back: a CoLa-A port does not answer
			 * CoLa-B at all (docs/cola-b.md §2.4).  Ask once in CoLa-A. */
			log_msg(LOG_INFO, TAG, "[%s] no answer to %s within %.1f s: probing for CoLa-A",
			        s->cfg.name, s->expect_name, s->cfg.answer_timeout_s);
			enter(s, SESSION_PROBE_COLA_A, now_s);
			act_pending(s, now_s, now_rt);
			break;
		}
		char why[96] = "";
		uint64_t bad = pipe_stats(s->pipe)->bad_frames - s->bad_frames_at_req;
		uint64_t stray = pipe_stray_bytes(s->pipe) - s->skipped_at_req;
		if (bad || stray)
			snprintf(why, sizeof why, " (received %" PRIu64 " unparsable telegrams, %" PRIu64
			         " stray bytes: not CoLa-B)", bad, stray);
		if (r->req == REQ_PROBE)
			fail(s, now_s, now_rt, "no answer to SetAccessMode (CoLa-B) nor to a CoLa-A probe within "
			     "%.1f s each%s", s->cfg.answer_timeout_s, why);
		else
			fail(s, now_s, now_rt, "no answer to %s within %.1f s%s", s->expect_name,
			     s->cfg.answer_timeout_s, why);
		break;
	}
	}
}

double session_deadline(const struct session *s)
{
	return s->deadline_s;
}

void session_stop(struct session *s, double now_s, const struct timespec *now_rt)
{
	if (s->st == SESSION_STOPPED || stop_state(s->st))
		return;
	pipe_restart(s->pipe, now_rt, now_s);
	if (s->tcp_up) {
		if (results_of(s))
			results_disconnected(results_of(s), now_rt, s->cfg.name, "daemon stopping", NULL);
		s->tcp_up = 0;
	}
	if (s->fd >= 0 && s->st >= SESSION_LOGIN && s->st != SESSION_PROBE_COLA_A &&
	    s->st != SESSION_HALTED && s->tx_off >= s->tx_len) {
		/* unsubscribe, then log in again to stop the measurement */
		enter(s, SESSION_STOPPING, now_s);
		s->deadline_s = now_s + SESSION_STOP_WAIT_S;
		if (!s->pending_fail[0])
			return;
	}
	s->pending_fail[0] = '\0';
	s->pending_halt = 0;
	close_stopped(s, now_s);
}

int session_halted(const struct session *s)
{
	return s->st == SESSION_HALTED;
}

int session_stopped(const struct session *s)
{
	return s->st == SESSION_STOPPED;
}

void session_status(struct session *s, double now_s, char *buf, size_t cap)
{
	double dt = now_s - s->rate_t0_s;
	if (dt >= 1.0) {
		s->scans_per_s = (double)(pipe_stats(s->pipe)->scans - s->rate_scans0) / dt;
		s->rate_scans0 = pipe_stats(s->pipe)->scans;
		s->rate_t0_s = now_s;
	}
	int locked = 0;
	int n = pipe_tracks(s->pipe, &locked);
	if (s->st == SESSION_STREAMING)
		snprintf(buf, cap, "%s: streaming %.1f scans/s, %d spheres (%d locked)%s%s", s->cfg.name,
		         s->scans_per_s, n, locked, s->applied[0] ? ", device " : "", s->applied);
	else if (s->st == SESSION_HALTED) {
		/* The reason can quote the device (DeviceIdent): a newline in it
		 * would start a notify assignment of the device's choosing. */
		int head = snprintf(buf, cap, "%s: halted: ", s->cfg.name);
		if (head >= 0 && (size_t)head < cap)
			log_sanitize(buf + head, cap - (size_t)head, s->halt_reason);
	}
	else if (s->st == SESSION_IDLE)
		snprintf(buf, cap, "%s: disconnected, retry in %.1f s", s->cfg.name,
		         s->deadline_s > now_s ? s->deadline_s - now_s : 0.0);
	else
		snprintf(buf, cap, "%s: %s", s->cfg.name, session_state_name(s->st));
}
