/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cfit_range.c — the range-space maximum-likelihood circle fit
 * (cfit_range.h): research, measured against the detector's fit in
 * bench_detect and tested in test_circlefit, not used by the daemon.
 */
#include <math.h>
#include <string.h>

#include "cfit_range.h"
#include "lmd.h"

/* Most points one fit takes: a whole scan line of the longest telegram. */
#define CFIT_MAX_POINTS LMD_MAX_POINTS
/* As in circlefit.c's geometric fit: a close start, so nearly Gauss–Newton;
 * a radius beyond this many point spans is a line, not a circle. */
#define GEO_LAMBDA0 1e-6
#define GEO_MAX_RADIUS_SPAN 500.0

static void set_why(const char **why, const char *reason)
{
	if (why)
		*why = reason;
}

/*
 * Range-space maximum likelihood.  Beam i has the unit direction b_i and
 * the measured range t_i; it meets the circle (c, r) on the near side at
 *   ρ_i = D − s,   D = b·c,   s = sqrt(q),   q = r² − |c|² + D²
 * (s = r·|cos ψ|).  With J_i = ∂ρ_i/∂(c, r) = (b + (c − D·b)/s, −r/s) the
 * fit is Gauss–Newton/LM on Σ (t_i − ρ_i)².  The beam angles are exact, so
 * this is ordinary nonlinear regression (no errors in the variables), and
 * its O(σ²) bias is Box's (1971)
 *   E[β̂ − β] = −(σ²/2)·(JᵀJ)⁻¹·Σ_i J_iᵀ·tr((JᵀJ)⁻¹·∇²ρ_i),
 *   ∇²ρ_i = −∇²q/(2s) + ∇q·∇qᵀ/(4s³),
 *   ∇q = (2(D·b − c), 2r),  ∇²q = [[2(b·bᵀ − I), 0], [0, 2]].
 * That is the bias of the mean.  Most of it lies along the estimator's own
 * linear direction (the radius error is a skewed function of one Gaussian
 * combination of the ranges), which moves the mean but not the median: to
 * O(σ²), with β̂_k − β_k ≈ Lε + ½εᵀQε, the median is shifted by
 * ½σ²·(tr Q − lᵀQl), l = L/|L| (Cornish–Fisher: mean − κ₃/(6·var)).
 * Along l = row k of (JᵀJ)⁻¹Jᵀ, normalised, the first-order residual is 0,
 * so ½σ²·lᵀQl = −½σ²·[(JᵀJ)⁻¹ Σ_i J_iᵀ vᵀ∇²ρ_i v]_k with v the column k of
 * (JᵀJ)⁻¹ over sqrt((JᵀJ)⁻¹_kk); CFIT_RANGE_MEDIAN subtracts that
 * median shift instead of the mean's.  Measured (bench_detect): at
 * σ_r = 1 mm the Box-corrected mean and the ML median are both within
 * their standard errors of 0, while the ML mean is +0.09 mm (6.5 σ²/R);
 * at 7 mm the series no longer holds (the Box correction overshoots to
 * −5…−23 σ²/R, the median correction to −0.1…−1.1 σ²/R).
 * Near a tangent (s → 0) ρ_i is not differentiable and a trial circle may
 * miss the beam (q < 0); there s is held at CFIT_RANGE_COS_MIN·r, a
 * continuation that is linear in (c, r), continuous in q and only matters
 * for beams within ~3° of grazing, which the detector trims anyway.
 */
#define RANGE_MAX_ITER 50
/* With millimetre residuals Gauss–Newton converges only linearly (×0.07
 * a step on a 10-beam arc); 1e-8 of a 0.1 m arc is 1 nm.  Exact data
 * converge quadratically and end at rounding anyway.  A rejected step
 * below RANGE_STALL_TOL means the objective no longer resolves it. */
#define RANGE_STEP_TOL 1e-8
#define RANGE_STALL_TOL 1e-6

struct range_pts {
	double bx[CFIT_MAX_POINTS], by[CFIT_MAX_POINTS], t[CFIT_MAX_POINTS];
	int n;
};

