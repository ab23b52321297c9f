/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * bench_detect.c — figures for the detector and the tracker against the
 * docs/design.md targets (printed, never asserted):
 *   1. detect_scan + track_scan throughput on 1141-point scans with three
 *      spheres, a wall and the ground (target: the daemon's 50 000 scans/s
 *      including decode, i.e. ≤ 20 µs per scan);
 *   2. one line's circle fit at 3–5 m, σ_r = 7 mm: trimmed centre RMSE
 *      against the KCR bound (target ≤ 1.1×) and radius bias against σ²/R
 *      (target ≤ 0.2), for each fitter, and at σ_r = 1 mm where the
 *      small-noise theory holds.  The radius bias judged against the
 *      target is the median (per-line estimates have no finite moments,
 *      docs/method.md §4), printed with its standard error; the 5 %-trimmed
 *      mean (5 % off each end) is printed beside it.  "det." marks the
 *      detector's fitter (detect.c: Hyper start, cfit_beam); "range ML"
 *      is cfit_range started from it, plain and with either correction;
 *      each fitter's statistics are over its own successful fits;
 *   3. the final estimator (the tracker's fused fix): radius bias and the
 *      statistical error per axis after 10 s at 25 Hz (target ≤ 1 mm);
 *   4. change detection (track.c, change_test): the delay in scans from a
 *      nudge of a locked sphere to the end of its fix ("moved"), and how
 *      far the fixes lie from where they were fused (target ≤ 3σ).
 * Scans come from tests/support/scangen.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cfit_range.h"
#include "circlefit.h"
#include "detect.h"
#include "scangen.h"
#include "track.h"

#define R_SPHERE 0.075
#define DT_S 0.04

static struct lmd_scan scans[64];
static struct lmd_scan one;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* CPU time of this thread: on a shared machine the wall clock counts the
 * other processes' time slices too. */
static double cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* ---- 1. throughput -------------------------------------------------- */

static void bench_throughput(void)
{
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, -1.2, -2.5, R_SPHERE, 0.03);
	scangen_add_sphere(&sc, 0.3, -3.5, R_SPHERE, 0.04);
	scangen_add_sphere(&sc, 1.6, -4.5, R_SPHERE, 0.02);
	scangen_add_line(&sc, -10, -6.0, 10, -6.0);   /* wall */
	scangen_add_line(&sc, -10, 0.8, -3.0, -8.0);  /* ground running away */
	struct scangen_rng g;
	scangen_rng_seed(&g, 11);
	for (int i = 0; i < 64; i++)
		scangen_scan(&sc, &g, (uint16_t)i, &scans[i]);
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	track_init(&trk, &tp, 1);
	struct track_event ev[TRACK_MAX_EVENTS];
	/* Several passes, each from a fresh tracker and detector state (so
	 * each includes the locking phase); the best pass is the one least
	 * disturbed by other load, and the figure compared with the target. */
	const int N = 100000, PASSES = 5;
	double best_wall = INFINITY, best_cpu = INFINITY;
	long fits = 0, events = 0;
	int locked = 0;
	for (int pass = 0; pass < PASSES; pass++) {
		detect_work_init(&work);
		track_init(&trk, &tp, 1);
		fits = events = 0;
		double t0 = now_s(), c0 = cpu_s();
		for (int k = 0; k < N; k++) {
			fits += detect_scan(&dp, &scans[k & 63], &work, &det);
			events += track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		}
		best_cpu = fmin(best_cpu, cpu_s() - c0);
		best_wall = fmin(best_wall, now_s() - t0);
		track_count(&trk, &locked);
	}
	printf("throughput: detect_scan + track_scan, 1141 beams, 3 spheres + wall + ground\n");
	printf("  %.0f scans/s CPU time (%.2f us/scan), %.0f scans/s wall clock; best of %d passes of %d scans "
	       "(%.2f fits/scan, %ld events, %d locked)\n",
	       N / best_cpu, best_cpu / N * 1e6, N / best_wall, PASSES, N, (double)fits / N, events, locked);
	printf("  target: 50000 scans/s including decode (20 us/scan; decode: bench_proto)\n");
}

