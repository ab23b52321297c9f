/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_placements.c — how honest the fixes' sigmas are where an operator
 * might put a sphere: the free-standing grid of test_placements (the real
 * LMS511 room looped, 0.7–2.2 m, S 10–60 mm, angles across the room, the
 * 5 mrad spot and 7 mm noise on the sphere, seeds 1–2), grouped by range.
 * Printed per group (never asserted here; test_placements asserts the
 * locks, test_rooms the sigmas):
 *   - RMS(error/σ) per axis of the last fixes (target <= 1.2 in every
 *     group);
 *   - the mean error along the line of sight and the mean σ in x and z
 *     (a range bias the sigmas do not carry shows as the first above the
 *     second);
 *   - the median and the largest time from the sphere's appearance to its
 *     lock;
 *   - false locks (target 0).
 * BENCH_PLACEMENTS_VERBOSE=1: every fix.  LMSCAL_CAPTURES names the
 * recordings' directory (tests/data/captures).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "room_grid.h"
#include "sim_rooms.h"

#define SIGMA_SPHERE 0.007
#define MAX_PER_GROUP 64

static struct lmd_scan lms[SIM_ROOMS_MAX_SCANS];
static struct sim_rooms_run base;


static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

int main(void)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	const char *vb = getenv("BENCH_PLACEMENTS_VERBOSE");
	int verbose = vb && *vb && *vb != '0';
	char path[1024], err[256];
	snprintf(path, sizeof path, "%s/%s", d && *d ? d : "tests/data/captures", "lms511-20210302-device.bin");
	base.n_scans = sim_rooms_load(path, lms, SIM_ROOMS_MAX_SCANS, &base.period_s, err, sizeof err);
	if (base.n_scans < 0) {
		printf("%s\n", err);
		return 1;
	}
	base.scans = lms;
	base.sigma_r_m = SIGMA_SPHERE;
	base.spot_mrad = 5.0;
	static struct room_place grid[ROOM_GRID_MAX];
	static struct sim_rooms_run run;
	static struct sim_rooms_result res;
	const int ng = room_grid(&base, grid, ROOM_GRID_MAX);
	int worst_ok = 1, false_total = 0;
	printf("free-standing grid in the LMS511 room, 5 mrad spot, sphere sigma_r 7 mm, seeds 1-2\n");
	for (int ri = 0, g = 0; ri < ROOM_GRID_RANGES; ri++) {
		const double D = room_grid_range_m[ri];
		double z2[3] = {0, 0, 0}, bias = 0.0, sig = 0.0, delay[MAX_PER_GROUP];
		int n = 0, missed = 0, fl = 0;
		for (; g < ng && grid[g].range_i == ri; g++) {
			const struct room_place *p = &grid[g];
			for (uint64_t seed = 1; seed <= 2; seed++) {
				room_grid_run(&base, p, seed, &run);
				if (sim_rooms_run(&run, &res) < 0) {
					printf("run failed\n");
					return 1;
				}
				const struct sim_rooms_sphere_result *s = &res.sph[0];
				if (s->visible_beams < 12)
					continue;
				fl += res.false_locks;
				if (s->locks < 1 || n >= MAX_PER_GROUP) {
					missed += s->locks < 1;
					continue;
				}
				double th = p->theta_deg * (M_PI / 180.0);
				/* line of sight (x, z) = (−cos θ, −sin θ) */
				double e_los = -s->err_m[0] * cos(th) - s->err_m[2] * sin(th);
				for (int k = 0; k < 3; k++)
					z2[k] += pow(s->err_m[k] / s->sigma_m[k], 2);
				bias += e_los;
				sig += 0.5 * (s->sigma_m[0] + s->sigma_m[2]);
				delay[n++] = s->lock_t_s - ROOM_GRID_APPEAR_S;
				if (verbose)
					printf("    %.1f m %5.0f deg S %2.0f mm seed %d: err/sigma %+.2f %+.2f %+.2f  "
					       "err %+.2f %+.2f %+.2f mm (los %+.2f)  sigma %.2f %.2f %.2f mm  lock %.1f s\n",
					       D, p->theta_deg, p->s_m * 1e3, (int)seed, s->err_m[0] / s->sigma_m[0],
					       s->err_m[1] / s->sigma_m[1], s->err_m[2] / s->sigma_m[2],
					       s->err_m[0] * 1e3, s->err_m[1] * 1e3, s->err_m[2] * 1e3, e_los * 1e3,
					       s->sigma_m[0] * 1e3, s->sigma_m[1] * 1e3, s->sigma_m[2] * 1e3,
					       s->lock_t_s - ROOM_GRID_APPEAR_S);
			}
		}
		false_total += fl;
		if (!n) {
			printf("  %.1f m: no placement\n", D);
			continue;
		}
		qsort(delay, (size_t)n, sizeof delay[0], cmp_double);
		double rx = sqrt(z2[0] / n), ry = sqrt(z2[1] / n), rz = sqrt(z2[2] / n);
		worst_ok &= rx <= 1.2 && ry <= 1.2 && rz <= 1.2;
		printf("  %.1f m: %2d fixes (missed %d, false locks %d); RMS(error/sigma) x %.2f y %.2f z %.2f; "
		       "line-of-sight error mean %+.2f mm, sigma x/z mean %.2f mm; lock after %.1f s median, "
		       "%.1f s max\n",
		       D, n, missed, fl, rx, ry, rz, bias / n * 1e3, sig / n * 1e3, delay[n / 2], delay[n - 1]);
	}
	printf("placements: %s; false locks %d (target 0)\n",
	       worst_ok ? "RMS(error/sigma) <= 1.2 in every group" : "RMS(error/sigma) above 1.2 in a group",
	       false_total);
	return 0;
}
