/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_survey.h — what the total station would measure in a scene (TS frame,
 * x north, y east, z up; docs/method.md §2): roof points C1..C6, the scanner's
 * feature point and every sphere centre, with the scene's Gaussian noise;
 * and the true extrinsics as JSON, so tests can judge the solver.
 */
#ifndef LMSCAL_SIM_SURVEY_H
#define LMSCAL_SIM_SURVEY_H

#include <stdint.h>
#include <stdio.h>

#include "sim_scene.h"

/* Most points a survey holds: roof, feature point, spheres. */
#define SIM_SURVEY_MAX (SIM_ROOF_POINTS + 1 + SIM_SCENE_MAX_SPHERES)

struct sim_survey_point {
	char   id[SIM_SCENE_NAME_MAX + 1];
	double p_ts[3];
};

/* Computes the noisy TS coordinates (noise sigma_m of the scene, stream
 * from seed).  Returns the number of points, or -1 with a reason in err
 * when the scene lacks roof or total_station. */
int sim_survey_points(const struct sim_scene *sc, uint64_t seed, struct sim_survey_point *pts,
                      char *err, size_t err_cap);
/* The same points without noise (the raw survey's targets). */
int sim_survey_true_points(const struct sim_scene *sc, struct sim_survey_point *pts, char *err,
                           size_t err_cap);
/* Writes "id,x,y,z" CSV (header first).  0 / -1 on a write error. */
int sim_survey_write_csv(FILE *f, const struct sim_survey_point *pts, int n);
/* Writes the scanner->vehicle pose as {"x":..,"y":..,"z":..,"alpha":..,
 * "beta":..,"gamma":..} (m, degrees in [0, 360)) and a newline. */
int sim_truth_write_json(FILE *f, const struct sim_scene *sc);

#endif
