/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * circlefit.c — algebraic and geometric circle fits (docs/method.md §4).
 *
 * The algebraic fits solve  M·A = η·N·A  for the circle A·z + B·x + C·y + D = 0
 * (z = x² + y²), M the moment matrix of (z, x, y, 1) and N the constraint
 * matrix of the method (Taubin: the gradient norm; Hyper: 2·Taubin − Pratt,
 * Al-Sharadqah & Chernov 2009), taking the smallest root η of the
 * characteristic polynomial det(M − η·N) by Newton's method from η = 0.
 * The data are centred and scaled to unit RMS radius first, which keeps the
 * moments O(1) for a 0.1 m arc 5 m from the scanner.
 *
 * The geometric fit is Levenberg–Marquardt on (xc, yc, r) with the radial
 * residual d_i = |p_i − c| − r.  Not here: segmentation and gates (detect.c).
 */
#include <math.h>
#include <string.h>
#include "circlefit.h"
#include "lmd.h"

/* Newton on a well-scaled polynomial converges in < 10 steps; the cap only
 * guards against a pathological input oscillating. */
#define ALG_MAX_NEWTON 100
/* LM iterations: a good start converges in 3–6; the cap bounds the time. */
#define GEO_MAX_ITER   100
/* Relative step below which LM hands over to the Gauss–Newton polish
 * (which takes the solution to rounding: exact arcs come back to 1e-12).
 * Tighter costs iterations (the IRLS weights move a little every step)
 * and buys nothing: 1e-7 of a 0.1 m arc is 10 nm. */
#define GEO_STEP_TOL   1e-7
/* The weighted fit's statistical error is millimetres per line and a
 * tenth of one fused: a relative step of 1e-5 (2 µm on an arc of 0.2 m
 * span plus radius) stops 2 of its ~6.4 iterations earlier (4.5, measured
 * on bench_detect's scene), about a tenth of detect + track's time. */
#define GEO_STEP_TOL_WEIGHTED 1e-5
/* The algebraic start is close: begin nearly Gauss–Newton. */
#define GEO_LAMBDA0    1e-6
/* An algebraic "circle" bigger than this many times the RMS spread of its
 * points only arises from (nearly exactly) collinear data. */
#define CFIT_MAX_RADIUS_SPREAD 1e6
/* The geometric fit walks off towards infinity on collinear points and
 * stalls where rounding hides the last improvements (r ≈ 800× the extent
 * for six exact collinear points).  A radius 500× the extent of the points
 * is an arc of 0.23°: a line for any purpose of this project. */
#define GEO_MAX_RADIUS_SPAN 500.0
#define GEO_POLISH_STEPS 4

struct moments {
	double xm, ym, scale;           /* centroid and RMS distance from it */
	double mxx, myy, mxy, mxz, myz, mzz;
};

static void set_why(const char **why, const char *reason)
{
	if (why)
		*why = reason;
}

/* Centred, scaled moments.  Returns -1 for non-finite or coincident points. */
static int moments_compute(const double *x, const double *y, int n, struct moments *m,
                           const char **why)
{
	double sx = 0.0, sy = 0.0;
	for (int i = 0; i < n; i++) {
		if (!isfinite(x[i]) || !isfinite(y[i])) {
			set_why(why, "non-finite point");
			return -1;
		}
		sx += x[i];
		sy += y[i];
	}
	m->xm = sx / n;
	m->ym = sy / n;
	double s2 = 0.0;
	for (int i = 0; i < n; i++) {
		double dx = x[i] - m->xm, dy = y[i] - m->ym;
		s2 += dx * dx + dy * dy;
	}
	s2 /= n;
	if (!(s2 > 0.0) || !isfinite(s2)) {
		set_why(why, "points coincide");
		return -1;
	}
	m->scale = sqrt(s2);
	double inv = 1.0 / m->scale;
	double mxx = 0, myy = 0, mxy = 0, mxz = 0, myz = 0, mzz = 0;
	for (int i = 0; i < n; i++) {
		double dx = (x[i] - m->xm) * inv, dy = (y[i] - m->ym) * inv;
		double z = dx * dx + dy * dy;
		mxx += dx * dx;
		myy += dy * dy;
		mxy += dx * dy;
		mxz += dx * z;
		myz += dy * z;
		mzz += z * z;
	}
	m->mxx = mxx / n;
	m->myy = myy / n;
	m->mxy = mxy / n;
	m->mxz = mxz / n;
	m->myz = myz / n;
	m->mzz = mzz / n;
	return 0;
}

