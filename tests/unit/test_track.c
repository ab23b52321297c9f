/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_track.c — fusion of per-line fits into fixes (daemon/track.c):
 * lock timing, rate-limited updates, FINAL after absence and at shutdown,
 * silent ends of tracks that never locked, moved and paired spheres,
 * quality grades, and the accuracy and honesty of the fused values over
 * repeated seeds (scans from tests/support/scangen.c through detect_scan).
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
#define DT_S 0.04          /* 25 Hz */

static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

#define MAX_LOG 512
struct ev_log {
	int n;
	struct track_event ev[MAX_LOG];
	int scan_index[MAX_LOG];
};
static struct ev_log logbuf;

static void log_events(struct ev_log *l, const struct track_event *ev, int n, int k)
{
	for (int i = 0; i < n && l->n < MAX_LOG; i++) {
		l->ev[l->n] = ev[i];
		l->scan_index[l->n] = k;
		l->n++;
	}
}

/* A new stream: the detector sees the room without the round objects for
 * two (noiseless) scans, so that spheres appear in front of a background
 * seen before, as when an operator places them.  Round objects in the
 * scene from scan 0 on would have stood there since the stream began and
 * lock only after the longer dwell (track.c). */
static void learn_room(const struct scangen_scene *sc, const struct detect_params *dp)
{
	static struct scangen_scene room;
	room = *sc;
	room.n_circles = 0;
	detect_work_init(&work);
	for (int k = 0; k < 2; k++) {
		scangen_scan(&room, NULL, (uint16_t)k, &scan);
		detect_scan(dp, &scan, &work, &det);
	}
}

/* Feeds scans k0 .. k0+n-1 of scene sc (noise from g) through detect and
 * track, logging events.  k0 == 0 starts a new stream (learn_room). */
static void feed(const struct scangen_scene *sc, struct scangen_rng *g, int k0, int n,
                 const struct detect_params *dp, struct ev_log *l)
{
	struct track_event ev[TRACK_MAX_EVENTS];
	if (k0 == 0)
		learn_room(sc, dp);
	for (int k = k0; k < k0 + n; k++) {
		scangen_scan(sc, g, (uint16_t)k, &scan);
		detect_scan(dp, &scan, &work, &det);
		int ne = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		log_events(l, ev, ne, k);
	}
}

static int count_kind(const struct ev_log *l, enum track_event_kind kind, uint32_t id)
{
	int c = 0;
	for (int i = 0; i < l->n; i++)
		if (l->ev[i].kind == kind && (id == 0 || l->ev[i].fix.id == id))
			c++;
	return c;
}

static const struct track_event *last_of(const struct ev_log *l, enum track_event_kind kind, uint32_t id)
{
	const struct track_event *e = NULL;
	for (int i = 0; i < l->n; i++)
		if (l->ev[i].kind == kind && (id == 0 || l->ev[i].fix.id == id))
			e = &l->ev[i];
	return e;
}

static void setup_params(struct detect_params *dp, struct track_params *tp, double sigma_r)
{
	detect_params_default(dp);
	dp->sigma_r_m = sigma_r;
	track_params_default(tp);
}

/* Error of a fix against the truth, per axis, within 4 of its sigmas plus
 * half the 1 mm range quantisation over sqrt(fused lines) (the fused
 * sigma already contains the quantisation noise; this covers its
 * non-Gaussian part). */
static void assert_fix_near(const struct track_fix *f, double x, double y, double z)
{
	double q = 0.5e-3 / sqrt(f->scans > 0 ? f->scans : 1);
	if (fabs(f->x_m - x) > 4 * f->sigma_x_m + q || fabs(f->y_m - y) > 4 * f->sigma_y_m + q ||
	    fabs(f->z_m - z) > 4 * f->sigma_z_m + q)
		fail_msg("fix (%.5f, %.5f, %.5f) ± (%.5f, %.5f, %.5f) vs truth (%.5f, %.5f, %.5f)", f->x_m,
		         f->y_m, f->z_m, f->sigma_x_m, f->sigma_y_m, f->sigma_z_m, x, y, z);
}

/* Low noise: the lock comes on exactly the lock_min_scans-th line. */
/* A fresh tracker with default parameters and one fit of 14 points, radius
 * 60 mm, at (0.5, -3.0) m: the set-up of the event tests. */
