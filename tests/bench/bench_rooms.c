/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_rooms.c — the detector on real rooms: the device recordings looped
 * to 24 s (LMS511) and 60 s (TiM) with simulated spheres put into them (tests/support/sim_inject.c,
 * placements in tests/support/sim_rooms.c), several seeds per placement set.
 * Printed against the targets (never asserted here; test_rooms asserts):
 *   - false locks: 0 per recording and set (a placed pole or leg of
 *     sphere-like radius is the stated limit, counted apart);
 *   - every sphere with >= 10 visible beams: exactly one lock, last fix
 *     within 1.5 mm in x and z and 5 mm in y;
 *   - RMS(error/σ) per axis <= 1.2 (over all spheres and seeds);
 *   - detect + track throughput on the injected scans, one thread (for
 *     comparison with bench_detect's 50 000 scans/s target).
 * LMSCAL_CAPTURES names the recordings' directory (tests/data/captures).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_rooms.h"

#define SEEDS 4

static struct lmd_scan scans[SIM_ROOMS_MAX_SCANS];

/* Injected noise: each recording's own σ_r (the detector's estimate
 * from the room, printed as "measured").  The TiM's 11 mm over 0.33°
 * beams needs longer than the LMS511 for a 1 mm lock: it runs 60 s. */
static const struct {
	const char *file;
	double sigma_r_m;
	double duration_s;
} rec[2] = {
	{"lms511-20210302-device.bin", 0.0036, 24.0},
	{"tim7xx-device.bin", 0.0108, 60.0},
};

int main(void)
{
	const char *dir = getenv("LMSCAL_CAPTURES");
	if (!dir || !*dir)
		dir = "tests/data/captures";
	/* BENCH_ROOMS_VERBOSE=1: every fix's error against its sigmas */
	const char *vb = getenv("BENCH_ROOMS_VERBOSE");
	int verbose = vb && *vb && *vb != '0';
	int all_ok = 1;
	long scans_total = 0;
	double secs_total = 0.0;
	for (int spot = 0; spot < 2; spot++) {
	double z2[3] = {0, 0, 0};
	int nz = 0;
	printf("beam spot %s\n", spot ? "5 mrad (mixed pixels)" : "thin");
	for (int r = 0; r < 2; r++) {
		char path[1024], err[256];
		snprintf(path, sizeof path, "%s/%s", dir, rec[r].file);
		struct sim_rooms_run run;
		memset(&run, 0, sizeof run);
		run.n_scans = sim_rooms_load(path, scans, SIM_ROOMS_MAX_SCANS, &run.period_s, err, sizeof err);
		if (run.n_scans < 0) {
			printf("  %s\n", err);
			return 1;
		}
		run.scans = scans;
		run.duration_s = rec[r].duration_s;
		run.sigma_r_m = rec[r].sigma_r_m;
		run.spot_mrad = spot ? 5.0 : 0.0;
		printf("  %s: %d scans looped to %.0f s, injected sigma_r %.1f mm\n", rec[r].file,
		       run.n_scans, rec[r].duration_s, rec[r].sigma_r_m * 1e3);
		for (int set = 0; set < SIM_ROOMS_N_SETS; set++) {
			int fl = 0, fl_st = 0, miss = 0, dup = 0, out_tol = 0, n_sph = 0, occl = 0;
			double emax[3] = {0, 0, 0};
			uint64_t refused[TRACK_N_REFUSALS] = {0};
			double sig_meas = 0.0;
			for (int seed = 1; seed <= SEEDS; seed++) {
				sim_rooms_setup(r, set, &run);
				run.seed = (uint64_t)(seed * 1000 + set * 10 + r);
				struct sim_rooms_result res;
				if (sim_rooms_run(&run, &res) < 0) {
					printf("  run failed\n");
					return 1;
				}
				scans_total += res.scans;
				sig_meas = res.sigma_r_m;
				for (int q = 0; q < TRACK_N_REFUSALS; q++)
					refused[q] += res.refused[q];
				secs_total += res.seconds;
				fl += res.false_locks;
				fl_st += res.false_standing;
				if (res.false_locks && seed == 1)
					printf("    false lock at x %.3f z %.3f\n", res.false_x_m, res.false_z_m);
				for (int i = 0; i < run.n; i++) {
					const struct sim_rooms_sphere_result *s = &res.sph[i];
					if (run.obj[i].kind != SIM_INJECT_SPHERE || s->visible_beams < 10)
						continue;
					n_sph++;
					if (s->locks == 0) {
						miss++;
						if (seed == 1)
							printf("    missed: %s (%d beams)\n", run.obj[i].what, s->visible_beams);
						continue;
					}
					dup += s->locks > 1;
					occl += s->occluded;
					int bad = 0;
					for (int k = 0; k < 3; k++) {
						emax[k] = fmax(emax[k], fabs(s->err_m[k]));
						if (s->sigma_m[k] > 0.0) {
							z2[k] += pow(s->err_m[k] / s->sigma_m[k], 2);
						}
						bad |= fabs(s->err_m[k]) > (k == 1 ? 0.005 : 0.0015);
					}
					nz++;
					out_tol += bad;
					if (verbose)
						printf("      %s seed %d: err/sigma %+.2f %+.2f %+.2f  err %+.2f %+.2f %+.2f mm  sigma %.2f %.2f %.2f mm\n",
						       run.obj[i].what, seed, s->err_m[0] / s->sigma_m[0],
						       s->err_m[1] / s->sigma_m[1], s->err_m[2] / s->sigma_m[2],
						       s->err_m[0] * 1e3, s->err_m[1] * 1e3, s->err_m[2] * 1e3,
						       s->sigma_m[0] * 1e3, s->sigma_m[1] * 1e3, s->sigma_m[2] * 1e3);
					if (bad && seed == 1)
						printf("    off: %s err %.2f %.2f %.2f mm sigma %.2f %.2f %.2f\n",
						       run.obj[i].what, s->err_m[0] * 1e3, s->err_m[1] * 1e3,
						       s->err_m[2] * 1e3, s->sigma_m[0] * 1e3, s->sigma_m[1] * 1e3,
						       s->sigma_m[2] * 1e3);
				}
			}
			/* poles and legs standing from the start: the stated limit
			 * allows a lock only with the "standing" flag */
			int limit = set == SIM_ROOMS_SET_POLES;
			int ok = (limit ? fl == fl_st : fl == 0) && !miss && !dup && !out_tol;
			all_ok &= ok;
			printf("    %-20s false locks %d%s%s  spheres %d: missed %d, "
			       "duplicate %d, outside 1.5/5/1.5 mm %d, occluded %d; max |err| %.2f %.2f %.2f mm\n",
			       sim_rooms_set_name(set), fl, limit ? " of which standing " : "",
			       limit ? (fl_st == fl ? "all (target: all)" : "not all (target: all)") : " (target 0)",
			       n_sph, miss, dup,
			       out_tol, occl, emax[0] * 1e3, emax[1] * 1e3, emax[2] * 1e3);
			printf("      measured sigma_r %.1f mm; lock refusals:", sig_meas * 1e3);
			for (int q = 1; q < TRACK_N_REFUSALS; q++)
				if (refused[q])
					printf(" %s %llu", track_refusal_str((enum track_refusal)q),
					       (unsigned long long)refused[q]);
			printf("\n");
		}
	}
	if (nz)
		printf("  RMS(error/sigma) x %.2f y %.2f z %.2f over %d fixes (target <= 1.2)\n",
		       sqrt(z2[0] / nz), sqrt(z2[1] / nz), sqrt(z2[2] / nz), nz);
	}
	/* The partly hidden spheres missed above, held longer: half an arc
	 * carries half the information, and the lock waits for the fused
	 * centre's 1 mm standard error. */
	printf("partly hidden spheres held longer (every sphere with >= 10 visible beams, %d seeds):\n", SEEDS);
	static const struct { int rec, set; double spot, dur; } hold[] = {
		{0, SIM_ROOMS_SET_OCCLUDED, 5.0, 72.0},
		{1, SIM_ROOMS_SET_CLUTTER, 0.0, 240.0},
		{1, SIM_ROOMS_SET_CLUTTER, 5.0, 240.0},
		{1, SIM_ROOMS_SET_OCCLUDED, 0.0, 240.0},
	};
	for (size_t h = 0; h < sizeof hold / sizeof hold[0]; h++) {
		char path[1024], err[256];
		snprintf(path, sizeof path, "%s/%s", dir, rec[hold[h].rec].file);
		struct sim_rooms_run run;
		memset(&run, 0, sizeof run);
		run.n_scans = sim_rooms_load(path, scans, SIM_ROOMS_MAX_SCANS, &run.period_s, err, sizeof err);
		if (run.n_scans < 0) {
			printf("  %s\n", err);
			return 1;
		}
		run.scans = scans;
		run.duration_s = hold[h].dur;
		run.sigma_r_m = rec[hold[h].rec].sigma_r_m;
		run.spot_mrad = hold[h].spot;
		int n_sph = 0, one = 0, in_tol = 0, fl = 0;
		for (int seed = 1; seed <= SEEDS; seed++) {
			sim_rooms_setup(hold[h].rec, hold[h].set, &run);
			run.seed = (uint64_t)(seed * 1000 + hold[h].set * 10 + hold[h].rec);
			struct sim_rooms_result res;
			if (sim_rooms_run(&run, &res) < 0)
				return 1;
			fl += res.false_locks;
			for (int i = 0; i < run.n; i++) {
				const struct sim_rooms_sphere_result *sr = &res.sph[i];
				if (run.obj[i].kind != SIM_INJECT_SPHERE || sr->visible_beams < 10)
					continue;
				n_sph++;
				one += sr->locks == 1;
				in_tol += sr->locks == 1 && fabs(sr->err_m[0]) <= 0.0015 &&
				          fabs(sr->err_m[1]) <= 0.005 && fabs(sr->err_m[2]) <= 0.0015;
			}
		}
		printf("  %s, %s, %s, %.0f s: spheres %d, one lock %d, within 1.5/5/1.5 mm %d; false locks %d\n",
		       rec[hold[h].rec].file, sim_rooms_set_name(hold[h].set),
		       hold[h].spot > 0 ? "5 mrad spot" : "thin beam", hold[h].dur, n_sph, one, in_tol, fl);
	}
	printf("detect + track on injected real scans: %.0f scans/s (one thread, wall clock) "
	       "(the 50 000 scans/s target is bench_detect's synthetic scene; real rooms carry more candidates)\n",
	       secs_total > 0 ? scans_total / secs_total : 0.0);
	printf("rooms: %s\n", all_ok ? "all targets met" : "targets missed (see above)");
	return 0;
}
