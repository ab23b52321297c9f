/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_rooms.c — detector and tracker scored on real recordings with
 * injected spheres (sim_rooms.h).
 *
 * A lock is a placed sphere's when the locked centre is within
 * SIM_ROOMS_MATCH_M of a sphere present at that time (in x and z: the
 * scan plane); anything else is a false lock.  The match radius is far
 * above a lock's error (millimetres) and below the spacing of placements.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "detect.h"
#include "sim_geom.h"
#include "sim_raycast.h"
#include "sim_rng.h"
#include "sim_scan.h"
#include "sim_scene.h"
#include "sim_rooms.h"
#include "track.h"

#define SIM_ROOMS_MATCH_M 0.03
#define SIM_ROOMS_MAX_IDS 256

void sim_rooms_centre(const struct sim_rooms_obj *o, double c[3])
{
	double th = o->theta_deg * (M_PI / 180.0);
	c[0] = -o->range_m * cos(th);
	c[1] = o->kind == SIM_INJECT_SPHERE ? o->s_m : 0.0;
	c[2] = -o->range_m * sin(th);
}

int sim_rooms_load(const char *path, struct lmd_scan *scans, int cap, double *period_s,
                   char *err, size_t err_cap)
{
	static uint8_t buf[1u << 22];
	FILE *fp = fopen(path, "rb");
	if (!fp) {
		snprintf(err, err_cap, "%s: cannot open", path);
		return -1;
	}
	size_t n = fread(buf, 1, sizeof buf, fp);
	fclose(fp);
	char why[200];
	int k = sim_inject_read_scans(buf, n, scans, cap, why, sizeof why);
	if (k < 0) {
		snprintf(err, err_cap, "%s: %s", path, why);
		return -1;
	}
	if (k == 0) {
		snprintf(err, err_cap, "%s: no scans", path);
		return -1;
	}
	*period_s = scans[0].scan_freq_hz100 ? 100.0 / scans[0].scan_freq_hz100 : 0.04;
	return k;
}

static double wall_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Index of the sphere present at t_s whose centre is within the match
 * radius of (x, z), or -1. */
static int match(const struct sim_rooms_run *run, double t_s, double x, double z)
{
	int best = -1;
	double bd = SIM_ROOMS_MATCH_M;
	for (int i = 0; i < run->n; i++) {
		const struct sim_rooms_obj *o = &run->obj[i];
		if (o->kind != SIM_INJECT_SPHERE || t_s < o->appear_s || t_s >= o->leave_s + 2.0)
			continue;
		double c[3];
		sim_rooms_centre(o, c);
		double d = hypot(x - c[0], z - c[2]);
		if (d <= bd) {
			bd = d;
			best = i;
		}
	}
	return best;
}

static void take_fix(const struct sim_rooms_run *run, struct sim_rooms_result *res, int i,
                     const struct track_fix *f)
{
	double c[3];
	sim_rooms_centre(&run->obj[i], c);
	struct sim_rooms_sphere_result *s = &res->sph[i];
	s->err_m[0] = f->x_m - c[0];
	s->err_m[1] = f->y_m - c[1];
	s->err_m[2] = f->z_m - c[2];
	s->sigma_m[0] = f->sigma_x_m;
	s->sigma_m[1] = f->sigma_y_m;
	s->sigma_m[2] = f->sigma_z_m;
	s->occluded = f->occluded;
	s->good = f->quality == TRACK_GOOD;
	s->points_mean = f->points_mean;
}

