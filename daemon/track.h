/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * track.h — association of per-scan circle fits into sphere tracks and
 * their fusion into fixes (docs/method.md §4).  Pure: no I/O, fixed capacity.
 */
#ifndef LMSCAL_TRACK_H
#define LMSCAL_TRACK_H

#include <stdint.h>
#include "detect.h"
#include "fixmodel.h"

struct track_params {
	double radius_m;          /* sphere radius R */
	int    side;              /* +1: centres on +y (housing top), −1: −y */
	int    lock_min_scans;    /* consistent scans before a lock */
	double lock_sigma_m;      /* standard error of the centre needed to lock */
	double assoc_dist_m;      /* max centre distance to join a track */
	double absent_s;          /* a track ends after this long unseen */
	double update_interval_s; /* at most one update event per interval */
	double s_min_good_m;      /* good placements: s_min <= S <= s_max */
	double s_max_good_m;
	int    min_points_good;   /* mean points per scan for a good fix */
	double s_max_lock_m;      /* no lock beyond: round clutter, not a placement */
	double spot_mrad;         /* full beam divergence: sizes the mixed-pixel term of the sigmas */
};
/* Defaults: the fix model's where it decides a fix (fixmodel.h). */
void track_params_default(struct track_params *p);
/* The fields of p the fix model decides by (lock, grade, footprint), as
 * the tracker hands them to it and lmscal plan's tests compare them. */
void track_lock_model(const struct track_params *p, struct fm_params *m);

enum track_event_kind { TRACK_LOCKED, TRACK_UPDATE, TRACK_FINAL };

/* The fix model's grades (fm_grade), and what the tracker adds. */
enum track_quality {
	TRACK_GOOD = FM_GOOD,
	TRACK_POOR_NEAR_DIAMETER = FM_POOR_NEAR_DIAMETER,  /* S too small: plane near the diameter */
	TRACK_POOR_SHORT_ARC = FM_POOR_SHORT_ARC,          /* S too near R: arc too short */
	TRACK_POOR_FEW_POINTS = FM_POOR_FEW_POINTS,
	TRACK_POOR_UNSTABLE,       /* per-scan centres scatter too much */
};

/* Why a fix ended: the sphere unseen for absent_s; the daemon stopped or
 * the stream restarted; the sphere left the position the fix fused
 * (track.c, change_test: the fix is from the scans before the move). */
enum track_end { TRACK_END_NONE = 0, TRACK_END_ABSENT, TRACK_END_SHUTDOWN, TRACK_END_MOVED };

/* The tests a track must pass before it locks (track.c, lock_evidence),
 * and what they measured.  The first failing test is refused_by. */
enum track_refusal {
	TRACK_OK = 0,
	TRACK_REFUSE_DUTY,         /* fitted in too few of the scans since it began */
	TRACK_REFUSE_EDGES,        /* arc ends not where a circle of r' at D puts them */
	TRACK_REFUSE_POINTS,       /* fewer points than a sphere shows at this range */
	TRACK_REFUSE_PROFILE,      /* fused profile does not fit a circle (χ²/dof) */
	TRACK_REFUSE_SAGITTA,      /* depth of the arc not the circle's */
	TRACK_REFUSE_RADIUS,       /* r' scatters across scans more than predicted */
	TRACK_REFUSE_DWELL,        /* standing since the start: not yet the longer dwell */
	TRACK_N_REFUSALS
};

struct track_evidence {
	double duty;               /* fitted scans / scans since the track began */
	double edge_first_beams;   /* measured arc end (profile) − predicted tangent beam */
	double edge_last_beams;
	double points_ratio;       /* profile beams / beams a sphere shows there */
	double chi2_dof;           /* fused profile fit, per-beam mean-range noise */
	double sagitta_sigmas;     /* |measured − predicted| sagitta / its σ */
	double radius_ratio;       /* per-scan r' spread / its predicted σ */
	double fg_share;           /* fits in front of the background */
	enum track_refusal refused_by;
};

struct track_fix {
	uint32_t id;
	double x_m, y_m, z_m;               /* sphere centre, scanner frame */
	double r_m;                         /* fused circle radius r' */
	double s_m;                         /* |y| = sqrt(R² − r'²) */
	double sigma_x_m, sigma_y_m, sigma_z_m;
	uint32_t scans;                     /* scans fused */
	double points_mean;                 /* mean points per fit */
	double rms_m;                       /* mean per-scan residual RMS */
	uint64_t first_scan, last_scan;     /* extended scan counters */
	enum track_quality quality;
	/* Optional record fields (results log): */
	int      occluded;                  /* some of the arc's beams hidden by a nearer object */
	int      standing;                  /* in view since the stream began: not seen placed */
	double   sigma_range_m;             /* range noise σ_r measured on this scanner */
	struct track_evidence evidence;     /* the lock tests, as last evaluated */
};

struct track_event {
	enum track_event_kind kind;
	enum track_end end;                 /* for TRACK_FINAL: why it ended */
	struct track_fix fix;
};

#define TRACK_MAX_TRACKS 16
#define TRACK_MAX_EVENTS (2 * TRACK_MAX_TRACKS)

/* The tracker's state; fields are private to track.c. */
struct tracker;

/* Size of struct tracker, for callers that embed or allocate it once. */
#include "track_state.h"

/* Starts empty; ids are handed out from first_id upwards. */
void track_init(struct tracker *t, const struct track_params *p, uint32_t first_id);
/* Feeds one scan's fits.  now_s is CLOCK_MONOTONIC seconds, scan_no the
 * extended scan counter.  Writes up to ev_cap events, returns how many. */
int track_scan(struct tracker *t, double now_s, uint64_t scan_no,
               const struct detect_result *r, struct track_event *ev, int ev_cap);
/* Ends every track (shutdown, reconnection): FINAL for each locked one. */
int track_finish(struct tracker *t, struct track_event *ev, int ev_cap);
/* Tracks currently alive, and how many of them are locked. */
int track_count(const struct tracker *t, int *locked);
/* The fix track slot i would give now, locked or not (diagnostics: why a
 * track does not lock).  Returns 1 and fills f and *locked for a live
 * slot, 0 for an empty one. */
int track_peek(struct tracker *t, int i, struct track_fix *f, int *locked);
/* Name of a lock test ("duty", "edges", …). */
const char *track_refusal_str(enum track_refusal r);
/* Locks refused so far, by test (diagnostics). */
uint64_t track_refusals(const struct tracker *t, enum track_refusal r);
/* "good" or "poor". */
const char *track_quality_str(enum track_quality q);
/* Why a fix is poor, in words for the operator ("" when good). */
const char *track_quality_reason(enum track_quality q);

#endif
