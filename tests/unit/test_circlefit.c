/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_circlefit.c — the circle fitters (fixmodel/circlefit.c): published
 * reference values, exact arcs of every length, degenerate input, and the
 * beam-weighted fit's covariance against a Monte Carlo spread; the
 * range-space ML fit: exact arcs, stationarity, its second-order bias
 * against a simulation.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "cfit_range.h"
#include "circlefit.h"
#include "detect.h"
#include "scangen.h"

/* Gander, Golub & Strebel (1994), "Least-squares fitting of circles and
 * ellipses", BIT 34: the six points of their example; the geometric and
 * Taubin values as published by Chernov for the same data. */
static const double ggs_x[6] = {1, 2, 5, 7, 9, 3};
static const double ggs_y[6] = {7, 6, 8, 7, 5, 7};

static void test_ggs_taubin(void **state)
{
	(void)state;
	struct cfit_circle c;
	const char *why = NULL;
	assert_int_equal(cfit_taubin(ggs_x, ggs_y, 6, &c, &why), 0);
	assert_true(fabs(c.xc - 4.613933) < 1e-6);
	assert_true(fabs(c.yc - 2.795209) < 1e-6);
	assert_true(fabs(c.r - 4.879213) < 1e-6);
}

static void test_ggs_geometric(void **state)
{
	(void)state;
	struct cfit_circle t, c;
	assert_int_equal(cfit_taubin(ggs_x, ggs_y, 6, &t, NULL), 0);
	assert_int_equal(cfit_geometric(ggs_x, ggs_y, 6, &t, &c, NULL), 0);
	assert_true(fabs(c.xc - 4.739782) < 1e-6);
	assert_true(fabs(c.yc - 2.983533) < 1e-6);
	assert_true(fabs(c.r - 4.714226) < 1e-6);
	/* From a poor start (the centroid, unit radius) it finds the same. */
	struct cfit_circle far = {5.0, 5.0, 1.0}, c2;
	assert_int_equal(cfit_geometric(ggs_x, ggs_y, 6, &far, &c2, NULL), 0);
	assert_true(fabs(c2.xc - 4.739782) < 1e-6);
	assert_true(fabs(c2.r - 4.714226) < 1e-6);
}

/* The geometric solution is a stationary point: Σ d_i·∂d_i/∂p = 0. */
static void test_ggs_geometric_stationary(void **state)
{
	(void)state;
	struct cfit_circle t, c;
	assert_int_equal(cfit_hyper(ggs_x, ggs_y, 6, &t, NULL), 0);
	assert_int_equal(cfit_geometric(ggs_x, ggs_y, 6, &t, &c, NULL), 0);
	double g[3] = {0, 0, 0};
	for (int i = 0; i < 6; i++) {
		double dx = ggs_x[i] - c.xc, dy = ggs_y[i] - c.yc, rho = hypot(dx, dy);
		double d = rho - c.r;
		g[0] += d * -dx / rho;
		g[1] += d * -dy / rho;
		g[2] += -d;
	}
	for (int k = 0; k < 3; k++)
		assert_true(fabs(g[k]) < 1e-10);
}

/* Exact points on arcs from 10° to 360°, at several centres and radii:
 * every fitter returns the circle to 1e-9 (relative to the radius). */
