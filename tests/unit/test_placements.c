/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_placements.c — spheres where an operator might put them, not where
 * the detector was tuned: simulated spheres in the real LMS511 recording
 * (tests/support/sim_rooms.c) and, beyond its walls, in scangen scenes.
 *
 *  - every free-standing place on a grid of 0.7–2.2 m, S 10–60 mm and
 *    angles across the room (the room at least 0.15 m behind the sphere
 *    over its span), with the 5 mrad spot and 7 mm noise on the sphere in
 *    the room's 3.6 mm: exactly one lock each, seeds 1–2, and no false
 *    lock; at 2.5–4 m (scangen, thin beam, 7 mm) the same;
 *  - a sphere the field of view's edge cuts (34 and 28 of its beams in the
 *    field): one lock, its fix within 3σ per axis of the truth (the cut
 *    side bounds nothing: a fix pulled towards the visible side would show);
 *  - 2, 3 and 5 spheres in view from the first scan: each locks once, as
 *    standing (before the arc ends were taken from the profile, the
 *    0.9 m sphere of the pair was refused by "edges" in one seed of two:
 *    "only one of two standing spheres locks").
 * Counts and tolerances, no timings.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "detect.h"
#include "room_grid.h"
#include "sample.h"
#include "scangen.h"
#include "sim_rooms.h"
#include "track.h"

#define R_SPHERE 0.075
/* The sphere's noise: the LMS5xx data sheet's σ_r, twice the room's. */
#define SIGMA_SPHERE 0.007

static struct lmd_scan lms[SIM_ROOMS_MAX_SCANS];
static struct sim_rooms_run base;

static int setup(void **state)
{
	(void)state;
	const char *d = getenv("LMSCAL_CAPTURES");
	char path[1024], err[256];
	snprintf(path, sizeof path, "%s/%s", d && *d ? d : "tests/data/captures", "lms511-20210302-device.bin");
	memset(&base, 0, sizeof base);
	base.n_scans = sim_rooms_load(path, lms, SIM_ROOMS_MAX_SCANS, &base.period_s, err, sizeof err);
	if (base.n_scans < 0) {
		fprintf(stderr, "%s (run from the repository root or set LMSCAL_CAPTURES)\n", err);
		return -1;
	}
	base.scans = lms;
	base.duration_s = 24.0;
	base.sigma_r_m = SIGMA_SPHERE;
	base.spot_mrad = 5.0;
	return 0;
}


static void put_sphere(struct sim_rooms_run *run, double theta_deg, double range_m, double s_m,
                       double appear_s)
{
	struct sim_rooms_obj *o = &run->obj[run->n++];
	memset(o, 0, sizeof *o);
	o->kind = SIM_INJECT_SPHERE;
	o->theta_deg = theta_deg;
	o->range_m = range_m;
	o->s_m = s_m;
	o->radius_m = R_SPHERE;
	o->appear_s = appear_s;
	o->leave_s = 1e9;
	o->what = "sphere";
}

/* The 99.9 % point of sqrt(χ²ₙ/n): Wilson–Hilferty, z = 3.090. */
static double chi2_rms_999(int n)
{
	double a = 2.0 / (9.0 * n), c = 1.0 - a + 3.090 * sqrt(a);
	return sqrt(c * c * c);
}

