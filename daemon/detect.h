/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * detect.h — sphere arcs in one scan line (docs/method.md §2, §4).
 *
 * From a decoded LMDscandata telegram to accepted circle fits in the
 * scanner frame (x, z).  Pure: no I/O, no allocation; all scratch space
 * lives in struct detect_work, owned by the caller.
 */
#ifndef LMSCAL_DETECT_H
#define LMSCAL_DETECT_H

#include <stddef.h>
#include <stdint.h>
#include "lmd.h"

struct detect_params {
	double radius_m;        /* reference sphere radius R (0.075 m) */
	double sigma_r_m;       /* range noise σ_r assumed until it is measured (the LMS5xx data sheet's) */
	int    measure_noise;   /* 1: σ_r measured from the stream replaces sigma_r_m */
	int    echo;            /* 1..5: DISTk channel used (first echo by default) */
	double min_range_m;     /* nearer returns are ignored */
	double max_range_m;     /* farther returns are ignored */
	int    min_points;      /* points needed after trimming the end beams */
	int    trim_end_beams;  /* mixed pixels dropped at each end of an arc */
	double radius_tol_m;    /* accept r' <= R + radius_tol_m */
	double rms_factor;      /* accept residual RMS <= rms_factor * σ_r */
	double break_angle_deg; /* λ of the adaptive breakpoint detector */
};
/* Fills p with the defaults documented in detect.c. */
void detect_params_default(struct detect_params *p);

/* Beams on one fitted arc: a 0.15 m sphere spans 2·asin(R/D)/Δθ beams,
 * 103 at 0.5 m at 0.1667°; nearer spheres are not candidates. */
#define DETECT_MAX_ARC_BEAMS 104

struct detect_fit {
	double xc_m, zc_m;      /* circle centre, scanner frame */
	double r_m;             /* fitted circle radius r' */
	double rms_m;           /* geometric residual RMS */
	double range_m;         /* distance scanner -> centre */
	int    n_points;        /* points used in the fit */
	int    first_beam, last_beam; /* beam indices of the arc, inclusive */
	double cov[3][3];       /* covariance of (xc, zc, r), m² */
	/* The segment before trimming, and how each end is bounded: 0 by a
	 * silhouette (a farther return or no return), 1 by a nearer object
	 * hiding the rest of the arc; edge_*: 1 when the segment ends at the
	 * telegram's first / last beam, where the field of view cuts the arc
	 * (a known boundary, like an occluder's; that end is not trimmed). */
	int    seg_first_beam, seg_last_beam;
	int    occl_first, occl_last;
	int    edge_first, edge_last;
	/* Arc beams nearer than the background model by more than its
	 * tolerance (detect.c): 1 for an object placed in front of a scene
	 * seen before, 0 for one that stood there since the stream began. */
	double fg_frac;
};

#define DETECT_MAX_FITS 16   /* spheres in one line: 3 are placed, 16 is ample */

struct detect_result {
	int n_fits;
	struct detect_fit fit[DETECT_MAX_FITS];
	int n_valid_points;     /* returns kept after range checks */
	int n_segments;
	int n_candidates;       /* segments passing the size gates */
	int n_rejected;         /* candidates whose fit was rejected */
	double sigma_r_m;       /* range noise used in this scan's gates (measured or assumed) */
	int    noise_measured;  /* 1 when sigma_r_m is the measured value */
	/* Every beam's range (0: no valid return) and the telegram geometry:
	 * beam i is at (start_1e4deg + i·step_1e4deg)·1e-4°.  The tracker
	 * averages a static sphere's beams over all scans in which it is
	 * present, fitted or not (track.c). */
	int      n_beams;
	int32_t  start_1e4deg;
	uint16_t step_1e4deg;
	float    range_m[LMD_MAX_POINTS];
};

/* Histogram of |Δ| between consecutive scans' raw values per beam, in
 * channel units (1 mm at scale 1): σ_r from its median (detect.c). */
#define DETECT_NOISE_BINS 256

/* Scratch buffers, sized by the largest telegram (LMD_MAX_POINTS), and the
 * state kept across scans of one scanner: the beam table, the background
 * range image and the range-noise estimate. */
struct detect_work {
	double x_m[LMD_MAX_POINTS];
	double z_m[LMD_MAX_POINTS];
	double r_m[LMD_MAX_POINTS];
	double theta_rad[LMD_MAX_POINTS];
	int    beam[LMD_MAX_POINTS];
	int    seg_start[LMD_MAX_POINTS];
	int    seg_len[LMD_MAX_POINTS];
	/* Beam directions cached across scans with the same start/step/count
	 * (detect.c): unit (x, z) of each beam from detect_beam_to_xz.  The key
	 * carries a magic value, so zeroed or garbage memory is never taken for
	 * a valid table; detect_work_init is optional. */
	double   dir_x[LMD_MAX_POINTS];
	double   dir_z[LMD_MAX_POINTS];
	double   break_ratio;        /* sinΔφ / sin(λ − Δφ) for this step */
	double   step_rad, start_rad;
	uint32_t cache_magic;
	int32_t  cache_start_1e4deg;
	uint16_t cache_step_1e4deg;
	uint16_t cache_count;
	/* Background: per beam the range of the static scene (bg_m, 0 before
	 * the first return) and runs of scans nearer / farther than it. */
	uint64_t bg_scans;                /* scans since the geometry last changed */
	float    bg_m[LMD_MAX_POINTS];
	uint16_t bg_near_run[LMD_MAX_POINTS];
	uint8_t  bg_far_run[LMD_MAX_POINTS];
	uint16_t prev_raw[LMD_MAX_POINTS];  /* last scan's raw values (0: none) */
	uint32_t noise_hist[DETECT_NOISE_BINS];
	uint32_t noise_n;                 /* samples in noise_hist */
	uint32_t noise_scans;             /* scans since the last estimate */
	double   noise_sigma_m;           /* 0 until measured */
};

/* Invalidates the cached beam table, and with it the background and the
 * noise estimate (optional: detect_scan validates the table's key and
 * starts both afresh when it rebuilds the table). */
void detect_work_init(struct detect_work *w);

/* Beam mapping of docs/method.md §2, the one place it lives:
 * (x, z) = (−r·cos θ, −r·sin θ) for telegram angle θ. */
void detect_beam_to_xz(double range_m, double theta_deg, double *x_m, double *z_m);

/* Finds sphere arcs in the scan.  Returns the number of accepted fits
 * (also out->n_fits), 0 when the echo channel is absent. */
int detect_scan(const struct detect_params *p, const struct lmd_scan *scan,
                struct detect_work *w, struct detect_result *out);

#endif