int sim_rooms_run(const struct sim_rooms_run *run, struct sim_rooms_result *res)
{
	static struct lmd_scan scan;
	static struct detect_work work;
	static struct detect_result det;
	static struct tracker trk;
	static struct sim_inject inj;
	memset(res, 0, sizeof *res);
	if (run->n_scans < 1 || run->n > SIM_ROOMS_MAX_OBJ || !(run->period_s > 0.0))
		return -1;
	sim_inject_init(&inj, run->seed);
	inj.sigma_r_m = run->sigma_r_m;
	inj.spot_mrad = run->spot_mrad;
	for (int i = 0; i < run->n; i++) {
		const struct sim_rooms_obj *o = &run->obj[i];
		double c[3];
		sim_rooms_centre(o, c);
		if (sim_inject_add(&inj, o->kind, c[0], c[1], c[2], o->radius_m, o->appear_s, o->leave_s) < 0)
			return -1;
		res->sph[i].visible_beams = -1;
	}
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	detect_work_init(&work);
	track_init(&trk, &tp, 1);
	/* id -> sphere index (−2: a false lock) */
	static int id_sphere[SIM_ROOMS_MAX_IDS];
	for (int i = 0; i < SIM_ROOMS_MAX_IDS; i++)
		id_sphere[i] = -3;
	long total = (long)ceil(run->duration_s / run->period_s);
	if (total < run->n_scans)
		total = run->n_scans;
	struct track_event ev[TRACK_MAX_EVENTS];
	double busy = 0.0;
	for (long k = 0; k <= total; k++) {
		int n_ev;
		double t_s = k * run->period_s;
		if (k < total) {
			scan = run->scans[k % run->n_scans];
			sim_inject_scan(&inj, t_s, &scan);
			for (int i = 0; i < run->n; i++) {
				const struct sim_rooms_obj *o = &run->obj[i];
				if (res->sph[i].visible_beams >= 0 || o->kind != SIM_INJECT_SPHERE ||
				    t_s < o->appear_s || t_s >= o->leave_s)
					continue;
				/* beams that end on this sphere (within 5σ of its surface) */
				double c[3];
				sim_rooms_centre(o, c);
				double rp = sqrt(o->radius_m * o->radius_m - c[1] * c[1]);
				const struct lmd_channel *ch = lmd_channel(&scan, "DIST1");
				int vis = 0;
				for (unsigned b = 0; ch && b < ch->count; b++) {
					double th = lmd_angle_deg(ch, b) * (M_PI / 180.0);
					double r = ch->data[b] * ch->scale * 1e-3 + ch->offset * 1e-3;
					double d = hypot(-r * cos(th) - c[0], -r * sin(th) - c[2]) - rp;
					vis += ch->data[b] >= 16 && fabs(d) <= 5.0 * run->sigma_r_m + 0.001;
				}
				res->sph[i].visible_beams = vis;
			}
			double t0 = wall_s();
			detect_scan(&dp, &scan, &work, &det);
			n_ev = track_scan(&trk, t_s, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
			busy += wall_s() - t0;
			res->scans++;
			if (getenv("SIM_ROOMS_DEBUG") && k % 50 == 49) {
				for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
					struct track_fix f;
					int lk;
					if (!track_peek(&trk, j, &f, &lk) || match(run, t_s, f.x_m, f.z_m) < 0)
						continue;
					const struct track_evidence *e = &f.evidence;
					fprintf(stderr, "t %.1f id %u lk %d sig %.2f %.2f x %.3f z %.3f r %.4f n %u pts %.1f occ %d st %d | duty %.2f edge %.2f %.2f pts %.2f chi2 %.2f sag %.2f rad %.2f fg %.2f -> %s\n",
					        t_s, f.id, lk, f.sigma_x_m * 1e3, f.sigma_z_m * 1e3, f.x_m, f.z_m, f.r_m, f.scans, f.points_mean, f.occluded, f.standing,
					        e->duty, e->edge_first_beams, e->edge_last_beams, e->points_ratio, e->chi2_dof,
					        e->sagitta_sigmas, e->radius_ratio, e->fg_share, track_refusal_str(e->refused_by));
				}
			}
		} else {
			n_ev = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		}
		for (int e = 0; e < n_ev; e++) {
			const struct track_fix *f = &ev[e].fix;
			int slot = (int)(f->id % SIM_ROOMS_MAX_IDS);
			if (ev[e].kind == TRACK_LOCKED) {
				res->locks++;
				int i = match(run, t_s, f->x_m, f->z_m);
				id_sphere[slot] = i >= 0 ? i : -2;
				if (i >= 0) {
					if (res->sph[i].locks++ == 0)
						res->sph[i].lock_t_s = t_s;
					res->sph[i].standing_locks += f->standing != 0;
				} else {
					if (res->false_locks == 0) {
						res->false_x_m = f->x_m;
						res->false_z_m = f->z_m;
					}
					res->false_locks++;
					res->false_standing += f->standing != 0;
				}
			}
			if (id_sphere[slot] >= 0)
				take_fix(run, res, id_sphere[slot], f);
		}
	}
	res->seconds = busy;
	res->sigma_r_m = det.sigma_r_m;
	for (int i = 0; i < TRACK_N_REFUSALS; i++)
		res->refused[i] = track_refusals(&trk, (enum track_refusal)i);
	return 0;
}