static void test_exact_arcs(void **state)
{
	(void)state;
	const double arcs_deg[] = {10, 20, 45, 90, 135, 180, 270, 360};
	const double radii[] = {0.07, 1.0, 25.0};
	const double centres[][2] = {{0, 0}, {3.5, -4.2}, {-120.0, 77.0}};
	const double start_deg[] = {0, 37, 201};
	for (unsigned ia = 0; ia < sizeof arcs_deg / sizeof *arcs_deg; ia++)
		for (unsigned ir = 0; ir < 3; ir++)
			for (unsigned ic = 0; ic < 3; ic++)
				for (unsigned is = 0; is < 3; is++) {
					enum { N = 15 };
					double x[N], y[N], R = radii[ir];
					/* A full circle: do not repeat the first point. */
					double span = arcs_deg[ia] >= 360 ? 360.0 * (N - 1) / N : arcs_deg[ia];
					for (int i = 0; i < N; i++) {
						double a = (start_deg[is] + span * i / (N - 1)) * M_PI / 180.0;
						x[i] = centres[ic][0] + R * cos(a);
						y[i] = centres[ic][1] + R * sin(a);
					}
					double tol = 1e-9 * fmax(R, 1.0);
					struct cfit_circle t, h, g, off;
					char msg[128];
					snprintf(msg, sizeof msg, "arc %g r %g centre %u start %g", arcs_deg[ia], R, ic,
					         start_deg[is]);
					assert_int_equal(cfit_taubin(x, y, N, &t, NULL), 0);
					assert_int_equal(cfit_hyper(x, y, N, &h, NULL), 0);
					/* The geometric fit starts 5 % off, to show it converges. */
					off = (struct cfit_circle){centres[ic][0] + 0.05 * R, centres[ic][1] - 0.05 * R,
					                           1.05 * R};
					assert_int_equal(cfit_geometric(x, y, N, &off, &g, NULL), 0);
					const struct cfit_circle *all[3] = {&t, &h, &g};
					for (int k = 0; k < 3; k++) {
						if (fabs(all[k]->xc - centres[ic][0]) > tol ||
						    fabs(all[k]->yc - centres[ic][1]) > tol || fabs(all[k]->r - R) > tol)
							fail_msg("%s: fitter %d gives (%.12g, %.12g, %.12g)", msg, k,
							         all[k]->xc, all[k]->yc, all[k]->r);
					}
				}
}

/* The beam-weighted fit on exact data also returns the circle exactly
 * (without the bias correction, which assumes noise). */
static void test_exact_arc_beam(void **state)
{
	(void)state;
	enum { N = 14 };
	double x[N], z[N];
	const double xc = 0.4, zc = -3.1, r = 0.0687;
	const double facing = atan2(-zc, -xc); /* centre -> scanner */
	for (int i = 0; i < N; i++) {
		double a = facing + (-70.0 + 140.0 * i / (N - 1)) * M_PI / 180.0;
		x[i] = xc + r * cos(a);
		z[i] = zc + r * sin(a);
	}
	struct cfit_circle init;
	assert_int_equal(cfit_hyper(x, z, N, &init, NULL), 0);
	struct cfit_beam_fit f;
	assert_int_equal(cfit_beam(x, z, N, 0.007, &init, 0, &f, NULL), 0);
	assert_true(fabs(f.c.xc - xc) < 1e-9);
	assert_true(fabs(f.c.yc - zc) < 1e-9);
	assert_true(fabs(f.c.r - r) < 1e-9);
	assert_true(f.rms < 1e-9);
	assert_true(f.cov[0][0] > 0 && f.cov[1][1] > 0 && f.cov[2][2] > 0);
}

