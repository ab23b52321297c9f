/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_scan.c — one simulated LMS511 revolution.  Beam i has telegram angle
 * start + i·step exactly as the telegram will state it, so a decoder that
 * maps (angle, range) back with docs/method.md §2 lands on the cast geometry up
 * to the range noise and the 1 mm quantisation.
 */
#include "sim_scan.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "lms5xx.h"
#include "sim_raycast.h"

/* DIST values below 16 mean "no echo / dazzled / reserved" (docs/cola-b.md §3):
 * a real echo that close is reported as 0 too. */
#define SCAN_MIN_VALID_MM 16
/* The brightest 8-bit RSSI the recordings show (long 0xFE runs close in):
 * the receiver saturates there, whatever the footprint model adds up to. */
#define SCAN_RSSI_SATURATED 254u

void sim_output_default(const struct sim_scene *sc, struct sim_output *o)
{
	const struct sim_scanner *s = &sc->scanner;
	memset(o, 0, sizeof *o);
	o->freq_hz100 = (uint32_t)lround(s->frequency_hz * 100.0);
	o->step_1e4deg = lms5xx_step_of_deg(s->resolution_deg);
	o->start_1e4deg = (int32_t)lround(s->start_deg * 10000.0);
	o->stop_1e4deg = (int32_t)lround(s->stop_deg * 10000.0);
	o->echo_filter = SIM_ECHO_ALL;
	o->data.channel_mask = 0x01;
	o->data.remission = s->rssi != SIM_RSSI_NONE;
	o->data.resolution = s->rssi == SIM_RSSI_16 ? 1 : 0;
	o->data.unit = 0;
	o->data.encoder = 0;
	o->data.time = 1;
	o->data.output_interval = 1;
}

unsigned sim_output_beams(const struct sim_output *o)
{
	if (o->step_1e4deg == 0 || o->stop_1e4deg <= o->start_1e4deg)
		return 1;
	long n = lround((double)(o->stop_1e4deg - o->start_1e4deg) / (double)o->step_1e4deg) + 1;
	if (n > LMD_MAX_POINTS)
		n = LMD_MAX_POINTS;
	return (unsigned)n;
}

uint32_t sim_output_period_us(const struct sim_output *o)
{
	return o->freq_hz100 ? (uint32_t)lround(1e8 / (double)o->freq_hz100) : 40000u;
}

unsigned sim_rssi8(double range_m, double cos_incidence)
{
	/* A diffuse target: brightness falls with incidence (Lambert, with a
	 * floor for retro-reflection) and slowly with range; saturates at
	 * 254 close in, as the recordings' long 0xFE runs show. */
	double lambert = 0.3 + 0.7 * cos_incidence;
	double falloff = 1.0 / (1.0 + (range_m / 25.0) * (range_m / 25.0));
	double v = 320.0 * lambert * falloff;
	if (v > 254.0)
		v = 254.0;
	if (v < 1.0)
		v = 1.0;
	return (unsigned)lround(v);
}

static void init_channel(struct lmd_channel *c, const char *kind, int echo,
                         const struct sim_output *o, unsigned n)
{
	/* "DIST1".."DIST5", "RSSI1".."RSSI5": echo is 1..SIM_MAX_ECHOES */
	memcpy(c->content, kind, 4);
	c->content[4] = (char)('0' + echo);
	c->content[5] = '\0';
	c->scale = 1.0f;
	c->offset = 0.0f;
	c->start_1e4deg = o->start_1e4deg;
	c->step_1e4deg = (uint16_t)o->step_1e4deg;
	c->count = (uint16_t)n;
}

static void fill_time(struct lmd_time *t, uint64_t uptime_us)
{
	/* The device clock was never set (every recording shows 1970-01-01):
	 * it counts from the epoch at power-up. */
	time_t secs = (time_t)(uptime_us / 1000000u);
	struct tm tm;
	gmtime_r(&secs, &tm);
	t->year = (uint16_t)(tm.tm_year + 1900);
	t->month = (uint8_t)(tm.tm_mon + 1);
	t->day = (uint8_t)tm.tm_mday;
	t->hour = (uint8_t)tm.tm_hour;
	t->minute = (uint8_t)tm.tm_min;
	t->second = (uint8_t)tm.tm_sec;
	t->usec = (uint32_t)(uptime_us % 1000000u);
}

