/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * track_state.h — the definition of struct tracker (included by track.h;
 * callers embed the struct, only track.c touches its fields).
 *
 * Fixed capacity: TRACK_MAX_TRACKS tracks, each with a ring of at most
 * TRACK_MAX_SAMPLES per-scan fits; fits beyond that are folded into running
 * sums (track.c).  Samples are floats relative to the track's first fit,
 * which keeps them exact to ~1e-9 m while the whole tracker stays ~200 KiB
 * (the daemon embeds one per scanner; track_init clears only the used
 * flags, so a slot's pages are touched when a track first opens in it, and
 * the 5 KiB of change detection at its end when it first locks).
 */
#ifndef LMSCAL_TRACK_STATE_H
#define LMSCAL_TRACK_STATE_H

#ifndef LMSCAL_TRACK_H
#error "include track.h, not track_state.h"
#endif

/* 10 s at 25 Hz: more than the ~100 scans a lock needs; a sphere left
 * longer keeps improving through the running sums. */
#define TRACK_MAX_SAMPLES 256

/* Per-beam range profile window: the widest arc (DETECT_MAX_ARC_BEAMS)
 * plus room for the arc to drift by a few beams. */
#define TRACK_PROFILE_BEAMS (DETECT_MAX_ARC_BEAMS + 24)

/* Change detection (track.c, change_test): each scan of a locked track is
 * held back from its fix for TRACK_HOLD_SCANS scans (0.64 s at 25 Hz), so
 * that a move found within that delay leaves the fix as it was before the
 * move.  The window test sums the last TRACK_CHANGE_WINDOW tested scans;
 * it is no longer than the hold, so the scans it finds after a change are
 * all still held. */
#define TRACK_HOLD_SCANS 16
#define TRACK_CHANGE_WINDOW TRACK_HOLD_SCANS
/* Ranges of the held scans, over the profile beams each covers (the fitted
 * extent and TRACK_PROFILE_MARGIN each side): room for 16 scans of 48
 * beams, an arc at 1.3 m at 0.1667° (a nearer sphere holds fewer scans;
 * its test has more beams per scan and decides sooner). */
#define TRACK_HOLD_FLOATS (TRACK_HOLD_SCANS * 48)

/* One scan held back from a locked track's fix: what slot_add and
 * profile_add take from it, the ranges in the slot's hold_rng. */
struct track_held {
	uint64_t scan_no;
	uint64_t pos;           /* first range, counted over hold_rng's reuse */
	int16_t  k0, n;         /* profile beams k0 .. k0+n−1 */
	int16_t  arc_lo, arc_hi; /* profile beams on the fitted arc (with a fit) */
	int16_t  n_points;
	uint8_t  has_fit, occl_first, occl_last, fov_first, fov_last;
	double   rel[3];        /* fit − anchor (xc, zc, r'), m */
	float    rms_m, var[3], fg_frac;
};

/* One tested scan in the change window: the gradient and normal matrix of
 * its ranges' deviation from the profile (track.c, change_scan). */
struct track_tested {
	uint64_t scan_no;
	float    g[3];
	float    h[6];          /* upper triangle: 00 01 02 11 12 22 */
	float    inv_c;         /* mean 1/(scans in a profile mean) */
};

/* A robust estimate of one track (track.c: median-anchored trimmed mean). */
struct track_estimate {
	int    valid;
	uint32_t n_in;          /* samples inside the trimming window */
	double mean[3];         /* x, z, r' (m, absolute) */
	double std[3];          /* per-scan standard deviation of the inliers */
	double med[3];          /* median of the ring (absolute) */
	double scale[3];        /* MAD-based robust spread of the ring */
};