/* ρ_i and J_i at q; returns 1 when the beam is on its clamped branch. */
static int range_model(const struct range_pts *rp, int i, const double q[3], double *rho,
                       double J[3], double *s_out)
{
	double bx = rp->bx[i], by = rp->by[i];
	double D = bx * q[0] + by * q[1];
	double qq = q[2] * q[2] - (q[0] * q[0] + q[1] * q[1]) + D * D;
	double smin = CFIT_RANGE_COS_MIN * q[2];
	if (qq > smin * smin) {
		double s = sqrt(qq);
		*rho = D - s;
		J[0] = bx + (q[0] - D * bx) / s;
		J[1] = by + (q[1] - D * by) / s;
		J[2] = -q[2] / s;
		*s_out = s;
		return 0;
	}
	*rho = D - smin;
	J[0] = bx;
	J[1] = by;
	J[2] = -CFIT_RANGE_COS_MIN;
	*s_out = smin;
	return 1;
}

/* JᵀJ, Jᵀe and Σ e² at q. */
static void range_sums(const struct range_pts *rp, const double q[3], double H[3][3],
                       double g[3], double *F)
{
	memset(H, 0, 9 * sizeof(double));
	g[0] = g[1] = g[2] = 0.0;
	double f = 0.0;
	for (int i = 0; i < rp->n; i++) {
		double rho, J[3], s;
		range_model(rp, i, q, &rho, J, &s);
		double e = rp->t[i] - rho;
		for (int a = 0; a < 3; a++) {
			g[a] += J[a] * e;
			for (int b = 0; b <= a; b++)
				H[a][b] += J[a] * J[b];
		}
		f += e * e;
	}
	for (int a = 0; a < 3; a++)
		for (int b = a + 1; b < 3; b++)
			H[a][b] = H[b][a];
	*F = f;
}

int cfit_range(const double *x, const double *y, int n, double sigma_r,
               const struct cfit_circle *init, unsigned flags,
               struct cfit_beam_fit *out, const char **why)
{
	if (!(sigma_r > 0.0) || !isfinite(sigma_r)) {
		set_why(why, "sigma_r must be positive");
		return -1;
	}
	if (n < CFIT_MIN_POINTS) {
		set_why(why, "too few points");
		return -1;
	}
	if (n > CFIT_MAX_POINTS) {
		set_why(why, "too many points");
		return -1;
	}
	if (!init || !isfinite(init->xc) || !isfinite(init->yc) || !(init->r > 0.0) ||
	    !isfinite(init->r)) {
		set_why(why, "bad starting circle");
		return -1;
	}
	static _Thread_local struct range_pts rp;
	rp.n = n;
	double span = 0.0;
	for (int i = 0; i < n; i++) {
		if (!isfinite(x[i]) || !isfinite(y[i])) {
			set_why(why, "non-finite point");
			return -1;
		}
		double t = sqrt(x[i] * x[i] + y[i] * y[i]);
		if (!(t > 0.0)) {
			set_why(why, "point at the scanner");
			return -1;
		}
		rp.t[i] = t;
		rp.bx[i] = x[i] / t;
		rp.by[i] = y[i] / t;
		double dx = x[i] - x[0], dy = y[i] - y[0];
		span = fmax(span, sqrt(dx * dx + dy * dy));
	}
	if (!(span > 0.0)) {
		set_why(why, "points coincide");
		return -1;
	}
	double p[3] = {init->xc, init->yc, init->r};
	double H[3][3], g[3], F;
	range_sums(&rp, p, H, g, &F);
	double lambda = GEO_LAMBDA0;
	int it;
	for (it = 0; it < RANGE_MAX_ITER; it++) {
		double A[3][3], step[3];
		for (int a = 0; a < 3; a++) {
			for (int b = 0; b < 3; b++)
				A[a][b] = H[a][b];
			A[a][a] += lambda * H[a][a];
		}
		if (cfit_solve3(A, g, step) < 0) {
			set_why(why, "singular normal matrix (collinear points)");
			return -1;
		}
		double q[3] = {p[0] + step[0], p[1] + step[1], p[2] + step[2]};
		double step_n = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
		double Hq[3][3], gq[3], Fq;
		if (q[2] > 0.0 && (range_sums(&rp, q, Hq, gq, &Fq), isfinite(Fq)) && Fq <= F) {
			memcpy(p, q, sizeof p);
			memcpy(H, Hq, sizeof H);
			memcpy(g, gq, sizeof g);
			F = Fq;
			lambda = fmax(lambda * 0.1, 1e-12);
			if (step_n <= RANGE_STEP_TOL * (span + p[2]))
				break;
		} else {
			lambda *= 10.0;
			if (lambda > 1e12 || step_n <= RANGE_STALL_TOL * (span + p[2]))
				break;
		}
		if (p[2] > GEO_MAX_RADIUS_SPAN * span) {
			set_why(why, "diverged (collinear points)");
			return -1;
		}
	}
	if (!isfinite(p[0]) || !isfinite(p[1]) || !(p[2] > 0.0) || !isfinite(p[2])) {
		set_why(why, "diverged");
		return -1;
	}
	double Hi[3][3];
	if (cfit_inv3(H, Hi) < 0) {
		set_why(why, "singular normal matrix (collinear points)");
		return -1;
	}

