/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_move.c — change detection on a track (daemon/track.c, change_test):
 *
 *  - a locked sphere at 1, 2 and 3 m nudged by 5, 10, 20 and 50 mm along
 *    and across the beam after 6 s: no fix, locked, updated or final,
 *    lies more than 3σ (its own sigma, per axis) from the position it was
 *    fused at; a nudge of 20 mm or more ends the first fix "moved" with
 *    the scans before the nudge, and the new place locks on its own;
 *  - a sphere that stands still is never split: 60 s at 1–4 m, 3 seeds
 *    each, and two wild scans in a row (a hand through the beams) change
 *    nothing;
 *  - a slow drift (1 mm/s) ends fixes "moved" instead of fusing its path
 *    into one, and each fix lies within 4σ of a point of the path it was
 *    fused over.
 * Scans from tests/support/scangen.c (thin beam, σ_r 7 mm, the wall 1.5 m
 * behind) through detect_scan: counts and tolerances, no timings.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "detect.h"
#include "scangen.h"
#include "track.h"

#define R_SPHERE 0.075
#define S_OFF 0.03         /* the sphere's centre above the scan plane */
#define DT_S 0.04          /* 25 Hz */
#define NUDGE_SCAN 150     /* 6 s */

static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

/* Where the sphere is in scan k: a straight path from a (scan k0 on)
 * at v_mps, or a jump to b at scan k0 when v_mps is 0. */
struct path {
	double ax, az;         /* before */
	double ux, uz;         /* unit direction of the move */
	double d_m;            /* nudge (v_mps 0) */
	double v_mps;          /* drift */
	int    k0;
};

static double path_offset(const struct path *p, double k)
{
	if (k < p->k0)
		return 0.0;
	return p->v_mps > 0.0 ? p->v_mps * (k - p->k0) * DT_S : p->d_m;
}

/* Largest |error|/σ over the three axes of fix f against the sphere at
 * offset o of the path; the 1 mm range quantum adds 0.5 mm/sqrt(scans)
 * as in test_track. */
static double fix_sigmas(const struct track_fix *f, const struct path *p, double o)
{
	double q = 0.5e-3 / sqrt(f->scans > 0 ? f->scans : 1);
	double ex = fabs(f->x_m - (p->ax + o * p->ux)) - q;
	double ey = fabs(f->y_m - S_OFF) - q;
	double ez = fabs(f->z_m - (p->az + o * p->uz)) - q;
	return fmax(fmax(ex / f->sigma_x_m, ey / f->sigma_y_m), ez / f->sigma_z_m);
}

/* The fewest sigmas from a position the sphere held while the fix was
 * fused (first_scan .. last_scan, sampled finely: the path is straight). */
static double fix_sigmas_held(const struct track_fix *f, const struct path *p)
{
	double best = INFINITY;
	for (int i = 0; i <= 200; i++) {
		double k = f->first_scan + (double)(f->last_scan - f->first_scan) * i / 200.0;
		best = fmin(best, fix_sigmas(f, p, path_offset(p, k)));
	}
	/* a fix that ends at a jump may hold a scan of either side */
	if (p->v_mps == 0.0 && f->first_scan < (uint64_t)p->k0 && f->last_scan >= (uint64_t)p->k0)
		best = fmin(fix_sigmas(f, p, 0.0), fix_sigmas(f, p, p->d_m));
	return best;
}

struct outcome {
	int locks, moved, finals;
	int moved_scan;        /* scan index of the first "moved" FINAL, -1: none */
	uint64_t moved_last;   /* its last fused scan */
	double worst;          /* largest fix_sigmas_held over every event */
	double longest_span_m; /* most path a fix was fused over */
	uint32_t new_id_first; /* first scan of the track locked after the move */
};

static void run(const struct path *p, int n_scans, uint64_t seed, int wild_scan, struct outcome *o)
{
	struct detect_params dp;
	detect_params_default(&dp);
	dp.sigma_r_m = 0.007;
	struct track_params tp;
	track_params_default(&tp);
	tp.spot_mrad = 0.0; /* scangen's beams are thin */
	track_init(&trk, &tp, 1);
	double D = hypot(p->ax, p->az);
	struct scangen_scene room;
	scangen_scene_lms511(&room);
	scangen_add_line(&room, -8, -(D + 1.5), 8, -(D + 1.5));
	/* the room first, so that the sphere is placed in front of it */
	detect_work_init(&work);
	for (int k = 0; k < 2; k++) {
		scangen_scan(&room, NULL, (uint16_t)k, &scan);
		detect_scan(&dp, &scan, &work, &det);
	}
	struct scangen_rng g;
	scangen_rng_seed(&g, seed);
	memset(o, 0, sizeof *o);
	o->moved_scan = -1;
	struct track_event ev[2 * TRACK_MAX_EVENTS];
	for (int k = 2; k < n_scans; k++) {
		double off = path_offset(p, k);
		double x = p->ax + off * p->ux, z = p->az + off * p->uz;
		if (wild_scan >= 0 && (k == wild_scan || k == wild_scan + 1)) {
			/* a hand: the sphere's beams 40 mm nearer for two scans */
			x -= 0.04 * p->ax / D;
			z -= 0.04 * p->az / D;
		}
		struct scangen_scene sc = room;
		scangen_add_sphere(&sc, x, z, R_SPHERE, S_OFF);
		scangen_scan(&sc, &g, (uint16_t)k, &scan);
		detect_scan(&dp, &scan, &work, &det);
		int n = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		if (k == n_scans - 1)
			n += track_finish(&trk, ev + n, TRACK_MAX_EVENTS);
		for (int i = 0; i < n; i++) {
			const struct track_fix *f = &ev[i].fix;
			o->worst = fmax(o->worst, fix_sigmas_held(f, p));
			o->longest_span_m = fmax(o->longest_span_m, path_offset(p, (double)f->last_scan) -
			                                                 path_offset(p, (double)f->first_scan));
			if (ev[i].kind == TRACK_LOCKED) {
				o->locks++;
				if (o->moved_scan >= 0 && !o->new_id_first)
					o->new_id_first = (uint32_t)f->first_scan;
			}
			if (ev[i].kind != TRACK_FINAL)
				continue;
			o->finals++;
			if (ev[i].end == TRACK_END_MOVED) {
				if (o->moved++ == 0) {
					o->moved_scan = k;
					o->moved_last = f->last_scan;
				}
			}
		}
	}
}

