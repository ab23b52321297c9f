/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * room_grid.h — the free-standing placement grid in the LMS511 room
 * recording: ranges 0.7–2.2 m, six telegram angles, S 10–60 mm, each
 * placement where the recorded room stands at least ROOM_GRID_GAP_M
 * behind the sphere's centre over its span and a degree either side.
 * test_placements asserts over it and bench_placements prints it: one
 * grid, so that the figures of the one are the checks of the other.
 */
#ifndef LMSCAL_ROOM_GRID_H
#define LMSCAL_ROOM_GRID_H

#include <stdint.h>
#include "sim_rooms.h"

#define ROOM_GRID_RANGES 7
#define ROOM_GRID_MAX (ROOM_GRID_RANGES * 6 * 4)
#define ROOM_GRID_GAP_M 0.15
#define ROOM_GRID_APPEAR_S 2.0     /* the sphere appears this long into the run */

struct room_place {
	int    range_i, angle_i, s_i;  /* indices into the grid's axes */
	double range_m, theta_deg, s_m;
};

/* The ranges of the grid, one group each (m). */
extern const double room_grid_range_m[ROOM_GRID_RANGES];

/* The placements base's recording leaves free, range by range; returns how
 * many (at most cap). */
int room_grid(const struct sim_rooms_run *base, struct room_place *out, int cap);

/* base with the sphere of p put in (radius 0.075 m), for seed: its own
 * noise stream per placement and seed, and time enough to lock (the 1 mm
 * lock of a 13-beam arc at 2.2 m takes 30 s at 7 mm). */
void room_grid_run(const struct sim_rooms_run *base, const struct room_place *p, uint64_t seed,
                   struct sim_rooms_run *run);

#endif