	/* Box's bias at the solution. */
	double s2 = sigma_r * sigma_r, jh[3] = {0, 0, 0}, jv[3][3] = {{0}};
	for (int i = 0; i < n; i++) {
		double rho, J[3], s;
		if (range_model(&rp, i, p, &rho, J, &s))
			continue; /* clamped branch: linear, no curvature */
		double bx = rp.bx[i], by = rp.by[i];
		double D = bx * p[0] + by * p[1];
		double gq[3] = {2.0 * (D * bx - p[0]), 2.0 * (D * by - p[1]), 2.0 * p[2]};
		double hq[3][3] = {{2.0 * (bx * bx - 1.0), 2.0 * bx * by, 0.0},
		                   {2.0 * bx * by, 2.0 * (by * by - 1.0), 0.0},
		                   {0.0, 0.0, 2.0}};
		double k1 = -1.0 / (2.0 * s), k2 = 1.0 / (4.0 * s * s * s), tr = 0.0;
		double Hr[3][3];
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++) {
				Hr[a][b] = k1 * hq[a][b] + k2 * gq[a] * gq[b];
				tr += Hi[a][b] * Hr[a][b];
			}
		for (int a = 0; a < 3; a++)
			jh[a] += J[a] * tr;
		/* vₖᵀ·∇²ρ_i·vₖ, vₖ = column k of (JᵀJ)⁻¹ (normalised below). */
		for (int k = 0; k < 3; k++) {
			double q2 = 0.0;
			for (int a = 0; a < 3; a++)
				for (int b = 0; b < 3; b++)
					q2 += Hi[a][k] * Hr[a][b] * Hi[b][k];
			jv[k][0] += J[0] * q2;
			jv[k][1] += J[1] * q2;
			jv[k][2] += J[2] * q2;
		}
	}
	double bias[3], cov[3][3];
	for (int a = 0; a < 3; a++) {
		bias[a] = 0.0;
		double along = 0.0;
		for (int b = 0; b < 3; b++) {
			bias[a] -= 0.5 * s2 * Hi[a][b] * jh[b];
			along -= 0.5 * s2 * Hi[a][b] * jv[a][b] / Hi[a][a];
			cov[a][b] = s2 * Hi[a][b];
		}
		if (flags & CFIT_RANGE_MEDIAN)
			bias[a] -= along;
	}
	for (int a = 0; a < 3; a++) {
		unsigned want = CFIT_RANGE_CORRECT_BIAS | CFIT_RANGE_MEDIAN;
		if (a < 2)
			want |= CFIT_RANGE_CORRECT_CENTRE;
		if (flags & want)
			p[a] -= bias[a];
	}
	if (!(p[2] > 0.0)) {
		set_why(why, "radius not positive after bias correction");
		return -1;
	}
	out->c.xc = p[0];
	out->c.yc = p[1];
	out->c.r = p[2];
	memcpy(out->cov, cov, sizeof cov);
	memcpy(out->bias, bias, sizeof bias);
	out->rms = sqrt(F / n);
	out->chi2 = F / s2;
	out->iterations = it + 1;
	return 0;
}
