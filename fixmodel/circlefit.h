/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * circlefit.h — circle fits to planar points (docs/method.md §4).
 *
 * Algebraic fits (Taubin, Hyper) as closed-form starting values and a
 * geometric Levenberg–Marquardt refinement, plain or weighted for range
 * noise along the beams of a scanner at the origin.  Pure functions: no
 * I/O, no allocation.  Every fit returns 0, or -1 with a static reason in
 * *why (may be NULL) for degenerate input (too few points, collinear,
 * non-finite, divergent).  Part of the fix model's layer (fixmodel.h):
 * the daemon fits its arcs with it, lmscal plan its planned beams.
 */
#ifndef LMSCAL_CIRCLEFIT_H
#define LMSCAL_CIRCLEFIT_H

#ifdef __cplusplus
extern "C" {
#endif

/* Three parameters plus one redundant point: with fewer there is no
 * residual to judge a fit by. */
#define CFIT_MIN_POINTS 4

struct cfit_circle {
	double xc, yc;   /* centre (the detector's x, z) */
	double r;        /* radius */
};

/* Taubin's algebraic fit (radius bias σ²/R, no Kåsa short-arc bias). */
int cfit_taubin(const double *x, const double *y, int n, struct cfit_circle *c,
                const char **why);

/* Al-Sharadqah & Chernov's Hyper fit (zero leading-order radius bias). */
int cfit_hyper(const double *x, const double *y, int n, struct cfit_circle *c,
               const char **why);

/* Unweighted geometric fit: minimises Σ (|p_i − c| − r)², starting from
 * init (e.g. a Taubin or Hyper fit). */
int cfit_geometric(const double *x, const double *y, int n,
                   const struct cfit_circle *init, struct cfit_circle *c,
                   const char **why);

/* Bias correction of cfit_beam (see circlefit.c). */
#define CFIT_BEAM_CORRECT_BIAS 1u

struct cfit_beam_fit {
	struct cfit_circle c;
	double cov[3][3];      /* covariance of (xc, yc, r) from the noise model */
	double rms;            /* sqrt(Σ d_i² / n), d_i the radial residual */
	double chi2;           /* Σ d_i² / var_i at the solution */
	double bias[3];        /* estimated leading-order bias (subtracted when corrected) */
	int    iterations;
};

/* Geometric fit weighted for range noise σ_r along the beam from the
 * origin (the scanner): var_i = σ_r²·cos²ψ_i + (CFIT_FLOOR_FRAC·σ_r)²,
 * ψ_i the angle between beam i and the circle normal at point i.
 * flags: CFIT_BEAM_CORRECT_BIAS subtracts the estimated bias. */
int cfit_beam(const double *x, const double *y, int n, double sigma_r,
              const struct cfit_circle *init, unsigned flags,
              struct cfit_beam_fit *out, const char **why);

/* The variance floor of cfit_beam as a fraction of σ_r (see circlefit.c). */
#define CFIT_FLOOR_FRAC 0.2

/* Solves A·s = b and inverts A for a symmetric positive definite 3×3 A
 * (Cholesky); -1 when A is not positive definite. */
int cfit_solve3(const double A[3][3], const double b[3], double s[3]);
int cfit_inv3(const double A[3][3], double inv[3][3]);

#ifdef __cplusplus
}
#endif

#endif