void sim_scan_make(const struct sim_scene *sc, const struct sim_output *o, double t_s,
                   const struct sim_scan_meta *meta, struct sim_rng *noise, struct lmd_scan *s)
{
	const struct sim_scanner *scn = &sc->scanner;
	unsigned n = sim_output_beams(o);
	int n_echo = o->echo_filter == SIM_ECHO_ALL ? scn->echoes : 1;
	int rssi = o->data.remission ? (o->data.resolution ? 16 : 8) : 0;

	s->is_poll_answer = 0;
	s->version = 0;
	s->device_number = scn->device_number;
	s->serial_number = scn->serial_number;
	s->device_status[0] = s->device_status[1] = 0;
	s->telegram_counter = meta->telegram_counter;
	s->scan_counter = meta->scan_counter;
	s->gen_tick_us = (uint32_t)meta->uptime_us;
	s->tx_tick_us = (uint32_t)(meta->uptime_us + meta->tx_delay_us);
	s->inputs[0] = s->inputs[1] = 0;
	s->outputs[0] = s->outputs[1] = 0;
	s->reserved = 0;
	s->scan_freq_hz100 = o->freq_hz100;
	s->meas_freq_100hz = lms5xx_shot_rate_100hz(o->freq_hz100, o->step_1e4deg);
	s->n_encoders = 0;

	s->n_ch16 = 0;
	s->n_ch8 = 0;
	struct lmd_channel *dist[SIM_MAX_ECHOES], *rs[SIM_MAX_ECHOES];
	for (int k = 0; k < n_echo; k++) {
		dist[k] = &s->ch16[s->n_ch16++];
		init_channel(dist[k], "DIST", k + 1, o, n);
	}
	for (int k = 0; k < n_echo; k++) {
		rs[k] = NULL;
		if (rssi == 16)
			rs[k] = &s->ch16[s->n_ch16++];
		else if (rssi == 8)
			rs[k] = &s->ch8[s->n_ch8++];
		if (rs[k])
			init_channel(rs[k], "RSSI", k + 1, o, n);
	}

	struct sim_hit hits[SIM_MAX_ECHOES];
	for (unsigned i = 0; i < n; i++) {
		double theta_deg = (double)(o->start_1e4deg + (int32_t)(i * o->step_1e4deg)) / 10000.0;
		int nh = sim_ray_cast_spot(sc, t_s, theta_deg, scn->spot_mrad * 1e-3, hits, scn->echoes);
		if (scn->dropout_p > 0.0 && sim_rng_chance(noise, scn->dropout_p))
			nh = 0;   /* no echo: a dark or specular spot */
		if (o->echo_filter == SIM_ECHO_LAST && nh > 1) {
			hits[0] = hits[nh - 1];
			nh = 1;
		}
		for (int k = 0; k < n_echo; k++) {
			unsigned dist_mm = 0, rssi8 = 0;
			if (k < nh) {
				double r_m = scn->range_scale * hits[k].range_m + scn->range_bias_m;
				if (scn->sigma_r_m > 0.0)
					r_m += scn->sigma_r_m * sim_rng_gauss(noise);
				long mm = lround(r_m * 1000.0);
				if (mm >= SCAN_MIN_VALID_MM && mm <= 65535) {
					dist_mm = (unsigned)mm;
					/* a partial footprint returns less light */
					rssi8 = sim_rssi8(hits[k].range_m, hits[k].cos_incidence);
					rssi8 = (unsigned)lround(rssi8 * hits[k].fraction);
					if (rssi8 < 1)
						rssi8 = 1;
					if (rssi8 > SCAN_RSSI_SATURATED)
						rssi8 = SCAN_RSSI_SATURATED; /* the receiver saturates */
				}
			}
			dist[k]->data[i] = (uint16_t)dist_mm;
			if (rs[k])
				rs[k]->data[i] = (uint16_t)(rssi == 16 ? rssi8 * 257u : rssi8);
		}
	}

	s->has_position = o->data.position ? 1 : 0;
	memset(&s->position, 0, sizeof s->position);
	if (s->has_position) {
		s->position.x = (float)scn->pose[0];
		s->position.y = (float)scn->pose[1];
		s->position.z = (float)scn->pose[2];
		s->position.rot_type = 0;
	}
	s->has_name = o->data.name ? 1 : 0;
	s->name_len_bytes = 2;
	snprintf(s->name, sizeof s->name, "%.*s", LMD_NAME_MAX, scn->name);
	s->has_comment = o->data.comment ? 1 : 0;
	s->comment_len_bytes = 2;
	snprintf(s->comment, sizeof s->comment, "lms511-sim");
	s->has_time = o->data.time ? 1 : 0;
	fill_time(&s->time, meta->uptime_us);
	s->has_event = 0;
	memset(&s->event, 0, sizeof s->event);
}

/* One channel's values against the width its telegram list gives them. */
static int check_channel(const struct lmd_channel *c, unsigned max_value, char *why, size_t cap)
{
	if (c->count > LMD_MAX_POINTS) {
		snprintf(why, cap, "channel %.5s: %u values, a telegram carries at most %u", c->content,
		         (unsigned)c->count, (unsigned)LMD_MAX_POINTS);
		return -1;
	}
	for (unsigned i = 0; i < c->count; i++) {
		if (c->data[i] <= max_value)
			continue;
		snprintf(why, cap, "channel %.5s beam %u (%.4f deg): value %u does not fit its %s channel",
		         c->content, i, lmd_angle_deg(c, i), (unsigned)c->data[i],
		         max_value == 0xffu ? "8-bit" : "16-bit");
		return -1;
	}
	return 0;
}

int sim_scan_check(const struct lmd_scan *s, char *why, size_t why_cap)
{
	if (s->n_ch16 > LMD_MAX_CH16 || s->n_ch8 > LMD_MAX_CH8 || s->n_encoders > LMD_MAX_ENCODERS) {
		snprintf(why, why_cap, "%u 16-bit, %u 8-bit channels and %u encoders: at most %u, %u and %u",
		         (unsigned)s->n_ch16, (unsigned)s->n_ch8, (unsigned)s->n_encoders,
		         (unsigned)LMD_MAX_CH16, (unsigned)LMD_MAX_CH8, (unsigned)LMD_MAX_ENCODERS);
		return -1;
	}
	for (unsigned i = 0; i < s->n_ch16; i++)
		if (check_channel(&s->ch16[i], 0xffffu, why, why_cap) < 0)
			return -1;
	for (unsigned i = 0; i < s->n_ch8; i++)
		if (check_channel(&s->ch8[i], 0xffu, why, why_cap) < 0)
			return -1;
	if (s->has_name && strnlen(s->name, LMD_NAME_MAX + 1) > LMD_NAME_MAX) {
		snprintf(why, why_cap, "device name longer than %u bytes", (unsigned)LMD_NAME_MAX);
		return -1;
	}
	if (s->has_comment && strnlen(s->comment, LMD_COMMENT_MAX + 1) > LMD_COMMENT_MAX) {
		snprintf(why, why_cap, "comment longer than %u bytes", (unsigned)LMD_COMMENT_MAX);
		return -1;
	}
	return 0;
}
