/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_clutter.c — the detector in simulated rooms of things that are not
 * spheres (lms511-sim's scan model, 5 mrad spot, 24 s, two seeds):
 *   clutter_room.yaml: walls with ends and a corner, a door frame, chair and
 *     table legs, a column, two people walking; four placed spheres.
 *     Targets: 0 false locks; each sphere one lock within 1.5/5/1.5 mm.
 *   clutter_standing.yaml: the stated limit: a 55 mm post there from the
 *     start (a lock only as "standing") and a person standing still for
 *     4 s (legs of sphere-like radius: may lock; counted, no target).
 * Printed, never asserted (test_clutter asserts the first).
 */
#include <math.h>
#include <stdio.h>

#include "sim_rooms.h"

#define SEEDS 2

int main(void)
{
	static struct sim_rooms_scene_result r;
	char err[512];
	int fl = 0, miss = 0, dup = 0, off = 0, n = 0;
	double emax[3] = {0, 0, 0}, cpu = 0.0;
	long scans = 0;
	for (int seed = 1; seed <= SEEDS; seed++) {
		if (sim_rooms_scene("tests/data/scenes/clutter_room.yaml", 24.0, (uint64_t)seed, &r, err,
		                    sizeof err) < 0) {
			printf("clutter: %s\n", err);
			return 1;
		}
		fl += r.false_locks;
		if (r.false_locks && seed == 1)
			printf("  false lock at x %.3f z %.3f\n", r.false_x_m, r.false_z_m);
		cpu += r.seconds;
		scans += r.scans;
		for (int i = 0; i < r.n_spheres; i++) {
			n++;
			miss += r.sphere_locks[i] == 0;
			dup += r.sphere_locks[i] > 1;
			int bad = 0;
			for (int k = 0; k < 3; k++) {
				emax[k] = fmax(emax[k], fabs(r.err_m[i][k]));
				bad |= fabs(r.err_m[i][k]) > (k == 1 ? 0.005 : 0.0015);
			}
			off += r.sphere_locks[i] && bad;
		}
	}
	printf("clutter room (walls, wall ends, corner, door frame, chair/table legs, column, 2 walkers), 24 s x %d seeds:\n",
	       SEEDS);
	printf("  false locks %d (target 0); spheres %d: missed %d, duplicate %d, outside 1.5/5/1.5 mm %d "
	       "(target 0 each); max |err| %.2f %.2f %.2f mm\n",
	       fl, n, miss, dup, off, emax[0] * 1e3, emax[1] * 1e3, emax[2] * 1e3);
	printf("  detect + track: %.0f scans/s (one thread, wall clock)\n", cpu > 0 ? scans / cpu : 0.0);
	int lim = 0, lim_st = 0;
	for (int seed = 1; seed <= SEEDS; seed++) {
		if (sim_rooms_scene("tests/data/scenes/clutter_standing.yaml", 24.0, (uint64_t)seed, &r, err,
		                    sizeof err) < 0) {
			printf("clutter: %s\n", err);
			return 1;
		}
		lim += r.false_locks;
		lim_st += r.false_standing;
	}
	printf("stated limit (a 55 mm post from the start, a person standing 4 s), 24 s x %d seeds:\n", SEEDS);
	printf("  locks %d, of which standing %d (the post: standing only; standing legs: no target)\n", lim,
	       lim_st);
	return 0;
}
