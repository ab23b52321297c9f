/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_mixed.c — honesty of the fix's sigmas with mixed pixels: one
 * sphere at 2, 2.5 and 3 m in lms511-sim's scan model (σ_r 7 mm), a wall
 * 0.3 m behind it (so its edge beams blend sphere and wall), a thin beam
 * and the LMS511's 5 mrad spot; 10 s at 25 Hz per seed.  Printed against
 * the targets (never asserted): RMS(error/σ) <= 1.2 per axis over the
 * seeds, and the RMS error of a fix from 10 s at 2–3 m <= 1 mm per axis.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "detect.h"
#include "sim_geom.h"
#include "sim_rng.h"
#include "sim_scan.h"
#include "sim_scene.h"
#include "track.h"

#define SEEDS 16

static struct sim_scene scene;
static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

int main(void)
{
	static const double ranges[] = {2.0, 2.5, 3.0};
	static const double spots[] = {0.0, 5.0};
	printf("mixed pixels: sphere S = 30 mm before a wall 0.3 m behind it, sigma_r 7 mm, 10 s at 25 Hz, %d seeds\n",
	       SEEDS);
	printf("  targets: RMS(error/sigma) <= 1.2 per axis; RMS error <= 1 mm per axis at 2-3 m\n");
	for (size_t si = 0; si < sizeof spots / sizeof spots[0]; si++) {
		for (size_t ri = 0; ri < sizeof ranges / sizeof ranges[0]; ri++) {
			double D = ranges[ri];
			char yaml[1024], err[256];
			/* scan plane = vehicle x-z (pose zero), the 90° beam is −z; sector
			 * 80–100° keeps the ray casting short */
			snprintf(yaml, sizeof yaml,
			         "scanner: {pose: [0, 0, 0, 0, 0, 0], start_deg: 80, stop_deg: 100, spot_mrad: %g}\n"
			         "spheres:\n  - {id: S1, centre_m: [0.2, 0.03, %.3f], radius_m: 0.075, appear_s: 1}\n"
			         "planes:\n  - {name: wall, point: [0, 0, %.3f], normal: [0, 0, 1]}\n",
			         spots[si], -D, -D - 0.3);
			if (sim_scene_parse("bench", yaml, strlen(yaml), &scene, err, sizeof err) < 0) {
				printf("  scene: %s\n", err);
				return 1;
			}
			struct sim_output out;
			sim_output_default(&scene, &out);
			double z2[3] = {0, 0, 0}, e2[3] = {0, 0, 0};
			int nfix = 0;
			for (int seed = 1; seed <= SEEDS; seed++) {
				struct sim_rng rng;
				sim_rng_seed(&rng, (uint64_t)seed, 7);
				struct detect_params dp;
				struct track_params tp;
				detect_params_default(&dp);
				track_params_default(&tp);
				detect_work_init(&work);
				track_init(&trk, &tp, 1);
				struct track_event ev[TRACK_MAX_EVENTS];
				struct track_fix last;
				memset(&last, 0, sizeof last);
				int have = 0;
				for (int k = 0; k <= 275; k++) {     /* 1 s of wall, then 10 s */
					double t = k * 0.04;
					int ne;
					if (k < 275) {
						struct sim_scan_meta meta = {(uint16_t)k, (uint16_t)k, (uint64_t)(t * 1e6), 40500};
						sim_scan_make(&scene, &out, t, &meta, &rng, &scan);
						detect_scan(&dp, &scan, &work, &det);
						ne = track_scan(&trk, t, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
					} else {
						ne = track_finish(&trk, ev, TRACK_MAX_EVENTS);
					}
					for (int e = 0; e < ne; e++)
						if (fabs(ev[e].fix.x_m - 0.2) < 0.03) {
							last = ev[e].fix;
							have = 1;
						}
				}
				if (!have)
					continue;
				double truth[3] = {0.2, 0.03, -D}, got[3] = {last.x_m, last.y_m, last.z_m};
				double sig[3] = {last.sigma_x_m, last.sigma_y_m, last.sigma_z_m};
				for (int a = 0; a < 3; a++) {
					double e = got[a] - truth[a];
					z2[a] += sig[a] > 0 ? e * e / (sig[a] * sig[a]) : 0.0;
					e2[a] += e * e;
				}
				nfix++;
			}
			printf("  %s, D = %.1f m: %d/%d fixes; RMS(error/sigma) x %.2f y %.2f z %.2f; RMS error %.2f %.2f %.2f mm\n",
			       spots[si] > 0 ? "5 mrad spot" : "thin beam  ", D, nfix, SEEDS,
			       nfix ? sqrt(z2[0] / nfix) : 0.0, nfix ? sqrt(z2[1] / nfix) : 0.0,
			       nfix ? sqrt(z2[2] / nfix) : 0.0, nfix ? sqrt(e2[0] / nfix) * 1e3 : 0.0,
			       nfix ? sqrt(e2[1] / nfix) * 1e3 : 0.0, nfix ? sqrt(e2[2] / nfix) * 1e3 : 0.0);
		}
	}
	return 0;
}
