/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * fixmodel.h — the model of a sphere fix, in the one place both its users
 * take it from: lmscald's tracker applies it to measured fits (track.c),
 * `lmscal plan` applies it to the noiseless beams of a planned sphere
 * (solver/core/plan.cpp, through fm_predict).  Here: the detector's and
 * the tracker's defaults that decide a fix, the tracker's evaluation
 * cadence, its lock criterion, the good/poor grading, σ_y from σ_r', and
 * the prediction itself, which fits the planned beams with the daemon's
 * own fitter (circlefit.h, in this layer too).  docs/method.md §4,
 * docs/design.md "Layering".
 *
 * Pure C: no I/O, no allocation.  Usable from C++ (extern "C").
 */
#ifndef LMSCAL_FIXMODEL_H
#define LMSCAL_FIXMODEL_H

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the defaults (lmscald.yaml documents them as keys, lmscald(8)) ---- */
#define FM_RADIUS_M          0.075  /* docs/method.md §1: the standard target sphere */
#define FM_TRIM_END_BEAMS    1      /* mixed pixels dropped at each end of an arc (detect.c) */
#define FM_MIN_POINTS        5      /* points a per-line fit needs after trimming (detect.c) */
#define FM_LOCK_MIN_SCANS    25     /* 1 s at 25 Hz */
#define FM_LOCK_SIGMA_M      0.001
/* S > 0.066 m is r' < 0.035 m: an arc no operator aims for, and the size
 * of pipes, posts and legs (a 0.03 m round object stands in the LMS511
 * recording).  Between FM_S_MAX_GOOD_M and this, a sphere (or a 0.05 m
 * pole, S = 0.056 m) is reported as "poor: arc too short". */
#define FM_S_MAX_LOCK_M      0.066
#define FM_S_MIN_GOOD_M      0.015  /* docs/method.md §4: good fixes, 15 mm <= S <= 55 mm */
#define FM_S_MAX_GOOD_M      0.055
#define FM_MIN_POINTS_GOOD   8      /* mean points per scan for a good fix */
#define FM_SPOT_MRAD         5.0    /* docs/method.md §4: the LMS511's beam divergence */
/* Nearer sphere centres are not candidates: at 0.5 m a sphere spans the
 * 104 beams the detector keeps for one arc at the default step (detect.h). */
#define FM_MIN_CANDIDATE_RANGE_M 0.5
/* How long the plan assumes a sphere stands in view (lmscal plan --seconds). */
#define FM_DWELL_S           10.0

/* ---- what decides the arc's ends (silhouette.c) ----
 * The detector's adaptive breakpoints (detect.c; Borges & Aldon 2004: the
 * worst surface kept whole is inclined λ to the beam, 10° their value for
 * indoor/outdoor clutter), with this many σ_r of range noise allowed on
 * top; the tracker's profile keeps a beam that was on the trimmed arc in
 * at least FM_PROFILE_MIN_ARC of the scans of the most frequent one
 * (track.c: a beam mostly on the trimmed arc is on the sphere, not a mixed
 * end pixel).  Returns less than FM_ECHO_MERGE_M apart along one beam are
 * one echo, the brightness-weighted mean of its footprint's parts (the
 * pulse does not separate them; lms511-sim's and the injected spheres'
 * value, sim_raycast.h). */
#define FM_BREAK_ANGLE_DEG    10.0
#define FM_BREAK_NOISE_SIGMAS 3.0
#define FM_PROFILE_MIN_ARC    0.5
#define FM_ECHO_MERGE_M       0.5

/* ---- the tracker's evaluation cadence ----
 * Before a lock the robust estimate is re-evaluated every scan for the
 * first FM_EVAL_EARLY fits (the association reference leaves a
 * heavy-tailed first fit quickly) and from lock_min_scans to
 * FM_EVAL_DENSE_FACTOR times that, then every FM_EVAL_EVERY scans: bounds
 * the cost of a track that never locks to a few µs per scan. */
#define FM_EVAL_EVERY        8
#define FM_EVAL_DENSE_FACTOR 4
#define FM_EVAL_EARLY        8
/* The lock's cheap pre-filter on the per-line scatter (it runs every scan
 * before the profile fit decides): std/sqrt(n) within this many times
 * lock_sigma_m. */