/*
 * Shared algebraic solver.  With Mz = Mxx + Myy (= 1 after scaling),
 * Cov = Mxx·Myy − Mxy², Var_z = Mzz − Mz², eliminating D gives
 *   P(η) = det [[Var_z − 4·Mz·η − h·4η², Mxz, Myz], [Mxz, Mxx − η, Mxy], [Myz, Mxy, Myy − η]]
 * with h = 0 for Taubin and h = 1 for Hyper (whose N couples A and D).
 * Q = −P is expanded below; Q(0) ≤ 0 and Newton from 0 climbs to the
 * smallest root.  The centre follows from rows 2–3 with A = 1, the radius
 * from D = −(Mz − 2hη).
 */
static int algebraic_fit(const double *x, const double *y, int n, int hyper,
                         struct cfit_circle *c, const char **why)
{
	if (n < CFIT_MIN_POINTS) {
		set_why(why, "too few points");
		return -1;
	}
	struct moments m;
	if (moments_compute(x, y, n, &m, why) < 0)
		return -1;

	double mz = m.mxx + m.myy;
	double cov_xy = m.mxx * m.myy - m.mxy * m.mxy;
	double var_z = m.mzz - mz * mz;
	double h = hyper ? 1.0 : 0.0;
	double a4 = 4.0 * h;
	double a3 = 4.0 * mz * (1.0 - h);
	double a2 = -var_z - 4.0 * mz * mz + 4.0 * h * cov_xy;
	double a1 = var_z * mz + 4.0 * cov_xy * mz - m.mxz * m.mxz - m.myz * m.myz;
	double a0 = m.mxz * (m.mxz * m.myy - m.myz * m.mxy) +
	            m.myz * (m.myz * m.mxx - m.mxz * m.mxy) - var_z * cov_xy;

	double eta = 0.0, q = a0;
	for (int it = 0; it < ALG_MAX_NEWTON; it++) {
		double dq = a1 + eta * (2.0 * a2 + eta * (3.0 * a3 + eta * 4.0 * a4));
		if (dq == 0.0 || !isfinite(dq))
			break;
		double eta_new = eta - q / dq;
		if (eta_new == eta || !isfinite(eta_new))
			break;
		double q_new = a0 + eta_new * (a1 + eta_new * (a2 + eta_new * (a3 + eta_new * a4)));
		if (fabs(q_new) >= fabs(q))
			break;
		eta = eta_new;
		q = q_new;
	}

	double det = eta * eta - eta * mz + cov_xy;
	/* Collinear points: the 2×2 system for the centre is singular.  The
	 * threshold is relative to the unit-scaled moments. */
	if (!(fabs(det) > 1e-14) || !isfinite(det)) {
		set_why(why, "collinear points");
		return -1;
	}
	double xc = (m.mxz * (m.myy - eta) - m.myz * m.mxy) / (2.0 * det);
	double yc = (m.myz * (m.mxx - eta) - m.mxz * m.mxy) / (2.0 * det);
	double r2 = xc * xc + yc * yc + mz - 2.0 * h * eta;
	if (!(r2 > 0.0) || !isfinite(r2)) {
		set_why(why, "no real circle");
		return -1;
	}
	double r = sqrt(r2);
	if (r > CFIT_MAX_RADIUS_SPREAD) {
		set_why(why, "collinear points");
		return -1;
	}
	c->xc = m.xm + xc * m.scale;
	c->yc = m.ym + yc * m.scale;
	c->r = r * m.scale;
	return 0;
}

int cfit_taubin(const double *x, const double *y, int n, struct cfit_circle *c,
                const char **why)
{
	return algebraic_fit(x, y, n, 0, c, why);
}