static void test_degenerate(void **state)
{
	(void)state;
	struct cfit_circle c, init = {0, 0, 1};
	struct cfit_beam_fit bf;
	const char *why;

	double lx[6] = {0, 1, 2, 3, 4, 5}, ly[6] = {1, 3, 5, 7, 9, 11}; /* collinear */
	why = NULL;
	assert_int_equal(cfit_taubin(lx, ly, 6, &c, &why), -1);
	assert_non_null(why);
	assert_int_equal(cfit_hyper(lx, ly, 6, &c, &why), -1);
	assert_int_equal(cfit_geometric(lx, ly, 6, &init, &c, &why), -1);
	assert_int_equal(cfit_beam(lx, ly, 6, 0.007, &init, 0, &bf, &why), -1);

	double tx[3] = {1, 0, -1}, ty[3] = {0, 1, 0}; /* three points: no residual */
	assert_int_equal(cfit_taubin(tx, ty, 3, &c, &why), -1);
	assert_int_equal(cfit_hyper(tx, ty, 3, &c, &why), -1);
	assert_int_equal(cfit_geometric(tx, ty, 3, &init, &c, &why), -1);
	assert_int_equal(cfit_beam(tx, ty, 3, 0.007, &init, 0, &bf, &why), -1);
	assert_int_equal(cfit_taubin(tx, ty, 0, &c, &why), -1);

	double nx[5] = {1, 0, -1, 0, NAN}, ny[5] = {0, 1, 0, -1, 0.5};
	assert_int_equal(cfit_taubin(nx, ny, 5, &c, &why), -1);
	assert_int_equal(cfit_hyper(nx, ny, 5, &c, &why), -1);
	assert_int_equal(cfit_geometric(nx, ny, 5, &init, &c, &why), -1);
	nx[4] = INFINITY;
	assert_int_equal(cfit_hyper(nx, ny, 5, &c, &why), -1);
	assert_int_equal(cfit_beam(nx, ny, 5, 0.007, &init, 0, &bf, &why), -1);

	double px[5] = {2, 2, 2, 2, 2}, py[5] = {1, 1, 1, 1, 1}; /* one point five times */
	assert_int_equal(cfit_taubin(px, py, 5, &c, &why), -1);
	assert_int_equal(cfit_geometric(px, py, 5, &init, &c, &why), -1);

	/* Good points, bad starts or settings. */
	double gx[5] = {1, 0, -1, 0, 0.7071067811865476}, gy[5] = {0, 1, 0, -1, 0.7071067811865476};
	assert_int_equal(cfit_geometric(gx, gy, 5, NULL, &c, &why), -1);
	struct cfit_circle bad = {NAN, 0, 1};
	assert_int_equal(cfit_geometric(gx, gy, 5, &bad, &c, &why), -1);
	bad = (struct cfit_circle){0, 0, -1};
	assert_int_equal(cfit_geometric(gx, gy, 5, &bad, &c, &why), -1);
	assert_int_equal(cfit_beam(gx, gy, 5, 0.0, &init, 0, &bf, &why), -1);
	assert_int_equal(cfit_beam(gx, gy, 5, NAN, &init, 0, &bf, &why), -1);
	/* And the good case passes, so the rejections above are not blanket. */
	assert_int_equal(cfit_geometric(gx, gy, 5, &init, &c, NULL), 0);
	assert_true(fabs(c.r - 1.0) < 1e-12);
}

/* Small range noise (σ_r = 0.5 mm on a 0.07 m circle at 3 m, the linear
 * regime): the spread of the beam-weighted fit over many draws matches its
 * covariance.  1000 draws: the sample variance is within ±13 % of the
 * true one at 3σ, so [0.75, 1.33] is a safe band. */
