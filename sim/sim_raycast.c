/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_raycast.c — ray/sphere, ray/plane, ray/vertical-cylinder (poles and
 * the legs of walkers) and ray/finite-wall intersections.  Only the entry
 * point of each surface counts: a beam that reaches a sphere's far side from
 * inside is not an echo the device sees.  In the footprint model light stops
 * at its first surface unless that is a transmitting plane (a glass pane).
 */
#include "sim_raycast.h"

#include <math.h>
#include <stdint.h>

/* Hits closer than this are the beam's own origin (a surface through the
 * scanner), not an echo. */
#define RAY_MIN_RANGE_M 1e-6

int sim_hit_transmits(const struct sim_scene *sc, const struct sim_hit *h)
{
	return h->kind == SIM_HIT_PLANE && sc->planes[h->index].transmit;
}

int sim_sphere_alive(const struct sim_sphere *sp, double t_s)
{
	return t_s >= sp->appear_s && t_s < sp->leave_s;
}

static int hit_sphere(const struct sim_sphere *sp, const double o[3], const double d[3],
                      double *s_out, double *cosi)
{
	double oc[3] = { o[0] - sp->centre_m[0], o[1] - sp->centre_m[1], o[2] - sp->centre_m[2] };
	double b = sim_dot3(oc, d);
	double c = sim_dot3(oc, oc) - sp->radius_m * sp->radius_m;
	double disc = b * b - c;
	if (disc < 0.0 || c <= 0.0)     /* miss, or origin inside the sphere */
		return 0;
	double s = -b - sqrt(disc);
	if (s <= RAY_MIN_RANGE_M)
		return 0;
	double p[3] = { oc[0] + s * d[0], oc[1] + s * d[1], oc[2] + s * d[2] };
	*s_out = s;
	*cosi = fabs(sim_dot3(p, d)) / sp->radius_m;
	return 1;
}

static int hit_plane(const struct sim_plane *pl, const double o[3], const double d[3],
                     double *s_out, double *cosi)
{
	double den = sim_dot3(pl->normal, d);
	if (fabs(den) < 1e-12)
		return 0;
	double w[3] = { pl->point_m[0] - o[0], pl->point_m[1] - o[1], pl->point_m[2] - o[2] };
	double s = sim_dot3(pl->normal, w) / den;
	if (s <= RAY_MIN_RANGE_M)
		return 0;
	*s_out = s;
	*cosi = fabs(den);
	return 1;
}

static int hit_pole(const struct sim_pole *po, const double o[3], const double d[3],
                    double *s_out, double *cosi)
{
	double best = INFINITY, best_cos = 0.0;
	double ox = o[0] - po->base_m[0], oy = o[1] - po->base_m[1];
	double z0 = po->base_m[2], z1 = po->base_m[2] + po->height_m;
	double a = d[0] * d[0] + d[1] * d[1];
	double r2 = po->radius_m * po->radius_m;
	if (a > 1e-15) {                 /* mantle */
		double b = ox * d[0] + oy * d[1];
		double c = ox * ox + oy * oy - r2;
		double disc = b * b - a * c;
		if (disc >= 0.0 && c > 0.0) {
			double s = (-b - sqrt(disc)) / a;
			double z = o[2] + s * d[2];
			if (s > RAY_MIN_RANGE_M && z >= z0 && z <= z1) {
				double nx = (ox + s * d[0]) / po->radius_m;
				double ny = (oy + s * d[1]) / po->radius_m;
				best = s;
				best_cos = fabs(nx * d[0] + ny * d[1]);
			}
		}
	}
	if (fabs(d[2]) > 1e-15) {        /* top and bottom discs */
		for (int k = 0; k < 2; k++) {
			double zc = k ? z1 : z0;
			double s = (zc - o[2]) / d[2];
			double x = ox + s * d[0], y = oy + s * d[1];
			if (s > RAY_MIN_RANGE_M && s < best && x * x + y * y <= r2) {
				best = s;
				best_cos = fabs(d[2]);
			}
		}
	}
	if (!isfinite(best))
		return 0;
	*s_out = best;
	*cosi = best_cos;
	return 1;
}

/* A finite vertical wall: the plane through its foot segment with a
 * horizontal normal, hit only inside the rectangle. */