/* ---- placements --------------------------------------------------------- */

/* Reference sphere radius (docs/method.md §1). */
#define ROOM_R 0.075
/* Placed spheres appear after the room has been seen this long. */
#define ROOM_APPEAR_S 2.0
#define ROOM_FOREVER 1e9

const char *sim_rooms_set_name(int set)
{
	static const char *const names[SIM_ROOMS_N_SETS] = {
		"room only", "free-standing", "5 cm before a wall", "in clutter",
		"partly occluded", "standing from start", "poles and legs",
	};
	return set >= 0 && set < SIM_ROOMS_N_SETS ? names[set] : "?";
}

/* Nearest recorded range over all scans within ±half_deg of theta_deg. */
static double nearest_recorded(const struct sim_rooms_run *run, double theta_deg, double half_deg)
{
	double best = 1e9;
	for (int i = 0; i < run->n_scans; i++) {
		const struct lmd_channel *c = lmd_channel(&run->scans[i], "DIST1");
		for (unsigned b = 0; c && b < c->count; b++) {
			double th = lmd_angle_deg(c, b);
			if (fabs(th - theta_deg) > half_deg || c->data[b] < 16)
				continue;
			best = fmin(best, c->data[b] * c->scale * 1e-3 + c->offset * 1e-3);
		}
	}
	return best;
}

static void add(struct sim_rooms_run *run, enum sim_inject_kind kind, double theta_deg,
                double range_m, double s_m, double radius_m, double appear_s, const char *what)
{
	struct sim_rooms_obj *o = &run->obj[run->n++];
	o->kind = kind;
	o->theta_deg = theta_deg;
	o->range_m = range_m;
	o->s_m = s_m;
	o->radius_m = radius_m;
	o->appear_s = appear_s;
	o->leave_s = ROOM_FOREVER;
	o->what = what;
}

static void sphere(struct sim_rooms_run *run, double theta_deg, double range_m, double s_m,
                   double appear_s, const char *what)
{
	add(run, SIM_INJECT_SPHERE, theta_deg, range_m, s_m, ROOM_R, appear_s, what);
}

/* A sphere whose nearest point to the wall behind it is gap_m away. */
static void before_wall(struct sim_rooms_run *run, double theta_deg, double s_m, double gap_m)
{
	double rp = sqrt(ROOM_R * ROOM_R - s_m * s_m);
	double bg = nearest_recorded(run, theta_deg, 1.0);
	double D = bg - gap_m - rp;
	double half = asin(rp / D) * (180.0 / M_PI) + 0.5;
	D = nearest_recorded(run, theta_deg, half) - gap_m - rp;
	sphere(run, theta_deg, D, s_m, ROOM_APPEAR_S, "before wall");
}

