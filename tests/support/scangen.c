/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * scangen.c — synthetic scans for detector tests (scangen.h).
 *
 * Exact ray casting against circles and segments, Gaussian range noise,
 * quantisation to the channel's integer values.  No mixed pixels or spot
 * model: the detector's handling of those is tested with hand-made scans.
 */
#include <math.h>
#include <string.h>
#include "lms5xx.h"
#include "scangen.h"

/* docs/cola-b.md §3: values below 16 are codes (0 no echo, 1 dazzled). */
#define SCANGEN_MIN_VALID 16.0

void scangen_rng_seed(struct scangen_rng *g, uint64_t seed)
{
	g->state = seed ^ 0x9e3779b97f4a7c15ull;
	g->have_spare = 0;
	g->spare = 0.0;
}

/* splitmix64 (Steele, Lea & Flood 2014): tiny, full period, good enough
 * for test noise. */
static uint64_t next_u64(struct scangen_rng *g)
{
	uint64_t z = (g->state += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

double scangen_uniform(struct scangen_rng *g)
{
	return (double)(next_u64(g) >> 11) * (1.0 / 9007199254740992.0);
}

/* Box–Muller, both normals used. */
double scangen_gauss(struct scangen_rng *g)
{
	if (g->have_spare) {
		g->have_spare = 0;
		return g->spare;
	}
	double u1 = scangen_uniform(g), u2 = scangen_uniform(g);
	if (u1 < 1e-300)
		u1 = 1e-300;
	double m = sqrt(-2.0 * log(u1));
	g->spare = m * sin(2.0 * M_PI * u2);
	g->have_spare = 1;
	return m * cos(2.0 * M_PI * u2);
}

void scangen_scene_lms511(struct scangen_scene *sc)
{
	memset(sc, 0, sizeof *sc);
	sc->sigma_r_m = lms5xx.range_noise_m;
	sc->max_range_m = lms5xx.max_range_m;
	sc->start_1e4deg = lms5xx.fov_start_1e4deg;
	sc->step_1e4deg = lms5xx.default_mode->step_1e4deg;
	sc->count = (uint16_t)lms5xx_points(sc->step_1e4deg);
	sc->scale = 1.0f;
	sc->offset = 0.0f;
	sc->echo = 1;
	sc->with_rssi = 1;
}

int scangen_add_circle(struct scangen_scene *sc, double x_m, double z_m, double r_m)
{
	if (sc->n_circles >= SCANGEN_MAX_CIRCLES || !(r_m > 0.0))
		return -1;
	sc->circle[sc->n_circles++] = (struct scangen_circle){x_m, z_m, r_m};
	return 0;
}

int scangen_add_sphere(struct scangen_scene *sc, double x_m, double z_m, double radius_m, double s_m)
{
	if (!(fabs(s_m) < radius_m))
		return -1;
	return scangen_add_circle(sc, x_m, z_m, sqrt(radius_m * radius_m - s_m * s_m));
}

int scangen_add_pole(struct scangen_scene *sc, double x_m, double z_m)
{
	return scangen_add_circle(sc, x_m, z_m, SCANGEN_POLE_RADIUS_M);
}

int scangen_add_line(struct scangen_scene *sc, double x0_m, double z0_m, double x1_m, double z1_m)
{
	if (sc->n_lines >= SCANGEN_MAX_LINES || (x0_m == x1_m && z0_m == z1_m))
		return -1;
	sc->line[sc->n_lines++] = (struct scangen_line){x0_m, z0_m, x1_m, z1_m};
	return 0;
}

void scangen_beam_point(double range_m, double theta_deg, double *x_m, double *z_m)
{
	double t = theta_deg * M_PI / 180.0;
	*x_m = -range_m * cos(t);
	*z_m = -range_m * sin(t);
}

double scangen_theta_deg(const struct scangen_scene *sc, unsigned i)
{
	return ((double)sc->start_1e4deg + (double)i * sc->step_1e4deg) / 10000.0;
}

double scangen_true_range(const struct scangen_scene *sc, double theta_deg)
{
	double dx, dz;
	scangen_beam_point(1.0, theta_deg, &dx, &dz);
	double best = INFINITY;
	for (int k = 0; k < sc->n_circles; k++) {
		const struct scangen_circle *c = &sc->circle[k];
		double b = dx * c->x_m + dz * c->z_m;
		double q = c->x_m * c->x_m + c->z_m * c->z_m - c->r_m * c->r_m;
		double disc = b * b - q;
		if (disc < 0.0 || q <= 0.0) /* miss, or the scanner inside */
			continue;
		double t = b - sqrt(disc);
		if (t > 0.0 && t < best)
			best = t;
	}
	for (int k = 0; k < sc->n_lines; k++) {
		const struct scangen_line *l = &sc->line[k];
		double ex = l->x1_m - l->x0_m, ez = l->z1_m - l->z0_m;
		/* t·d = p0 + s·e  ->  [d, −e]·(t, s) = p0 */
		double det = dx * (-ez) - dz * (-ex);
		if (fabs(det) < 1e-15)
			continue;
		double t = (l->x0_m * (-ez) - l->z0_m * (-ex)) / det;
		double s = (dx * l->z0_m - dz * l->x0_m) / det;
		if (t > 0.0 && s >= 0.0 && s <= 1.0 && t < best)
			best = t;
	}
	return isfinite(best) ? best : 0.0;
}

void scangen_scan(const struct scangen_scene *sc, struct scangen_rng *g, uint16_t counter,
                  struct lmd_scan *out)
{
	memset(out, 0, sizeof *out);
	out->version = 1;
	out->device_number = 1;
	out->serial_number = 18110550;
	out->telegram_counter = counter;
	out->scan_counter = counter;
	/* The header of the default mode, whatever the scene's step: the
	 * detector reads only the channels' geometry. */
	const struct lms5xx_mode *m = lms5xx.default_mode;
	out->gen_tick_us = (uint32_t)counter * (100000000u / m->freq_hz100);   /* one period */
	out->tx_tick_us = out->gen_tick_us + 40500u;
	out->scan_freq_hz100 = m->freq_hz100;
	out->meas_freq_100hz = lms5xx_shot_rate_100hz(m->freq_hz100, m->step_1e4deg);

	unsigned n = sc->count < LMD_MAX_POINTS ? sc->count : LMD_MAX_POINTS;
	struct lmd_channel *d = &out->ch16[0];
	out->n_ch16 = 1;
	memcpy(d->content, "DIST", 4);
	d->content[4] = (char)('0' + (sc->echo >= 1 && sc->echo <= 5 ? sc->echo : 1));
	d->content[5] = '\0';
	d->scale = sc->scale;
	d->offset = sc->offset;
	d->start_1e4deg = sc->start_1e4deg;
	d->step_1e4deg = sc->step_1e4deg;
	d->count = (uint16_t)n;
	struct lmd_channel *rs = &out->ch8[0];
	if (sc->with_rssi) {
		out->n_ch8 = 1;
		memcpy(rs->content, "RSSI1", 6);
		rs->scale = 1.0f;
		rs->start_1e4deg = sc->start_1e4deg;
		rs->step_1e4deg = sc->step_1e4deg;
		rs->count = (uint16_t)n;
	}
	for (unsigned i = 0; i < n; i++) {
		double r = scangen_true_range(sc, scangen_theta_deg(sc, i));
		uint16_t v = 0;
		if (r > 0.0 && r <= sc->max_range_m) {
			if (g)
				r += sc->sigma_r_m * scangen_gauss(g);
			double raw = nearbyint((r * 1000.0 - sc->offset) / sc->scale);
			if (raw >= SCANGEN_MIN_VALID && raw <= 65535.0)
				v = (uint16_t)raw;
		}
		d->data[i] = v;
		if (sc->with_rssi)
			rs->data[i] = v ? 180 : 0;
	}
}