static void test_room_grid(void **state)
{
	(void)state;
	static struct room_place grid[ROOM_GRID_MAX];
	static struct sim_rooms_run run;
	static struct sim_rooms_result res;
	const int ng = room_grid(&base, grid, ROOM_GRID_MAX);
	int placed = 0;
	for (int ri = 0, g = 0; ri < ROOM_GRID_RANGES; ri++) {
		const double D = room_grid_range_m[ri];
		int found = 0, tried = 0;
		double z2[3] = {0, 0, 0};
		for (int nth = 0; g < ng && grid[g].range_i == ri; g++, nth++) {
			const struct room_place *p = &grid[g];
			if (nth % TEST_STRIDE != 0)
				continue;
			for (uint64_t seed = 1; seed <= TEST_SEEDS(2); seed++) {
				room_grid_run(&base, p, seed, &run);
				assert_int_equal(sim_rooms_run(&run, &res), 0);
				if (res.sph[0].visible_beams < 12)
					continue;
				tried++;
				if (res.false_locks)
					fail_msg("%.1f m %.0f deg S %.0f mm: false lock at x %.3f z %.3f", D, p->theta_deg,
					         p->s_m * 1e3, res.false_x_m, res.false_z_m);
				if (res.sph[0].locks != 1)
					fail_msg("%.1f m %.0f deg S %.0f mm seed %d: %d locks (%d beams; refused by "
					         "edges %llu, points %llu)", D, p->theta_deg, p->s_m * 1e3, (int)run.seed,
					         res.sph[0].locks, res.sph[0].visible_beams,
					         (unsigned long long)res.refused[TRACK_REFUSE_EDGES],
					         (unsigned long long)res.refused[TRACK_REFUSE_POINTS]);
				found++;
				for (int k = 0; k < 3; k++)
					z2[k] += pow(res.sph[0].err_m[k] / res.sph[0].sigma_m[k], 2);
			}
		}
		printf("  %.1f m: %d of %d placements found once", D, found, tried);
		if (found) {
			double bound = chi2_rms_999(found);
			printf("; RMS(error/sigma) x %.2f y %.2f z %.2f (bound %.2f)", sqrt(z2[0] / found),
			       sqrt(z2[1] / found), sqrt(z2[2] / found), bound);
			for (int k = 0; k < 3; k++)
				if (!(sqrt(z2[k] / found) <= bound))
					fail_msg("%.1f m axis %d: RMS(error/sigma) %.2f over %d fixes, bound %.2f", D, k,
					         sqrt(z2[k] / found), found, bound);
		}
		printf("\n");
		placed += tried;
	}
	/* the grid reaches every range: the room has free places at each */
	assert_true(placed >= 75 * TEST_SEEDS(2) / TEST_STRIDE);
}