int cfit_hyper(const double *x, const double *y, int n, struct cfit_circle *c,
               const char **why)
{
	return algebraic_fit(x, y, n, 1, c, why);
}

/* Solves the symmetric positive definite 3×3 system A·s = b by Cholesky.
 * Returns -1 when A is not positive definite (a degenerate geometry). */
int cfit_solve3(const double A[3][3], const double b[3], double s[3])
{
	double L[3][3] = {{0}};
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j <= i; j++) {
			double sum = A[i][j];
			for (int k = 0; k < j; k++)
				sum -= L[i][k] * L[j][k];
			if (i == j) {
				if (!(sum > 0.0) || !isfinite(sum))
					return -1;
				L[i][i] = sqrt(sum);
			} else {
				L[i][j] = sum / L[j][j];
			}
		}
	}
	double t[3];
	for (int i = 0; i < 3; i++) {
		double sum = b[i];
		for (int k = 0; k < i; k++)
			sum -= L[i][k] * t[k];
		t[i] = sum / L[i][i];
	}
	for (int i = 2; i >= 0; i--) {
		double sum = t[i];
		for (int k = i + 1; k < 3; k++)
			sum -= L[k][i] * s[k];
		s[i] = sum / L[i][i];
	}
	return 0;
}

int cfit_inv3(const double A[3][3], double inv[3][3])
{
	for (int j = 0; j < 3; j++) {
		double e[3] = {0, 0, 0}, col[3];
		e[j] = 1.0;
		if (cfit_solve3(A, e, col) < 0)
			return -1;
		for (int i = 0; i < 3; i++)
			inv[i][j] = col[i];
	}
	return 0;
}

/* Inverse variance of a point's radial residual under range noise σ_r
 * along the beam.  c is cos ψ, ψ the angle between the beam and the circle
 * normal at the point.  Range noise δ along the unit beam b moves the
 * point's distance from the centre by δ·(b·n) to first order, so
 * var = σ_r²·cos²ψ.  That alone would give near-tangent points unbounded
 * weight; but there the 5 mrad spot straddles a surface at grazing
 * incidence and the return is a range average over the footprint, an
 * error the first-order model lacks.  The floor (CFIT_FLOOR_FRAC·σ_r)²
 * caps a grazing point's weight at 25× that of a point at normal
 * incidence. */
static inline double beam_weight(double c, double inv_s2)
{
	return inv_s2 / (c * c + CFIT_FLOOR_FRAC * CFIT_FLOOR_FRAC);
}

/* Most points one geometric fit takes: a whole scan line of the longest
 * telegram (proto/lms5xx.h). */
#define CFIT_MAX_POINTS LMD_MAX_POINTS

struct geo_sums {
	double H[3][3];   /* Jᵀ W J */
	double g[3];      /* Jᵀ W d */
	double F;         /* Σ w d² */
	double ss;        /* Σ d² */
};

struct geo_pts {
	const double *x, *y;
	int n;
	double inv_s2;                   /* 1/σ_r², 0 when unweighted */
	double inv_pr[CFIT_MAX_POINTS];  /* 1/|p_i|: the beam direction is p_i/|p_i| */
};

/* Sums at q = (xc, yc, r) with the weights at q itself, and in *f_wp the
 * objective at q with the weights held at wp (IRLS: LM compares a step
 * under fixed weights; the sums for the next step need the new ones).
 * One pass, so one LM iteration costs one evaluation. */
