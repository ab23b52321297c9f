/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_survey_raw.c — raw total-station readings of the scene's survey and
 * their GSI-16 file.  The readings follow the observation equations of
 * docs/method.md §5.1 exactly, so that an adjustment of noiseless readings
 * gives back the scene's points: instrument centre I = mark + (0, 0, hi),
 * d = target − I, Hz = atan2(d_y, d_x) − omega (+ pi in face II), V the
 * zenith angle (2 pi − V in face II), SD = |d|; the instrument's errors
 * and the noise are added to those.
 */
#include "sim_survey_raw.h"

#include <math.h>
#include <string.h>

#include "sim_rng.h"

#define ARCSEC_RAD (M_PI / (180.0 * 3600.0))
/* GSI-16's data field: 16 characters. */
#define GSI16_DATA 16

static double wrap_2pi(double a)
{
	a = fmod(a, 2.0 * M_PI);
	return a < 0.0 ? a + 2.0 * M_PI : a;
}

/* GSI-16 ids are 16 characters, left-padded with zeros that a reader
 * strips: an id longer, or one that starts with a zero, would not read
 * back as itself. */
static int gsi_id_ok(const char *id)
{
	size_t n = strlen(id);
	return n > 0 && n <= GSI16_DATA && id[0] != '0';
}

/* The default set-ups: as lmscal plan places its automatic ones
 * (docs/method.md §5.2), 6 m to either side of the centroid of the roof
 * points and the scanner, in the vehicle's -y and +y directions, the
 * instrument at the scanner's height; each mark hi below its instrument. */
static void default_setups(const struct sim_scene *sc, struct sim_raw_survey *out, double hi_m)
{
	double c[3];
	for (int k = 0; k < 3; k++) {
		c[k] = sc->scanner.vehicle_T_scanner.t[k];
		for (int i = 0; i < SIM_ROOF_POINTS; i++)
			c[k] += sc->roof_m[i][k];
		c[k] /= SIM_ROOF_POINTS + 1;
	}
	for (int s = 0; s < 2; s++) {
		double b = -M_PI / 2 + M_PI * s;
		double i_v[3] = { c[0] + 6.0 * cos(b), c[1] + 6.0 * sin(b),
		                  sc->scanner.vehicle_T_scanner.t[2] };
		double *m = out->setups[s].mark_ts_m;
		sim_pose_apply(&sc->ts_T_vehicle, i_v, m);
		m[2] -= hi_m;
	}
	out->n_setups = 2;
}

