/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * lms5xx.c — the LMS5xx model table and its look-ups (lms5xx.h).
 */
#include "lms5xx.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

/* Every LMS5xx names itself "LMS5…" in DeviceIdent: LMS500, LMS511,
 * LMS531, LMS5xx Lite (docs/cola-b.md §2.3, REC-0302). */
static const char *const ident_prefixes[] = { "LMS5" };

/* The field of view and the finest step, in the telegram's 1/10000°:
 * together they are LMS5XX_MAX_POINTS, which sizes arrays. */
#define FOV_START_1E4DEG   (-50000)
#define FOV_STOP_1E4DEG    1850000
#define FINEST_STEP_1E4DEG 1667
_Static_assert((FOV_STOP_1E4DEG - FOV_START_1E4DEG + FINEST_STEP_1E4DEG / 2) / FINEST_STEP_1E4DEG + 1
               == LMS5XX_MAX_POINTS,
               "LMS5XX_MAX_POINTS is the field of view at the finest step, as the device counts");

/* docs/cola-b.md §4 item 2.  The full table is not public; these are the
 * pairs of the operating instructions' table, 25 Hz / 0.1667° confirmed by
 * a recording and 100 Hz / 0.6667° by a device.  The device keeps the last
 * word through its status byte: the daemon only refuses at start what the
 * device would refuse anyway. */
static const struct lms5xx_mode modes[] = {
	{ 2500, FINEST_STEP_1E4DEG }, { 2500, 2500 }, { 2500, 5000 }, { 2500, 10000 },
	{ 3500, 2500 }, { 3500, 5000 },
	{ 5000, 3333 }, { 5000, 5000 }, { 5000, 10000 },
	{ 7500, 5000 }, { 7500, 10000 },
	{ 10000, 6667 }, { 10000, 10000 },
};

static const uint16_t known_steps[] = { FINEST_STEP_1E4DEG, 2500, 3333, 5000, 6667, 7500, 10000 };

const struct lms5xx_model lms5xx = {
	.family = "LMS5xx",
	.ident_prefixes = ident_prefixes,
	.n_ident_prefixes = sizeof ident_prefixes / sizeof ident_prefixes[0],
	.fov_start_1e4deg = FOV_START_1E4DEG,
	.fov_stop_1e4deg = FOV_STOP_1E4DEG,
	.max_points = LMS5XX_MAX_POINTS,
	.modes = modes,
	.n_modes = sizeof modes / sizeof modes[0],
	.known_steps = known_steps,
	.n_known_steps = sizeof known_steps / sizeof known_steps[0],
	.max_echoes = LMS5XX_MAX_ECHOES,
	.channel_mask = 0x01,
	.rssi_16bit = 0,
	.echo_filter_first = 0,
	.echo_filter_all = 1,
	.port_cola_b = 2112,
	.default_mode = &modes[0],
	.range_noise_m = 0.007,
	.max_range_m = 80.0,
};

double lms5xx_mode_hz(const struct lms5xx_mode *m)
{
	return m->freq_hz100 / 100.0;
}

double lms5xx_mode_deg(const struct lms5xx_mode *m)
{
	return m->step_1e4deg / 10000.0;
}

double lms5xx_fov_start_deg(void)
{
	return lms5xx.fov_start_1e4deg / 10000.0;
}

double lms5xx_fov_stop_deg(void)
{
	return lms5xx.fov_stop_1e4deg / 10000.0;
}

uint16_t lms5xx_step_of_deg(double resolution_deg)
{
	double s = resolution_deg * 10000.0;
	if (!(s >= 0.5 && s < 65535.5))
		return 0;
	return (uint16_t)(s + 0.5);   /* as the daemon rounds what it sends */
}

uint16_t lms5xx_hz100_of_hz(double frequency_hz)
{
	double f = frequency_hz * 100.0;
	if (!(f >= 0.5 && f < 65535.5))
		return 0;
	uint16_t hz100 = (uint16_t)(f + 0.5);
	return hz100 / 100.0 == frequency_hz ? hz100 : 0;
}