int sim_rooms_setup(int recording, int set, struct sim_rooms_run *run)
{
	run->n = 0;
	if (set < 0 || set >= SIM_ROOMS_N_SETS || recording < 0 || recording > 1)
		return -1;
	const double A = ROOM_APPEAR_S;
	if (recording == 0) {
		/* LMS511 room: walls 0.9–2.8 m, objects at 0.43–0.48 m (72–88°) and
		 * 0.6–0.75 m (171–185°). */
		switch (set) {
		case SIM_ROOMS_SET_FREE:
			sphere(run, 150.0, 2.2, 0.030, A, "free 2.2 m");
			sphere(run, 40.0, 0.8, 0.020, A, "free 0.8 m");
			sphere(run, 120.0, 0.9, 0.045, A, "free 0.9 m");
			sphere(run, 160.0, 1.6, 0.010, A, "free 1.6 m, S 10 mm");
			sphere(run, 135.0, 1.3, 0.060, A, "free 1.3 m, S 60 mm");
			break;
		case SIM_ROOMS_SET_WALL:
			before_wall(run, 164.0, 0.020, 0.05);
			before_wall(run, 113.0, 0.035, 0.05);
			before_wall(run, 50.0, 0.055, 0.05);
			break;
		case SIM_ROOMS_SET_CLUTTER:
			sphere(run, 96.0, 0.75, 0.030, A, "beside object");
			sphere(run, 166.0, 1.1, 0.015, A, "behind object");
			break;
		case SIM_ROOMS_SET_OCCLUDED:
			sphere(run, 150.0, 2.0, 0.030, A, "pole in front");
			add(run, SIM_INJECT_POLE, 148.6, 1.4, 0.0, 0.025, 0.0, "occluding pole");
			sphere(run, 92.0, 0.7, 0.025, A, "room object in front");
			break;
		case SIM_ROOMS_SET_STANDING:
			sphere(run, 150.0, 2.0, 0.030, 0.0, "standing 2.0 m");
			sphere(run, 120.0, 0.9, 0.020, 0.0, "standing 0.9 m");
			break;
		case SIM_ROOMS_SET_POLES:
			/* standing since the start: at most a "standing" lock */
			add(run, SIM_INJECT_POLE, 150.0, 2.0, 0.0, 0.060, 0.0, "pole r 60 mm");
			add(run, SIM_INJECT_POLE, 120.0, 0.9, 0.0, 0.055, 0.0, "leg r 55 mm");
			add(run, SIM_INJECT_POLE, 40.0, 0.8, 0.0, 0.012, 0.0, "chair leg r 12 mm");
			break;
		}
	} else {
		/* TiM room: walls 0.9–2.7 m, objects at 0.25–0.27 m (75–82°),
		 * 0.69–0.94 m (115–122°) and 0.45–0.65 m (195–215°). */
		switch (set) {
		case SIM_ROOMS_SET_FREE:
			sphere(run, 145.0, 1.6, 0.030, A, "free 1.6 m");
			sphere(run, 40.0, 1.2, 0.020, A, "free 1.2 m");
			break;
		case SIM_ROOMS_SET_WALL:
			before_wall(run, 100.0, 0.025, 0.05);
			before_wall(run, 165.0, 0.045, 0.05);
			break;
		case SIM_ROOMS_SET_CLUTTER:
			sphere(run, 128.0, 1.2, 0.030, A, "beside object");
			sphere(run, 88.0, 1.0, 0.020, A, "beside object");
			break;
		case SIM_ROOMS_SET_OCCLUDED:
			sphere(run, 145.0, 1.5, 0.030, A, "pole in front");
			add(run, SIM_INJECT_POLE, 142.6, 1.0, 0.0, 0.020, 0.0, "occluding pole");
			break;
		case SIM_ROOMS_SET_STANDING:
			sphere(run, 145.0, 1.6, 0.030, 0.0, "standing 1.6 m");
			break;
		case SIM_ROOMS_SET_POLES:
			add(run, SIM_INJECT_POLE, 145.0, 1.6, 0.0, 0.060, 0.0, "pole r 60 mm");
			add(run, SIM_INJECT_POLE, 40.0, 1.2, 0.0, 0.050, 0.0, "leg r 50 mm");
			break;
		}
	}
	return 0;
}

/* ---- simulated scenes ------------------------------------------------------ */

/* Scanner-frame centre of sphere i: p_s = Rᵀ(p_v − t). */
static void scene_sphere(const struct sim_scene *sc, unsigned i, double c[3])
{
	const struct sim_pose *p = &sc->scanner.vehicle_T_scanner;
	double d[3];
	for (int k = 0; k < 3; k++)
		d[k] = sc->spheres[i].centre_m[k] - p->t[k];
	for (int k = 0; k < 3; k++)
		c[k] = p->R[0][k] * d[0] + p->R[1][k] * d[1] + p->R[2][k] * d[2];
}