/* ---- 2. one line's fit ----------------------------------------------- */

/* KCR bound of the centre and radius for the given points' true normals:
 * Cov ⪰ (Wᵀ Σ⁻¹ W)⁻¹, rows [u, v, 1], Σ the normal variance of each point
 * (docs/method.md §4 with the effective σ of range noise: σ_r·|cos ψ|). */
static void kcr(const double *x, const double *z, int n, double xc, double zc, double sigma_r,
                double cov[3][3])
{
	double A[3][3] = {{0}};
	for (int i = 0; i < n; i++) {
		double dx = x[i] - xc, dz = z[i] - zc, rho = hypot(dx, dz);
		double u = dx / rho, v = dz / rho;
		double pr = hypot(x[i], z[i]);
		double c = (x[i] * u + z[i] * v) / pr;
		double var = sigma_r * sigma_r * c * c;
		double w[3] = {u, v, 1.0};
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++)
				A[a][b] += w[a] * w[b] / var;
	}
	/* 3×3 inverse by cofactors. */
	double dt = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
	             A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
	             A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
	cov[0][0] = (A[1][1] * A[2][2] - A[1][2] * A[2][1]) / dt;
	cov[1][1] = (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / dt;
	cov[2][2] = (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / dt;
	cov[0][1] = cov[1][0] = -(A[1][0] * A[2][2] - A[1][2] * A[2][0]) / dt;
}

/* The trimmed RMSE (largest 5 % dropped) of centre errors drawn from the
 * KCR covariance itself: the reference the fitters' trimmed RMSE is
 * compared with, so that the trimming does not flatter them. */
static double kcr_trimmed(const double K[3][3], struct scangen_rng *g)
{
	enum { M = 20000 };
	static double d[M];
	double l00 = sqrt(K[0][0]), l10 = K[1][0] / l00;
	double l11 = sqrt(fmax(K[1][1] - l10 * l10, 0.0));
	for (int i = 0; i < M; i++) {
		double a = scangen_gauss(g), b = scangen_gauss(g);
		d[i] = hypot(l00 * a, l10 * a + l11 * b);
	}
	qsort(d, M, sizeof(double), cmp_double);
	double s = 0;
	int keep = M - M / 20;
	for (int i = 0; i < keep; i++)
		s += d[i] * d[i];
	return sqrt(s / keep);
}

enum { FITTERS = 8, LINES = 20000 };
static const char *fitter_name[FITTERS] = {"Hyper", "geometric", "beam-weighted (det.)",
                                           "beam + bias corr.", "range ML", "range ML + Box corr.", "range ML + median c.", "range ML, centre corr."};
static double err_c[FITTERS][LINES], err_r[FITTERS][LINES];

static void bench_line_fit(double dist, double sigma_r)
{
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	double bearing = 80.0 * M_PI / 180.0;
	double xc = -dist * cos(bearing), zc = -dist * sin(bearing);
	double rp = sqrt(R_SPHERE * R_SPHERE - 0.03 * 0.03);
	scangen_add_circle(&sc, xc, zc, rp);
	int b0 = -1, b1 = -1;
	for (unsigned i = 0; i < sc.count; i++)
		if (scangen_true_range(&sc, scangen_theta_deg(&sc, i)) > 0) {
			if (b0 < 0)
				b0 = (int)i;
			b1 = (int)i;
		}
	b0++; /* trim_end_beams = 1, as the detector */
	b1--;
	int n = b1 - b0 + 1;
	double tx[128], tz[128];
	for (int i = 0; i < n; i++) {
		double th = scangen_theta_deg(&sc, (unsigned)(b0 + i));
		detect_beam_to_xz(scangen_true_range(&sc, th), th, &tx[i], &tz[i]);
	}
	double K[3][3];
	kcr(tx, tz, n, xc, zc, sigma_r, K);
	double kcr_c = sqrt(K[0][0] + K[1][1]);
	struct scangen_rng g;
	scangen_rng_seed(&g, 99);
	double kcr_t = kcr_trimmed(K, &g);
	scangen_rng_seed(&g, 1234);
	int m[FITTERS] = {0}, lines = 0;
	for (int k = 0; k < LINES; k++) {
		double x[128], z[128];
		for (int i = 0; i < n; i++) {
			double th = scangen_theta_deg(&sc, (unsigned)(b0 + i));
			double rg = scangen_true_range(&sc, th) + sigma_r * scangen_gauss(&g);
			detect_beam_to_xz(rg, th, &x[i], &z[i]);
		}
		/* Every fitter starts from the Hyper fit but the range ML, which
		 * starts from the beam-weighted fit as in the detector; a line
		 * the start fails on counts as failed for the fitters after it. */
		struct cfit_circle h, geo;
		struct cfit_beam_fit b, bc, rm, rc, rq;
		lines++;
		if (cfit_hyper(x, z, n, &h, NULL))
			continue;
		int ok[FITTERS];
		ok[0] = 1;
		ok[1] = cfit_geometric(x, z, n, &h, &geo, NULL) == 0;
		ok[2] = cfit_beam(x, z, n, sigma_r, &h, 0, &b, NULL) == 0;
		ok[3] = cfit_beam(x, z, n, sigma_r, &h, CFIT_BEAM_CORRECT_BIAS, &bc, NULL) == 0;
		ok[4] = ok[2] && cfit_range(x, z, n, sigma_r, &b.c, 0, &rm, NULL) == 0;
		ok[5] = ok[2] && cfit_range(x, z, n, sigma_r, &b.c, CFIT_RANGE_CORRECT_BIAS, &rc, NULL) == 0;
		ok[6] = ok[2] && cfit_range(x, z, n, sigma_r, &b.c, CFIT_RANGE_MEDIAN, &rq, NULL) == 0;
		struct cfit_beam_fit hf;
		ok[7] = ok[2] && cfit_range(x, z, n, sigma_r, &b.c, CFIT_RANGE_CORRECT_CENTRE, &hf, NULL) == 0;
		const struct cfit_circle hy = hf.c;
		const struct cfit_circle *c[FITTERS] = {&h, &geo, &b.c, &bc.c, &rm.c, &rc.c, &rq.c, &hy};
		for (int f = 0; f < FITTERS; f++) {
			if (!ok[f])
				continue;
			err_c[f][m[f]] = hypot(c[f]->xc - xc, c[f]->yc - zc);
			err_r[f][m[f]] = c[f]->r - rp;
			m[f]++;
		}
	}
	double s2r = sigma_r * sigma_r / R_SPHERE;
	printf("  D = %.0f m, sigma_r = %.1f mm, %d points, r' = %.4f m: KCR centre %.2f mm (trimmed %.2f); %d lines\n",
	       dist, sigma_r * 1e3, n, rp, kcr_c * 1e3, kcr_t * 1e3, lines);
	for (int f = 0; f < FITTERS; f++) {
		int mf = m[f];
		if (mf < 20) {
			printf("    %-22s %d fits\n", fitter_name[f], mf);
			continue;
		}
		/* Trimmed: the 5 % largest centre errors dropped (no finite moments). */
		qsort(err_c[f], (size_t)mf, sizeof(double), cmp_double);
		double s = 0;
		int keep = mf - mf / 20;
		for (int i = 0; i < keep; i++)
			s += err_c[f][i] * err_c[f][i];
		double trmse = sqrt(s / keep);
		/* Radius: median (the bias the target is judged by) with its
		 * standard error sqrt(π/2)·σ/sqrt(m), σ from the interquartile
		 * range; and the 5 %-trimmed mean (5 % off each end). */
		qsort(err_r[f], (size_t)mf, sizeof(double), cmp_double);
		double med = err_r[f][mf / 2], tm = 0;
		double sig = (err_r[f][3 * mf / 4] - err_r[f][mf / 4]) / 1.349;
		double se = 1.2533 * sig / sqrt((double)mf);
		int lo = mf / 20, hi = mf - mf / 20;
		for (int i = lo; i < hi; i++)
			tm += err_r[f][i];
		tm /= hi - lo;
		printf("    %-22s %5d fits  trimmed centre RMSE %6.2f mm = %.2f x KCR(tr.)  radius bias: median %+6.3f mm "
		       "(%+.2f ± %.2f s2/R), trimmed mean %+6.3f mm (%+.2f s2/R)\n",
		       fitter_name[f], mf, trmse * 1e3, trmse / kcr_t, med * 1e3, med / s2r, se / s2r,
		       tm * 1e3, tm / s2r);
	}
}

/* Time per fit on one noisy 10-point arc (4 m, 7 mm): what the range ML
 * would add to the detector's budget per candidate arc. */
static void bench_fit_cost(void)
{
	double bear = 80.0 * M_PI / 180.0, d = 4.0, xc = -d * cos(bear), zc = -d * sin(bear);
	double rp = sqrt(R_SPHERE * R_SPHERE - 0.03 * 0.03);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_circle(&sc, xc, zc, rp);
	double x[128], z[128];
	int n = 0;
	struct scangen_rng g;
	scangen_rng_seed(&g, 3);
	for (unsigned i = 0; i < sc.count && n < 128; i++) {
		double th = scangen_theta_deg(&sc, i), t = scangen_true_range(&sc, th);
		if (t > 0) {
			detect_beam_to_xz(t + 0.007 * scangen_gauss(&g), th, &x[n], &z[n]);
			n++;
		}
	}
	struct cfit_circle h;
	struct cfit_beam_fit b, r;
	if (n < 7 || cfit_hyper(x + 1, z + 1, n - 2, &h, NULL) ||
	    cfit_beam(x + 1, z + 1, n - 2, 0.007, &h, 0, &b, NULL)) {
		printf("  fit cost: no fit\n");
		return;
	}
	const int N = 200000;
	double sink = 0.0, t0 = now_s();
	for (int k = 0; k < N; k++) {
		cfit_beam(x + 1, z + 1, n - 2, 0.007, &h, 0, &b, NULL);
		sink += b.c.r;
	}
	double t_beam = (now_s() - t0) / N;
	t0 = now_s();
	for (int k = 0; k < N; k++) {
		cfit_range(x + 1, z + 1, n - 2, 0.007, &b.c, 0, &r, NULL);
		sink += r.c.r;
	}
	double t_range = (now_s() - t0) / N;
	printf("  fit cost, %d points: cfit_beam %.2f us, cfit_range from it %.2f us (%d iterations) [%.0f]\n",
	       n - 2, t_beam * 1e6, t_range * 1e6, r.iterations, sink * 0.0);
}

/* ---- 3. the fused fix -------------------------------------------------- */

static void bench_fused(double dist, int lines, int seeds)
{
	double bearing = 100.0 * M_PI / 180.0, s_off = 0.03;
	double xc = -dist * cos(bearing), zc = -dist * sin(bearing);
	double rp = sqrt(R_SPHERE * R_SPHERE - s_off * s_off);
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	double e2[3] = {0}, sg[3] = {0}, rb = 0, rb2 = 0;
	int got = 0;
	for (int seed = 0; seed < seeds; seed++) {
		struct scangen_scene sc;
		scangen_scene_lms511(&sc);
		scangen_add_sphere(&sc, xc, zc, R_SPHERE, s_off);
		scangen_add_line(&sc, -10, -7.0, 10, -7.0);
		struct scangen_rng g;
		scangen_rng_seed(&g, 5000 + seed);
		track_init(&trk, &tp, 1);
		struct track_event ev[TRACK_MAX_EVENTS];
		for (int k = 0; k < lines; k++) {
			scangen_scan(&sc, &g, (uint16_t)k, &one);
			detect_scan(&dp, &one, &work, &det);
			track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		}
		int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		if (n != 1)
			continue;
		const struct track_fix *f = &ev[0].fix;
		double e[3] = {f->x_m - xc, f->y_m - s_off, f->z_m - zc};
		double s[3] = {f->sigma_x_m, f->sigma_y_m, f->sigma_z_m};
		for (int k = 0; k < 3; k++) {
			e2[k] += e[k] * e[k];
			sg[k] += s[k] * s[k];
		}
		rb += f->r_m - rp;
		rb2 += (f->r_m - rp) * (f->r_m - rp);
		got++;
	}
	if (!got) {
		printf("  D = %.0f m, %.0f s: no seed locked\n", dist, lines * DT_S);
		return;
	}
	double s2r = 0.007 * 0.007 / R_SPHERE;
	double mean_rb = rb / got, se_rb = sqrt((rb2 / got - mean_rb * mean_rb) / got);
	printf("  D = %.0f m, S = %.0f mm, %.0f s: locked %d/%d; RMS error x %.2f y %.2f z %.2f mm "
	       "(reported sigma x %.2f y %.2f z %.2f mm); radius bias %+.3f ± %.3f mm (%+.3f s2/R)\n",
	       dist, s_off * 1e3, lines * DT_S, got, seeds, sqrt(e2[0] / got) * 1e3, sqrt(e2[1] / got) * 1e3,
	       sqrt(e2[2] / got) * 1e3, sqrt(sg[0] / got) * 1e3, sqrt(sg[1] / got) * 1e3,
	       sqrt(sg[2] / got) * 1e3, mean_rb * 1e3, se_rb * 1e3, mean_rb / s2r);
}

/* ---- 4. change detection ------------------------------------------- */

/* A sphere at range D, 10° off −z, nudged by d_m along (or across) the
 * beam at scan NUDGE: the scan of the "moved" FINAL less NUDGE (-1: not
 * found within 4 s), and in *worst the largest |error|/σ of the fixes
 * emitted from the nudge on against the position nearer each (either
 * side of the nudge); the fixes before it are the still sphere's, whose
 * honesty bench_fused and test_track judge. */
#define BENCH_NUDGE_SCAN 150
static int bench_nudge_once(double D, double d_m, int across, uint64_t seed, double *worst)
{
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	tp.spot_mrad = 0.0;   /* scangen's beams are thin */
	track_init(&trk, &tp, 1);
	double a = 10.0 * M_PI / 180.0, bx = sin(a), bz = -cos(a);
	double ux = across ? -bz : bx, uz = across ? bx : bz;
	struct scangen_scene room;
	scangen_scene_lms511(&room);
	scangen_add_line(&room, -8, -(D + 1.5), 8, -(D + 1.5));
	detect_work_init(&work);
	for (int k = 0; k < 2; k++) {
		scangen_scan(&room, NULL, (uint16_t)k, &one);
		detect_scan(&dp, &one, &work, &det);
	}
	struct scangen_rng g;
	scangen_rng_seed(&g, seed);
	struct track_event ev[TRACK_MAX_EVENTS];
	int delay = -1;
	*worst = 0.0;
	for (int k = 2; k < BENCH_NUDGE_SCAN + 100 && (delay < 0 || k < BENCH_NUDGE_SCAN + 50); k++) {
		double o = k >= BENCH_NUDGE_SCAN ? d_m : 0.0;
		struct scangen_scene sc = room;
		scangen_add_sphere(&sc, D * bx + o * ux, D * bz + o * uz, R_SPHERE, 0.03);
		scangen_scan(&sc, &g, (uint16_t)k, &one);
		detect_scan(&dp, &one, &work, &det);
		int n = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		for (int i = 0; i < n; i++) {
			const struct track_fix *f = &ev[i].fix;
			double best = INFINITY;
			for (int side = 0; side <= 1; side++) {
				double tx = D * bx + side * d_m * ux, tz = D * bz + side * d_m * uz;
				double e = fmax(fmax(fabs(f->x_m - tx) / f->sigma_x_m, fabs(f->y_m - 0.03) / f->sigma_y_m),
				                fabs(f->z_m - tz) / f->sigma_z_m);
				best = fmin(best, e);
			}
			if (k >= BENCH_NUDGE_SCAN)
				*worst = fmax(*worst, best);
			if (ev[i].kind == TRACK_FINAL && ev[i].end == TRACK_END_MOVED && delay < 0)
				delay = k - BENCH_NUDGE_SCAN;
		}
	}
	return delay;
}

static void bench_nudges(int seeds)
{
	static const double nudge_mm[] = {5, 10, 20, 50};
	printf("change detection: scans from a nudge (after 6 s at 25 Hz) to the fix ending \"moved\", "
	       "median / max over %d seeds (7 mm noise, thin beam; -: not found within 4 s)\n", seeds);
	printf("  target: a nudge of 20 mm or more found; no fix beyond 3 sigma of where it was fused\n");
	printf("  range  dir   ");
	for (unsigned j = 0; j < sizeof nudge_mm / sizeof *nudge_mm; j++)
		printf("  %4.0f mm", nudge_mm[j]);
	printf("   worst |error|/sigma after the nudge\n");
	for (double D = 1.0; D <= 3.0; D += 1.0)
		for (int across = 0; across <= 1; across++) {
			printf("  %3.0f m  %-6s", D, across ? "across" : "along");
			double worst = 0.0;
			for (unsigned j = 0; j < sizeof nudge_mm / sizeof *nudge_mm; j++) {
				double d[64];
				int found = 0, max = -1;
				for (int s = 0; s < seeds && s < 64; s++) {
					double w;
					int k = bench_nudge_once(D, nudge_mm[j] * 1e-3, across, 500 + (uint64_t)s, &w);
					worst = fmax(worst, w);
					if (k < 0)
						continue;
					d[found++] = k;
					if (k > max)
						max = k;
				}
				if (found < seeds) {
					printf("  %2d/%d -", found, seeds);
					continue;
				}
				qsort(d, found, sizeof d[0], cmp_double);
				printf("  %3.0f/%-3d", d[found / 2], max);
			}
			printf("   %.2f\n", worst);
		}
}

int main(int argc, char **argv)
{
	bench_throughput();
	if (argc > 1 && !strcmp(argv[1], "--throughput"))
		return 0;
	printf("per-line circle fit (trimmed arc of a sphere cut at S = 30 mm, range noise along the beam):\n");
	printf("  targets: trimmed centre RMSE <= 1.1 x KCR; radius bias (median over lines) <= 0.2 s2/R "
	       "(s2/R = %.3f mm at 7 mm)\n",
	       0.007 * 0.007 / R_SPHERE * 1e3);
	for (double d = 3.0; d <= 5.0; d += 1.0)
		bench_line_fit(d, 0.007);
	bench_line_fit(4.0, 0.001);
	bench_line_fit(3.0, 0.001);
	bench_fit_cost();
	printf("fused fix (track.c: fit to the per-beam mean ranges), 7 mm range noise:\n");
	printf("  target: statistical error <= 1 mm per axis after 10 s at 25 Hz\n");
	for (double d = 2.0; d <= 5.0; d += 1.0)
		bench_fused(d, 250, 40);
	bench_fused(5.0, 750, 40);
	bench_nudges(10);
	return 0;
}
