/*
 * session.h — one scanner's CoLa-B session over a non-blocking TCP
 * socket, driven by the daemon's poll loop (COLA-B.md §2.3):
 *
 *   connect -> SetAccessMode -> FirmwareVersion -> SerialNumber
 *   -> [mLMPsetscancfg] -> LMPscancfg -> [FREchoFilter] -> LMCstartmeas
 *   -> Run -> sEN LMDscandata 1 -> streaming
 *
 * mLMPsetscancfg may be answered sAN (done, with a status byte) or sMA
 * (accepted, applied later: COLA-B.md §2.1).  After sMA the LMPscancfg
 * read moves behind Run, when the device has applied it:
 *
 *   ... -> mLMPsetscancfg (sMA) -> [FREchoFilter] -> LMCstartmeas -> Run
 *   -> LMPscancfg (what was applied) -> sEN LMDscandata 1 -> streaming
 *
 * One request is outstanding at a time, so an sFA is its answer.  Every
 * state has a deadline (connect, answer, scan watchdog, backoff); every
 * failure closes the socket, ends the scanner's tracks and reconnects
 * after a capped exponential backoff with jitter.  Received bytes go to
 * the scanner's pipe (pipe.h), which hands answers back here.
 */
#ifndef LMSCAL_SESSION_H
#define LMSCAL_SESSION_H

#include <poll.h>
#include <stdint.h>
#include <time.h>
#include "config.h"
#include "log.h"
#include "pipe.h"
#include "rec.h"

enum session_state {
	SESSION_IDLE = 0,     /* waiting for the backoff deadline */
	SESSION_CONNECTING,   /* non-blocking connect in progress */
	SESSION_LOGIN,        /* sMN SetAccessMode */
	SESSION_FIRMWARE,     /* sRN FirmwareVersion (sFA tolerated) */
	SESSION_SERIAL,       /* sRN SerialNumber (sFA tolerated) */
	SESSION_SETCFG,       /* sMN mLMPsetscancfg (scan_config: set) */
	SESSION_READCFG,      /* sRN LMPscancfg (sFA tolerated) */
	SESSION_ECHO,         /* sWN FREchoFilter 1 when echo > 1 */
	SESSION_STARTMEAS,    /* sMN LMCstartmeas */
	SESSION_RUN,          /* sMN Run */
	SESSION_READBACK,     /* sRN LMPscancfg after an sMA mLMPsetscancfg (sFA tolerated) */
	SESSION_SUBSCRIBE,    /* sEN LMDscandata 1 */
	SESSION_STREAMING,
	SESSION_STOPPING,     /* sEN LMDscandata 0 sent */
	SESSION_STOPPED,      /* closed for good */
};

/* Backoff between attempts: BACKOFF_MIN doubling to BACKOFF_MAX (s). */
#define SESSION_BACKOFF_MIN_S 0.5
#define SESSION_BACKOFF_MAX_S 30.0
/* How long an orderly stop waits for sEA LMDscandata 0. */
#define SESSION_STOP_WAIT_S   1.0

struct session {
	struct cfg_scanner cfg;
	struct pipe *pipe;
	enum session_state st;
	int fd;
	double deadline_s;        /* of the current state */
	double backoff_s;         /* the next backoff (before jitter) */
	double outage_since_s;    /* start of the current failure run, <0: none */
	double state_since_s;
	int tcp_up;               /* connected, "disconnected" owed on failure */
	int streaming_seen;       /* a scan arrived in this connection */
	char pending_fail[160];   /* failure found inside the pipe callback */

	uint8_t tx[128];          /* the one outstanding request */
	size_t tx_len, tx_off;
	enum cola_kind expect_kind;
	char expect_name[COLA_NAME_MAX + 1];

	char firmware[64];
	char serial[64];
	int setcfg_async;         /* mLMPsetscancfg answered sMA in this connection */
	int device_cfg_known;     /* device_cfg holds an LMPscancfg answer */
	struct cola_scancfg device_cfg;  /* the device's scan config, as last read */
	uint64_t scans_at_connect;
	uint64_t scans_seen;      /* pipe scan count at the last check */
	double last_scan_s;

	/* figures for STATUS= */
	uint64_t connects, failures;
	uint64_t rate_scans0;
	double rate_t0_s;
	double scans_per_s;

	uint32_t rng;             /* jitter */
	struct rec rec;
	struct log_limit lim_fail, lim_conn;
};

/* Prepares a session (no I/O); the first connect is due at now_s. */
void session_init(struct session *s, const struct cfg_scanner *c, struct pipe *p, double now_s);
/* Closes without protocol (after session_stop, or on exit paths). */
void session_fini(struct session *s);
/* The descriptor to poll and its events; -1 when there is none. */
int  session_pollfd(const struct session *s, short *events);
/* Handles poll results for the session's descriptor. */
void session_io(struct session *s, short revents, double now_s, const struct timespec *now_rt);
/* Handles an expired deadline (connect, answer, watchdog, backoff). */
void session_timer(struct session *s, double now_s, const struct timespec *now_rt);
/* The next deadline, CLOCK_MONOTONIC s (negative: none). */
double session_deadline(const struct session *s);
/* Orderly stop: ends the tracks (final records), sends sEN LMDscandata 0
 * when streaming and closes once answered or after SESSION_STOP_WAIT_S. */
void session_stop(struct session *s, double now_s, const struct timespec *now_rt);
int  session_stopped(const struct session *s);
const char *session_state_name(enum session_state st);
/* One line for STATUS=: "rear streaming 25.0/s 2 spheres (1 locked)". */
void session_status(struct session *s, double now_s, char *buf, size_t cap);

/* JSON string body escaping for event members (quotes not included). */
void session_json_escape(const char *in, char *out, size_t cap);

#endif
