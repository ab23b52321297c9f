/* SPDX-License-Identifier: BSD-2-Clause */
/* room_grid.c — the placement grid of room_grid.h. */
#include "room_grid.h"

#include <math.h>
#include <string.h>

#define R_SPHERE_M 0.075

const double room_grid_range_m[ROOM_GRID_RANGES] = {0.7, 0.8, 0.9, 1.0, 1.3, 1.8, 2.2};
static const double s_mm[] = {10, 25, 45, 60};
static const double angles_deg[] = {5, 30, 115, 140, 150, 160};

int room_grid(const struct sim_rooms_run *base, struct room_place *out, int cap)
{
	int n = 0;
	for (int ri = 0; ri < ROOM_GRID_RANGES; ri++) {
		double d = room_grid_range_m[ri], half = asin(R_SPHERE_M / d) * (180.0 / M_PI) + 1.0;
		for (int ai = 0; ai < (int)(sizeof angles_deg / sizeof angles_deg[0]); ai++) {
			if (sim_rooms_nearest_m(base, angles_deg[ai], half) < d + ROOM_GRID_GAP_M)
				continue;
			for (int si = 0; si < (int)(sizeof s_mm / sizeof s_mm[0]) && n < cap; si++)
				out[n++] = (struct room_place){ri, ai, si, d, angles_deg[ai], s_mm[si] * 1e-3};
		}
	}
	return n;
}

void room_grid_run(const struct sim_rooms_run *base, const struct room_place *p, uint64_t seed,
                   struct sim_rooms_run *run)
{
	*run = *base;
	run->seed = seed * 1000 + (uint64_t)(p->range_i * 100 + p->angle_i * 10 + p->s_i);
	run->duration_s = p->range_m > 1.5 ? 40.0 : 24.0;
	run->n = 1;
	struct sim_rooms_obj *o = &run->obj[0];
	memset(o, 0, sizeof *o);
	o->kind = SIM_INJECT_SPHERE;
	o->theta_deg = p->theta_deg;
	o->range_m = p->range_m;
	o->s_m = p->s_m;
	o->radius_m = R_SPHERE_M;
	o->appear_s = ROOM_GRID_APPEAR_S;
	o->leave_s = 1e9;
	o->what = "sphere";
}
