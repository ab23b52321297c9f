/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_device.h — the LMS511 as a state machine without I/O: answers one
 * CoLa-B request at a time (docs/cola-b.md §2.2) and produces the scan of each
 * period.  Access level, measurement state, subscription and the pending
 * scan configuration behave like the device: a login stops measurement,
 * "sMN Run" resumes it and applies mLMPsetscancfg.  It also answers the
 * reads of the field-evaluation set that the vendor's driver makes at
 * start-up (field000..field029, LIDinputstate) the way the recorded LMS511
 * does.  sim_server.c does the sockets; --capture drives it directly.
 */
#ifndef LMSCAL_SIM_DEVICE_H
#define LMSCAL_SIM_DEVICE_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "cola.h"
#include "lmd.h"
#include "sim_rng.h"
#include "sim_scan.h"
#include "sim_scene.h"

struct sim_device {
	const struct sim_scene *scene;
	struct sim_output out;         /* applied settings */
	uint32_t pending_freq_hz100;   /* mLMPsetscancfg, applied by Run */
	uint32_t pending_step_1e4deg;
	int      has_pending;
	int      access_level;         /* 0: logged out (measuring allowed) */
	int      meas_on;              /* LMCstartmeas / LMCstopmeas */
	int      subscribed;           /* sEN LMDscandata 1 in this session */
	int      refuse_login;
	const char *device_name;       /* DeviceIdent name */
	uint16_t telegram_counter;     /* value of the next telegram sent */
	uint16_t scan_counter;         /* value of the next scan measured */
	uint64_t uptime_us;            /* generation time of the next period */
	double   scene_t_s;            /* scene time of the next period */
	unsigned interval_phase;       /* scans since the last output (LMDscandatacfg interval) */
	uint64_t scans_measured, telegrams_made;
	struct sim_rng noise;
	struct sim_rng jitter;         /* transmission delay jitter, its own stream */
	struct sim_rng tick_jitter;    /* generation tick jitter, its own stream */
	int      fresh_run;            /* the next telegram is the first after Run */
	int      have_scan;
	struct lmd_scan scan;          /* the last scan measured */
	uint8_t  payload[COLA_MAX_PAYLOAD];
	char     error[256];           /* why the last -1 of sim_dev_next_scan / a poll */
};

/* Power-up state for the scene; seed drives the range noise. */
void sim_dev_init(struct sim_device *d, const struct sim_scene *sc, uint64_t seed,
                  int refuse_login);
/* A new TCP session starts: no subscription, logged out. */
void sim_dev_connect(struct sim_device *d);
/* The session ended: a client that logged in and vanished is logged out,
 * its pending scan configuration discarded. */
void sim_dev_disconnect(struct sim_device *d);
/* 1 when scans are measured and subscribed (logged out, measuring, sEN 1). */
int sim_dev_streaming(const struct sim_device *d);
/* Current scan period in µs of device time. */
uint32_t sim_dev_period_us(const struct sim_device *d);

/* Answers one request payload with one frame in out.  Returns the frame
 * length, or -1 when out is too small. */
ssize_t sim_dev_request(struct sim_device *d, const uint8_t *payload, size_t len,
                        uint8_t *out, size_t cap);
/* Writes the frame "sFA" + code.  Returns its length or -1. */
ssize_t sim_dev_sfa(uint8_t *out, size_t cap, uint16_t code);

/* Advances one scan period.  If measuring, measures the scan (scan counter
 * +1); if also subscribed, due by the output interval and may_output, the
 * telegram is framed into out (telegram counter +1).  Returns the frame
 * length, 0 when nothing is sent, -1 when the scan cannot be encoded or out
 * is too small, with the reason in d->error. */
ssize_t sim_dev_next_scan(struct sim_device *d, int may_output, uint8_t *out, size_t cap);

#endif
