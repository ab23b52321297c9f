/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * session.h — one scanner's CoLa-B session over a non-blocking TCP
 * socket, driven by the daemon's poll loop (docs/cola-b.md §2.3):
 *
 *   connect -> SetAccessMode -> FirmwareVersion -> DeviceIdent
 *   -> SerialNumber -> mLMPsetscancfg (scan_config: set) | LMPscancfg (keep)
 *   -> LMPoutputRange (full field of view) -> LMDscandatacfg (DIST, RSSI,
 *   time block, every scan) -> FREchoFilter -> LMCstartmeas -> Run
 *   -> LMPscancfg, LMPoutputRange, LMDscandatacfg (what the device applied)
 *   -> sEN LMDscandata 1 -> streaming
 *
 * The session owns the device's output: whatever a previous client or
 * SOPAS left set (a narrowed sector, RSSI or the time block off, another
 * echo filter) is overwritten, and what the device applied after Run is
 * read back, logged and shown in STATUS=.  mLMPsetscancfg may be answered
 * sAN (with a status byte) or sMA (accepted, completed later: docs/cola-b.md
 * §2.1); the device applies it at Run either way, so the scan
 * configuration is only reported after Run.
 *
 * Each state is one row of session.c's table: the request entering it
 * sends, the answer it expects, whether an sFA may be done without, what
 * an sMA means, what its deadline means, the next state and the reader of
 * the answer.  One request is outstanding at a time, so an sFA is its
 * answer.  Every state's answer is classified: the expected one moves on, sFA moves on
 * where the request is optional and fails otherwise, sMA to a method waits
 * for its sAN, anything else is an error naming what came and what was
 * asked.  Every state has a deadline (connect, answer, scan watchdog,
 * backoff); every failure closes the socket, ends the scanner's tracks and
 * reconnects after a capped exponential backoff with jitter.
 *
 * A port that does not speak CoLa-B is probed once in CoLa-A (ASCII) when
 * the login goes unanswered; a CoLa-A answer, or a DeviceIdent naming a
 * device other than an LMS5xx, halts the session (no reconnect loop) with
 * a message naming the device and the fix; a restart, or a reload that
 * changes this scanner's entry, starts it again.  An orderly stop unsubscribes, logs in again and stops the
 * measurement (LMCstopmeas).  Received bytes go to the scanner's pipe
 * (pipe.h), which hands answers back here.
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
	SESSION_PROBE_COLA_A, /* login unanswered: sRN DeviceIdent in CoLa-A */
	SESSION_FIRMWARE,     /* sRN FirmwareVersion (sFA tolerated) */
	SESSION_IDENT,        /* sRN DeviceIdent (sFA tolerated) */
	SESSION_SERIAL,       /* sRN SerialNumber (sFA tolerated) */
	SESSION_SETCFG,       /* sMN mLMPsetscancfg (scan_config: set) */
	SESSION_READCFG,      /* sRN LMPscancfg (scan_config: keep; sFA tolerated) */
	SESSION_SETRANGE,     /* sWN LMPoutputRange: the full field of view */
	SESSION_SETDATA,      /* sWN LMDscandatacfg */
	SESSION_ECHO,         /* sWN FREchoFilter: first echo, or all when echo > 1 (sFA tolerated) */
	SESSION_STARTMEAS,    /* sMN LMCstartmeas */
	SESSION_RUN,          /* sMN Run */
	SESSION_READBACK,     /* sRN LMPscancfg after Run (sFA tolerated) */
	SESSION_READRANGE,    /* sRN LMPoutputRange after Run (sFA tolerated) */
	SESSION_READDATA,     /* sRN LMDscandatacfg after Run (sFA tolerated) */
	SESSION_SUBSCRIBE,    /* sEN LMDscandata 1 */
	SESSION_STREAMING,
	SESSION_STOPPING,     /* sEN LMDscandata 0 sent */
	SESSION_STOP_LOGIN,   /* sMN SetAccessMode, to be allowed LMCstopmeas */
	SESSION_STOP_MEAS,    /* sMN LMCstopmeas */
	SESSION_HALTED,       /* wrong dialect or device: no reconnect until reloaded */
	SESSION_STOPPED,      /* closed for good */
};
#define SESSION_N_STATES (SESSION_STOPPED + 1)

/* Backoff between attempts: BACKOFF_MIN doubling to BACKOFF_MAX (s). */
#define SESSION_BACKOFF_MIN_S 0.5
#define SESSION_BACKOFF_MAX_S 30.0
/* How long an orderly stop waits for its answers (unsubscribe, login,
 * LMCstopmeas: a few ms each on a LAN). */
#define SESSION_STOP_WAIT_S   1.0

struct session {
	struct cfg_scanner cfg;
	struct pipe *pipe;        /* its chain, through pipe.h only */
	struct results *results;  /* the daemon's log, or NULL (tests) */
	enum session_state st;
	int fd;
	double deadline_s;        /* of the current state */
	double backoff_s;         /* the next backoff (before jitter) */
	double outage_since_s;    /* start of the current failure run, <0: none */
	double state_since_s;
	int tcp_up;               /* connected, "disconnected" owed on failure */
	int streaming_seen;       /* a scan arrived in this connection */
	char pending_fail[256];   /* failure found inside the pipe callback */

	uint8_t tx[128];          /* the one outstanding request */
	size_t tx_len, tx_off;
	enum cola_kind expect_kind;
	char expect_name[COLA_NAME_MAX + 1];

	int pending_halt;         /* pending_fail halts instead of reconnecting */
	char halt_reason[256];    /* why the session is halted */
	uint64_t bad_frames_at_req;  /* pipe counters when the request was sent */
	uint64_t skipped_at_req;
	uint64_t rx_bytes;        /* read in this connection */
	uint64_t rx_at_req;
	char last_fail[256];      /* the reason of the last failure */

	char firmware[64];
	char serial[64];
	char ident[64];           /* DeviceIdent name, "" when not answered */
	int setcfg_async;         /* mLMPsetscancfg answered sMA in this connection */
	int device_cfg_known;     /* device_cfg holds an LMPscancfg answer */
	struct cola_scancfg device_cfg;  /* the device's scan config, as last read */
	int device_range_known;   /* device_range holds an LMPoutputRange answer */
	struct cola_sector device_range;
	int device_data_known;    /* device_data holds an LMDscandatacfg answer */
	struct cola_scandatacfg device_data;
	char applied[160];        /* what the device applied after Run, for STATUS= (room for every part at its widest) */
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
void session_init(struct session *s, const struct cfg_scanner *c, struct pipe *p,
                  struct results *res, double now_s);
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
/* Orderly stop: ends the tracks (final records); when connected sends
 * sEN LMDscandata 0, logs in and sends LMCstopmeas, and closes once they
 * are answered or after SESSION_STOP_WAIT_S. */
void session_stop(struct session *s, double now_s, const struct timespec *now_rt);
int  session_stopped(const struct session *s);
const char *session_state_name(enum session_state st);
int  session_halted(const struct session *s);
/* The LMDscandatacfg lmscald writes: DIST (echoes by FREchoFilter), 8-bit
 * RSSI, the time block, every scan (docs/cola-b.md §2.2). */
void session_wanted_datacfg(struct cola_scandatacfg *c);
/* One line for STATUS=: "rear: streaming 25.0 scans/s, 2 spheres (1 locked),
 * device 25.00 Hz 0.1667° -5..185° DIST1 RSSI8". */
void session_status(struct session *s, double now_s, char *buf, size_t cap);

#endif