static void test_beam_cov_matches_spread(void **state)
{
	(void)state;
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	const double xc = 0.3, zc = -3.0, r = 0.0687, sigma = 0.0005;
	scangen_add_circle(&sc, xc, zc, r);
	int b0 = -1, b1 = -1;
	for (unsigned i = 0; i < sc.count; i++)
		if (scangen_true_range(&sc, scangen_theta_deg(&sc, i)) > 0) {
			if (b0 < 0)
				b0 = (int)i;
			b1 = (int)i;
		}
	b0++; /* the trimmed arc, as the detector fits it */
	b1--;
	assert_true(b1 - b0 + 1 >= 10);
	struct scangen_rng g;
	scangen_rng_seed(&g, 42);
	enum { DRAWS = 1000 };
	double sum[3] = {0}, sq[3] = {0}, cov_sum[3] = {0};
	for (int k = 0; k < DRAWS; k++) {
		double x[64], z[64];
		int n = 0;
		for (int b = b0; b <= b1; b++) {
			double th = scangen_theta_deg(&sc, (unsigned)b);
			double rg = scangen_true_range(&sc, th) + sigma * scangen_gauss(&g);
			detect_beam_to_xz(rg, th, &x[n], &z[n]);
			n++;
		}
		struct cfit_circle init;
		struct cfit_beam_fit f;
		assert_int_equal(cfit_hyper(x, z, n, &init, NULL), 0);
		assert_int_equal(cfit_beam(x, z, n, sigma, &init, CFIT_BEAM_CORRECT_BIAS, &f, NULL), 0);
		double v[3] = {f.c.xc - xc, f.c.yc - zc, f.c.r - r};
		for (int a = 0; a < 3; a++) {
			sum[a] += v[a];
			sq[a] += v[a] * v[a];
			cov_sum[a] += f.cov[a][a];
		}
	}
	for (int a = 0; a < 3; a++) {
		double var = sq[a] / DRAWS - (sum[a] / DRAWS) * (sum[a] / DRAWS);
		double pred = cov_sum[a] / DRAWS;
		double ratio = var / pred;
		if (ratio < 0.75 || ratio > 1.33)
			fail_msg("axis %d: spread²/cov = %.3f", a, ratio);
		/* No bias worth the name at this noise: |mean| < 4 standard errors. */
		double se = sqrt(var / DRAWS);
		if (fabs(sum[a] / DRAWS) > 4.0 * se + 1e-6)
			fail_msg("axis %d: mean error %.3g m, standard error %.3g m", a, sum[a] / DRAWS, se);
	}
}

/* The near-side arc of the circle (xc, zc, r) as an LMS511 sees it: the
 * beams at 1/6° that cross the circle, the end beam trimmed on each side as
 * the detector does, and their exact ranges.  Returns the beam count. */
static int range_arc(double xc, double zc, double r, double *th_rad, double *t_m, int cap)
{
	double step = (1.0 / 6.0) * M_PI / 180.0;
	double a0 = atan2(zc, xc), d = hypot(xc, zc), half = asin(r / d);
	int n = 0;
	for (int k = -400; k <= 400 && n < cap; k++) {
		double a = a0 + (k + 0.37) * step; /* not symmetric about the centre */
		if (fabs(a - a0) < half)
			th_rad[n++] = a;
	}
	n -= 2;
	for (int i = 0; i < n; i++) {
		th_rad[i] = th_rad[i + 1];
		double bx = cos(th_rad[i]), by = sin(th_rad[i]), D = bx * xc + by * zc;
		t_m[i] = D - sqrt(r * r - (xc * xc + zc * zc) + D * D);
	}
	return n;
}

/* Exact ranges: the range-space fit returns the circle to 1e-9 from a
 * start 10 % of the radius off (it needs a close start such as the
 * beam-weighted fit: from a third of the radius off a 0.03 m circle it
 * can settle on the clamped branch of the end beams), the residuals vanish, and its bias estimate is the
 * (noise-only) second-order term, proportional to σ_r²: a hundredth at a
 * tenth of the noise, and 0 in the limit. */