int sim_rooms_scene(const char *path, double duration_s, uint64_t seed,
                    struct sim_rooms_scene_result *res, char *err, size_t err_cap)
{
	static struct sim_scene scene;
	static struct lmd_scan scan;
	static struct detect_work work;
	static struct detect_result det;
	static struct tracker trk;
	static int id_sphere[SIM_ROOMS_MAX_IDS];
	memset(res, 0, sizeof *res);
	if (sim_scene_load(path, &scene, err, err_cap) < 0)
		return -1;
	if (scene.n_spheres > 64) {
		snprintf(err, err_cap, "%s: more than 64 spheres", path);
		return -1;
	}
	res->n_spheres = (int)scene.n_spheres;
	struct sim_output out;
	sim_output_default(&scene, &out);
	double period = sim_output_period_us(&out) * 1e-6;
	struct sim_rng rng;
	sim_rng_seed(&rng, seed, 1);
	struct detect_params dp;
	struct track_params tp;
	detect_params_default(&dp);
	track_params_default(&tp);
	detect_work_init(&work);
	track_init(&trk, &tp, 1);
	for (int i = 0; i < SIM_ROOMS_MAX_IDS; i++)
		id_sphere[i] = -3;
	struct track_event ev[TRACK_MAX_EVENTS];
	long n = (long)(duration_s / period);
	double busy = 0.0;
	for (long k = 0; k <= n; k++) {
		int ne;
		double t = k * period;
		if (k < n) {
			struct sim_scan_meta meta = {(uint16_t)k, (uint16_t)k, (uint64_t)(t * 1e6), 40500};
			sim_scan_make(&scene, &out, t, &meta, &rng, &scan);
			double t0 = wall_s();
			detect_scan(&dp, &scan, &work, &det);
			ne = track_scan(&trk, t, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
			busy += wall_s() - t0;
			res->scans++;
		} else {
			ne = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		}
		for (int e = 0; e < ne; e++) {
			const struct track_fix *f = &ev[e].fix;
			int slot = (int)(f->id % SIM_ROOMS_MAX_IDS);
			if (ev[e].kind == TRACK_LOCKED) {
				res->locks++;
				int best = -1;
				for (unsigned i = 0; i < scene.n_spheres; i++) {
					double c[3];
					scene_sphere(&scene, i, c);
					if (sim_sphere_alive(&scene.spheres[i], t) &&
					    hypot(f->x_m - c[0], f->z_m - c[2]) <= SIM_ROOMS_MATCH_M)
						best = (int)i;
				}
				id_sphere[slot] = best >= 0 ? best : -2;
				if (best < 0) {
					if (res->false_locks == 0) {
						res->false_x_m = f->x_m;
						res->false_z_m = f->z_m;
					}
					res->false_locks++;
					res->false_standing += f->standing != 0;
				} else {
					res->sphere_locks[best]++;
				}
			}
			int i = id_sphere[slot];
			if (i >= 0) {
				double c[3];
				scene_sphere(&scene, (unsigned)i, c);
				res->err_m[i][0] = f->x_m - c[0];
				res->err_m[i][1] = f->y_m - c[1];
				res->err_m[i][2] = f->z_m - c[2];
				res->sigma_m[i][0] = f->sigma_x_m;
				res->sigma_m[i][1] = f->sigma_y_m;
				res->sigma_m[i][2] = f->sigma_z_m;
				res->standing[i] = f->standing;
			}
		}
	}
	res->seconds = busy;
	return 0;
}

double sim_rooms_nearest_m(const struct sim_rooms_run *run, double theta_deg, double half_deg)
{
	double best = 1e9;
	for (int i = 0; i < run->n_scans; i++) {
		const struct lmd_channel *c = lmd_channel(&run->scans[i], "DIST1");
		for (unsigned b = 0; c && b < c->count; b++)
			if (fabs(lmd_angle_deg(c, b) - theta_deg) <= half_deg && c->data[b] >= 16)
				best = fmin(best, c->data[b] * c->scale * 1e-3 + c->offset * 1e-3);
	}
	return best;
}
