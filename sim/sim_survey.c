/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_survey.c — simulated total-station survey and ground truth.  Points
 * are written with 10 decimals (0.1 nm) so a noiseless survey reproduces
 * the transformed truth far below any tolerance a solver test uses.
 */
#include "sim_survey.h"

#include <stdio.h>
#include <string.h>

#include "sim_rng.h"

static void add_point(struct sim_survey_point *p, const char *id, const double v[3],
                      double sigma, struct sim_rng *rng)
{
	snprintf(p->id, sizeof p->id, "%s", id);
	for (int k = 0; k < 3; k++)
		p->p_ts[k] = v[k] + (sigma > 0.0 ? sigma * sim_rng_gauss(rng) : 0.0);
}

/* The points in the TS frame, with noise sigma per axis (none at 0). */
static int survey_points(const struct sim_scene *sc, double sigma, struct sim_rng *rng,
                         struct sim_survey_point *pts, char *err, size_t err_cap)
{
	if (!sc->has_roof || !sc->has_total_station) {
		snprintf(err, err_cap, "%s: --survey needs the 'roof' and 'total_station' sections",
		         sc->path);
		return -1;
	}
	const struct sim_pose *tTv = &sc->ts_T_vehicle;
	double p[3];
	int n = 0;
	for (int i = 0; i < SIM_ROOF_POINTS; i++) {
		char id[3] = { 'C', (char)('1' + i), '\0' };   /* C1..C6 */
		sim_pose_apply(tTv, sc->roof_m[i], p);
		add_point(&pts[n++], id, p, sigma, rng);
	}
	struct sim_pose tTs;
	sim_pose_compose(tTv, &sc->scanner.vehicle_T_scanner, &tTs);
	sim_pose_apply(&tTs, sc->feature_scanner_m, p);
	add_point(&pts[n++], sc->feature_id, p, sigma, rng);
	for (unsigned i = 0; i < sc->n_spheres; i++) {
		sim_pose_apply(tTv, sc->spheres[i].centre_m, p);
		add_point(&pts[n++], sc->spheres[i].id, p, sigma, rng);
	}
	return n;
}

int sim_survey_points(const struct sim_scene *sc, uint64_t seed, struct sim_survey_point *pts,
                      char *err, size_t err_cap)
{
	struct sim_rng rng;
	sim_rng_seed(&rng, seed, 3);
	return survey_points(sc, sc->ts_sigma_m, &rng, pts, err, err_cap);
}

int sim_survey_true_points(const struct sim_scene *sc, struct sim_survey_point *pts, char *err,
                           size_t err_cap)
{
	return survey_points(sc, 0.0, NULL, pts, err, err_cap);
}

int sim_survey_write_csv(FILE *f, const struct sim_survey_point *pts, int n)
{
	fprintf(f, "id,x,y,z\n");
	for (int i = 0; i < n; i++)
		fprintf(f, "%s,%.10f,%.10f,%.10f\n", pts[i].id, pts[i].p_ts[0], pts[i].p_ts[1],
		        pts[i].p_ts[2]);
	return ferror(f) ? -1 : 0;
}

int sim_truth_write_json(FILE *f, const struct sim_scene *sc)
{
	const struct sim_pose *vTs = &sc->scanner.vehicle_T_scanner;
	double a, b, g;
	sim_pose_angles_deg(vTs, &a, &b, &g);
	fprintf(f, "{\"x\":%.10f,\"y\":%.10f,\"z\":%.10f,\"alpha\":%.10f,\"beta\":%.10f,"
	           "\"gamma\":%.10f}\n", vTs->t[0], vTs->t[1], vTs->t[2], a, b, g);
	return ferror(f) ? -1 : 0;
}
