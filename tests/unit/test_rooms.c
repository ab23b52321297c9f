/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_rooms.c — the detector and tracker on the real recordings with
 * simulated spheres put in (tests/support/sim_rooms.c): counts, not timings.
 *
 *  - each recording alone, looped past 20 s: no lock at all;
 *  - spheres free-standing, 5 cm before a wall, beside and behind the
 *    room's objects, behind an injected pole, and standing from the start
 *    (LMS511, thin beam and 5 mrad spot): every sphere with >= 10 visible
 *    beams gets exactly one lock, its last fix within 1.5 mm in x and z
 *    and 5 mm in y, and no false lock;
 *  - with the 5 mrad spot the fixes' sigmas stay honest (RMS(error/σ)
 *    over 20 fixes within the χ² band of a unit normal);
 *  - a hidden side is reported (fix.occluded), a sphere in place from the
 *    first scan is locked as standing;
 *  - poles and legs of sphere-like radius standing from the start lock at
 *    most as standing (the stated limit: one plane cannot tell them from a
 *    sphere's section), a 12 mm chair leg never;
 *  - the measured range noise is the recording's (3.6–4.4 mm LMS511,
 *    10–12 mm TiM: per-beam spread of the static room).
 * The TiM room runs 60 s: its 11 mm noise on 0.33° beams needs longer
 * than the LMS511 for the 1 mm lock.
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

#include "sample.h"
#include "sim_rooms.h"

static struct lmd_scan lms[SIM_ROOMS_MAX_SCANS], tim[SIM_ROOMS_MAX_SCANS];
static struct sim_rooms_run lms_run, tim_run;

static int load(const char *name, struct lmd_scan *scans, struct sim_rooms_run *run)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	char path[1024], err[256];
	snprintf(path, sizeof path, "%s/%s", d && *d ? d : "tests/data/captures", name);
	memset(run, 0, sizeof *run);
	run->n_scans = sim_rooms_load(path, scans, SIM_ROOMS_MAX_SCANS, &run->period_s, err, sizeof err);
	if (run->n_scans < 0) {
		fprintf(stderr, "%s (run from the repository root or set LMSCAL_CAPTURES)\n", err);
		return -1;
	}
	run->scans = scans;
	return 0;
}

static int setup(void **state)
{
	(void)state;
	if (load("lms511-20210302-device.bin", lms, &lms_run) < 0 ||
	    load("tim7xx-device.bin", tim, &tim_run) < 0)
		return -1;
	lms_run.duration_s = 24.0;
	lms_run.sigma_r_m = 0.0036;
	tim_run.duration_s = 60.0;
	tim_run.sigma_r_m = 0.0108;
	return 0;
}

static void run_set(struct sim_rooms_run *run, int recording, int set, double spot_mrad,
                    uint64_t seed, struct sim_rooms_result *res)
{
	assert_int_equal(sim_rooms_setup(recording, set, run), 0);
	run->spot_mrad = spot_mrad;
	run->seed = seed;
	assert_int_equal(sim_rooms_run(run, res), 0);
}

/* Every placed sphere with >= 10 visible beams: one lock, within
 * 1.5 / 5 / 1.5 mm; no false lock. */
static void assert_spheres(const struct sim_rooms_run *run, const struct sim_rooms_result *res,
                           int want_occluded)
{
	if (res->false_locks)
		fail_msg("%d false lock(s), the first at x %.3f z %.3f", res->false_locks, res->false_x_m,
		         res->false_z_m);
	int checked = 0, occluded = 0;
	for (int i = 0; i < run->n; i++) {
		const struct sim_rooms_sphere_result *s = &res->sph[i];
		if (run->obj[i].kind != SIM_INJECT_SPHERE || s->visible_beams < 10)
			continue;
		checked++;
		if (s->locks != 1)
			fail_msg("%s: %d locks (%d beams visible)", run->obj[i].what, s->locks, s->visible_beams);
		if (fabs(s->err_m[0]) > 0.0015 || fabs(s->err_m[1]) > 0.005 || fabs(s->err_m[2]) > 0.0015)
			fail_msg("%s: error %.2f %.2f %.2f mm", run->obj[i].what, s->err_m[0] * 1e3,
			         s->err_m[1] * 1e3, s->err_m[2] * 1e3);
		occluded += s->occluded;
		if (run->obj[i].appear_s == 0.0)
			assert_int_equal(s->standing_locks, 1);
		else
			assert_int_equal(s->standing_locks, 0);
	}
	assert_true(checked > 0);
	if (want_occluded >= 0)
		assert_int_equal(occluded, want_occluded);
}

