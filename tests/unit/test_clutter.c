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
#include "track.h"

#define MATCH_M 0.03

static struct sim_scene scene;
static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

/* Scanner-frame centre of sphere i: p_s = Rᵀ(p_v − t). */
static void sphere_in_scanner(const struct sim_scene *sc, unsigned i, double c[3])
{
	const struct sim_pose *p = &sc->scanner.vehicle_T_scanner;
	double d[3];
	for (int k = 0; k < 3; k++)
		d[k] = sc->spheres[i].centre_m[k] - p->t[k];
	for (int k = 0; k < 3; k++)
		c[k] = p->R[0][k] * d[0] + p->R[1][k] * d[1] + p->R[2][k] * d[2];
}

struct outcome {
	int false_locks;
	int locks[SIM_SCENE_MAX_SPHERES];
	struct track_fix last[SIM_SCENE_MAX_SPHERES];
};

static void run_scene(const char *path, double duration_s, uint64_t seed, struct outcome *o)
{
	char err[512];
	if (sim_scene_load(path, &scene, err, sizeof err) < 0)
		fail_msg("%s", err);
	struct sim_output out;
	sim_output_default(&scene, &out);
	double period = sim_output_period_us(&out) * 1e-6;
	struct sim_rng rng;
	sim_rng_seed(&rng, seed, 1);
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	detect_work_init(&work);
	track_init(&trk, &tp, 1);
	memset(o, 0, sizeof *o);
	int id_sphere[1024];
	for (int i = 0; i < 1024; i++)
		id_sphere[i] = -1;
	struct track_event ev[TRACK_MAX_EVENTS];
	long n = (long)(duration_s / period);
	for (long k = 0; k <= n; k++) {
		int ne;
		double t = k * period;
		if (k < n) {
			struct sim_scan_meta meta = {(uint16_t)k, (uint16_t)k, (uint64_t)(t * 1e6), 40500};
			sim_scan_make(&scene, &out, t, &meta, &rng, &scan);
			detect_scan(&dp, &scan, &work, &det);
			ne = track_scan(&trk, t, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		} else {
			/* CLUTTER_DEBUG=1: every live track and its lock tests */
			if (getenv("CLUTTER_DEBUG"))
				for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
					struct track_fix f;
					int lk;
					if (track_peek(&trk, j, &f, &lk))
						fprintf(stderr, "track %u lk %d x %.3f z %.3f r %.4f n %u pts %.1f sig %.2f %.2f occ %d st %d duty %.2f edge %.2f %.2f ptsr %.2f chi2 %.2f sag %.2f rad %.2f -> %s\n",
						        f.id, lk, f.x_m, f.z_m, f.r_m, f.scans, f.points_mean, f.sigma_x_m * 1e3, f.sigma_z_m * 1e3, f.occluded, f.standing,
						        f.evidence.duty, f.evidence.edge_first_beams, f.evidence.edge_last_beams, f.evidence.points_ratio,
						        f.evidence.chi2_dof, f.evidence.sagitta_sigmas, f.evidence.radius_ratio,
						        track_refusal_str(f.evidence.refused_by));
				}
			ne = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		}
		for (int e = 0; e < ne; e++) {
			const struct track_fix *f = &ev[e].fix;
			int slot = (int)(f->id % 1024);
			if (ev[e].kind == TRACK_LOCKED) {
				int best = -1;
				for (unsigned i = 0; i < scene.n_spheres; i++) {
					double c[3];
					sphere_in_scanner(&scene, i, c);
					if (sim_sphere_alive(&scene.spheres[i], t) &&
					    hypot(f->x_m - c[0], f->z_m - c[2]) <= MATCH_M)
						best = (int)i;
				}
				id_sphere[slot] = best;
				if (best < 0) {
					o->false_locks++;
					fprintf(stderr, "false lock at t %.1f s: x %.3f z %.3f r' %.4f (%s)\n", t,
					        f->x_m, f->z_m, f->r_m, f->standing ? "standing" : "placed");
				} else {
					o->locks[best]++;
				}
			}
			if (id_sphere[slot] >= 0)
				o->last[id_sphere[slot]] = *f;
		}
	}
}

static void test_clutter_room(void **state)
{
	(void)state;
	struct outcome o;
	for (uint64_t seed = 1; seed <= 1; seed++) {
		run_scene("tests/data/scenes/clutter_room.yaml", 24.0, seed, &o);
		assert_int_equal(o.false_locks, 0);
		for (unsigned i = 0; i < scene.n_spheres; i++) {
			double c[3];
			sphere_in_scanner(&scene, i, c);
			const struct track_fix *f = &o.last[i];
			if (o.locks[i] != 1)
				fail_msg("%s: %d locks", scene.spheres[i].id, o.locks[i]);
			if (fabs(f->x_m - c[0]) > 0.0015 || fabs(f->y_m - c[1]) > 0.005 ||
			    fabs(f->z_m - c[2]) > 0.0015)
				fail_msg("%s: error %.2f %.2f %.2f mm", scene.spheres[i].id,
				         (f->x_m - c[0]) * 1e3, (f->y_m - c[1]) * 1e3, (f->z_m - c[2]) * 1e3);
			assert_int_equal(f->standing, 0);
		}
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