static void test_range_exact_and_bias_scaling(void **state)
{
	(void)state;
	const double cases[][3] = {{0.4, -3.1, 0.0687}, {-1.2, -2.5, 0.075}, {2.0, -4.4, 0.05},
	                           {0.1, -1.3, 0.03}, {3.0, 1.0, 0.5}};
	for (unsigned c = 0; c < sizeof cases / sizeof *cases; c++) {
		double th[256], t[256], x[256], z[256];
		int n = range_arc(cases[c][0], cases[c][1], cases[c][2], th, t, 256);
		assert_true(n >= 5);
		for (int i = 0; i < n; i++) {
			x[i] = t[i] * cos(th[i]);
			z[i] = t[i] * sin(th[i]);
		}
		double off = 0.1 * cases[c][2];
		struct cfit_circle init = {cases[c][0] + off, cases[c][1] - off, cases[c][2] * 1.1};
		struct cfit_beam_fit f, f10, fc;
		assert_int_equal(cfit_range(x, z, n, 0.007, &init, 0, &f, NULL), 0);
		if (fabs(f.c.xc - cases[c][0]) > 1e-9 || fabs(f.c.yc - cases[c][1]) > 1e-9 ||
		    fabs(f.c.r - cases[c][2]) > 1e-9)
			fail_msg("case %u: (%.12g, %.12g, %.12g)", c, f.c.xc, f.c.yc, f.c.r);
		assert_true(f.rms < 1e-9 && f.chi2 < 1e-12);
		assert_true(f.cov[0][0] > 0 && f.cov[1][1] > 0 && f.cov[2][2] > 0);
		/* The covariance is σ_r²·(JᵀJ)⁻¹ and the bias σ_r²-proportional. */
		assert_int_equal(cfit_range(x, z, n, 0.0007, &init, 0, &f10, NULL), 0);
		for (int a = 0; a < 3; a++) {
			assert_true(fabs(f10.cov[a][a] * 100.0 - f.cov[a][a]) <= 1e-6 * f.cov[a][a]);
			assert_true(fabs(f10.bias[a] * 100.0 - f.bias[a]) <= 1e-6 * fabs(f.bias[a]) + 1e-15);
		}
		/* A curved model has a nonzero radius bias at finite noise... */
		assert_true(fabs(f.bias[2]) > 1e-7);
		/* ...and the corrected fit differs from the ML fit by exactly it,
		 * which vanishes as σ_r → 0. */
		assert_int_equal(cfit_range(x, z, n, 1e-9, &init, CFIT_RANGE_CORRECT_BIAS, &fc, NULL), 0);
		assert_true(fabs(fc.c.r - cases[c][2]) < 1e-9 && fabs(fc.bias[2]) < 1e-15);
		assert_int_equal(cfit_range(x, z, n, 1e-9, &init, CFIT_RANGE_MEDIAN, &fc, NULL), 0);
		assert_true(fabs(fc.c.r - cases[c][2]) < 1e-9 && fabs(fc.bias[2]) < 1e-15);
		assert_int_equal(cfit_range(x, z, n, 0.007, &init, CFIT_RANGE_CORRECT_BIAS, &fc, NULL), 0);
		assert_true(fabs((f.c.xc - fc.c.xc) - f.bias[0]) < 1e-12);
		assert_true(fabs((f.c.yc - fc.c.yc) - f.bias[1]) < 1e-12);
		assert_true(fabs((f.c.r - fc.c.r) - f.bias[2]) < 1e-12);
		/* The centre-only correction leaves the ML radius. */
		assert_int_equal(cfit_range(x, z, n, 0.007, &init, CFIT_RANGE_CORRECT_CENTRE, &fc, NULL), 0);
		assert_true(fabs((f.c.xc - fc.c.xc) - f.bias[0]) < 1e-12);
		assert_true(fabs((f.c.yc - fc.c.yc) - f.bias[1]) < 1e-12);
		assert_true(fc.c.r == f.c.r);
	}
}

/* The fitted value is a stationary point of Σ (t_i − ρ_i)² on noisy data:
 * a numerical gradient (central differences) of the objective vanishes. */
static double range_objective(const double *th, const double *t, int n, const double q[3])
{
	double F = 0.0;
	for (int i = 0; i < n; i++) {
		double bx = cos(th[i]), by = sin(th[i]), D = bx * q[0] + by * q[1];
		double rho = D - sqrt(q[2] * q[2] - (q[0] * q[0] + q[1] * q[1]) + D * D);
		F += (t[i] - rho) * (t[i] - rho);
	}
	return F;
}