unsigned lms5xx_points(uint32_t step_1e4deg)
{
	if (step_1e4deg == 0)
		return 0;
	uint32_t span = (uint32_t)(lms5xx.fov_stop_1e4deg - lms5xx.fov_start_1e4deg);
	return (span + step_1e4deg / 2) / step_1e4deg + 1;
}

uint32_t lms5xx_shot_rate_100hz(uint32_t freq_hz100, uint32_t step_1e4deg)
{
	if (step_1e4deg == 0)
		return 0;
	/* (f/100 Hz) · 360° / (step/10⁴ °) / 100 = f · 360 / step, rounded */
	uint64_t num = (uint64_t)freq_hz100 * 360u;
	return (uint32_t)((num + step_1e4deg / 2) / step_1e4deg);
}

int lms5xx_frequency_known(uint32_t freq_hz100)
{
	for (size_t i = 0; i < lms5xx.n_modes; i++)
		if (lms5xx.modes[i].freq_hz100 == freq_hz100)
			return 1;
	return 0;
}

int lms5xx_step_known(uint32_t step_1e4deg)
{
	for (size_t i = 0; i < lms5xx.n_known_steps; i++)
		if (lms5xx.known_steps[i] == step_1e4deg)
			return 1;
	return 0;
}

int lms5xx_mode_accepted(uint32_t freq_hz100, uint32_t step_1e4deg)
{
	for (size_t i = 0; i < lms5xx.n_modes; i++)
		if (lms5xx.modes[i].freq_hz100 == freq_hz100 && lms5xx.modes[i].step_1e4deg == step_1e4deg)
			return 1;
	return 0;
}

int lms5xx_config_accepted(double frequency_hz, double resolution_deg)
{
	return lms5xx_mode_accepted(lms5xx_hz100_of_hz(frequency_hz), lms5xx_step_of_deg(resolution_deg));
}

uint8_t lms5xx_scancfg_status(uint32_t freq_hz100, uint32_t step_1e4deg,
                              int32_t start_1e4deg, int32_t stop_1e4deg)
{
	int fok = lms5xx_frequency_known(freq_hz100);
	int rok = lms5xx_step_known(step_1e4deg);
	if (!fok && !rok)
		return 3;
	if (!fok)
		return 1;
	if (!lms5xx_mode_accepted(freq_hz100, step_1e4deg))
		return 2;
	if (start_1e4deg < lms5xx.fov_start_1e4deg || stop_1e4deg > lms5xx.fov_stop_1e4deg ||
	    start_1e4deg >= stop_1e4deg)
		return 4;
	return 0;
}

int lms5xx_ident_matches(const char *ident)
{
	for (size_t i = 0; i < lms5xx.n_ident_prefixes; i++) {
		const char *p = lms5xx.ident_prefixes[i];
		if (strncasecmp(ident, p, strlen(p)) == 0)
			return 1;
	}
	return 0;
}

char *lms5xx_modes_text(char *out, size_t cap)
{
	size_t len = 0;
	if (cap == 0)
		return out;
	out[0] = '\0';
	for (size_t i = 0; i < lms5xx.n_modes; i++) {
		const struct lms5xx_mode *m = &lms5xx.modes[i];
		int first = i == 0 || lms5xx.modes[i - 1].freq_hz100 != m->freq_hz100;
		int last = i + 1 == lms5xx.n_modes || lms5xx.modes[i + 1].freq_hz100 != m->freq_hz100;
		int w;
		if (first)
			w = snprintf(out + len, cap - len, "%s%g Hz: %g", i ? "; " : "",
			             lms5xx_mode_hz(m), lms5xx_mode_deg(m));
		else
			w = snprintf(out + len, cap - len, " %g", lms5xx_mode_deg(m));
		if (w >= 0 && (size_t)w < cap - len && last)
			w += snprintf(out + len + (size_t)w, cap - len - (size_t)w, "°");
		if (w < 0 || (size_t)w >= cap - len)
			return out;     /* snprintf left it terminated */
		len += (size_t)w;
	}
	return out;
}

uint8_t lms5xx_echo_filter_for(int echo)
{
	return echo > 1 ? lms5xx.echo_filter_all : lms5xx.echo_filter_first;
}
