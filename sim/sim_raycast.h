/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_raycast.h — casts one laser beam into a scene: intersections with the
 * spheres alive at a scene time, the planes and the poles, sorted nearest
 * first, one hit per surface (echo k = the k-th surface along the beam).
 * Exact geometry in doubles; noise and quantisation are sim_scan.c's job.
 */
#ifndef LMSCAL_SIM_RAYCAST_H
#define LMSCAL_SIM_RAYCAST_H

#include "sim_scene.h"

#define SIM_MAX_ECHOES 5

struct sim_hit {
	double range_m;      /* distance from the beam origin */
	double cos_incidence;/* |cos| of the angle between beam and surface normal */
	int    kind;         /* SIM_HIT_SPHERE, _PLANE, _POLE, _WALL, _WALKER */
	int    index;        /* into the scene's array of that kind */
	double fraction;     /* share of the beam footprint in this echo (1: thin beam) */
};

enum { SIM_HIT_SPHERE = 1, SIM_HIT_PLANE, SIM_HIT_POLE, SIM_HIT_WALL, SIM_HIT_WALKER };

/* Casts the ray origin_v + s·dir_v (vehicle frame, dir_v unit, s > 0) at
 * scene time t_s.  Writes up to max hits nearer than max_range_m, nearest
 * first, and returns their count. */
int sim_ray_cast(const struct sim_scene *sc, double t_s, const double origin_v[3],
                 const double dir_v[3], double max_range_m, struct sim_hit *hits, int max);

/* Casts the beam of telegram angle theta_deg of the scene's scanner. */
int sim_ray_cast_beam(const struct sim_scene *sc, double t_s, double theta_deg,
                      struct sim_hit *hits, int max);

/* Returns closer than this along the beam merge into one echo: the pulse
 * cannot separate them, the device reports their energy-weighted range (a
 * mixed pixel). */
#define SIM_ECHO_MERGE_M 0.5

/* The beam as a cone of full divergence spot_rad (0: the thin beam of
 * sim_ray_cast_beam).  The footprint is sampled by 19 rays, each stopping at
 * its first surface; returns within SIM_ECHO_MERGE_M merge.  Writes up to
 * max echoes, nearest first, with the share of the footprint in each. */
int sim_ray_cast_spot(const struct sim_scene *sc, double t_s, double theta_deg, double spot_rad,
                      struct sim_hit *hits, int max);

/* 1 when the surface of h lets the beam through (a plane with transmit):
 * it returns an echo and the light goes on to the surfaces behind. */
int sim_hit_transmits(const struct sim_scene *sc, const struct sim_hit *h);

/* 1 when sphere i is in place at scene time t_s. */
int sim_sphere_alive(const struct sim_sphere *sp, double t_s);

#endif