static void test_range_stationary(void **state)
{
	(void)state;
	double th[64], t[64], x[64], z[64];
	int n = range_arc(0.5, -3.0, 0.0687, th, t, 64);
	struct scangen_rng g;
	scangen_rng_seed(&g, 7);
	for (int i = 0; i < n; i++) {
		t[i] += 0.003 * scangen_gauss(&g);
		x[i] = t[i] * cos(th[i]);
		z[i] = t[i] * sin(th[i]);
	}
	struct cfit_circle init;
	struct cfit_beam_fit f;
	assert_int_equal(cfit_hyper(x, z, n, &init, NULL), 0);
	assert_int_equal(cfit_range(x, z, n, 0.003, &init, 0, &f, NULL), 0);
	double q[3] = {f.c.xc, f.c.yc, f.c.r}, F0 = range_objective(th, t, n, q);
	assert_true(fabs(f.chi2 * 0.003 * 0.003 - F0) < 1e-12);
	for (int a = 0; a < 3; a++) {
		const double h = 1e-6;
		double qp[3] = {q[0], q[1], q[2]}, qm[3] = {q[0], q[1], q[2]};
		qp[a] += h;
		qm[a] -= h;
		double grad = (range_objective(th, t, n, qp) - range_objective(th, t, n, qm)) / (2 * h);
		/* |∂F/∂q| ~ 2·Σ|e|·|J| ≈ 0.1 away from the minimum; rounding
		 * in F (1e-16·F0/h) is far below 1e-7. */
		if (fabs(grad) > 1e-7)
			fail_msg("parameter %d: gradient %.3g", a, grad);
	}
}

/* Box's second-order bias against a simulation in the small-noise regime
 * (σ_r = 1 mm, the bench's 4 m arc of r' = 0.0687 m, 10 beams): the ML
 * radius is biased by the predicted amount (+0.087 mm, ~6.5 σ²/R; the
 * mean over 50000 draws measured +0.077 ± 0.007 mm) and the corrected
 * radius is not (−0.010 ± 0.007 mm).  The standard error of each mean is
 * ~0.0075 mm; the checks allow 4 of them plus 10 % of the prediction for
 * the O(σ⁴) terms, and the bias itself is ~12 standard errors, so a
 * wrong sign or a factor of 2 fails (halving the correction fails). */
static void test_range_bias_simulated(void **state)
{
	(void)state;
	const double bear = 80.0 * M_PI / 180.0, d = 4.0;
	const double xc = d * cos(bear), zc = d * sin(bear), r = sqrt(0.075 * 0.075 - 0.03 * 0.03);
	const double sigma = 0.001;
	double th[64], t0[64];
	int n = range_arc(xc, zc, r, th, t0, 64);
	assert_true(n >= 8 && n <= 11);
	struct scangen_rng g;
	scangen_rng_seed(&g, 2024);
	enum { DRAWS = 50000 };
	double s_ml = 0, q_ml = 0, s_c = 0, q_c = 0, pred = 0;
	int m = 0;
	for (int k = 0; k < DRAWS; k++) {
		double x[64], z[64];
		for (int i = 0; i < n; i++) {
			double tt = t0[i] + sigma * scangen_gauss(&g);
			x[i] = tt * cos(th[i]);
			z[i] = tt * sin(th[i]);
		}
		struct cfit_circle init;
		struct cfit_beam_fit a, b;
		if (cfit_hyper(x, z, n, &init, NULL) < 0 ||
		    cfit_range(x, z, n, sigma, &init, 0, &a, NULL) < 0 ||
		    cfit_range(x, z, n, sigma, &init, CFIT_RANGE_CORRECT_BIAS, &b, NULL) < 0)
			continue;
		double e0 = a.c.r - r, e1 = b.c.r - r;
		s_ml += e0;
		q_ml += e0 * e0;
		s_c += e1;
		q_c += e1 * e1;
		pred += a.bias[2];
		m++;
	}
	assert_true(m >= DRAWS - 10);
	double mean_ml = s_ml / m, mean_c = s_c / m;
	double se_ml = sqrt((q_ml / m - mean_ml * mean_ml) / m), se_c = sqrt((q_c / m - mean_c * mean_c) / m);
	pred /= m;
	if (!(pred > 6.0 * se_ml))
		fail_msg("predicted bias %.4g m not resolvable (se %.3g m)", pred, se_ml);
	if (fabs(mean_ml - pred) > 4.0 * se_ml + 0.1 * pred)
		fail_msg("ML radius bias %.4g m, predicted %.4g m (se %.3g m)", mean_ml, pred, se_ml);
	if (fabs(mean_c) > 4.0 * se_c + 0.1 * pred)
		fail_msg("corrected radius bias %.4g m (se %.3g m)", mean_c, se_c);
}

