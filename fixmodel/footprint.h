/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * footprint.h — the beam's footprint as a bundle of rays, inside the fix
 * model only (spot.c: the footprint term of the sigmas; silhouette.c: the
 * beams the tracker's profile keeps at the silhouettes).  Not part of the
 * model's interface (fixmodel.h).
 *
 * The footprint of a spot of full divergence w is a disc of angular
 * radius w/2 about the beam's axis, sampled by FM_SPOT_RAYS rays of equal
 * area: a centre ray and rings of 6, 12 and 18 at the radii that halve
 * their annuli.  Each ray's return is weighted by its brightness,
 * FM_SPOT_W_FLOOR plus the rest times the cosine of the incidence (a
 * matte target; the law lms511-sim gives its surfaces).
 */
#ifndef LMSCAL_FIXMODEL_FOOTPRINT_H
#define LMSCAL_FIXMODEL_FOOTPRINT_H

#define FM_SPOT_RAYS 37
#define FM_SPOT_W_FLOOR 0.3

/* The rays' offsets from the axis (rad): a in the scan plane, along the
 * beam's in-plane normal u = (sin θ, 0, −cos θ), b out of it (along y);
 * inv_len normalises d0 + a·u + b·ŷ.  n is FM_SPOT_RAYS, or 1 (the axis
 * alone) for a thin beam. */
struct fm_footprint {
	int    n;
	double a[FM_SPOT_RAYS], b[FM_SPOT_RAYS], inv_len[FM_SPOT_RAYS];
};

/* The bundle of a spot of half-width half_rad (<= 0: a thin beam). */
void fm_footprint_init(struct fm_footprint *f, double half_rad);

/* Unit direction of ray k of the beam at telegram angle θ, given cos θ
 * and sin θ (docs/method.md §2: the axis is (−cos θ, 0, −sin θ)). */
static inline void fm_footprint_ray(const struct fm_footprint *f, int k, double cth, double sth, double d[3])
{
	double a = f->a[k], l = f->inv_len[k];
	d[0] = (-cth + a * sth) * l;
	d[1] = f->b[k] * l;
	d[2] = (-sth - a * cth) * l;
}

/* Range along unit d from the scanner to the ball (c, R), 0 for a miss;
 * *cos_inc the cosine of the incidence there. */
double fm_ray_ball(const double d[3], const double c[3], double R, double *cos_inc);

/* The fused fit's shift (x, z, r') from the footprints of the beams x, z,
 * th (telegram angles) on the sphere of the circle q (spot.c). */
void fm_spot_shift(const double *x, const double *z, const double *th, int n, const double q[3], double R,
                   const struct fm_footprint *fp, double dp[3]);

#endif