int sim_survey_raw(const struct sim_scene *sc, uint64_t seed, struct sim_raw_survey *out,
                   char *err, size_t err_cap)
{
	memset(out, 0, sizeof *out);
	int n = sim_survey_true_points(sc, out->points, err, err_cap);
	if (n < 0)
		return -1;
	out->n_points = n;
	for (int p = 0; p < n; p++)
		if (!gsi_id_ok(out->points[p].id)) {
			snprintf(err, err_cap, "%s: point id '%s' cannot be written in GSI-16 (1 to 16 "
			         "characters, not starting with 0)", sc->path, out->points[p].id);
			return -1;
		}
	/* The height is read off a tape to the millimetre, and GSI's WI 43
	 * holds millimetres: the readings are taken from that height. */
	double hi_m = round(sc->instrument_height_m * 1000.0) / 1000.0;
	if (sc->n_setups == 0) {
		default_setups(sc, out, hi_m);
	} else {
		out->n_setups = (int)sc->n_setups;
		for (int s = 0; s < out->n_setups; s++)
			memcpy(out->setups[s].mark_ts_m, sc->setup_mark_ts_m[s], sizeof out->setups[s].mark_ts_m);
	}
	struct sim_rng rng;
	sim_rng_seed(&rng, seed, 8);
	double s_hz = sc->sigma_hz_arcsec * ARCSEC_RAD, s_v = sc->sigma_v_arcsec * ARCSEC_RAD;
	double s_c = sc->centring_mm * 1e-3;
	double c_rad = sc->collimation_arcsec * ARCSEC_RAD, i_rad = sc->tilting_axis_arcsec * ARCSEC_RAD;
	double k_rad = sc->vertical_index_arcsec * ARCSEC_RAD;
	int faces = sc->faces, rounds = sc->rounds;
	if (rounds > SIM_RAW_MAX_ROUNDS)
		rounds = SIM_RAW_MAX_ROUNDS;
	for (int s = 0; s < out->n_setups; s++) {
		struct sim_raw_setup *su = &out->setups[s];
		snprintf(su->id, sizeof su->id, "TS%d", s + 1);
		for (int p = 0; p < n; p++)
			if (strcmp(out->points[p].id, su->id) == 0) {
				snprintf(err, err_cap, "%s: point id '%s' is also the id of set-up %d's mark",
				         sc->path, su->id, s + 1);
				return -1;
			}
		su->hi_m = hi_m;
		/* A free set-up: the circle's zero is wherever the instrument
		 * was switched on.  Drawn before any noise, so that the
		 * orientations of a seed do not depend on the instrument. */
		su->omega_rad = 2.0 * M_PI * sim_rng_uniform(&rng);
	}
	for (int s = 0; s < out->n_setups; s++) {
		const struct sim_raw_setup *su = &out->setups[s];
		double I[3] = { su->mark_ts_m[0], su->mark_ts_m[1], su->mark_ts_m[2] + hi_m };
		/* Centring: one offset per target for the whole set-up, shared
		 * by its faces and rounds (docs/method.md §5.1, "Weights").
		 * Every draw is made at any sigma, zero included: a seed's
		 * noise of one kind does not depend on the sigma of another. */
		double off[SIM_SURVEY_MAX][3];
		for (int p = 0; p < n; p++)
			for (int k = 0; k < 3; k++)
				off[p][k] = s_c * sim_rng_gauss(&rng);
		for (int r = 0; r < rounds; r++)
			for (int f = 1; f <= faces; f++)
				for (int k = 0; k < n; k++) {
					/* Face II runs back through the targets, as
					 * the instrument is turned over once per round. */
					int p = f == 1 ? k : n - 1 - k;
					double d[3];
					for (int j = 0; j < 3; j++)
						d[j] = out->points[p].p_ts[j] + off[p][j] - I[j];
					double h = hypot(d[0], d[1]);
					double sd = sqrt(h * h + d[2] * d[2]);
					double az = atan2(d[1], d[0]), zen = atan2(h, d[2]);
					/* Nearer than 0.1 m, or within 0.06 degrees of the
					 * plumb line, no telescope can point at it. */
					if (sd < 0.1 || sin(zen) < 1e-3) {
						snprintf(err, err_cap, "%s: set-up %d's instrument is %.3f m from "
						         "point '%s' at a zenith angle of %.3f deg: it cannot be "
						         "read", sc->path, s + 1, sd, out->points[p].id,
						         zen * 180.0 / M_PI);
						return -1;
					}
					struct sim_raw_reading *rd = &out->readings[out->n_readings++];
					rd->setup = s;
					rd->point = p;
					rd->face = f;
					/* The instrument's errors: the collimation and
					 * tilting axis turn the direction one way in
					 * face I and the other in face II, which is why
					 * the faces' mean is free of them. */
					double e_hz = (c_rad / sin(zen) + i_rad / tan(zen)) * (f == 2 ? -1.0 : 1.0);
					double hz = az - su->omega_rad + (f == 2 ? M_PI : 0.0) + e_hz;
					double v = (f == 2 ? 2.0 * M_PI - zen : zen) + k_rad;
					double s_d = (sc->sigma_d_mm + sc->sigma_d_ppm * 1e-3 * sd) * 1e-3;
					rd->hz_rad = wrap_2pi(hz + s_hz * sim_rng_gauss(&rng));
					rd->v_rad = v + s_v * sim_rng_gauss(&rng);
					rd->sd_m = sd + s_d * sim_rng_gauss(&rng);
				}
	}
	return 0;
}

static void gsi_word_id(FILE *f, const char *head, const char *id)
{
	fprintf(f, "%s+", head);
	for (size_t k = strlen(id); k < GSI16_DATA; k++)
		fputc('0', f);
	fputs(id, f);
}

/* Rounds a non-negative value to whole units of the word; an angle that
 * rounds up to the full circle is zero. */
static long long units_of(double v, double unit, long long circle)
{
	long long u = llround(v / unit);
	return circle > 0 && u >= circle ? u - circle : u;
}

int sim_survey_raw_write_gsi(FILE *f, const struct sim_raw_survey *s)
{
	/* Angles in gon at 1e-5 (unit code 2: 0.03", far below any reading's
	 * noise), distances at 1e-5 m (unit code 8). */
	const double gon_unit = M_PI / 200.0 * 1e-5;
	unsigned block = 0;
	int cur = -1;
	for (int i = 0; i < s->n_readings; i++) {
		const struct sim_raw_reading *rd = &s->readings[i];
		if (rd->setup != cur) {
			cur = rd->setup;
			const struct sim_raw_setup *su = &s->setups[cur];
			/* WI 43 without a unit code: millimetres. */
			fprintf(f, "*41%04u+%016d ", ++block % 10000, 21);
			gsi_word_id(f, "42....", su->id);
			fprintf(f, " 43....+%016lld\n", llround(su->hi_m * 1000.0));
		}
		fprintf(f, "*");
		char head[8];
		snprintf(head, sizeof head, "11%04u", ++block % 10000);
		gsi_word_id(f, head, s->points[rd->point].id);
		fprintf(f, " 21.322+%016lld 22.322+%016lld 31..08+%016lld 87..18+%016d\n",
		        units_of(rd->hz_rad, gon_unit, 40000000LL), units_of(rd->v_rad, gon_unit, 0),
		        units_of(rd->sd_m, 1e-5, 0), 0);
	}
	return ferror(f) ? -1 : 0;
}