static void test_range_degenerate(void **state)
{
	(void)state;
	struct cfit_beam_fit f;
	const char *why;
	struct cfit_circle init = {0.4, -3.1, 0.07};
	double th[64], t[64], x[64], z[64];
	int n = range_arc(0.4, -3.1, 0.0687, th, t, 64);
	for (int i = 0; i < n; i++) {
		x[i] = t[i] * cos(th[i]);
		z[i] = t[i] * sin(th[i]);
	}
	why = NULL;
	assert_int_equal(cfit_range(x, z, 3, 0.007, &init, 0, &f, &why), -1);
	assert_non_null(why);
	assert_int_equal(cfit_range(x, z, n, 0.0, &init, 0, &f, &why), -1);
	assert_int_equal(cfit_range(x, z, n, NAN, &init, 0, &f, &why), -1);
	assert_int_equal(cfit_range(x, z, n, 0.007, NULL, 0, &f, &why), -1);
	struct cfit_circle bad = {NAN, 0, 1};
	assert_int_equal(cfit_range(x, z, n, 0.007, &bad, 0, &f, &why), -1);
	bad = (struct cfit_circle){0.4, -3.1, -0.07};
	assert_int_equal(cfit_range(x, z, n, 0.007, &bad, 0, &f, &why), -1);
	double x0 = x[2];
	x[2] = INFINITY;
	assert_int_equal(cfit_range(x, z, n, 0.007, &init, 0, &f, &why), -1);
	x[2] = 0.0;
	double z0 = z[2];
	z[2] = 0.0; /* a point at the scanner */
	assert_int_equal(cfit_range(x, z, n, 0.007, &init, 0, &f, &why), -1);
	x[2] = x0;
	z[2] = z0;
	/* Collinear points along a wall: no circle, no crash. */
	double lx[8], lz[8];
	for (int i = 0; i < 8; i++) {
		lx[i] = -0.05 + 0.0125 * i;
		lz[i] = -3.0;
	}
	struct cfit_circle far = {0.0, -3.1, 0.1};
	if (cfit_range(lx, lz, 8, 0.007, &far, 0, &f, &why) == 0)
		assert_true(f.c.r > 0.0 && isfinite(f.c.xc) && isfinite(f.c.yc) && isfinite(f.c.r));
	/* And the good case passes. */
	assert_int_equal(cfit_range(x, z, n, 0.007, &init, 0, &f, NULL), 0);
	assert_true(fabs(f.c.r - 0.0687) < 1e-9);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ggs_taubin),
		cmocka_unit_test(test_ggs_geometric),
		cmocka_unit_test(test_ggs_geometric_stationary),
		cmocka_unit_test(test_exact_arcs),
		cmocka_unit_test(test_exact_arc_beam),
		cmocka_unit_test(test_degenerate),
		cmocka_unit_test(test_beam_cov_matches_spread),
		cmocka_unit_test(test_range_exact_and_bias_scaling),
		cmocka_unit_test(test_range_stationary),
		cmocka_unit_test(test_range_bias_simulated),
		cmocka_unit_test(test_range_degenerate),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