static struct detect_fit *one_fit(double fg_frac)
{
	struct track_params tp;
	track_params_default(&tp);
	track_init(&trk, &tp, 1);
	memset(&det, 0, sizeof det);
	det.n_fits = 1;
	struct detect_fit *f = &det.fit[0];
	f->xc_m = 0.5;
	f->zc_m = -3.0;
	f->r_m = 0.06;
	f->n_points = 14;
	f->cov[0][0] = f->cov[1][1] = f->cov[2][2] = 1e-5;
	f->fg_frac = fg_frac;
	return f;
}

static void test_lock_after_min_scans(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.0005);
	track_init(&trk, &tp, 7);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	sc.sigma_r_m = 0.0005;
	scangen_add_sphere(&sc, 0.3, -3.0, R_SPHERE, 0.03);
	struct scangen_rng g;
	scangen_rng_seed(&g, 1);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, tp.lock_min_scans - 1, &dp, &logbuf);
	assert_int_equal(logbuf.n, 0);
	int total, locked;
	total = track_count(&trk, &locked);
	assert_int_equal(total, 1);
	assert_int_equal(locked, 0);
	/* The lock comes once lock_min_scans fits agree (the trimming window
	 * may set a line or two aside first). */
	feed(&sc, &g, tp.lock_min_scans - 1, 5, &dp, &logbuf);
	assert_int_equal(logbuf.n, 1);
	const struct track_event *e = &logbuf.ev[0];
	assert_int_equal(e->kind, TRACK_LOCKED);
	assert_int_equal(e->fix.id, 7); /* ids from first_id */
	assert_int_equal(e->fix.scans, (uint32_t)tp.lock_min_scans);
	assert_int_equal(e->fix.first_scan, 0);
	assert_int_equal(e->fix.last_scan, (uint64_t)logbuf.scan_index[0]);
	assert_true(e->fix.sigma_x_m <= tp.lock_sigma_m && e->fix.sigma_z_m <= tp.lock_sigma_m);
	assert_fix_near(&e->fix, 0.3, 0.03, -3.0);
	total = track_count(&trk, &locked);
	assert_int_equal(locked, 1);
	/* A stricter lock_sigma_m than the noise allows after lock_min_scans lines waits. */
	tp.lock_sigma_m = 1e-6;
	track_init(&trk, &tp, 1);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, 60, &dp, &logbuf);
	assert_int_equal(logbuf.n, 0);
}

/* Updates: at most one per update_interval_s, and the estimate improves
 * (sigmas shrink) along them; FINAL after the sphere is gone absent_s. */
static void test_updates_and_final(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.3, -2.5, R_SPHERE, 0.035);
	scangen_add_line(&sc, -6, -4.0, 6, -4.0);
	struct scangen_rng g;
	scangen_rng_seed(&g, 2);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, 250, &dp, &logbuf); /* 10 s */
	assert_int_equal(count_kind(&logbuf, TRACK_LOCKED, 0), 1);
	int n_upd = count_kind(&logbuf, TRACK_UPDATE, 0);
	assert_true(n_upd >= 3);
	double prev_t = -1.0, prev_sz = INFINITY;
	for (int i = 0; i < logbuf.n; i++) {
		double t = logbuf.scan_index[i] * DT_S;
		if (prev_t >= 0.0)
			assert_true(t - prev_t >= tp.update_interval_s - 1e-9);
		prev_t = t;
		assert_true(logbuf.ev[i].fix.sigma_z_m <= prev_sz * 1.05);
		prev_sz = logbuf.ev[i].fix.sigma_z_m;
	}
	/* Remove the sphere: FINAL on the first line more than absent_s later. */
	struct scangen_scene empty = sc;
	empty.n_circles = 0;
	int before = logbuf.n;
	feed(&empty, &g, 250, 40, &dp, &logbuf);
	assert_int_equal(count_kind(&logbuf, TRACK_FINAL, 0), 1);
	const struct track_event *fin = last_of(&logbuf, TRACK_FINAL, 0);
	int k_fin = 0;
	for (int i = before; i < logbuf.n; i++)
		if (&logbuf.ev[i] == fin)
			k_fin = logbuf.scan_index[i];
	double gone_s = k_fin * DT_S - 249 * DT_S;
	assert_true(gone_s > tp.absent_s && gone_s <= tp.absent_s + DT_S + 1e-9);
	assert_int_equal(fin->end, TRACK_END_ABSENT);
	assert_int_equal(fin->fix.last_scan, 249);
	assert_fix_near(&fin->fix, 0.3, 0.035, -2.5);
	assert_int_equal(fin->fix.quality, TRACK_GOOD);
	assert_int_equal(track_count(&trk, NULL), 0);
	assert_int_equal(track_finish(&trk, logbuf.ev, 4), 0);
}

