/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_scan.h — turns the scene at one scene time into an LMDscandata
 * telegram struct (proto/lmd.h): beams by the current output settings,
 * ray cast, Gaussian range noise, mm quantisation, RSSI by incidence.
 * Counters and ticks come from the caller (sim_device.c).
 */
#ifndef LMSCAL_SIM_SCAN_H
#define LMSCAL_SIM_SCAN_H

#include <stddef.h>
#include <stdint.h>

#include "cola.h"
#include "lmd.h"
#include "sim_rng.h"
#include "sim_scene.h"

enum sim_echo_filter { SIM_ECHO_FIRST = 0, SIM_ECHO_ALL = 1, SIM_ECHO_LAST = 2 };

/* What the device currently measures and outputs. */
struct sim_output {
	uint32_t freq_hz100;            /* scan frequency, 2500 = 25 Hz */
	uint32_t step_1e4deg;           /* angular resolution of the scan core */
	int32_t  start_1e4deg;          /* LMPoutputRange */
	int32_t  stop_1e4deg;
	enum sim_echo_filter echo_filter;
	struct cola_scandatacfg data;   /* LMDscandatacfg */
};

/* The per-scan values the device's counters provide. */
struct sim_scan_meta {
	uint16_t telegram_counter;
	uint16_t scan_counter;
	uint64_t uptime_us;             /* generation time since power-up, unwrapped */
	uint32_t tx_delay_us;
};

/* Output settings a freshly powered device has for this scene: its
 * frequency, resolution and sector, DIST1 + RSSI per scene, time block. */
void sim_output_default(const struct sim_scene *sc, struct sim_output *o);
/* Beams per scan for these settings (<= LMD_MAX_POINTS). */
unsigned sim_output_beams(const struct sim_output *o);
/* Scan period in µs (40000 at 25 Hz). */
uint32_t sim_output_period_us(const struct sim_output *o);

/* Fills *s with the scan at scene time t_s.  noise supplies the range
 * noise (sigma from the scene).  Deterministic for a given rng state. */
void sim_scan_make(const struct sim_scene *sc, const struct sim_output *o, double t_s,
                   const struct sim_scan_meta *meta, struct sim_rng *noise, struct lmd_scan *s);

/* 0 when the telegram struct can be encoded (lmd_encode) as it stands;
 * otherwise -1 with the first reason in why, naming the channel, the beam
 * and its angle or the field and its size (an encoder refuses such a scan
 * rather than truncate it, so the reason is the error the caller reports). */
int sim_scan_check(const struct lmd_scan *s, char *why, size_t why_cap);

/* The RSSI model: 8-bit value for a hit at range_m with |cos incidence|. */
unsigned sim_rssi8(double range_m, double cos_incidence);

#endif
