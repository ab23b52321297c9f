/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_geom.c — rotation matrices R1, R2, R3 exactly as docs/method.md §3 writes
 * them (note the sign placement: R1(α) has +sin in row 1), composition and
 * the angle extraction the solver uses, so that a pose written in a scene
 * and one printed by --truth round-trip.
 */
#include "sim_geom.h"

#include <math.h>

static const double DEG = M_PI / 180.0;

static void mat_mul(const double a[3][3], const double b[3][3], double c[3][3])
{
	double r[3][3];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			c[i][j] = r[i][j];
}

void sim_pose_from6(struct sim_pose *p, const double six[6])
{
	double ca = cos(six[3] * DEG), sa = sin(six[3] * DEG);
	double cb = cos(six[4] * DEG), sb = sin(six[4] * DEG);
	double cg = cos(six[5] * DEG), sg = sin(six[5] * DEG);
	const double r1[3][3] = { { 1, 0, 0 }, { 0, ca, sa }, { 0, -sa, ca } };
	const double r2[3][3] = { { cb, 0, -sb }, { 0, 1, 0 }, { sb, 0, cb } };
	const double r3[3][3] = { { cg, sg, 0 }, { -sg, cg, 0 }, { 0, 0, 1 } };
	double r21[3][3];
	mat_mul(r2, r1, r21);
	mat_mul(r3, r21, p->R);
	for (int i = 0; i < 3; i++)
		p->t[i] = six[i];
}

void sim_pose_rotate(const struct sim_pose *p, const double in[3], double out[3])
{
	double r[3];
	for (int i = 0; i < 3; i++)
		r[i] = p->R[i][0] * in[0] + p->R[i][1] * in[1] + p->R[i][2] * in[2];
	for (int i = 0; i < 3; i++)
		out[i] = r[i];
}

void sim_pose_apply(const struct sim_pose *p, const double in[3], double out[3])
{
	sim_pose_rotate(p, in, out);
	for (int i = 0; i < 3; i++)
		out[i] += p->t[i];
}

void sim_pose_compose(const struct sim_pose *a, const struct sim_pose *b, struct sim_pose *c)
{
	double t[3];
	sim_pose_apply(a, b->t, t);
	mat_mul(a->R, b->R, c->R);
	for (int i = 0; i < 3; i++)
		c->t[i] = t[i];
}

static double wrap360(double deg)
{
	double w = fmod(deg, 360.0);
	if (w < 0.0)
		w += 360.0;
	/* fmod of a tiny negative number can round up to exactly 360 */
	if (w >= 360.0)
		w -= 360.0;
	return w + 0.0;   /* -0.0 + 0.0 is +0.0: never print "-0" */
}

void sim_pose_angles_deg(const struct sim_pose *p, double *alpha_deg, double *beta_deg,
                         double *gamma_deg)
{
	/* β by atan2 against cos β, as docs/method.md §3 takes it back: asin
	 * of R(2,0) loses half its digits near ±90°.  There only α ± γ is
	 * defined: γ = 0 and R(1,1) = cos α, R(1,2) = sin α. */
	double cb = hypot(p->R[2][1], p->R[2][2]);
	*beta_deg = wrap360(atan2(p->R[2][0], cb) / DEG);
	if (cb < 1e-12 || hypot(p->R[0][0], p->R[1][0]) < 1e-12) {
		*alpha_deg = wrap360(atan2(p->R[1][2], p->R[1][1]) / DEG);
		*gamma_deg = 0.0;
		return;
	}
	*alpha_deg = wrap360(atan2(-p->R[2][1], p->R[2][2]) / DEG);
	*gamma_deg = wrap360(atan2(-p->R[1][0], p->R[0][0]) / DEG);
}

void sim_beam_dir_scanner(double theta_deg, double d[3])
{
	d[0] = -cos(theta_deg * DEG);
	d[1] = 0.0;
	d[2] = -sin(theta_deg * DEG);
}

double sim_dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double sim_norm3(const double a[3])
{
	return sqrt(sim_dot3(a, a));
}