/* Beyond the room's walls: scangen, a wall 1.5 m behind, thin beam. */
static void test_far(void **state)
{
	(void)state;
	static struct lmd_scan scan;
	static struct detect_work work;
	static struct detect_result det;
	static struct tracker trk;
	static const double ranges[] = {2.5, 3.0, 3.5, 4.0};
	static const double s_mm[] = {10, 25, 45, 60};
	struct track_event ev[TRACK_MAX_EVENTS];
	for (size_t ri = 0; ri < sizeof ranges / sizeof ranges[0]; ri++) {
		for (size_t si = 0; si < sizeof s_mm / sizeof s_mm[0]; si++) {
			double D = ranges[ri], th = (60.0 + 20.0 * si) * (M_PI / 180.0);
			double x = -D * cos(th), z = -D * sin(th);
			struct detect_params dp;
			detect_params_default(&dp);
			struct track_params tp;
			track_params_default(&tp);
			tp.spot_mrad = 0.0;
			track_init(&trk, &tp, 1);
			detect_work_init(&work);
			struct scangen_scene room, sc;
			scangen_scene_lms511(&room);
			room.sigma_r_m = SIGMA_SPHERE;
			scangen_add_line(&room, -20, -(D + 1.5), 20, -(D + 1.5));
			sc = room;
			scangen_add_sphere(&sc, x, z, R_SPHERE, s_mm[si] * 1e-3);
			struct scangen_rng g;
			scangen_rng_seed(&g, 10 * ri + si + 1);
			int locks = 0, false_locks = 0;
			for (int k = 0; k < 750; k++) { /* 30 s, the sphere from 2 s on */
				scangen_scan(k < 50 ? &room : &sc, &g, (uint16_t)k, &scan);
				detect_scan(&dp, &scan, &work, &det);
				int n = track_scan(&trk, k * 0.04, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
				for (int e = 0; e < n; e++) {
					if (ev[e].kind != TRACK_LOCKED)
						continue;
					if (hypot(ev[e].fix.x_m - x, ev[e].fix.z_m - z) < 0.03)
						locks++;
					else
						false_locks++;
				}
			}
			if (locks != 1 || false_locks)
				fail_msg("%.1f m S %.0f mm: %d locks, %d false", D, s_mm[si], locks, false_locks);
		}
	}
}

/* The field of view's edge (the LMS511 telegram starts at -5°) cuts a
 * sphere 1.1 m away: 34 and 28 of its 43 beams in the field. */
static void test_fan_edge(void **state)
{
	(void)state;
	static struct sim_rooms_run run;
	static struct sim_rooms_result res;
	static const double theta[] = {-2.9, -4.0};
	double z2 = 0.0;
	int n = 0;
	for (size_t i = 0; i < sizeof theta / sizeof theta[0]; i++) {
		for (uint64_t seed = 1; seed <= 4; seed++) {
			run = base;
			run.n = 0;
			run.seed = seed;
			put_sphere(&run, theta[i], 1.1, 0.030, 2.0);
			assert_int_equal(sim_rooms_run(&run, &res), 0);
			const struct sim_rooms_sphere_result *s = &res.sph[0];
			assert_in_range(s->visible_beams, i == 0 ? 32 : 26, i == 0 ? 36 : 30);
			assert_int_equal(res.false_locks, 0);
			if (s->locks != 1)
				fail_msg("cut at %.1f deg, seed %d: %d locks", theta[i], (int)seed, s->locks);
			for (int k = 0; k < 3; k++) {
				double zk = s->err_m[k] / s->sigma_m[k];
				if (!(fabs(zk) <= 3.0))
					fail_msg("cut at %.1f deg, seed %d, axis %d: error %.2f mm = %.1f sigma", theta[i],
					         (int)seed, k, s->err_m[k] * 1e3, zk);
				z2 += zk * zk;
				n++;
			}
		}
	}
	/* 24 values: RMS(error/σ) below the 99.9 % point of sqrt(χ²₂₄/24) */
	assert_true(sqrt(z2 / n) <= 1.45);
}

/* Several spheres in view from the first scan, apart in the room. */
static void test_standing_several(void **state)
{
	(void)state;
	static struct sim_rooms_run run;
	static struct sim_rooms_result res;
	static const struct {
		double theta_deg, range_m, s_m;
	} place[5] = {
		{150.0, 2.0, 0.030}, {120.0, 0.9, 0.020}, {30.0, 0.9, 0.040}, {5.0, 1.0, 0.025}, {160.0, 1.5, 0.045},
	};
	static const int counts[] = {2, 3, 5};
	for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
		for (uint64_t seed = 1; seed <= 2; seed++) {
			run = base;
			run.n = 0;
			run.seed = seed;
			for (int i = 0; i < counts[c]; i++)
				put_sphere(&run, place[i].theta_deg, place[i].range_m, place[i].s_m, 0.0);
			assert_int_equal(sim_rooms_run(&run, &res), 0);
			assert_int_equal(res.false_locks, 0);
			for (int i = 0; i < counts[c]; i++) {
				if (res.sph[i].locks != 1 || res.sph[i].standing_locks != 1)
					fail_msg("%d standing, seed %d: sphere at %.0f deg %.1f m: %d locks (%d standing)",
					         counts[c], (int)seed, place[i].theta_deg, place[i].range_m,
					         res.sph[i].locks, res.sph[i].standing_locks);
			}
		}
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_room_grid),
		cmocka_unit_test(test_far),
		cmocka_unit_test(test_fan_edge),
		cmocka_unit_test(test_standing_several),
	};
	return cmocka_run_group_tests_name("placements", tests, setup, NULL);
}