/* Identical fits: after the lock nothing changes, so no update is sent. */
static void test_no_update_without_change(void **state)
{
	(void)state;
	struct detect_fit *f = one_fit(1.0);   /* placed in front of the room */
	f->rms_m = 0.005;
	f->first_beam = 620;
	f->last_beam = 633;
	struct track_event ev[TRACK_MAX_EVENTS];
	int locks = 0, updates = 0;
	for (int k = 0; k < 500; k++) {
		int n = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		for (int i = 0; i < n; i++) {
			locks += ev[i].kind == TRACK_LOCKED;
			updates += ev[i].kind == TRACK_UPDATE;
		}
	}
	assert_int_equal(locks, 1);
	assert_int_equal(updates, 0);
	int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 1);
	assert_int_equal(ev[0].kind, TRACK_FINAL);
	assert_int_equal(ev[0].end, TRACK_END_SHUTDOWN);
	assert_true(fabs(ev[0].fix.x_m - 0.5) < 1e-9 && fabs(ev[0].fix.z_m + 3.0) < 1e-9);
	assert_true(fabs(ev[0].fix.s_m - sqrt(R_SPHERE * R_SPHERE - 0.06 * 0.06)) < 1e-9);
	assert_int_equal(ev[0].fix.scans, 500);
	assert_true(fabs(ev[0].fix.points_mean - 14.0) < 1e-12);
	/* The robust mean ignores a wild fit now and then (a fresh tracker, the
	 * same fit). */
	struct track_params tp;
	track_params_default(&tp);
	track_init(&trk, &tp, 1);
	for (int k = 0; k < 300; k++) {
		f->xc_m = 0.5 + ((k % 3) - 1) * 0.001;
		f->zc_m = (k % 50 == 17) ? -3.02 : -3.0;
		track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
	}
	n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 1);
	assert_true(fabs(ev[0].fix.z_m + 3.0) < 1e-9);
	assert_true(fabs(ev[0].fix.x_m - 0.5) < 1e-4);
}

/* A sphere seen too briefly to lock ends without any event, and a track
 * that has not locked is dropped silently at shutdown. */
static void test_never_locked_is_silent(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	struct scangen_scene sc, empty;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.3, -3.0, R_SPHERE, 0.03);
	empty = sc;
	empty.n_circles = 0;
	struct scangen_rng g;
	scangen_rng_seed(&g, 3);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, 10, &dp, &logbuf);
	feed(&empty, &g, 10, 60, &dp, &logbuf);
	assert_int_equal(logbuf.n, 0);
	assert_int_equal(track_count(&trk, NULL), 0);
	/* Shutdown: one locked sphere, one that just appeared. */
	struct scangen_scene two = sc;
	feed(&two, &g, 100, 200, &dp, &logbuf);
	scangen_add_sphere(&two, -0.6, -2.8, R_SPHERE, 0.03);
	feed(&two, &g, 300, 5, &dp, &logbuf);
	int locked;
	assert_int_equal(track_count(&trk, &locked), 2);
	assert_int_equal(locked, 1);
	struct track_event ev[TRACK_MAX_EVENTS];
	/* No room: nothing is lost, the call can be repeated. */
	assert_int_equal(track_finish(&trk, ev, 0), 0);
	assert_int_equal(track_count(&trk, &locked), 1);
	assert_int_equal(locked, 1);
	int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 1);
	assert_int_equal(ev[0].kind, TRACK_FINAL);
	assert_int_equal(ev[0].end, TRACK_END_SHUTDOWN);
	assert_fix_near(&ev[0].fix, 0.3, 0.03, -3.0);
	assert_int_equal(track_count(&trk, NULL), 0);
}

/* A sphere moved by hand 0.2 m: the old track ends FINAL after absent_s,
 * the new place gets a new id and its own fix. */
