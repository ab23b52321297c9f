/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_mixed.c — honesty of the fix's sigmas with mixed pixels: one
 * sphere at 2, 2.5 and 3 m in lms511-sim's scan model (σ_r 7 mm), a wall
 * 0.3 m behind it (so its edge beams blend sphere and wall), a thin beam
 * and the LMS511's 5 mrad spot; 10 s at 25 Hz per seed.  Printed against
 * the targets (never asserted): RMS(error/σ) <= 1.2 per axis over the
 * seeds, and the RMS error of a fix from 10 s at 2–3 m <= 1 mm per axis.
 * Beside the thin-beam rows, the Cramér–Rao bound of y for the beams the
 * fit uses (the end beam of each side trimmed) and for all the beams the
 * circle meets: the fused fit reaches the first; only the silhouette
 * beams, which a real spot mixes, would carry it below 1 mm at 2.5–3 m.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "circlefit.h"
#include "detect.h"
#include "sim_geom.h"
#include "sim_rng.h"
#include "sim_scan.h"
#include "sim_scene.h"
#include "track.h"

#define SEEDS 16

static struct sim_scene scene;

/* Range along the beam at telegram angle th_deg to the circle (xc, zc, r)
 * of the scan plane, 0 for a miss. */
static double circle_range(double xc, double zc, double r, double th_deg)
{
	double t = th_deg * (M_PI / 180.0), dx = -cos(t), dz = -sin(t);
	double b = dx * xc + dz * zc, q = b * b - (xc * xc + zc * zc) + r * r;
	return q > 0.0 ? b - sqrt(q) : 0.0;
}

/* Cramér–Rao bound of y for a thin beam: range noise sigma_m on each beam
 * the circle (xc, zc, r') meets, averaged over n_scans, the first and last
 * `trim` beams left out (as the detector trims them); y = sqrt(R² − r'²),
 * so sd(y) = (r'/S)·sd(r').  Returns sd(y), or -1 when singular. */
static double crb_y(const struct lmd_channel *c, double xc, double zc, double R, double S,
                    double sigma_m, int n_scans, int trim)
{
	double rp = sqrt(R * R - S * S);
	int first = -1, last = -1;
	for (unsigned i = 0; i < c->count; i++)
		if (circle_range(xc, zc, rp, lmd_angle_deg(c, i)) > 0.0) {
			if (first < 0)
				first = (int)i;
			last = (int)i;
		}
	if (first < 0)
		return -1.0;
	double H[3][3] = {{0}};
	const double h = 1e-7;
	for (int i = first + trim; i <= last - trim; i++) {
		double th = lmd_angle_deg(c, (unsigned)i), g[3];
		for (int k = 0; k < 3; k++) {
			double p[3] = {xc, zc, rp}, m[3] = {xc, zc, rp};
			p[k] += h;
			m[k] -= h;
			g[k] = (circle_range(p[0], p[1], p[2], th) - circle_range(m[0], m[1], m[2], th)) / (2 * h);
		}
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++)
				H[a][b] += g[a] * g[b];
	}
	double C[3][3];
	if (cfit_inv3(H, C) < 0)
		return -1.0;
	return rp / S * sqrt(C[2][2]) * sigma_m / sqrt((double)n_scans);
}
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
			if (spots[si] == 0.0) {
				/* the information in the beams the fit uses: the bound */
				struct sim_rng rng0;
				sim_rng_seed(&rng0, 1, 7);
				struct sim_scan_meta meta0 = {0, 0, 0, 40500};
				sim_scan_make(&scene, &out, 1.0, &meta0, &rng0, &scan);
				const struct lmd_channel *ch = lmd_channel(&scan, "DIST1");
				if (ch)
					printf("  D = %.1f m: bound on y for 250 scans, thin beam: %.2f mm with the end beams trimmed "
					       "(as fitted), %.2f mm with them\n",
					       D, crb_y(ch, 0.2, -D, 0.075, 0.03, 0.007, 250, 1) * 1e3,
					       crb_y(ch, 0.2, -D, 0.075, 0.03, 0.007, 250, 0) * 1e3);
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