static int hit_wall(const struct sim_wall *wa, const double o[3], const double d[3],
                    double *s_out, double *cosi)
{
	double ex = wa->to_m[0] - wa->from_m[0], ey = wa->to_m[1] - wa->from_m[1];
	double L = hypot(ex, ey);
	double n[3] = { -ey / L, ex / L, 0.0 };
	double den = sim_dot3(n, d);
	if (fabs(den) < 1e-12)
		return 0;
	double w[3] = { wa->from_m[0] - o[0], wa->from_m[1] - o[1], wa->from_m[2] - o[2] };
	double s = sim_dot3(n, w) / den;
	if (s <= RAY_MIN_RANGE_M)
		return 0;
	double px = o[0] + s * d[0] - wa->from_m[0], py = o[1] + s * d[1] - wa->from_m[1];
	double along = (px * ex + py * ey) / L, z = o[2] + s * d[2];
	if (along < 0.0 || along > L || z < wa->from_m[2] || z > wa->from_m[2] + wa->height_m)
		return 0;
	*s_out = s;
	*cosi = fabs(den);
	return 1;
}

/* Inserts h into the sorted list hits[0..*n), keeping at most max. */
static void insert_hit(struct sim_hit *hits, int *n, int max, struct sim_hit h)
{
	int i = *n;
	if (i == max) {
		if (h.range_m >= hits[max - 1].range_m)
			return;
		i = max - 1;
	} else {
		(*n)++;
	}
	while (i > 0 && hits[i - 1].range_m > h.range_m) {
		hits[i] = hits[i - 1];
		i--;
	}
	hits[i] = h;
}

int sim_ray_cast(const struct sim_scene *sc, double t_s, const double o[3], const double d[3],
                 double max_range_m, struct sim_hit *hits, int max)
{
	int n = 0;
	double s, ci;
	if (max <= 0)
		return 0;
	for (unsigned i = 0; i < sc->n_spheres; i++)
		if (sim_sphere_alive(&sc->spheres[i], t_s) && hit_sphere(&sc->spheres[i], o, d, &s, &ci) &&
		    s <= max_range_m)
			insert_hit(hits, &n, max, (struct sim_hit){ s, ci, SIM_HIT_SPHERE, (int)i, 1.0 });
	for (unsigned i = 0; i < sc->n_planes; i++)
		if (hit_plane(&sc->planes[i], o, d, &s, &ci) && s <= max_range_m)
			insert_hit(hits, &n, max, (struct sim_hit){ s, ci, SIM_HIT_PLANE, (int)i, 1.0 });
	for (unsigned i = 0; i < sc->n_poles; i++)
		if (hit_pole(&sc->poles[i], o, d, &s, &ci) && s <= max_range_m)
			insert_hit(hits, &n, max, (struct sim_hit){ s, ci, SIM_HIT_POLE, (int)i, 1.0 });
	for (unsigned i = 0; i < sc->n_walls; i++)
		if (hit_wall(&sc->walls[i], o, d, &s, &ci) && s <= max_range_m)
			insert_hit(hits, &n, max, (struct sim_hit){ s, ci, SIM_HIT_WALL, (int)i, 1.0 });
	for (unsigned i = 0; i < sc->n_walkers; i++) {
		struct sim_pole legs[2];
		sim_walker_legs(&sc->walkers[i], t_s, legs);
		for (int k = 0; k < 2; k++)
			if (hit_pole(&legs[k], o, d, &s, &ci) && s <= max_range_m)
				insert_hit(hits, &n, max, (struct sim_hit){ s, ci, SIM_HIT_WALKER, (int)i, 1.0 });
	}
	return n;
}

int sim_ray_cast_beam(const struct sim_scene *sc, double t_s, double theta_deg,
                      struct sim_hit *hits, int max)
{
	double d_s[3], d_v[3];
	const struct sim_pose *vTs = &sc->scanner.vehicle_T_scanner;
	sim_beam_dir_scanner(theta_deg, d_s);
	sim_pose_rotate(vTs, d_s, d_v);
	return sim_ray_cast(sc, t_s, vTs->t, d_v, sc->scanner.max_range_m, hits, max);
}

/* Footprint samples of a uniformly lit disc of radius a: the centre, a
 * ring of 6 and a ring of 12, each sample standing for 1/19 of the area;
 * a ring sits at the mean radius of the annulus it stands for (the annuli
 * end at a·sqrt(1/19), a·sqrt(7/19) and a). */
