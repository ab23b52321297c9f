/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_scene.h — what lms511-sim simulates: one scanner with its pose in the
 * vehicle frame, spheres that come and go, planes, poles, the van's roof
 * points and the total station.  Loaded from a strict YAML file (schema at
 * the top of sim_scene.c); every error carries FILE:LINE:COL.
 * Fixed capacities, no allocation after loading.
 */
#ifndef LMSCAL_SIM_SCENE_H
#define LMSCAL_SIM_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "sim_geom.h"

#define SIM_SCENE_MAX_SPHERES 64
#define SIM_SCENE_MAX_PLANES  16
#define SIM_SCENE_MAX_POLES   32
#define SIM_SCENE_MAX_WALLS   16
#define SIM_SCENE_MAX_WALKERS 8
#define SIM_SCENE_NAME_MAX    31   /* names and point ids, without NUL */
#define SIM_ROOF_POINTS       6    /* C1..C6 (docs/method.md §6) */
#define SIM_TS_MAX_SETUPS     8    /* set-ups of a raw survey */

enum sim_rssi { SIM_RSSI_NONE = 0, SIM_RSSI_8 = 8, SIM_RSSI_16 = 16 };

struct sim_scanner {
	char     name[SIM_SCENE_NAME_MAX + 1];
	double   pose[6];               /* scanner -> vehicle: x, y, z m, α, β, γ deg */
	struct sim_pose vehicle_T_scanner;
	double   frequency_hz;
	double   resolution_deg;
	double   start_deg, stop_deg;   /* telegram angles of the first/last beam */
	int      echoes;                /* 1..5 */
	enum sim_rssi rssi;
	double   sigma_r_m;             /* Gaussian range noise, 1σ */
	double   range_scale;           /* systematic error: r = scale·r_true + bias */
	double   range_bias_m;
	double   dropout_p;             /* probability that a beam returns no echo */
	double   spot_mrad;             /* beam divergence; 0: an ideal thin beam */
	double   max_range_m;           /* beyond: DIST 0 */
	uint32_t serial_number;
	uint16_t device_number;
	uint16_t first_telegram_counter;
	uint16_t first_scan_counter;
	uint32_t first_tick_us;         /* device tick of the first scan */
	uint32_t tx_delay_us;           /* transmission - generation tick */
	uint32_t tx_jitter_us;          /* ± uniform jitter on that delay */
};

struct sim_sphere {
	char   id[SIM_SCENE_NAME_MAX + 1];
	double centre_m[3];             /* vehicle frame */
	double radius_m;
	double appear_s, leave_s;       /* alive for appear_s <= t < leave_s */
};

struct sim_plane {
	char   name[SIM_SCENE_NAME_MAX + 1];
	double point_m[3];              /* vehicle frame */
	double normal[3];               /* unit */
	int    transmit;                /* 1: a glass pane, echoes and lets the beam go on */
};

struct sim_pole {                       /* vertical (vehicle Z) cylinder */
	char   name[SIM_SCENE_NAME_MAX + 1];
	double base_m[3];
	double radius_m, height_m;
};

/* A finite vertical wall: the rectangle standing on the segment from_m ->
 * to_m (its z is the foot), height_m tall.  Its ends are the wall ends and
 * door frames of a room. */
struct sim_wall {
	char   name[SIM_SCENE_NAME_MAX + 1];
	double from_m[3], to_m[3];
	double height_m;
};

/* A person walking to and fro between from_m and to_m (feet on their z),
 * seen as two vertical legs that swing in a gait; pause_s at each end
 * standing still. */
struct sim_walker {
	char   name[SIM_SCENE_NAME_MAX + 1];
	double from_m[3], to_m[3];
	double speed_mps;
	double pause_s;
	double leg_radius_m, leg_height_m;
};

/* The two legs of walker w at scene time t_s, as (unnamed) poles. */
void sim_walker_legs(const struct sim_walker *w, double t_s, struct sim_pole legs[2]);

struct sim_scene {
	char   path[256];
	struct sim_scanner scanner;
	unsigned n_spheres, n_planes, n_poles, n_walls, n_walkers;
	struct sim_sphere spheres[SIM_SCENE_MAX_SPHERES];
	struct sim_plane  planes[SIM_SCENE_MAX_PLANES];
	struct sim_pole   poles[SIM_SCENE_MAX_POLES];
	struct sim_wall   walls[SIM_SCENE_MAX_WALLS];
	struct sim_walker walkers[SIM_SCENE_MAX_WALKERS];

	int    has_roof;
	double roof_m[SIM_ROOF_POINTS][3];  /* C1..C6, vehicle frame */
	double antenna_height_m;

	int    has_total_station;
	double vehicle_to_ts[6];            /* p_ts = t + R p_vehicle */
	struct sim_pose ts_T_vehicle;
	double ts_sigma_m;
	/* The raw survey (--survey-raw, sim_survey_raw.h): set-up marks in
	 * the TS frame (none given: the default two), the instrument model. */
	unsigned n_setups;
	double setup_mark_ts_m[SIM_TS_MAX_SETUPS][3];
	double instrument_height_m;         /* instrument centre above each mark */
	int    faces;                       /* 1: face I; 2: face I and face II */
	int    rounds;                      /* readings per face, set-up and target */
	double sigma_hz_arcsec, sigma_v_arcsec;
	double sigma_d_mm, sigma_d_ppm;     /* distance: a mm + b ppm */
	double centring_mm;                 /* a target's offset, per set-up, per axis */
	/* The instrument's own errors (docs/method.md §5.1): Hz of face I reads
	 * c/sin z + i·cot z too much, face II as much too little; both faces'
	 * V read k too much. */
	double collimation_arcsec, tilting_axis_arcsec, vertical_index_arcsec;

	char   feature_id[SIM_SCENE_NAME_MAX + 1];
	double feature_scanner_m[3];
};

/* Fills s with the defaults, then reads the YAML text.  name is used in
 * messages.  Returns 0, or -1 with "name:LINE:COL: message" in err. */
int sim_scene_parse(const char *name, const char *text, size_t len, struct sim_scene *s,
                    char *err, size_t err_cap);
/* Reads and parses a file; same contract (missing file: "path: reason"). */
int sim_scene_load(const char *path, struct sim_scene *s, char *err, size_t err_cap);

/* Number of beams for a resolution and sector, as an LMS511 sends them
 * (docs/cola-b.md §4 item 3; the step on the wire is lms5xx_step_of_deg). */
unsigned sim_beam_count(double start_deg, double stop_deg, double resolution_deg);

#endif