static void test_moved_sphere(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	struct scangen_scene a, b;
	scangen_scene_lms511(&a);
	scangen_add_line(&a, -6, -4.0, 6, -4.0);
	b = a;
	scangen_add_sphere(&a, 0.3, -2.5, R_SPHERE, 0.03);
	scangen_add_sphere(&b, 0.5, -2.6, R_SPHERE, 0.03);
	struct scangen_rng g;
	scangen_rng_seed(&g, 4);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&a, &g, 0, 200, &dp, &logbuf);
	feed(&b, &g, 200, 250, &dp, &logbuf);
	struct track_event ev[TRACK_MAX_EVENTS];
	log_events(&logbuf, ev, track_finish(&trk, ev, TRACK_MAX_EVENTS), 450);
	const struct track_event *l1 = last_of(&logbuf, TRACK_LOCKED, 0);
	assert_non_null(l1);
	assert_int_equal(count_kind(&logbuf, TRACK_LOCKED, 0), 2);
	assert_int_equal(count_kind(&logbuf, TRACK_FINAL, 0), 2);
	uint32_t id_a = 0, id_b = 0;
	for (int i = 0; i < logbuf.n; i++) {
		const struct track_event *e = &logbuf.ev[i];
		if (e->kind != TRACK_FINAL)
			continue;
		if (e->end == TRACK_END_ABSENT) {
			id_a = e->fix.id;
			assert_fix_near(&e->fix, 0.3, 0.03, -2.5);
			assert_true(logbuf.scan_index[i] > 200 && logbuf.scan_index[i] <= 200 + 27);
		} else {
			id_b = e->fix.id;
			assert_int_equal(e->end, TRACK_END_SHUTDOWN);
			assert_fix_near(&e->fix, 0.5, 0.03, -2.6);
			assert_true(e->fix.first_scan >= 200);
		}
	}
	assert_true(id_a != 0 && id_b != 0 && id_a != id_b);
}

/* Two spheres side by side in one line (0.3 m apart), and a third one
 * appearing while they are locked: three tracks, three fixes. */
static void test_two_spheres_and_a_newcomer(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_line(&sc, -6, -4.5, 6, -4.5);
	scangen_add_sphere(&sc, -0.15, -3.0, R_SPHERE, 0.02);
	scangen_add_sphere(&sc, 0.15, -3.0, R_SPHERE, 0.04);
	struct scangen_rng g;
	scangen_rng_seed(&g, 5);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, 250, &dp, &logbuf);
	assert_int_equal(count_kind(&logbuf, TRACK_LOCKED, 0), 2);
	scangen_add_sphere(&sc, 1.2, -2.2, R_SPHERE, 0.03);
	feed(&sc, &g, 250, 250, &dp, &logbuf);
	assert_int_equal(count_kind(&logbuf, TRACK_LOCKED, 0), 3);
	struct track_event ev[TRACK_MAX_EVENTS];
	int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 3);
	const double truth[3][3] = {{-0.15, 0.02, -3.0}, {0.15, 0.04, -3.0}, {1.2, 0.03, -2.2}};
	int matched[3] = {0, 0, 0};
	for (int i = 0; i < n; i++)
		for (int t = 0; t < 3; t++)
			if (hypot(ev[i].fix.x_m - truth[t][0], ev[i].fix.z_m - truth[t][2]) < 0.02) {
				assert_fix_near(&ev[i].fix, truth[t][0], truth[t][1], truth[t][2]);
				matched[t]++;
			}
	assert_int_equal(matched[0], 1);
	assert_int_equal(matched[1], 1);
	assert_int_equal(matched[2], 1);
	assert_true(ev[0].fix.id != ev[1].fix.id && ev[1].fix.id != ev[2].fix.id &&
	            ev[0].fix.id != ev[2].fix.id);
}

/*
 * Accuracy and honesty over seeds: spheres at 2–6 m, side ±1, behind them
 * a wall, 10 s each at 2–3 m, longer farther out where the centre's
 * standard error needs more lines to reach lock_sigma_m (40 s at 6 m,
 * where one line has 6 beams).
 * Every fix within 4σ (+ quantisation) of the truth, and over 12 seeds
 * the RMS of error/σ per axis in [0.5, 1.6] (for 12 draws of a unit
 * normal sqrt(χ²₁₂/12) is inside [0.47, 1.55] with 99.8 %).
 */