static int geo_eval(const struct geo_pts *g, const double q[3], const double *wp,
                    struct geo_sums *s, double *f_wp)
{
	double h00 = 0, h01 = 0, h02 = 0, h11 = 0, h12 = 0, h22 = 0;
	double g0 = 0, g1 = 0, g2 = 0, F = 0, ss = 0, Fw = 0;
	int weighted = g->inv_s2 > 0.0;
	for (int i = 0; i < g->n; i++) {
		double dx = g->x[i] - q[0], dy = g->y[i] - q[1];
		double rho = sqrt(dx * dx + dy * dy); /* no overflow at these scales; hypot is slow */
		if (!(rho > 0.0))
			return -1;
		double inv = 1.0 / rho;
		double u = dx * inv, v = dy * inv;
		double d = rho - q[2];
		double w = 1.0, ww = 1.0;
		if (weighted) {
			double ip = g->inv_pr[i];
			w = beam_weight((g->x[i] * u + g->y[i] * v) * ip, g->inv_s2);
			if (wp) {
				double wx = g->x[i] - wp[0], wy = g->y[i] - wp[1];
				double wr = sqrt(wx * wx + wy * wy);
				if (!(wr > 0.0))
					return -1;
				ww = beam_weight((g->x[i] * wx + g->y[i] * wy) * ip / wr, g->inv_s2);
			} else {
				ww = w;
			}
		}
		/* J = (−u, −v, −1) */
		h00 += w * u * u;
		h01 += w * u * v;
		h02 += w * u;
		h11 += w * v * v;
		h12 += w * v;
		h22 += w;
		g0 -= w * u * d;
		g1 -= w * v * d;
		g2 -= w * d;
		F += w * d * d;
		Fw += ww * d * d;
		ss += d * d;
	}
	s->H[0][0] = h00;
	s->H[0][1] = s->H[1][0] = h01;
	s->H[0][2] = s->H[2][0] = h02;
	s->H[1][1] = h11;
	s->H[1][2] = s->H[2][1] = h12;
	s->H[2][2] = h22;
	s->g[0] = g0;
	s->g[1] = g1;
	s->g[2] = g2;
	s->F = F;
	s->ss = ss;
	if (f_wp)
		*f_wp = Fw;
	return isfinite(F) && isfinite(Fw) ? 0 : -1;
}

/* Levenberg–Marquardt from init.  On success p holds the solution, s the
 * sums there and *iters the iterations taken. */
