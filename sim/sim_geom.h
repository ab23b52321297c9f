/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_geom.h — the simulator's small 3-D geometry: 6-parameter poses of
 * docs/method.md §3 (p_t = t + R3(γ)·R2(β)·R1(α)·p_s, angles in degrees), the
 * scanner-frame beam direction of docs/method.md §2, and angles back from R.
 * Plain doubles; the solver has its own Eigen implementation.
 */
#ifndef LMSCAL_SIM_GEOM_H
#define LMSCAL_SIM_GEOM_H

/* A rigid transform source -> target: p_target = t + R · p_source. */
struct sim_pose {
	double t[3];
	double R[3][3];
};

/* Builds the pose of [x, y, z, alpha_deg, beta_deg, gamma_deg]. */
void sim_pose_from6(struct sim_pose *p, const double six[6]);
/* out = t + R·in (out may alias in). */
void sim_pose_apply(const struct sim_pose *p, const double in[3], double out[3]);
/* out = R·in, direction only (out may alias in). */
void sim_pose_rotate(const struct sim_pose *p, const double in[3], double out[3]);
/* c = a ∘ b, i.e. c(p) = a(b(p)). */
void sim_pose_compose(const struct sim_pose *a, const struct sim_pose *b, struct sim_pose *c);
/* Angles of R per docs/method.md §3, degrees in [0, 360). */
void sim_pose_angles_deg(const struct sim_pose *p, double *alpha_deg, double *beta_deg,
                         double *gamma_deg);
/* Unit beam direction in the scanner frame for telegram angle theta:
 * (−cos θ, 0, −sin θ) (docs/method.md §2). */
void sim_beam_dir_scanner(double theta_deg, double d[3]);

double sim_dot3(const double a[3], const double b[3]);
double sim_norm3(const double a[3]);

#endif