static void test_accuracy_over_seeds(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	const struct {
		double x, z, s;
		int side;
		int lines;
	} cases[] = {
		{0.2, -2.0, 0.045, 1, 250},
		{-0.5, -3.0, 0.03, -1, 250},
		{0.8, -4.0, 0.04, 1, 500},
		{-0.3, -5.0, 0.025, -1, 750},
		{1.0, -6.0, 0.03, 1, 1000},
	};
	enum { SEEDS = 12 };
	for (unsigned c = 0; c < sizeof cases / sizeof *cases; c++) {
		double z2[3] = {0, 0, 0};
		int got = 0;
		for (int seed = 0; seed < SEEDS; seed++) {
			setup_params(&dp, &tp, 0.007);
			tp.side = cases[c].side;
			/* scangen's beams are thin: no mixed-pixel term in the
			 * sigmas (test_rooms checks it with a spot) */
			tp.spot_mrad = 0.0;
			track_init(&trk, &tp, 1);
			struct scangen_scene sc;
			scangen_scene_lms511(&sc);
			scangen_add_line(&sc, -8, -7.0, 8, -7.0);
			scangen_add_sphere(&sc, cases[c].x, cases[c].z, R_SPHERE, cases[c].s);
			struct scangen_rng g;
			scangen_rng_seed(&g, 100 + seed);
			memset(&logbuf, 0, sizeof logbuf);
			feed(&sc, &g, 0, cases[c].lines, &dp, &logbuf);
			struct track_event ev[TRACK_MAX_EVENTS];
			int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
			if (n != 1)
				fail_msg("case %u seed %d: %d fixes", c, seed, n);
			const struct track_fix *f = &ev[0].fix;
			double ty = cases[c].side * cases[c].s;
			assert_fix_near(f, cases[c].x, ty, cases[c].z);
			assert_true(f->y_m * cases[c].side > 0);
			double e[3] = {(f->x_m - cases[c].x) / f->sigma_x_m, (f->y_m - ty) / f->sigma_y_m,
			               (f->z_m - cases[c].z) / f->sigma_z_m};
			for (int k = 0; k < 3; k++)
				z2[k] += e[k] * e[k];
			got++;
		}
		for (int k = 0; k < 3; k++) {
			double rz = sqrt(z2[k] / got);
			if (rz < 0.5 || rz > 1.6)
				fail_msg("case %u axis %d: rms(error/sigma) = %.2f", c, k, rz);
		}
	}
}

/* The full clutter scene: wall behind, ground running away, a 0.05 m
 * pole, two spheres side by side: two good fixes at the spheres and the
 * pole as a poor one ("arc too short"), nothing else. */
static void test_clutter_scene(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_line(&sc, -8, -5.0, 8, -5.0);
	scangen_add_line(&sc, -8, 1.0, -2.5, -8.0);
	scangen_add_pole(&sc, 1.4, -2.8);
	scangen_add_sphere(&sc, -0.1, -2.5, R_SPHERE, 0.03);
	scangen_add_sphere(&sc, 0.2, -2.5, R_SPHERE, 0.04);
	struct scangen_rng g;
	scangen_rng_seed(&g, 31);
	memset(&logbuf, 0, sizeof logbuf);
	feed(&sc, &g, 0, 750, &dp, &logbuf);
	struct track_event ev[TRACK_MAX_EVENTS];
	int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 3);
	int good = 0, pole = 0;
	for (int i = 0; i < n; i++) {
		const struct track_fix *f = &ev[i].fix;
		if (hypot(f->x_m - 1.4, f->z_m + 2.8) < 0.02) {
			pole++;
			assert_int_equal(f->quality, TRACK_POOR_SHORT_ARC);
			assert_true(fabs(f->r_m - SCANGEN_POLE_RADIUS_M) < 4 * f->sigma_z_m + 1e-3);
			continue;
		}
		double x = f->x_m < 0.05 ? -0.1 : 0.2, s_off = f->x_m < 0.05 ? 0.03 : 0.04;
		assert_fix_near(f, x, s_off, -2.5);
		assert_int_equal(f->quality, TRACK_GOOD);
		good++;
	}
	assert_int_equal(good, 2);
	assert_int_equal(pole, 1);
}