static void test_rooms_alone(void **state)
{
	(void)state;
	struct sim_rooms_result res;
	for (uint64_t seed = 1; seed <= 2; seed++) {
		run_set(&lms_run, 0, SIM_ROOMS_SET_EMPTY, 0.0, seed, &res);
		assert_true(res.scans * lms_run.period_s >= 20.0);
		assert_int_equal(res.locks, 0);
		/* measured noise of the real LMS511 room */
		assert_true(res.sigma_r_m >= 0.0030 && res.sigma_r_m <= 0.0045);
		run_set(&tim_run, 1, SIM_ROOMS_SET_EMPTY, 0.0, seed, &res);
		assert_true(res.scans * tim_run.period_s >= 20.0);
		/* the TiM room's round object at 0.3 m stood there from the start
		 * and shows fewer beams than a sphere would: no lock at all */
		assert_int_equal(res.locks, 0);
		assert_true(res.sigma_r_m >= 0.0095 && res.sigma_r_m <= 0.0125);
	}
}

static void test_lms511_placements(void **state)
{
	(void)state;
	static const struct {
		int set;
		int occluded;   /* spheres whose fix must say occluded; -1: not checked */
	} sets[] = {
		{SIM_ROOMS_SET_FREE, 0},
		{SIM_ROOMS_SET_WALL, 0},
		{SIM_ROOMS_SET_CLUTTER, 1},
		{SIM_ROOMS_SET_OCCLUDED, 1},
		{SIM_ROOMS_SET_STANDING, 0},
	};
	struct sim_rooms_result res;
	for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
		for (uint64_t seed = 1; seed <= 2; seed++) {
			run_set(&lms_run, 0, sets[k].set, 0.0, seed, &res);
			assert_spheres(&lms_run, &res, sets[k].occluded);
		}
	}
}

/* Mixed pixels: the 5 mrad spot of the LMS511 over the same rooms.  The
 * sphere behind the pole then shows 12 beams of which 9 survive the end
 * trimming; with the two beside the pole taken back into the fused fit
 * once they agree with it (track.c, profile_extend) it locks within the
 * 24 s too. */
static void test_lms511_mixed_pixels(void **state)
{
	(void)state;
	static const int sets[] = {SIM_ROOMS_SET_FREE, SIM_ROOMS_SET_WALL, SIM_ROOMS_SET_CLUTTER,
	                           SIM_ROOMS_SET_OCCLUDED, SIM_ROOMS_SET_STANDING};
	struct sim_rooms_result res;
	for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
		run_set(&lms_run, 0, sets[k], 5.0, 3, &res);
		assert_spheres(&lms_run, &res, -1);
	}
}

/* Honest sigmas with mixed pixels: the free-standing spheres of the
 * LMS511 room (0.8–2.2 m, S 10–60 mm) with the 5 mrad spot, 4 seeds.
 * The spot biases the beams next to each silhouette by millimetres, which
 * averaging over scans does not remove (at S = 60 mm the fix came out 5σ
 * off without the footprint term of track.c).  Every fix within 4σ per
 * axis, and over the 20 fixes RMS(error/σ) in [0.54, 1.5] per axis (the
 * 0.1 % and 99.9 % points of sqrt(χ²₂₀/20)): neither optimistic nor
 * inflated beyond what the bias explains. */
