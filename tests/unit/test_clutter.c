/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_clutter.c — the detector and tracker on simulated rooms full of
 * things that are not spheres (tests/data/scenes/clutter_*.yaml through
 * lms511-sim's scan model, 5 mrad spot): walls with ends and corners, door
 * frames, chair and table legs, a column, people walking.  24 s each:
 * no false lock, and each placed sphere exactly one lock within 1.5 mm in
 * x and z and 5 mm in y.  Also the finite walls and walkers of the scene
 * model themselves (ray casts against hand-computed hits).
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
#include "sim_geom.h"
#include "sim_raycast.h"
#include "sim_rng.h"
#include "sim_scan.h"
#include "sim_scene.h"
#include "sim_rooms.h"
#include "track.h"


static struct sim_scene scene;

static void test_clutter_room(void **state)
{
	(void)state;
	static struct sim_rooms_scene_result o;
	char err[512];
	if (sim_rooms_scene("tests/data/scenes/clutter_room.yaml", 24.0, 1, &o, err, sizeof err) < 0)
		fail_msg("%s", err);
	if (o.false_locks)
		fail_msg("%d false locks, the first at x %.3f z %.3f", o.false_locks, o.false_x_m, o.false_z_m);
	assert_int_equal(o.n_spheres, 4);
	for (int i = 0; i < o.n_spheres; i++) {
		if (o.sphere_locks[i] != 1)
			fail_msg("sphere %d: %d locks", i + 1, o.sphere_locks[i]);
		if (fabs(o.err_m[i][0]) > 0.0015 || fabs(o.err_m[i][1]) > 0.005 || fabs(o.err_m[i][2]) > 0.0015)
			fail_msg("sphere %d: error %.2f %.2f %.2f mm", i + 1, o.err_m[i][0] * 1e3,
			         o.err_m[i][1] * 1e3, o.err_m[i][2] * 1e3);
		assert_int_equal(o.standing[i], 0);
	}
}

/* A wall's rectangle ends where it is defined; a walker's legs stay on
 * its path and swing. */
static void test_walls_and_walkers(void **state)
{
	(void)state;
	char err[512];
	static const char yaml[] =
	    "scanner: {pose: [0, 0, 0, 0, 0, 0]}\n"
	    "walls:\n  - {name: w, from: [-1, -0.5, -2], to: [1, 0.5, -2], height_m: 1}\n"
	    "walkers:\n  - {name: p, from: [0, 0, 0], to: [4, 0, 0], speed_mps: 1, pause_s: 2}\n";
	assert_int_equal(sim_scene_parse("inline", yaml, sizeof yaml - 1, &scene, err, sizeof err), 0);
	assert_int_equal(scene.n_walls, 1);
	double o[3] = {0, 0, 0}, down[3] = {0, 0, -1}, side[3] = {0.8, 0, -0.6};
	struct sim_hit h[2];
	/* straight down: through the wall's plane z = -2 ... the wall is
	 * vertical, so a vertical ray runs inside its plane: no hit */
	assert_int_equal(sim_ray_cast(&scene, 0.0, o, down, 80.0, h, 2), 0);
	(void)side;
	/* a horizontal ray at z = -1.5 towards +y meets the wall at x = 0, y = 0 */
	double o2[3] = {0, -3, -1.5}, d2[3] = {0, 1, 0};
	assert_int_equal(sim_ray_cast(&scene, 0.0, o2, d2, 80.0, h, 2), 1);
	assert_int_equal(h[0].kind, SIM_HIT_WALL);
	assert_true(fabs(h[0].range_m - 3.0) < 1e-9);
	/* beyond its end (x = 1.5 > 1) nothing, above its top (z = -0.5) nothing */
	double o3[3] = {1.5, -3, -1.5}, o4[3] = {0, -3, -0.5};
	assert_int_equal(sim_ray_cast(&scene, 0.0, o3, d2, 80.0, h, 2), 0);
	assert_int_equal(sim_ray_cast(&scene, 0.0, o4, d2, 80.0, h, 2), 0);
	/* walker: 4 s out, 2 s standing, 4 s back, 2 s standing */
	struct sim_pole legs[2];
	sim_walker_legs(&scene.walkers[0], 5.0, legs);
	assert_true(fabs(legs[0].base_m[0] - 4.0) < 1e-9 && fabs(legs[1].base_m[0] - 4.0) < 1e-9);
	assert_true(fabs(legs[0].base_m[1] - legs[1].base_m[1]) > 0.15); /* stance across the path */
	sim_walker_legs(&scene.walkers[0], 7.0, legs);
	double mid = 0.5 * (legs[0].base_m[0] + legs[1].base_m[0]);
	assert_true(fabs(mid - 3.0) < 1e-9);   /* 1 s back from 4 m */
	/* mid-stride the feet are apart along the path */
	sim_walker_legs(&scene.walkers[0], 0.35, legs);
	assert_true(fabs(legs[0].base_m[0] - legs[1].base_m[0]) > 0.1);
	static const char bad[] =
	    "scanner: {pose: [0, 0, 0, 0, 0, 0]}\n"
	    "walkers:\n  - {name: p, from: [0, 0, 0], to: [0, 0.05, 0]}\n";
	assert_int_equal(sim_scene_parse("bad", bad, sizeof bad - 1, &scene, err, sizeof err), -1);
	assert_non_null(strstr(err, "bad:3:"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_walls_and_walkers),
		cmocka_unit_test(test_clutter_room),
	};
	return cmocka_run_group_tests_name("clutter", tests, NULL, NULL);
}