/* Quality grades: near the diameter, near the edge, few points, the pole
 * (see detect.c: reported, graded "arc too short"), unstable. */
static void test_quality(void **state)
{
	(void)state;
	struct detect_params dp;
	struct track_params tp;
	struct track_event ev[TRACK_MAX_EVENTS];
	struct scangen_rng g;
	const struct {
		double r;      /* circle radius in the plane */
		double dist;
		int min_points_good;
		enum track_quality want;
	} cases[] = {
		{sqrt(R_SPHERE * R_SPHERE - 0.005 * 0.005), 2.5, 8, TRACK_POOR_NEAR_DIAMETER},
		{sqrt(R_SPHERE * R_SPHERE - 0.035 * 0.035), 2.5, 8, TRACK_GOOD},
		{sqrt(R_SPHERE * R_SPHERE - 0.065 * 0.065), 2.5, 8, TRACK_POOR_SHORT_ARC},
		{SCANGEN_POLE_RADIUS_M, 2.5, 8, TRACK_POOR_SHORT_ARC},
		{sqrt(R_SPHERE * R_SPHERE - 0.035 * 0.035), 2.5, 40, TRACK_POOR_FEW_POINTS},
	};
	for (unsigned c = 0; c < sizeof cases / sizeof *cases; c++) {
		setup_params(&dp, &tp, 0.007);
		tp.min_points_good = cases[c].min_points_good;
		track_init(&trk, &tp, 1);
		struct scangen_scene sc;
		scangen_scene_lms511(&sc);
		scangen_add_circle(&sc, 0.1, -cases[c].dist, cases[c].r);
		scangen_rng_seed(&g, 50 + c);
		memset(&logbuf, 0, sizeof logbuf);
		feed(&sc, &g, 0, 500, &dp, &logbuf);
		int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		if (n != 1)
			fail_msg("case %u: %d fixes", c, n);
		if (ev[0].fix.quality != cases[c].want)
			fail_msg("case %u: quality %d (%s), want %d, S = %.4f", c, ev[0].fix.quality,
			         track_quality_reason(ev[0].fix.quality), cases[c].want, ev[0].fix.s_m);
		assert_string_equal(track_quality_str(ev[0].fix.quality),
		                    cases[c].want == TRACK_GOOD ? "good" : "poor");
		assert_true((cases[c].want == TRACK_GOOD) == (track_quality_reason(ev[0].fix.quality)[0] == 0));
	}
	/* A 0.03 m round object (S would be 0.069 m > s_max_lock_m): tracked,
	 * never locked, so never reported. */
	setup_params(&dp, &tp, 0.007);
	track_init(&trk, &tp, 1);
	{
		struct scangen_scene sc;
		scangen_scene_lms511(&sc);
		scangen_add_circle(&sc, 1.5, -1.3, 0.03);
		scangen_rng_seed(&g, 77);
		memset(&logbuf, 0, sizeof logbuf);
		feed(&sc, &g, 0, 500, &dp, &logbuf);
		assert_int_equal(logbuf.n, 0);
		assert_int_equal(track_count(&trk, NULL), 1);
		assert_int_equal(track_finish(&trk, ev, TRACK_MAX_EVENTS), 0);
	}
	/* Unstable: fits that scatter 5× more than their covariance says. */
	struct detect_fit *f = one_fit(1.0);
	f->r_m = 0.065;
	f->cov[0][0] = f->cov[1][1] = f->cov[2][2] = 1e-6; /* claims 1 mm */
	scangen_rng_seed(&g, 9);
	for (int k = 0; k < 2500; k++) {
		f->xc_m = 0.5 + 0.005 * scangen_gauss(&g);
		f->zc_m = -3.0 + 0.005 * scangen_gauss(&g);
		track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
	}
	int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	assert_int_equal(n, 1);
	assert_int_equal(ev[0].fix.quality, TRACK_POOR_UNSTABLE);
}

/* "Standing" is decided at the lock: a placed sphere left long enough to
 * become background (detect.c absorbs it after 10 min) stays placed, and
 * one standing since the start waits twice the scans. */
