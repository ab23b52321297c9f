/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * session.c — per-scanner CoLa-B state machine (session.h).
 *
 * Failures found while the pipe is delivering telegrams are only noted
 * (pending_fail) and acted on after pipe_feed returns: a failure restarts
 * the pipe, which must not happen under its own feet.
 */
#include "session.h"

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
#include "beep.h"
#include "cola_a.h"
#include "lms5xx.h"
#include "resolve.h"
#include "results.h"

#define TAG "session"

static const char *const state_names[] = {
	[SESSION_IDLE] = "idle", [SESSION_CONNECTING] = "connecting",
	[SESSION_LOGIN] = "login", [SESSION_PROBE_COLA_A] = "probe-cola-a",
	[SESSION_FIRMWARE] = "firmware", [SESSION_IDENT] = "deviceident",
	[SESSION_SERIAL] = "serial", [SESSION_SETCFG] = "setscancfg",
	[SESSION_READCFG] = "scancfg", [SESSION_SETRANGE] = "outputrange",
	[SESSION_SETDATA] = "scandatacfg", [SESSION_ECHO] = "echofilter",
	[SESSION_STARTMEAS] = "startmeas", [SESSION_RUN] = "run",
	[SESSION_READBACK] = "scancfg-readback", [SESSION_READRANGE] = "outputrange-readback",
	[SESSION_READDATA] = "scandatacfg-readback",
	[SESSION_SUBSCRIBE] = "subscribe", [SESSION_STREAMING] = "streaming",
	[SESSION_STOPPING] = "stopping", [SESSION_STOP_LOGIN] = "stop-login",
	[SESSION_STOP_MEAS] = "stopmeas", [SESSION_HALTED] = "halted",
	[SESSION_STOPPED] = "stopped",
};

