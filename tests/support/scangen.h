/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * scangen.h — synthetic LMDscandata scans of a 2-D scene in the scan plane,
 * for the detector's unit tests and benches (not used by lms511-sim).
 *
 * The scene lives in the scanner frame's x-z plane (docs/method.md §2): circles
 * (a sphere's cut, radius r' = sqrt(R² − S²), or a pole), and line segments
 * (ground, walls).  Each beam is ray-cast exactly, Gaussian range noise σ_r
 * is added from a seeded PRNG and the range is quantised to the channel's
 * units like the device (mm at scale 1).  The beam mapping is written out
 * independently of detect_beam_to_xz so that a mistake in either shows.
 */
#ifndef LMSCAL_SCANGEN_H
#define LMSCAL_SCANGEN_H

#include <stdint.h>
#include "lmd.h"

#define SCANGEN_MAX_CIRCLES 16
#define SCANGEN_MAX_LINES   8
/* The pole of the tests: a 0.1 m diameter post. */
#define SCANGEN_POLE_RADIUS_M 0.05

struct scangen_circle {
	double x_m, z_m, r_m;
};

struct scangen_line {
	double x0_m, z0_m, x1_m, z1_m;   /* a segment */
};

struct scangen_scene {
	int n_circles;
	struct scangen_circle circle[SCANGEN_MAX_CIRCLES];
	int n_lines;
	struct scangen_line line[SCANGEN_MAX_LINES];
	double   sigma_r_m;       /* Gaussian range noise, 1σ */
	double   max_range_m;     /* farther hits give no return (value 0) */
	int32_t  start_1e4deg;    /* telegram geometry */
	uint16_t step_1e4deg;
	uint16_t count;
	float    scale, offset;   /* channel: mm = value·scale + offset */
	int      echo;            /* content "DIST<echo>" */
	int      with_rssi;       /* add an 8-bit RSSI1 channel */
};

struct scangen_rng {
	uint64_t state;
	int      have_spare;
	double   spare;
};

void   scangen_rng_seed(struct scangen_rng *g, uint64_t seed);
/* Uniform in [0, 1). */
double scangen_uniform(struct scangen_rng *g);
/* Standard normal. */
double scangen_gauss(struct scangen_rng *g);

/* An empty LMS511 scene: the whole field of view at the default step, the
 * data sheet's σ_r and working range (proto/lms5xx.h), scale 1, offset 0,
 * DIST1 + RSSI1. */
void scangen_scene_lms511(struct scangen_scene *sc);
/* Returns 0, or -1 when the scene is full or the shape is degenerate. */
int scangen_add_circle(struct scangen_scene *sc, double x_m, double z_m, double r_m);
/* A sphere of radius R whose centre is s_m off the scan plane. */
int scangen_add_sphere(struct scangen_scene *sc, double x_m, double z_m, double radius_m, double s_m);
int scangen_add_pole(struct scangen_scene *sc, double x_m, double z_m);
int scangen_add_line(struct scangen_scene *sc, double x0_m, double z0_m, double x1_m, double z1_m);

/* Scanner-frame point of telegram angle theta at range r (docs/method.md §2). */
void scangen_beam_point(double range_m, double theta_deg, double *x_m, double *z_m);
/* Noiseless range of the nearest hit along the beam, or 0 for none. */
double scangen_true_range(const struct scangen_scene *sc, double theta_deg);
/* Telegram angle of beam i. */
double scangen_theta_deg(const struct scangen_scene *sc, unsigned i);

/* Builds one scan (counters = counter).  g NULL: noiseless. */
void scangen_scan(const struct scangen_scene *sc, struct scangen_rng *g, uint16_t counter,
                  struct lmd_scan *out);

#endif