static void test_standing_flag(void **state)
{
	(void)state;
	struct track_params tp;   /* one_fit's: the lock is due after lock_min_scans */
	track_params_default(&tp);
	struct track_event ev[TRACK_MAX_EVENTS];
	for (int placed = 0; placed <= 1; placed++) {
		struct detect_fit *f = one_fit(placed ? 1.0 : 0.0);
		int lock_k = -1;
		for (int k = 0; k < 400; k++) {
			if (k == 100)
				f->fg_frac = 0.0;   /* absorbed into the background */
			int n = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
			for (int i = 0; i < n; i++)
				if (ev[i].kind == TRACK_LOCKED) {
					lock_k = k;
					assert_int_equal(ev[i].fix.standing, !placed);
				}
		}
		/* standing: not before twice lock_min_scans */
		if (placed)
			assert_in_range(lock_k, tp.lock_min_scans - 1, tp.lock_min_scans + 5);
		else
			assert_in_range(lock_k, 2 * tp.lock_min_scans - 1, 2 * tp.lock_min_scans + 5);
		int n = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		assert_int_equal(n, 1);
		assert_int_equal(ev[0].fix.standing, !placed);
	}
}

/* No room for events: a lock or a FINAL waits for the next call. */
static void test_event_capacity(void **state)
{
	(void)state;
	one_fit(1.0);
	struct track_event ev[TRACK_MAX_EVENTS];
	int k = 0;
	/* past the lock's due scan (lock_min_scans and the evaluation cadence) */
	for (; k < trk.p.lock_min_scans + 15; k++)
		assert_int_equal(track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, 0), 0);
	assert_int_equal(track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, 1), 1);
	assert_int_equal(ev[0].kind, TRACK_LOCKED);
	k++;
	memset(&det, 0, sizeof det);
	for (int j = 0; j < 40; j++, k++)
		assert_int_equal(track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, 0), 0);
	assert_int_equal(track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, 1), 1);
	assert_int_equal(ev[0].kind, TRACK_FINAL);
	assert_int_equal(ev[0].end, TRACK_END_ABSENT);
}

/* More spheres than tracks, and garbage fits: bounded, no crash. */
static void test_capacity_and_garbage(void **state)
{
	(void)state;
	struct track_params tp;
	track_params_default(&tp);
	track_init(&trk, &tp, 1);
	struct track_event ev[TRACK_MAX_EVENTS];
	memset(&det, 0, sizeof det);
	det.n_fits = DETECT_MAX_FITS;
	for (int k = 0; k < 100; k++) {
		for (int i = 0; i < DETECT_MAX_FITS; i++) {
			/* A fresh place every line for the first half: clutter. */
			det.fit[i].xc_m = i < 8 ? -2.0 + 0.3 * i : 0.1 * k + i;
			det.fit[i].zc_m = -3.0;
			det.fit[i].r_m = 0.06;
			det.fit[i].n_points = 10;
			det.fit[i].fg_frac = 1.0;
			det.fit[i].cov[0][0] = det.fit[i].cov[1][1] = det.fit[i].cov[2][2] = 1e-6;
		}
		det.fit[15].xc_m = NAN;
		int n = track_scan(&trk, k * DT_S, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		assert_true(n >= 0 && n <= TRACK_MAX_EVENTS);
		assert_true(track_count(&trk, NULL) <= TRACK_MAX_TRACKS);
	}
	/* The eight steady ones locked despite the churn. */
	int locked;
	track_count(&trk, &locked);
	assert_int_equal(locked, 8);
	assert_true(trk.n_fits_dropped == 0 || track_count(&trk, NULL) == TRACK_MAX_TRACKS);
	det.n_fits = -3; /* nonsense count */
	assert_int_equal(track_scan(&trk, 100 * DT_S, 100, &det, ev, TRACK_MAX_EVENTS), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lock_after_min_scans),
		cmocka_unit_test(test_updates_and_final),
		cmocka_unit_test(test_no_update_without_change),
		cmocka_unit_test(test_never_locked_is_silent),
		cmocka_unit_test(test_moved_sphere),
		cmocka_unit_test(test_two_spheres_and_a_newcomer),
		cmocka_unit_test(test_accuracy_over_seeds),
		cmocka_unit_test(test_clutter_scene),
		cmocka_unit_test(test_quality),
		cmocka_unit_test(test_standing_flag),
		cmocka_unit_test(test_event_capacity),
		cmocka_unit_test(test_capacity_and_garbage),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