struct track_slot {
	int      locked;
	uint32_t id;
	double   x0_m, z0_m, r0_m;        /* anchor: the first fit */
	double   ref_x_m, ref_z_m, ref_r_m; /* association reference */
	uint64_t first_scan, last_scan;
	double   last_seen_s;
	double   last_check_s;            /* last update-interval check */
	uint32_t n_ring;
	float    dx[TRACK_MAX_SAMPLES];   /* fit − anchor, m */
	float    dz[TRACK_MAX_SAMPLES];
	float    dr[TRACK_MAX_SAMPLES];
	/* Fits beyond the ring that fell inside the trimming window. */
	uint32_t n_over;
	double   over_sum[3], over_sq[3]; /* relative to the anchor */
	/* Every associated fit. */
	uint32_t n_all;
	double   sum_points, sum_rms;
	double   sum_var_x, sum_var_z;    /* predicted per-scan variances (fit cov) */
	double   sum_var_r;
	/* Evidence that the arc is a sphere's (track.c, lock_evidence). */
	uint32_t n_fg;                    /* fits mostly in front of the background */
	int      standing_at_lock;        /* track_is_standing when it locked: kept, since a
	                                   * sphere left for long becomes background */
	uint32_t n_occl;                  /* fits with an end hidden by a nearer object */
	uint32_t n_occl_first, n_occl_last; /* fits whose first / last end is hidden */
	uint32_t n_fov_first, n_fov_last; /* fits whose first / last end is the field's edge */
	/* Ranges summed per beam over the track's scans (the scene is static,
	 * so beam k sees the same surface point every scan), for every beam in
	 * the fits' windows, on the arc or not. */
	int      prof_ok;                 /* 0 once the telegram geometry changed */
	int32_t  prof_start_1e4deg;
	uint16_t prof_step_1e4deg;
	int      prof_base;               /* beam index of prof_*[0] */
	int      prof_n_beams;            /* beams in the telegram */
	int      prof_lo, prof_hi;        /* extent of the fitted arcs, profile indices */
	double   prof_sum[TRACK_PROFILE_BEAMS];
	double   prof_sq[TRACK_PROFILE_BEAMS];
	uint32_t prof_cnt[TRACK_PROFILE_BEAMS];   /* valid ranges summed */
	uint32_t prof_in_arc[TRACK_PROFILE_BEAMS]; /* scans with the beam on the fitted arc */
	uint32_t since_eval;
	/* The footprint term of the sigmas (fixmodel/spot.c, fm_spot_spread) and the
	 * fused (xc, zc, r') it was computed at: it depends on the geometry
	 * only, so it is reused while the fix stays within a fraction of a
	 * millimetre. */
	int      spot_valid;
	double   spot_at[3];
	double   spot_dp[3];
	struct track_estimate est;
	struct track_fix last_fix;        /* as last emitted */
	/* Change detection (track.c, change_test). */
	uint64_t seen_scan;               /* last scan with a fit or present (last_scan: last fused) */
	int      born_moved;              /* opened where a track ended "moved": placed, not standing */
	int      chg_ref_ok;
	double   chg_ref[3];              /* (xc, zc, r') the range gradients are taken at: the last fix */
	uint32_t chg_run;                 /* consecutive tested scans out of consistency */
	uint64_t chg_run_scan;            /* the first of them */
	int      chg_alarm;               /* a move found, FINAL not yet emitted (no room) */
	uint64_t chg_from_scan;           /* its change point: the first scan after the move */
	int      chg_rot_ok, chg_k0;
	double   chg_u0[2];               /* unit direction of profile beam chg_k0 */
	double   chg_rot[2];              /* cos, sin of the beam step */
	uint32_t n_win, win_head;
	double   win_g[3], win_h[6], win_ic; /* the window's sums */
	uint32_t n_hold, hold_tail;
	uint64_t hold_wr;
	/* Last: slot_open clears the slot up to here.  The window, the held
	 * scans and their ranges are written before they are read (n_win,
	 * n_hold), and only a locked track writes them: the ~5 KiB stay
	 * untouched in the slots of tracks that never lock. */
	struct track_tested win[TRACK_CHANGE_WINDOW];
	struct track_held hold[TRACK_HOLD_SCANS];
	float    hold_rng[TRACK_HOLD_FLOATS];
};

struct tracker {
	struct track_params p;
	struct fm_params fm;              /* p's fields the fix model decides by (track_lock_model) */
	uint32_t next_id;
	/* Which slots hold a track: here, not in the slots, so that a scan
	 * looking for tracks reads nothing of an unused slot, whose ~12 KiB
	 * of pages then stay out of the resident set. */
	uint8_t  used[TRACK_MAX_TRACKS];
	struct track_slot slot[TRACK_MAX_TRACKS];
	double   scratch[TRACK_MAX_SAMPLES]; /* median selection */
	uint64_t n_fits_dropped;          /* no slot for a new track */
	double   sigma_r_m;               /* range noise of the last scan (detect_result) */
	uint64_t n_refused[TRACK_N_REFUSALS]; /* lock refusals by test */
	uint64_t n_events_deferred;       /* ev_cap too small: retried next scan */
	uint64_t n_merged;                /* tracks found to be an older one's (track.c, profiles_same) */
	uint64_t n_moved;                 /* fixes ended by a move (track.c, change_test) */
};

#endif
