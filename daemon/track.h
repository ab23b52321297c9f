/*
 * track.h — association of per-scan circle fits into sphere tracks and
 * their fusion into fixes (METHOD.md §4).  Pure: no I/O, fixed capacity.
 */
#ifndef LMSCAL_TRACK_H
#define LMSCAL_TRACK_H

#include <stdint.h>
#include "detect.h"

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
};
void track_params_default(struct track_params *p);

enum track_event_kind { TRACK_LOCKED, TRACK_UPDATE, TRACK_FINAL };

enum track_quality {
	TRACK_GOOD = 0,
	TRACK_POOR_NEAR_DIAMETER,  /* S too small: plane near the diameter */
	TRACK_POOR_SHORT_ARC,      /* S too near R: arc too short */
	TRACK_POOR_FEW_POINTS,
	TRACK_POOR_UNSTABLE,       /* per-scan centres scatter too much */
};

enum track_end { TRACK_END_NONE = 0, TRACK_END_ABSENT, TRACK_END_SHUTDOWN };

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
/* "good" or "poor". */
const char *track_quality_str(enum track_quality q);
/* Why a fix is poor, in words for the operator ("" when good). */
const char *track_quality_reason(enum track_quality q);

#endif