#define FM_LOCK_PREFILTER    1.5

/* What decides a lock and the grade of a fix.  The tracker's own
 * parameters (struct track_params) carry the same fields under the same
 * names; track_lock_model (track.h) copies them here. */
struct fm_params {
	double radius_m;          /* sphere radius R */
	int    lock_min_scans;    /* consistent scans before a lock */
	double lock_sigma_m;      /* standard error of the centre (x, z) needed to lock */
	double s_max_lock_m;      /* no lock beyond: round clutter, not a placement */
	double s_min_good_m;      /* good fixes: s_min <= S <= s_max */
	double s_max_good_m;
	int    min_points_good;   /* mean points per scan for a good fix */
	double spot_mrad;         /* full beam divergence: the footprint term of the sigmas */
};
void fm_params_default(struct fm_params *p);

/* Whether the tracker re-estimates an unlocked track now: n_ring fits in
 * its ring, since_eval fits since the last estimate. */
int fm_eval_due(const struct fm_params *p, unsigned n_ring, unsigned since_eval);

/* The lock criterion, in the order the tracker runs it (track.c,
 * lockable): fm_lock_scatter on the robust per-line estimate (n_in fits
 * inside its trimming window, their per-scan spread std_*), then
 * fm_lock_fused on the fused circle (x, z, r') and its standard errors,
 * the statistical part only (the footprint term does not shrink with
 * scans).  The evidence that the arc is a sphere's (track.c,
 * lock_evidence) comes after; a sphere in free view passes it. */
enum fm_lock {
	FM_LOCK_OK = 0,
	FM_LOCK_FEW_SCANS,        /* fewer than lock_min_scans fits */
	FM_LOCK_SCATTER,          /* the per-line pre-filter */
	FM_LOCK_SHORT_ARC,        /* S beyond s_max_lock_m */
	FM_LOCK_SIGMA,            /* the centre's standard error above lock_sigma_m */
};
enum fm_lock fm_lock_scatter(const struct fm_params *p, int n_in, double std_x_m, double std_z_m);
enum fm_lock fm_lock_fused(const struct fm_params *p, double r_m, double sig_x_m, double sig_z_m);

/* The grade of a fix from its geometry (the tracker adds "unstable" from
 * the scatter of its fits). */
enum fm_grade {
	FM_GOOD = 0,
	FM_POOR_NEAR_DIAMETER,    /* S too small: plane near the diameter */
	FM_POOR_SHORT_ARC,        /* S too near R: arc too short */
	FM_POOR_FEW_POINTS,
};
enum fm_grade fm_grade(const struct fm_params *p, double s_m, double points_mean);

/* S = sqrt(R² − r'²), 0 when r' >= R. */
double fm_s_of_r(double radius_m, double r_m);
/* σ_y from σ_r' (y = ±S): r'/S·σ_r', capped where dS/dr' = −r'/S diverges
 * (at the diameter S ≈ sqrt(2R·δr'), so the spread of S is capped at
 * sqrt(2R·σ_r')). */
double fm_sigma_y(double radius_m, double r_m, double sigma_r_m);

/* ---- the footprint term (spot.c) ----
 * The RMS shift of the fused fit (xc, zc, r') = q that the beam's
 * footprint gives near the silhouettes of the sphere of radius R at
 * (q[0], sqrt(R² − q[2]²), q[1]), over where its tangents fall between
 * beams: x, z the fit's points, th their telegram angles (rad), half_rad
 * the spot's half-width (rad; 0: none), pitch_rad the beam step.  Added
 * in quadrature to the statistical sigmas; the lock does not see it. */
void fm_spot_spread(const double *x, const double *z, const double *th, int n, const double q[3],
                    double R, double half_rad, double pitch_rad, double dp[3]);

/* ---- the prediction for a planned sphere ---- */