static int geo_lm(struct geo_pts *gp, double sigma_r, const struct cfit_circle *init, double p[3],
                  struct geo_sums *s, int *iters, const char **why)
{
	const double *x = gp->x, *y = gp->y;
	int n = gp->n;
	if (n < CFIT_MIN_POINTS) {
		set_why(why, "too few points");
		return -1;
	}
	if (n > CFIT_MAX_POINTS) {
		set_why(why, "too many points");
		return -1;
	}
	double span = 0.0;
	for (int i = 0; i < n; i++) {
		if (!isfinite(x[i]) || !isfinite(y[i])) {
			set_why(why, "non-finite point");
			return -1;
		}
		double dx = x[i] - x[0], dy = y[i] - y[0];
		span = fmax(span, sqrt(dx * dx + dy * dy));
	}
	if (!(span > 0.0)) {
		set_why(why, "points coincide");
		return -1;
	}
	if (!init || !isfinite(init->xc) || !isfinite(init->yc) || !(init->r > 0.0)) {
		set_why(why, "bad starting circle");
		return -1;
	}
	gp->inv_s2 = 0.0;
	if (sigma_r > 0.0) {
		gp->inv_s2 = 1.0 / (sigma_r * sigma_r);
		for (int i = 0; i < n; i++) {
			double pr = sqrt(x[i] * x[i] + y[i] * y[i]);
			if (!(pr > 0.0)) {
				set_why(why, "point at the scanner");
				return -1;
			}
			gp->inv_pr[i] = 1.0 / pr;
		}
	}
	p[0] = init->xc;
	p[1] = init->yc;
	p[2] = init->r;
	double lambda = GEO_LAMBDA0;
	double step_tol = gp->inv_s2 > 0.0 ? GEO_STEP_TOL_WEIGHTED : GEO_STEP_TOL;
	struct geo_sums t;
	if (geo_eval(gp, p, NULL, s, NULL) < 0) {
		set_why(why, "point at the centre");
		return -1;
	}
	int it;
	for (it = 0; it < GEO_MAX_ITER; it++) {
		double A[3][3], b[3], step[3];
		for (int a = 0; a < 3; a++) {
			for (int c = 0; c < 3; c++)
				A[a][c] = s->H[a][c];
			A[a][a] += lambda * s->H[a][a];
			b[a] = -s->g[a];
		}
		if (cfit_solve3(A, b, step) < 0) {
			set_why(why, "singular normal matrix (collinear points)");
			return -1;
		}
		double q[3] = {p[0] + step[0], p[1] + step[1], p[2] + step[2]};
		double step_n = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
		double f_fixed;
		if (q[2] > 0.0 && geo_eval(gp, q, p, &t, &f_fixed) == 0 && f_fixed <= s->F) {
			p[0] = q[0];
			p[1] = q[1];
			p[2] = q[2];
			*s = t;
			lambda = fmax(lambda * 0.1, 1e-12);
			if (step_n <= step_tol * (span + p[2]))
				break;
		} else {
			lambda *= 10.0;
			if (lambda > 1e12) /* no descent left: at the minimum to rounding */
				break;
		}
		if (p[2] > GEO_MAX_RADIUS_SPAN * span) {
			set_why(why, "diverged (collinear points)");
			return -1;
		}
	}
	/* Unweighted, LM stops when F no longer decreases in floating point,
	 * which leaves the gradient at ~1e-9 of F; a few plain Gauss–Newton
	 * steps, kept while they shrink, take the solution to rounding.  (The
	 * weighted fit stops at GEO_STEP_TOL_WEIGHTED: its statistical error is
	 * millimetres.) */
	double last_n = INFINITY;
	for (int k = 0; k < GEO_POLISH_STEPS && gp->inv_s2 == 0.0; k++) {
		double b[3], step[3];
		for (int a = 0; a < 3; a++)
			b[a] = -s->g[a];
		if (cfit_solve3(s->H, b, step) < 0)
			break;
		double step_n = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
		if (!(step_n < last_n) || !(p[2] + step[2] > 0.0))
			break;
		double q[3] = {p[0] + step[0], p[1] + step[1], p[2] + step[2]};
		if (geo_eval(gp, q, NULL, &t, NULL) < 0)
			break;
		p[0] = q[0];
		p[1] = q[1];
		p[2] = q[2];
		*s = t;
		last_n = step_n;
	}
	if (!isfinite(p[0]) || !isfinite(p[1]) || !(p[2] > 0.0) || !isfinite(p[2])) {
		set_why(why, "diverged");
		return -1;
	}
	if (p[2] > GEO_MAX_RADIUS_SPAN * span) {
		set_why(why, "collinear points (radius beyond any arc)");
		return -1;
	}
	*iters = it + 1;
	return 0;
}

int cfit_geometric(const double *x, const double *y, int n,
                   const struct cfit_circle *init, struct cfit_circle *c,
                   const char **why)
{
	static _Thread_local struct geo_pts gp; /* 9 KiB: off the stack */
	gp.x = x;
	gp.y = y;
	gp.n = n;
	double p[3];
	struct geo_sums s;
	int iters;
	if (geo_lm(&gp, 0.0, init, p, &s, &iters, why) < 0)
		return -1;
	c->xc = p[0];
	c->yc = p[1];
	c->r = p[2];
	return 0;
}

