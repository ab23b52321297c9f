/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_rooms.h — the detector and tracker run over real recordings with
 * simulated spheres put in (sim_inject.h), scored against the truth:
 * which locks belong to a placed sphere, which are false, and how far each
 * sphere's last fix is from its centre.  Shared by the unit test that
 * asserts the counts and the bench that prints them.
 *
 * A placement is given as the telegram angle of its centre, the centre's
 * range and S (the centre's distance from the scan plane, on the +y side),
 * so that it reads against the recording's range profile.  Not here:
 * choosing placements (the callers, from the recordings' profiles).
 */
#ifndef LMSCAL_SIM_ROOMS_H
#define LMSCAL_SIM_ROOMS_H

#include <stddef.h>
#include <stdint.h>
#include "lmd.h"
#include "sim_inject.h"
#include "track.h"

#define SIM_ROOMS_MAX_SCANS 256
#define SIM_ROOMS_MAX_OBJ SIM_INJECT_MAX_OBJECTS

struct sim_rooms_obj {
	enum sim_inject_kind kind;
	double theta_deg, range_m;   /* centre, telegram angle and range */
	double s_m;                  /* sphere: centre off the plane (+y); pole: unused */
	double radius_m;             /* sphere R or pole radius */
	double appear_s, leave_s;
	const char *what;            /* label for the bench */
};

struct sim_rooms_run {
	const struct lmd_scan *scans;  /* one pass of the recording */
	int n_scans;
	double period_s;               /* scan period of the recording */
	double duration_s;             /* looped to at least this long */
	double sigma_r_m, spot_mrad;   /* of the injected ranges */
	uint64_t seed;
	int n;
	struct sim_rooms_obj obj[SIM_ROOMS_MAX_OBJ];
};

struct sim_rooms_sphere_result {
	int locks;                 /* distinct ids locked on this sphere */
	double lock_t_s;           /* stream time of its first lock (0: none) */
	int standing_locks;        /* of those, locked as standing since the start */
	int occluded;              /* the last fix says it was partly hidden */
	int good;                  /* the last fix is graded good */
	double err_m[3];           /* last fix − truth, x y z */
	double sigma_m[3];         /* the last fix's sigmas */
	double points_mean;
	int visible_beams;         /* beams on the sphere in the first scan it is present */
};

struct sim_rooms_result {
	long scans;
	int locks, false_locks, false_standing;
	double false_x_m, false_z_m;   /* where the first false lock was */
	struct sim_rooms_sphere_result sph[SIM_ROOMS_MAX_OBJ];
	double seconds;                /* wall time of detect + track */
	uint64_t refused[TRACK_N_REFUSALS]; /* lock refusals by test */
	double sigma_r_m;              /* the detector's range noise at the end */
};

/* Truth centre of a placement in the scanner frame. */
void sim_rooms_centre(const struct sim_rooms_obj *o, double c[3]);

/* Runs the detector and tracker (defaults, radius 0.075 m) over the
 * looped recording with the objects injected.  Returns 0, or -1 when the
 * run is malformed. */
int sim_rooms_run(const struct sim_rooms_run *run, struct sim_rooms_result *res);

/* The nearest range the recording of run has within ±half_deg of
 * theta_deg over its scans (m; 1e9 when none): where a sphere can stand
 * free of the room. */
double sim_rooms_nearest_m(const struct sim_rooms_run *run, double theta_deg, double half_deg);

/* Reads a capture file's scans into scans[] (at most cap); period from the
 * scan frequency.  Returns the count or -1 with the reason in err. */
int sim_rooms_load(const char *path, struct lmd_scan *scans, int cap, double *period_s,
                   char *err, size_t err_cap);

/* A lms511-sim scene file run through its scan model (sim_scan.c) for
 * duration_s, the detector and tracker scored the same way: truth = the
 * scene's spheres in the scanner frame.  Returns 0, or -1 with the
 * scene's error in err. */
struct sim_rooms_scene_result {
	int locks, false_locks, false_standing;
	double false_x_m, false_z_m;
	int n_spheres;
	int sphere_locks[64];
	double err_m[64][3];       /* last fix − truth */
	double sigma_m[64][3];
	int standing[64];
	double seconds;            /* wall time of detect + track */
	long scans;
};
int sim_rooms_scene(const char *path, double duration_s, uint64_t seed,
                    struct sim_rooms_scene_result *res, char *err, size_t err_cap);

/* The benchmark's placements.  Recordings: 0 = the LMS511 room
 * (lms511-20210302-device.bin), 1 = the TiM7xx room (tim7xx-device.bin).
 * Sets: SIM_ROOMS_SET_*.  Fills run->obj and run->n from the recording's
 * scans already in run (a sphere "in front of a wall" is placed from the
 * nearest recorded range across its span).  Returns 0, or -1 for an
 * unknown recording or set. */
enum {
	SIM_ROOMS_SET_EMPTY = 0,   /* nothing injected: the room alone */
	SIM_ROOMS_SET_FREE,        /* free-standing, well in front of the room */
	SIM_ROOMS_SET_WALL,        /* about 5 cm in front of a wall */
	SIM_ROOMS_SET_CLUTTER,     /* beside the room's nearer objects */
	SIM_ROOMS_SET_OCCLUDED,    /* partly hidden by a nearer pole or object */
	SIM_ROOMS_SET_STANDING,    /* in place since the stream began */
	SIM_ROOMS_SET_POLES,       /* poles and legs of sphere-like radius, standing from the start */
	SIM_ROOMS_N_SETS
};
const char *sim_rooms_set_name(int set);
int sim_rooms_setup(int recording, int set, struct sim_rooms_run *run);

#endif