/* Bearing of the sphere: 10° off the scanner's −z axis. */
static void place(struct path *p, double D, int across)
{
	memset(p, 0, sizeof *p);
	double a = 10.0 * M_PI / 180.0;
	p->ax = D * sin(a);
	p->az = -D * cos(a);
	double bx = p->ax / D, bz = p->az / D;
	p->ux = across ? -bz : bx;
	p->uz = across ? bx : bz;
	p->k0 = NUDGE_SCAN;
}

static void test_nudges(void **state)
{
	(void)state;
	static const double ranges[] = {1.0, 2.0, 3.0};
	static const double nudges[] = {0.005, 0.010, 0.020, 0.050};
	for (unsigned i = 0; i < sizeof ranges / sizeof *ranges; i++)
		for (unsigned j = 0; j < sizeof nudges / sizeof *nudges; j++)
			for (int across = 0; across <= 1; across++)
				for (uint64_t seed = 1; seed <= 2; seed++) {
					struct path p;
					place(&p, ranges[i], across);
					p.d_m = nudges[j];
					struct outcome o;
					/* 10 s after the nudge: at 3 m a lock needs up to 7 s */
					run(&p, NUDGE_SCAN + 250, seed, -1, &o);
					const char *dir = across ? "across" : "along";
					if (o.worst > 3.0)
						fail_msg("%.0f m, %.0f mm %s, seed %d: a fix %.2f sigma from where it was fused",
						         ranges[i], nudges[j] * 1e3, dir, (int)seed, o.worst);
					if (o.moved > 1)
						fail_msg("%.0f m, %.0f mm %s, seed %d: %d moves", ranges[i], nudges[j] * 1e3,
						         dir, (int)seed, o.moved);
					if (nudges[j] < 0.020)
						continue;
					if (o.moved != 1)
						fail_msg("%.0f m, %.0f mm %s, seed %d: no move found", ranges[i],
						         nudges[j] * 1e3, dir, (int)seed);
					/* the old fix holds at most a scan or two of the new place */
					assert_true(o.moved_last <= NUDGE_SCAN + 2);
					assert_true(o.moved_scan >= NUDGE_SCAN);
					/* the new place locks on its own scans */
					if (o.locks != 2 || o.new_id_first < NUDGE_SCAN)
						fail_msg("%.0f m, %.0f mm %s, seed %d: %d locks, new track from scan %u",
						         ranges[i], nudges[j] * 1e3, dir, (int)seed, o.locks, o.new_id_first);
				}
}

static void test_standing_never_split(void **state)
{
	(void)state;
	static const double ranges[] = {1.0, 2.0, 3.0, 4.0};
	for (unsigned i = 0; i < sizeof ranges / sizeof *ranges; i++)
		for (uint64_t seed = 11; seed <= 13; seed++) {
			struct path p;
			place(&p, ranges[i], 0);
			p.k0 = 1 << 30;
			struct outcome o;
			/* 60 s; seed 13 with two wild scans after the lock */
			run(&p, 1500, seed, seed == 13 ? 600 : -1, &o);
			if (o.moved || o.locks != 1 || o.finals != 1)
				fail_msg("%.0f m seed %d: %d moves, %d locks, %d finals", ranges[i], (int)seed, o.moved,
				         o.locks, o.finals);
			assert_true(o.worst <= 3.0);
		}
}

/* A drift is a path, not a position: each fix must lie near the part of
 * it that it fused, and no fix may fuse much of it.  Over some 60 fixes a
 * run, each of three axes, an honest 3σ is exceeded now and then by
 * chance (measured over 36 runs: RMS of the worst axis 1.0, 3 runs with a
 * fix at 3.2–3.5σ), so the bound here is test_track's 4σ. */
static void test_slow_drift(void **state)
{
	(void)state;
	for (int across = 0; across <= 1; across++)
		for (double D = 1.0; D <= 3.0; D += 1.0) {
			struct path p;
			place(&p, D, across);
			p.v_mps = 0.001;
			struct outcome o;
			/* 6 s still, then 30 s at 1 mm/s */
			run(&p, NUDGE_SCAN + 750, 21, -1, &o);
			const char *dir = across ? "across" : "along";
			if (o.moved < 3)
				fail_msg("%.0f m %s: the drift ended %d fixes", D, dir, o.moved);
			if (o.worst > 4.0)
				fail_msg("%.0f m %s: a fix %.2f sigma from every position of its path", D, dir, o.worst);
			/* 10 s of drift is 10 mm: more is a precise centre of nothing */
			if (o.longest_span_m > 0.010)
				fail_msg("%.0f m %s: a fix fused %.1f mm of the path", D, dir, o.longest_span_m * 1e3);
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nudges),
		cmocka_unit_test(test_standing_never_split),
		cmocka_unit_test(test_slow_drift),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
