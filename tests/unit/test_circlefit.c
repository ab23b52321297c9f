/*
 * test_circlefit.c — the circle fitters (daemon/circlefit.c): published
 * reference values, exact arcs of every length, degenerate input, and the
 * beam-weighted fit's covariance against a Monte Carlo spread.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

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
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