static void test_mixed_pixel_sigmas(void **state)
{
	(void)state;
	struct sim_rooms_result res;
	double z2[3] = {0, 0, 0};
	int n = 0;
	for (uint64_t seed = 1; seed <= 4; seed++) {
		run_set(&lms_run, 0, SIM_ROOMS_SET_FREE, 5.0, seed, &res);
		assert_spheres(&lms_run, &res, 0);
		for (int i = 0; i < lms_run.n; i++) {
			const struct sim_rooms_sphere_result *s = &res.sph[i];
			if (lms_run.obj[i].kind != SIM_INJECT_SPHERE || s->locks != 1)
				continue;
			for (int k = 0; k < 3; k++) {
				double z = s->err_m[k] / s->sigma_m[k];
				if (!(fabs(z) <= 4.0))
					fail_msg("%s seed %d axis %d: error %.2f mm = %.1f sigma", lms_run.obj[i].what,
					         (int)seed, k, s->err_m[k] * 1e3, z);
				z2[k] += z * z;
			}
			n++;
		}
	}
	assert_int_equal(n, 20);
	for (int k = 0; k < 3; k++) {
		double rz = sqrt(z2[k] / n);
		if (rz < 0.54 || rz > 1.5)
			fail_msg("axis %d: RMS(error/sigma) %.2f over %d fixes", k, rz, n);
	}
}

/* Partly hidden spheres held longer.  Behind the pole with the 5 mrad
 * spot (9 of 23 beams on the fitted arc at 3.9 mm) and beside the TiM
 * room's object (11 of 25 at 11 mm) the per-line centres slide along the
 * beam by centimetres; they once split the sphere over two tracks, neither
 * fitted often enough for the duty test.  Joined by their beams (track.c,
 * profile_match, and profiles_same for a second track opened before the
 * first could vouch for a fit) the sphere is one track that passes every
 * evidence test,
 * and it locks once the fused centre's standard error reaches 1 mm: the
 * information of half an arc, measured 1.5 mm in z after 24 s on the
 * LMS511 and 2.1 mm after 40 s on the TiM, so held 72 s and 240 s here
 * (4 seeds; the TiM with a thin beam and with the 5 mrad spot). */
static void test_partly_hidden_long_hold(void **state)
{
	(void)state;
	struct sim_rooms_result res;
	struct sim_rooms_run lms_long = lms_run, tim_long = tim_run;
	lms_long.duration_s = 72.0;
	tim_long.duration_s = 240.0;
	for (uint64_t seed = 1; seed <= TEST_SEEDS(4); seed++) {
		run_set(&lms_long, 0, SIM_ROOMS_SET_OCCLUDED, 5.0, seed, &res);
		assert_spheres(&lms_long, &res, -1);
		run_set(&tim_long, 1, SIM_ROOMS_SET_CLUTTER, 0.0, seed, &res);
		assert_spheres(&tim_long, &res, -1);
		run_set(&tim_long, 1, SIM_ROOMS_SET_CLUTTER, 5.0, seed, &res);
		assert_spheres(&tim_long, &res, -1);
	}
}

static void test_tim_placements(void **state)
{
	(void)state;
	static const int sets[] = {SIM_ROOMS_SET_FREE, SIM_ROOMS_SET_WALL, SIM_ROOMS_SET_STANDING};
	struct sim_rooms_result res;
	for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
		run_set(&tim_run, 1, sets[k], 0.0, 1, &res);
		assert_spheres(&tim_run, &res, 0);
	}
}

static void test_standing_poles(void **state)
{
	(void)state;
	struct sim_rooms_result res;
	run_set(&lms_run, 0, SIM_ROOMS_SET_POLES, 0.0, 1, &res);
	/* the 60 mm pole and the 55 mm leg: standing locks only */
	assert_int_equal(res.false_standing, res.false_locks);
	assert_true(res.false_locks <= 2);
	run_set(&tim_run, 1, SIM_ROOMS_SET_POLES, 0.0, 1, &res);
	assert_int_equal(res.false_standing, res.false_locks);
	assert_true(res.false_locks <= 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rooms_alone),
		cmocka_unit_test(test_lms511_placements),
		cmocka_unit_test(test_lms511_mixed_pixels),
		cmocka_unit_test(test_mixed_pixel_sigmas),
		cmocka_unit_test(test_partly_hidden_long_hold),
		cmocka_unit_test(test_tim_placements),
		cmocka_unit_test(test_standing_poles),
	};
	return cmocka_run_group_tests_name("rooms", tests, setup, NULL);
}