const char *session_state_name(enum session_state st)
{
	if ((unsigned)st < sizeof state_names / sizeof state_names[0] && state_names[st])
		return state_names[st];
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
	return s->pipe->ctx->results;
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
		if (had_scans && s->pipe->ctx->beep)
			beep_play(s->pipe->ctx->beep, BEEP_DISCONNECTED, now_s);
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
	s->bad_frames_at_req = s->pipe->st.bad_frames;
	s->skipped_at_req = s->pipe->def.skipped_bytes;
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

/* Enters st and sends its request. */
static void enter(struct session *s, enum session_state st, double now_s)
{
	set_state(s, st, now_s);
	uint8_t *b = s->tx;
	size_t cap = sizeof s->tx;
	switch (st) {
	case SESSION_LOGIN:
	case SESSION_STOP_LOGIN:
		request(s, cola_req_set_access_mode(b, cap, (int8_t)s->cfg.login_level, s->cfg.password_hash),
		        COLA_SAN, "SetAccessMode", now_s);
		break;
	case SESSION_PROBE_COLA_A:
		request(s, cola_a_req_ident(b, cap), COLA_SRA, "DeviceIdent", now_s);
		break;
	case SESSION_FIRMWARE:
		request(s, cola_req_read(b, cap, "FirmwareVersion"), COLA_SRA, "FirmwareVersion", now_s);
		break;
	case SESSION_IDENT:
		request(s, cola_req_read(b, cap, "DeviceIdent"), COLA_SRA, "DeviceIdent", now_s);
		break;
	case SESSION_SERIAL:
		request(s, cola_req_read(b, cap, "SerialNumber"), COLA_SRA, "SerialNumber", now_s);
		break;
	case SESSION_SETCFG: {
		struct cola_scancfg c;
		memset(&c, 0, sizeof c);
		c.freq_hz100 = (uint32_t)(s->cfg.frequency_hz * 100.0 + 0.5);
		c.n_sectors = 1;
		c.sector[0].resolution_1e4deg = (uint32_t)(s->cfg.resolution_deg * 10000.0 + 0.5);
		/* The LMS5xx field of view; the sector is cut with LMPoutputRange,
		 * not here (docs/cola-b.md §7). */
		c.sector[0].start_1e4deg = lms5xx.fov_start_1e4deg;
		c.sector[0].stop_1e4deg = lms5xx.fov_stop_1e4deg;
		request(s, cola_req_set_scancfg(b, cap, &c), COLA_SAN, "mLMPsetscancfg", now_s);
		break;
	}
	case SESSION_READCFG:
	case SESSION_READBACK:
		request(s, cola_req_read(b, cap, "LMPscancfg"), COLA_SRA, "LMPscancfg", now_s);
		break;
	case SESSION_SETRANGE: {
		/* The whole field of view: a sector narrowed by a previous
		 * client would hide spheres without any error. */
		struct cola_sector r = { wanted_resolution(s), lms5xx.fov_start_1e4deg, lms5xx.fov_stop_1e4deg };
		request(s, cola_req_set_output_range(b, cap, &r), COLA_SWA, "LMPoutputRange", now_s);
		break;
	}
	case SESSION_READRANGE:
		request(s, cola_req_read(b, cap, "LMPoutputRange"), COLA_SRA, "LMPoutputRange", now_s);
		break;
	case SESSION_SETDATA: {
		struct cola_scandatacfg c;
		session_wanted_datacfg(&c);
		request(s, cola_req_set_scandatacfg(b, cap, &c), COLA_SWA, "LMDscandatacfg", now_s);
		break;
	}
	case SESSION_READDATA:
		request(s, cola_req_read(b, cap, "LMDscandatacfg"), COLA_SRA, "LMDscandatacfg", now_s);
		break;
	case SESSION_ECHO:
		/* first echo, or all of them so that DIST<echo> is in the telegram */
		request(s, cola_req_set_echo_filter(b, cap, lms5xx_echo_filter_for(s->cfg.echo)), COLA_SWA,
		        "FREchoFilter", now_s);
		break;
	case SESSION_STARTMEAS:
		request(s, cola_req_method(b, cap, "LMCstartmeas"), COLA_SAN, "LMCstartmeas", now_s);
		break;
	case SESSION_STOP_MEAS:
		request(s, cola_req_method(b, cap, "LMCstopmeas"), COLA_SAN, "LMCstopmeas", now_s);
		break;
	case SESSION_RUN:
		request(s, cola_req_method(b, cap, "Run"), COLA_SAN, "Run", now_s);
		break;
	case SESSION_SUBSCRIBE:
		request(s, cola_req_scandata_events(b, cap, 1), COLA_SEA, "LMDscandata", now_s);
		break;
	case SESSION_STREAMING:
		s->expect_name[0] = '\0';
		s->expect_kind = COLA_UNKNOWN;
		s->scans_seen = s->pipe->st.scans;
		/* First scan: the device needs up to a period after sEA (REC:
		 * 223 ms); allow the answer timeout on top of the watchdog. */
		s->deadline_s = now_s + s->cfg.answer_timeout_s + s->cfg.watchdog_scans * s->pipe->period_s;
		break;
	default:
		break;
	}
}

static enum session_state next_state(const struct session *s, enum session_state st)
{
	switch (st) {
	case SESSION_LOGIN:     return SESSION_FIRMWARE;
	case SESSION_FIRMWARE:  return SESSION_IDENT;
	case SESSION_IDENT:     return SESSION_SERIAL;
	case SESSION_SERIAL:    return s->cfg.scan_mode == CFG_SCAN_SET ? SESSION_SETCFG : SESSION_READCFG;
	/* The device applies a new scan config at Run (sAN or sMA alike):
	 * reading it now would report the old one; it is read after Run. */
	case SESSION_SETCFG:    return SESSION_SETRANGE;
	case SESSION_READCFG:   return SESSION_SETRANGE;
	case SESSION_SETRANGE:  return SESSION_SETDATA;
	case SESSION_SETDATA:   return SESSION_ECHO;
	case SESSION_ECHO:      return SESSION_STARTMEAS;
	case SESSION_STARTMEAS: return SESSION_RUN;
	case SESSION_RUN:       return SESSION_READBACK;
	case SESSION_READBACK:  return SESSION_READRANGE;
	case SESSION_READRANGE: return SESSION_READDATA;
	case SESSION_READDATA:  return SESSION_SUBSCRIBE;
	case SESSION_SUBSCRIBE: return SESSION_STREAMING;
	case SESSION_STOPPING:  return SESSION_STOP_LOGIN;
	case SESSION_STOP_LOGIN: return SESSION_STOP_MEAS;
	case SESSION_STOP_MEAS: return SESSION_STOPPED;
	default:                return st;
	}
}

/* Requests the session can do without: an sFA moves on. */
static int optional_state(enum session_state st)
{
	return st == SESSION_FIRMWARE || st == SESSION_IDENT || st == SESSION_SERIAL ||
	       st == SESSION_READCFG || st == SESSION_READBACK || st == SESSION_READRANGE ||
	       st == SESSION_READDATA || st == SESSION_ECHO;
}

static int stop_state(enum session_state st)
{
	return st == SESSION_STOPPING || st == SESSION_STOP_LOGIN || st == SESSION_STOP_MEAS;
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

static int is_method(enum session_state st)
{
	return st == SESSION_LOGIN || st == SESSION_SETCFG || st == SESSION_STARTMEAS ||
	       st == SESSION_RUN || st == SESSION_STOP_LOGIN || st == SESSION_STOP_MEAS;
}

/* The pipe's callback: one answer telegram. */
static void on_msg(void *user, const struct cola_msg *m, double now_s)
{
	struct session *s = user;
	if (s->pending_fail[0] || s->fd < 0)
		return;
	if (s->st == SESSION_STREAMING || s->st < SESSION_LOGIN || s->st == SESSION_HALTED ||
	    s->st == SESSION_STOPPED) {
		log_msg(LOG_DEBUG, TAG, "[%s] unsolicited %s %s ignored", s->cfg.name, cola_kind_str(m->kind), m->name);
		return;
	}
	/* The completion of an asynchronous mLMPsetscancfg, whenever it comes. */
	if (s->setcfg_async && m->kind == COLA_SAN && !strcmp(m->name, "mLMPsetscancfg")) {
		if (log_setcfg_answer(s, m) < 0)
			log_msg(LOG_WARNING, TAG, "[%s] short late mLMPsetscancfg answer ignored", s->cfg.name);
		return;
	}
	if (stop_state(s->st)) {
		/* Whatever the answer, the stop goes on: nothing is left to
		 * protect. */
		stop_next(s, now_s);
		return;
	}
	if (m->kind == COLA_SFA) {
		if (optional_state(s->st)) {
			log_msg(s->st == SESSION_ECHO ? LOG_WARNING : LOG_INFO, TAG, "[%s] %s not supported: sFA %u %s",
			        s->cfg.name, s->expect_name, m->error_code, cola_error_name(m->error_code));
			if (s->st == SESSION_READDATA)
				report_applied(s);
			enter(s, next_state(s, s->st), now_s);
			return;
		}
		fail_later(s, "sFA %u (%s) to %s", m->error_code, cola_error_name(m->error_code), s->expect_name);
		return;
	}
	int named = strcmp(m->name, s->expect_name) == 0;
	if (m->kind == COLA_SMA && named && is_method(s->st)) {
		if (s->st == SESSION_SETCFG) {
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
		           m->name, m->args_len, s->st == SESSION_PROBE_COLA_A ? "probe" :
		           cola_kind_str(s->expect_kind == COLA_SAN ? COLA_SMN : s->expect_kind == COLA_SWA ?
		           COLA_SWN : s->expect_kind == COLA_SEA ? COLA_SEN : COLA_SRN), s->expect_name);
		return;
	}
	uint8_t st8 = m->args_len > 0 ? m->args[0] : 0xff;
	struct cola_reader r;
	switch (s->st) {
	case SESSION_LOGIN:
		if (st8 != 1) {
			fail_later(s, "login at level %d refused (status %u)", s->cfg.login_level, st8);
			return;
		}
		break;
	case SESSION_PROBE_COLA_A:
		/* a CoLa-B answer to a CoLa-A probe cannot be: this is
		 * something else that frames like CoLa-B */
		fail_later(s, "CoLa-B answer to a CoLa-A probe");
		return;
	case SESSION_FIRMWARE:
		cola_reader_init(&r, m->args, m->args_len);
		if (cola_get_flexstr(&r, s->firmware, sizeof s->firmware) < 0)
			s->firmware[0] = '\0';
		break;
	case SESSION_IDENT:
		check_ident(s, m);
		if (s->pending_fail[0])
			return;
		break;
	case SESSION_SERIAL:
		cola_reader_init(&r, m->args, m->args_len);
		if (cola_get_flexstr(&r, s->serial, sizeof s->serial) < 0)
			s->serial[0] = '\0';
		break;
	case SESSION_SETCFG:
		if (log_setcfg_answer(s, m) < 0) {
			fail_later(s, "short mLMPsetscancfg answer");
			return;
		}
		break;
	case SESSION_READCFG:
	case SESSION_READBACK: {
		struct cola_scancfg c;
		if (cola_parse_scancfg(m->args, m->args_len, NULL, &c) == 0) {
			s->device_cfg = c;
			s->device_cfg_known = 1;
			if (s->st == SESSION_READBACK)
				check_applied(s, &c);
			else
				log_scancfg(s, "device scan config", &c);
		} else {
			log_msg(LOG_WARNING, TAG, "[%s] LMPscancfg answer of %zu bytes not understood", s->cfg.name,
			        m->args_len);
		}
		break;
	}
	case SESSION_READRANGE:
		if (cola_parse_output_range(m->args, m->args_len, &s->device_range) == 0) {
			s->device_range_known = 1;
			check_range(s, &s->device_range);
		} else {
			log_msg(LOG_WARNING, TAG, "[%s] LMPoutputRange answer of %zu bytes not understood",
			        s->cfg.name, m->args_len);
		}
		break;
	case SESSION_READDATA:
		if (cola_parse_scandatacfg(m->args, m->args_len, &s->device_data) == 0) {
			s->device_data_known = 1;
			check_data(s, &s->device_data);
		} else {
			log_msg(LOG_WARNING, TAG, "[%s] LMDscandatacfg answer of %zu bytes not understood",
			        s->cfg.name, m->args_len);
		}
		report_applied(s);
		break;
	case SESSION_SETRANGE:
	case SESSION_SETDATA:
	case SESSION_ECHO:
		break;
	case SESSION_STARTMEAS:
		if (st8 != 0) {
			fail_later(s, "LMCstartmeas refused (status %u)", st8);
			return;
		}
		break;
	case SESSION_RUN:
		if (st8 != 1)   /* docs/cola-b.md §7: 1 = success; 0 seen in a manual */
			log_msg(LOG_WARNING, TAG, "[%s] Run answered %u; waiting for scans anyway", s->cfg.name, st8);
		break;
	case SESSION_SUBSCRIBE:
		log_msg(LOG_INFO, TAG, "[%s] scan stream requested", s->cfg.name);
		break;
	default:
		return;
	}
	enter(s, next_state(s, s->st), now_s);
}

void session_init(struct session *s, const struct cfg_scanner *c, struct pipe *p, double now_s)
{
	memset(s, 0, sizeof *s);
	s->cfg = *c;
	s->pipe = p;
	p->on_msg = on_msg;
	p->user = s;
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
	const struct lmd_scan *sc = &s->pipe->scan;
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
	if (s->st == SESSION_STREAMING && s->pipe->st.scans != s->scans_seen) {
		s->scans_seen = s->pipe->st.scans;
		s->last_scan_s = now_s;
		s->deadline_s = now_s + s->cfg.watchdog_scans * s->pipe->period_s;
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
	switch (s->st) {
	case SESSION_IDLE:
		start_connect(s, now_s, now_rt);
		break;
	case SESSION_CONNECTING:
		fail(s, now_s, now_rt, "connect timed out after %.1f s", s->cfg.connect_timeout_s);
		break;
	case SESSION_STREAMING:
		if (s->streaming_seen)
			fail(s, now_s, now_rt, "no scan for %d periods (%.2f s): stream stalled",
			     s->cfg.watchdog_scans, now_s - s->last_scan_s);
		else
			fail(s, now_s, now_rt, "no scan within %.1f s of subscribing", now_s - s->state_since_s);
		break;
	case SESSION_STOPPING:
	case SESSION_STOP_LOGIN:
	case SESSION_STOP_MEAS:
		close_stopped(s, now_s);
		break;
	case SESSION_STOPPED:
	case SESSION_HALTED:
		s->deadline_s = -1;
		break;
	case SESSION_LOGIN:
		if (s->rx_bytes == s->rx_at_req) {
			/* Not a CoLa-B frame back: a CoLa-A port does not answer
			 * CoLa-B at all (docs/cola-b.md §2.4).  Ask once in CoLa-A. */
			log_msg(LOG_INFO, TAG, "[%s] no answer to SetAccessMode within %.1f s: probing for CoLa-A",
			        s->cfg.name, s->cfg.answer_timeout_s);
			enter(s, SESSION_PROBE_COLA_A, now_s);
			act_pending(s, now_s, now_rt);
			break;
		}
		/* fall through */
	default: {
		char why[96] = "";
		uint64_t bad = s->pipe->st.bad_frames - s->bad_frames_at_req;
		uint64_t stray = s->pipe->def.skipped_bytes - s->skipped_at_req;
		if (bad || stray)
			snprintf(why, sizeof why, " (received %" PRIu64 " unparsable telegrams, %" PRIu64
			         " stray bytes: not CoLa-B)", bad, stray);
		if (s->st == SESSION_PROBE_COLA_A)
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
		request(s, cola_req_scandata_events(s->tx, sizeof s->tx, 0), COLA_SEA, "LMDscandata", now_s);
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
		s->scans_per_s = (double)(s->pipe->st.scans - s->rate_scans0) / dt;
		s->rate_scans0 = s->pipe->st.scans;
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