#define SPOT_RAYS 19
#define SPOT_RING1_RADIUS 0.4467
#define SPOT_RING2_RADIUS 0.8195

static int bits_set(uint32_t v)
{
	int n = 0;
	for (; v; v &= v - 1)
		n++;
	return n;
}

int sim_ray_cast_spot(const struct sim_scene *sc, double t_s, double theta_deg, double spot_rad,
                      struct sim_hit *hits, int max)
{
	if (spot_rad <= 0.0)
		return sim_ray_cast_beam(sc, t_s, theta_deg, hits, max);
	if (max <= 0)
		return 0;
	const struct sim_pose *vTs = &sc->scanner.vehicle_T_scanner;
	double th = theta_deg * M_PI / 180.0;
	/* beam d, its in-plane normal u (= dd/dθ) and the plane normal v */
	const double d[3] = { -cos(th), 0.0, -sin(th) };
	const double u[3] = { sin(th), 0.0, -cos(th) };
	const double v[3] = { 0.0, 1.0, 0.0 };
	/* each sample ray: its glass panes, then its first opaque surface;
	 * ray_of names the sample each return came from */
	struct sim_hit sub[SPOT_RAYS * SIM_MAX_ECHOES];
	int ray_of[SPOT_RAYS * SIM_MAX_ECHOES];
	int nsub = 0;
	for (int k = 0; k < SPOT_RAYS; k++) {
		double a = 0.0, b = 0.0, half = 0.5 * spot_rad;
		if (k >= 1 && k <= 6) {
			double phi = (k - 1) * M_PI / 3.0;
			a = SPOT_RING1_RADIUS * half * cos(phi);
			b = SPOT_RING1_RADIUS * half * sin(phi);
		} else if (k > 6) {
			double phi = (k - 7) * M_PI / 6.0;
			a = SPOT_RING2_RADIUS * half * cos(phi);
			b = SPOT_RING2_RADIUS * half * sin(phi);
		}
		double ds[3], dv[3];
		for (int j = 0; j < 3; j++)
			ds[j] = d[j] + a * u[j] + b * v[j];
		double len = sim_norm3(ds);
		for (int j = 0; j < 3; j++)
			ds[j] /= len;
		sim_pose_rotate(vTs, ds, dv);
		struct sim_hit along[SIM_MAX_ECHOES];
		int na = sim_ray_cast(sc, t_s, vTs->t, dv, sc->scanner.max_range_m, along, SIM_MAX_ECHOES);
		/* light stops at the first surface it meets, unless that is a pane
		 * that lets it through (the device cannot report more echoes than
		 * SIM_MAX_ECHOES, so neither does one sample) */
		for (int m = 0; m < na; m++) {
			struct sim_hit h = along[m];
			int i = nsub++;
			while (i > 0 && sub[i - 1].range_m > h.range_m) {
				sub[i] = sub[i - 1];
				ray_of[i] = ray_of[i - 1];
				i--;
			}
			sub[i] = h;
			ray_of[i] = k;
			if (!sim_hit_transmits(sc, &h))
				break;
		}
	}
	/* Merge returns along the beam into echoes; each sample carries 1/19
	 * of the pulse, weighted by its Lambertian brightness.  The echo's
	 * share of the footprint counts sample rays, not returns: a ray whose
	 * pane and the surface behind it fall into one echo lights one 1/19
	 * of the footprint, not two (counted twice, a pane half a metre in
	 * front of the road gave shares up to 2 and 8-bit RSSI values the
	 * telegram cannot carry). */
	int n = 0;
	for (int i = 0; i < nsub && n < max;) {
		double first = sub[i].range_m, w_sum = 0.0, wr = 0.0, wc = 0.0;
		uint32_t rays = 0;
		int j = i;
		for (; j < nsub && sub[j].range_m - first <= SIM_ECHO_MERGE_M; j++) {
			double w = 0.3 + 0.7 * sub[j].cos_incidence;
			w_sum += w;
			wr += w * sub[j].range_m;
			wc += w * sub[j].cos_incidence;
			rays |= 1u << ray_of[j];
		}
		struct sim_hit e = sub[i];   /* the echo is named after its nearest surface */
		e.range_m = wr / w_sum;
		e.cos_incidence = wc / w_sum;
		e.fraction = (double)bits_set(rays) / SPOT_RAYS;
		hits[n++] = e;
		i = j;
	}
	return n;
}
