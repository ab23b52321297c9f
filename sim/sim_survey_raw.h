/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_survey_raw.h — the survey as a surveyor takes it: raw readings of a
 * total station from free set-ups around the van (docs/method.md §5.1).
 * Every set-up reads the roof points, the feature point and every sphere
 * centre: horizontal direction Hz on a circle of unknown zero, zenith angle
 * V and slope distance SD to the target's centre, in face I and, with
 * faces 2, face II; written as Leica GSI-16 (docs/survey-formats.md, "Raw
 * readings").  Frame T: x north, y east, z up.
 */
#ifndef LMSCAL_SIM_SURVEY_RAW_H
#define LMSCAL_SIM_SURVEY_RAW_H

#include <stdint.h>
#include <stdio.h>

#include "sim_scene.h"
#include "sim_survey.h"

#define SIM_RAW_MAX_ROUNDS   10
#define SIM_RAW_MAX_READINGS (SIM_TS_MAX_SETUPS * SIM_SURVEY_MAX * 2 * SIM_RAW_MAX_ROUNDS)

struct sim_raw_setup {
	char   id[16];            /* the mark's point id, "TS1".. */
	double mark_ts_m[3];      /* the mark on the ground */
	double hi_m;              /* instrument centre above the mark (to the mm) */
	double omega_rad;         /* orientation: azimuth = Hz + omega (face I) */
};

/* One pointing: the three readings a total station stores in one block. */
struct sim_raw_reading {
	int    setup;             /* index into setups */
	int    point;             /* index into points */
	int    face;              /* 1 or 2 */
	double hz_rad;            /* [0, 2 pi), clockwise */
	double v_rad;             /* zenith angle; face II above pi */
	double sd_m;              /* to the target's centre */
};

struct sim_raw_survey {
	int n_points, n_setups, n_readings;
	struct sim_survey_point points[SIM_SURVEY_MAX];   /* true TS coordinates */
	struct sim_raw_setup setups[SIM_TS_MAX_SETUPS];
	struct sim_raw_reading readings[SIM_RAW_MAX_READINGS];
};

/* The readings of the scene's survey: set-ups from total_station.setups
 * (or the default two), orientations and noise from the stream of seed.
 * Returns 0, or -1 with a reason in err (no roof or total station, a
 * target at the instrument, a point id that GSI-16 cannot carry or that
 * is also a set-up's id). */
int sim_survey_raw(const struct sim_scene *sc, uint64_t seed, struct sim_raw_survey *out,
                   char *err, size_t err_cap);

/* Writes the survey as GSI-16: per set-up a code block (WI 41, station id
 * in 42, instrument height in 43, millimetres), then one block per
 * pointing with WI 11, 21, 22 (gon, 1e-5), 31 (1e-5 m) and 87 (0).
 * Returns 0, or -1 on a write error. */
int sim_survey_raw_write_gsi(FILE *f, const struct sim_raw_survey *s);

#endif