/*
 * Bias.  A point displaced by the noise component t tangential to the circle
 * lies at |p − c| ≈ r + δ_n + t²/(2r): its radial residual is biased by
 * E[t²]/(2r).  For range noise along the beam E[t²] = σ_r²·sin²ψ_i (with
 * isotropic noise this is the σ²/(2R) radius bias of the geometric fit,
 * Al-Sharadqah & Chernov 2009).  Propagating the per-point biases b_i
 * through the linearised weighted least squares gives the parameter bias
 * −(JᵀWJ)⁻¹·JᵀW·b, which CFIT_BEAM_CORRECT_BIAS subtracts.
 *
 * Measured (bench_detect, trimmed arc of r' = 0.0687 m at 3–5 m): this
 * term is not the one that dominates.  The per-line radius comes out low,
 * median −6 σ²/R at σ_r = 1 mm and −5…−7 σ²/R at 7 mm, for every fitter
 * (Hyper included), and the correction moves it further down by ~1 σ²/R.
 * So the daemon does not apply it; it removes the bias by averaging the
 * ranges over scans before fitting (track.c), where σ is ~σ_r/16.
 *
 * The low radius is a property of the normal-distance residual under
 * range noise, not of the weights: the range-space ML fit (cfit_range, tests/support/cfit_range.c) on
 * the same lines has a median radius bias of +0.4, +0.2, +0.1 σ²/R
 * (± 0.16…0.35) at 3, 4, 5 m.  It is not the detector's fit because at
 * σ_r = 7 mm its trimmed centre RMSE is 1.17–1.18× KCR at 3–4 m and
 * 1.41× at 5 m (this fit: 0.98–0.99× and 1.30×), and on short arcs
 * (a 0.03 m circle at 2 m) its radius has a heavy upper tail whose wild
 * centres open spurious tracks (bench_detect, test_track's test_quality).
 * With the centre corrected by Box's mean bias (CFIT_RANGE_CORRECT_CENTRE)
 * the per-line figures meet both targets at 3–4 m (centre 0.94×, 0.90×
 * KCR, radius median +0.4, +0.2 σ²/R) but not at 5 m (1.59×), and in the
 * detector the corrected wild fits open spurious tracks in four of
 * test_track's scenes.  Dropping lines whose radius standard error
 * exceeds R (no curvature information) removes those, and the end-to-end
 * tests and the fused fixes come out as before, but detect + track then
 * ran at 41 000 scans/s (24 µs; 98 000 with cfit_beam alone) and the
 * range fit is less distorted by untrimmed mixed pixels than test_detect's
 * test_mixed_end_pixels expects (r' −1.7, z −1.3 mm against > 2 mm):
 * measured, not adopted.
 */
int cfit_beam(const double *x, const double *y, int n, double sigma_r,
              const struct cfit_circle *init, unsigned flags,
              struct cfit_beam_fit *out, const char **why)
{
	if (!(sigma_r > 0.0) || !isfinite(sigma_r)) {
		set_why(why, "sigma_r must be positive");
		return -1;
	}
	static _Thread_local struct geo_pts gp;
	gp.x = x;
	gp.y = y;
	gp.n = n;
	double p[3];
	struct geo_sums s;
	int iters;
	if (geo_lm(&gp, sigma_r, init, p, &s, &iters, why) < 0)
		return -1;

	/* The bias term at the solution (the sums s already hold H = JᵀWJ). */
	double jwb[3] = {0, 0, 0};
	for (int i = 0; i < n; i++) {
		double dx = x[i] - p[0], dy = y[i] - p[1];
		double rho = sqrt(dx * dx + dy * dy);
		double u = dx / rho, v = dy / rho;
		double c = (x[i] * u + y[i] * v) * gp.inv_pr[i];
		double w = beam_weight(c, gp.inv_s2);
		double bi = sigma_r * sigma_r * (1.0 - c * c) / (2.0 * rho);
		jwb[0] -= w * u * bi;
		jwb[1] -= w * v * bi;
		jwb[2] -= w * bi;
	}
	double F = s.F, ss = s.ss;
	double H[3][3];
	memcpy(H, s.H, sizeof H);
	double cov[3][3], bias[3];
	if (cfit_inv3(H, cov) < 0) {
		set_why(why, "singular normal matrix (collinear points)");
		return -1;
	}
	for (int a = 0; a < 3; a++) {
		bias[a] = 0.0;
		for (int b = 0; b < 3; b++)
			bias[a] -= cov[a][b] * jwb[b];
	}
	if (flags & CFIT_BEAM_CORRECT_BIAS)
		for (int a = 0; a < 3; a++)
			p[a] -= bias[a];
	if (!(p[2] > 0.0)) {
		set_why(why, "radius not positive after bias correction");
		return -1;
	}
	out->c.xc = p[0];
	out->c.yc = p[1];
	out->c.r = p[2];
	memcpy(out->cov, cov, sizeof cov);
	memcpy(out->bias, bias, sizeof bias);
	out->rms = sqrt(ss / n);
	out->chi2 = F;
	out->iterations = iters;
	return 0;
}