/* The scanner and the detector as the plan assumes them. */
struct fm_sensor {
	double frequency_hz;
	double resolution_deg;
	double start_deg, stop_deg;   /* telegram angles of the first and last beam */
	double sigma_r_m;             /* range noise, 1 σ */
	double dwell_s;               /* time the sphere stands in view */
	int    trim_end_beams;
	int    min_points;
	double min_range_m;           /* nearer centres are not candidates */
	/* The ground the beams past a sphere meet, when known (the site's):
	 * the plane ground_n_S · p = ground_d_m in the scanner frame, n a unit
	 * vector.  0: nothing near behind the spheres. */
	int    ground;
	double ground_n_S[3], ground_d_m;
};
/* Fills s with the LMS5xx's defaults (proto/lms5xx.h: its default mode,
 * field of view and range noise), the detector's trimming, FM_DWELL_S and
 * no ground: the scanner lmscald drives when its configuration sets none. */
void fm_sensor_default(struct fm_sensor *s);

/* How a planned sphere fares, in the order the checks run. */
enum fm_outcome {
	FM_NOT_CUT = 0,           /* |y| >= R */
	FM_TOO_NEAR,              /* inside the sphere or nearer than min_range_m */
	FM_OUTSIDE_FAN,           /* the arc is not inside the fan */
	FM_TOO_FEW_BEAMS,         /* too few beams on the trimmed arc for a fit */
	FM_NO_FIT,                /* the fitter refuses the beams (degenerate) */
	FM_NO_LOCK_SHORT_ARC,     /* S beyond s_max_lock_m */
	FM_NO_LOCK_DWELL,         /* no lock within the dwell */
	FM_LOCKED,
};

/* Most beams on one planned arc (a sphere at min_range 0.5 m spans 104 at
 * 0.1667°; finer grids or nearer spheres are clipped to this, which only
 * the fitter's cost would notice). */
#define FM_MAX_ARC_BEAMS 512

struct fm_prediction {
	enum fm_outcome outcome;
	enum fm_grade grade;          /* when locked */
	int    beams;                 /* beams of the fused profile (fm_profile_beams) */
	int    scans;                 /* scans over the dwell */
	int    lock_scans;            /* scans from appearance to lock, 0 when none */
	double range_m;               /* scanner -> centre, in the scan plane */
	double angle_deg;             /* telegram angle of the centre, in [start, start + 360) */
	double s_m;                   /* |y| */
	double r_cut_m;               /* r' */
	double cov1[3][3];            /* one scan's covariance of (x, z, r') */
	double sigma_stat_m[3];       /* the fused fix's statistical σ of x, y, z */
	double spot_m[3];             /* the footprint term of x, z, r' (0 without a spot) */
	double sigma_m[3];            /* the final fix's σ of x, y, z, as the daemon logs it */
};

/* The beams of the tracker's fused profile for a sphere centred at p_S
 * (scanner frame, m), as silhouette.c models the detector's segments at
 * the silhouettes: each one's point at its echo's range (the footprint's
 * mean, noiseless) and its telegram angle (rad), in beam order, at most
 * cap; *first_beam (when not NULL) the grid index of the first, −1 when
 * none.  Returns how many (0: no arc in the fan). */
int fm_profile_beams(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3], double *x,
                     double *z, double *th, int cap, int *first_beam);

/* The footprint term (x, z, r') lmscald is expected to log for a sphere
 * placed near p_S: fm_spot_spread on the profile's beams at its circle,
 * the RMS over placements a fraction of a beam apart (silhouette.c). */
void fm_spot_expected(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3], double dp[3]);

/* The daemon's fix for a sphere centred at p_S (scanner frame, m): the
 * beams of its fused profile (fm_profile_beams), fitted by the daemon's
 * fitter (cfit_hyper, then cfit_beam with σ_r) for the one-scan
 * covariance; the fused fix is that fit to per-beam mean ranges over the
 * dwell, so its covariance is the one-scan one over the scans.  The lock
 * comes on the first scan at which the tracker, evaluating on its cadence
 * (fm_eval_due), passes fm_lock_scatter (the per-line spread taken as the
 * one-scan σ) and fm_lock_fused.  The final σ adds the footprint term
 * (fm_spot_expected, spot_mrad) in quadrature, as make_fix does.  Returns
 * pr->outcome. */
enum fm_outcome fm_predict(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3],
                           struct fm_prediction *pr);

#ifdef __cplusplus
}
#endif

#endif
