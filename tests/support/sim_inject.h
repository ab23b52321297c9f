/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_inject.h — simulated reference spheres (and round occluders) put into
 * real device recordings, so that the detector is measured against real
 * rooms: real walls, clutter, people and real range noise, with a known
 * truth added on top.
 *
 * For every scan, each beam of the first-echo channel (DIST1) whose ray
 * meets an injected object nearer than the recorded range takes the
 * object's range plus Gaussian noise, quantised like the device; every
 * other byte of the telegram stays as recorded (later echoes included:
 * the recordings here carry DIST1 only).  With a finite spot (spot_mrad > 0) the beam
 * is a cone of 19 rays: rays on the object and rays on the recorded
 * background merge into one energy-weighted echo when they are less than
 * SIM_INJECT_MERGE_M apart along the beam (a mixed pixel), otherwise the
 * nearer one is the first echo, as in sim_raycast.c.
 *
 * Geometry is in the scanner frame of docs/method.md §2 (scan plane y = 0,
 * beam of telegram angle θ along (−cos θ, 0, −sin θ)).  Not here: reading
 * files (the callers), the simulator's own scenes (sim_scene.c).
 */
#ifndef LMSCAL_SIM_INJECT_H
#define LMSCAL_SIM_INJECT_H

#include <stddef.h>
#include <stdint.h>
#include "lmd.h"
#include "scangen.h"

#define SIM_INJECT_MAX_OBJECTS 16
/* Returns nearer than this to each other along one beam merge into one
 * echo (the pulse cannot separate them); the value of sim_raycast.h. */
#define SIM_INJECT_MERGE_M 0.5

enum sim_inject_kind {
	SIM_INJECT_SPHERE = 0,   /* ball of radius_m centred at (x, y, z) */
	SIM_INJECT_POLE,         /* cylinder of radius_m along the scanner's y axis through (x, z) */
};

struct sim_inject_object {
	enum sim_inject_kind kind;
	double x_m, y_m, z_m;    /* centre, scanner frame (y unused for a pole) */
	double radius_m;
	double appear_s, leave_s; /* present for appear_s <= t < leave_s (stream time) */
};

struct sim_inject {
	int n;
	struct sim_inject_object obj[SIM_INJECT_MAX_OBJECTS];
	double sigma_r_m;        /* Gaussian noise on the injected ranges, 1σ */
	double spot_mrad;        /* full beam divergence; 0: a thin beam */
	struct scangen_rng rng;  /* advanced by every noisy range */
};

/* Empty: σ_r 7 mm, thin beam, seed 1. */
void sim_inject_init(struct sim_inject *inj, uint64_t seed);
/* Returns 0, or -1 when full or the object is degenerate. */
int sim_inject_add(struct sim_inject *inj, enum sim_inject_kind kind, double x_m, double y_m,
                   double z_m, double radius_m, double appear_s, double leave_s);

/* Noiseless range along telegram angle theta_deg to the nearest object
 * present at t_s (thin beam), or 0 for none. */
double sim_inject_true_range(const struct sim_inject *inj, double t_s, double theta_deg);

/* Puts the objects present at t_s into the scan, in place.  Returns the
 * number of beam values changed. */
int sim_inject_scan(struct sim_inject *inj, double t_s, struct lmd_scan *scan);

/* Counters of a stream rewrite. */
struct sim_inject_stats {
	unsigned frames_in, scans_in;   /* in one pass over the input */
	unsigned frames_out, scans_out;
	unsigned long beams_changed;
};

/* Rewrites a recording (concatenated CoLa-B frames) into out: the
 * non-scan frames once, in place, and the scans loops times (loop k > 0
 * continues the telegram and scan counters and the device ticks where the
 * previous pass ended, so a replay sees one long stream); scan i of pass k
 * is at stream time (k·n + i)·period, period from the telegram's scan
 * frequency.  Each scan is decoded, injected and encoded again; every
 * frame's checksum is recomputed.  A scan whose re-encoding without
 * injection would not give its recorded bytes is an error (the rewrite
 * must change nothing else).  Returns 0 with *out_len set, or -1 with a
 * reason naming the frame in err. */
int sim_inject_stream(struct sim_inject *inj, const uint8_t *in, size_t in_len, int loops,
                      uint8_t *out, size_t out_cap, size_t *out_len,
                      struct sim_inject_stats *st, char *err, size_t err_cap);

/* Decodes the LMDscandata frames of a recording into scans[] (at most
 * cap).  Returns the count, or -1 with a reason in err. */
int sim_inject_read_scans(const uint8_t *in, size_t in_len, struct lmd_scan *scans, int cap,
                          char *err, size_t err_cap);

#endif
