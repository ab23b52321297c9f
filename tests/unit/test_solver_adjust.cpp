// SPDX-License-Identifier: BSD-2-Clause
// test_solver_adjust.cpp — the scanner -> TS adjustment: analytic Jacobian
// against central differences, exact recovery of random poses (rigid and
// with scale) to 1e-9 without noise, degenerate geometry refused, a planted
// 5 cm blunder found by data snooping, σ0 ≈ 1 on average when the stated
// precisions are true, and the chi-square quantiles behind the σ0 check.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "adjust.hpp"
#include "error.hpp"
#include "frames.hpp"
#include "stats.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;
typedef Eigen::Matrix<double, 7, 1> Params;

static void assert_near(double a, double b, double tol)
{
	if (!(std::fabs(a - b) <= tol)) {
		print_error("%.15g != %.15g (tol %g)\n", a, b, tol);
		fail();
	}
}

static Params random_params(std::mt19937 &rng, bool scale)
{
	std::uniform_real_distribution<double> ut(-10, 10), ua(-kPi, kPi), ub(-1.4, 1.4), um(0.99, 1.01);
	Params p;
	p << ut(rng), ut(rng), ut(rng), ua(rng), ub(rng), ua(rng), scale ? um(rng) : 1.0;
	return p;
}

// Sphere centres near a scan plane y ≈ ±S plus the feature point: the real layout.
static std::vector<Eigen::Vector3d> layout(std::mt19937 &rng, int n)
{
	std::uniform_real_distribution<double> ux(-3, 3), uz(-2, -0.4), us(0.015, 0.055);
	for (;;) {
		std::vector<Eigen::Vector3d> p{Eigen::Vector3d(0, -0.063, 0)};
		for (int i = 1; i < n; ++i)
			p.emplace_back(ux(rng), us(rng), uz(rng));
		if (n < 3)
			return p;
		// A surveyor spreads the spheres: redraw layouts that are nearly collinear.
		Eigen::Vector3d mean = Eigen::Vector3d::Zero();
		for (const auto &q : p)
			mean += q / n;
		Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
		for (const auto &q : p)
			S += (q - mean) * (q - mean).transpose();
		if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues()(1) > 0.25)
			return p;
	}
}

static AdjustInput make_input(const std::vector<Eigen::Vector3d> &pS, const Params &truth,
			      double sigma_S, double sigma_T, std::mt19937 *noise)
{
	AdjustInput in;
	std::normal_distribution<double> g(0, 1);
	for (size_t i = 0; i < pS.size(); ++i) {
		Eigen::Vector3d s = pS[i], t = adjust_model(truth, pS[i]);
		if (noise) {
			for (int a = 0; a < 3; ++a) {
				s(a) += sigma_S * g(*noise);
				t(a) += sigma_T * g(*noise);
			}
		}
		in.ids.push_back(std::to_string(i));
		in.p_S.push_back(s);
		in.p_T.push_back(t);
		in.cov_S.push_back(sigma_S * sigma_S * Eigen::Matrix3d::Identity());
		in.cov_T.push_back(sigma_T * sigma_T * Eigen::Matrix3d::Identity());
	}
	return in;
}

static void test_jacobian_vs_numeric(void **state)
{
	(void)state;
	std::mt19937 rng(11);
	for (int trial = 0; trial < 200; ++trial) {
		Params p = random_params(rng, true);
		Eigen::Vector3d q = layout(rng, 2)[1] * 2;
		Eigen::MatrixXd J = adjust_jacobian(p, q, 7);
		for (int j = 0; j < 7; ++j) {
			const double h = 1e-6;
			Params pp = p, pm = p;
			pp(j) += h;
			pm(j) -= h;
			Eigen::Vector3d d = (adjust_model(pp, q) - adjust_model(pm, q)) / (2 * h);
			for (int a = 0; a < 3; ++a)
				assert_near(J(a, j), d(a), 1e-7);
		}
		// The 6-parameter Jacobian is the first six columns.
		Eigen::MatrixXd J6 = adjust_jacobian(p, q, 6);
		assert_int_equal(J6.cols(), 6);
		assert_true((J6 - J.leftCols(6)).norm() < 1e-15);
	}
}

static void check_recovered(const AdjustResult &r, const Params &truth, bool scale)
{
	for (int k = 0; k < 3; ++k)
		assert_near(r.params(k), truth(k), 1e-9);
	// Angles compared as rotations: the branch of β may differ only by wrap.
	Eigen::Matrix3d Rt = rotation_from_angles(truth(3), truth(4), truth(5));
	assert_true((r.R_TS - Rt).norm() < 1e-9);
	for (int k = 3; k < 6; ++k)
		assert_near(wrap180(rad2deg(r.params(k) - truth(k))), 0, 1e-8);
	if (scale)
		assert_near(r.scale, truth(6), 1e-10);
	else
		assert_near(r.scale, 1.0, 0);
}

static void test_exact_recovery(void **state)
{
	(void)state;
	std::mt19937 rng(12);
	for (int trial = 0; trial < 500; ++trial) {
		const bool scale = trial % 2 == 1;
		Params truth = random_params(rng, scale);
		AdjustInput in = make_input(layout(rng, 3 + trial % 6), truth, 0.002, 0.002, nullptr);
		in.estimate_scale = scale;
		AdjustResult r = adjust_scanner_to_ts(in);
		check_recovered(r, truth, scale);
		assert_true(r.sigma0 < 1e-6);
		assert_int_equal(r.redundancy, 3 * (int)in.p_S.size() - (scale ? 7 : 6));
		for (const auto &v : r.v_T)
			assert_true(v.norm() < 1e-9);
	}
}

// Poses near the wrap of every angle (α ≈ 360°, β ≈ 0/360°, γ ≈ 0).
static void test_wrap_poses(void **state)
{
	(void)state;
	std::mt19937 rng(13);
	const double cases[][3] = {{359.99, 0.001, 268.9}, {0.001, 359.999, 0.0005}, {358.42, 0.51, 359.999},
				   {180, -0.0001, 180}};
	for (const auto &c : cases) {
		Params truth;
		truth << 4.2, 1.36, -0.61, deg2rad(c[0]), deg2rad(c[1]), deg2rad(c[2]), 1.0;
		AdjustResult r = adjust_scanner_to_ts(make_input(layout(rng, 5), truth, 0.002, 0.002, nullptr));
		check_recovered(r, truth, false);
	}
}

// A TS frame far from its origin (a national grid) or a scanner frame of
// kilometre-sized coordinates: the same rotation, the translation moved by
// the offset, the same statistics as the fit near the origin.
static void test_far_from_origin(void **state)
{
	(void)state;
	std::mt19937 rng(17);
	std::uniform_real_distribution<double> far(-1e7, 1e7);
	std::normal_distribution<double> g(0, 1);
	for (int trial = 0; trial < 200; ++trial) {
		const bool scale = trial % 2 == 1;
		Params truth = random_params(rng, scale);
		std::mt19937 noise(100 + trial);
		AdjustInput in = make_input(layout(rng, 3 + trial % 6), truth, 0.002, 0.002, &noise);
		in.estimate_scale = scale;
		const AdjustResult r0 = adjust_scanner_to_ts(in);
		const Eigen::Vector3d d(far(rng), far(rng), far(rng) / 100);
		AdjustInput moved = in;
		for (auto &p : moved.p_T)
			p += d;
		const AdjustResult r1 = adjust_scanner_to_ts(moved);
		// Adding d rounds each coordinate by up to 1e7·2^-53 ≈ 1e-9 m, over
		// a spread of metres: 1e-8 relative bounds what can be compared.
		assert_true((r1.R_TS - r0.R_TS).norm() < 1e-8);
		assert_true((r1.t_TS - d - r0.t_TS).norm() < 1e-6);
		assert_near(r1.scale, r0.scale, 1e-8);
		assert_near(r1.sigma0, r0.sigma0, 1e-6 * r0.sigma0);
		assert_true((r1.cov - r0.cov).norm() <= 1e-6 * r0.cov.norm());
		for (size_t i = 0; i < r0.v_T.size(); ++i)
			assert_true((r1.v_T[i] - r0.v_T[i]).norm() < 1e-7);
	}
}

static void expect_input_error(const AdjustInput &in, const char *fragment)
{
	bool thrown = false;
	try {
		adjust_scanner_to_ts(in);
	} catch (const InputError &e) {
		thrown = true;
		if (!std::strstr(e.what(), fragment)) {
			print_error("message '%s' lacks '%s'\n", e.what(), fragment);
			fail();
		}
	}
	assert_true(thrown);
}

static void test_degenerate(void **state)
{
	(void)state;
	std::mt19937 rng(14);
	Params truth = random_params(rng, false);
	// Two points.
	expect_input_error(make_input(layout(rng, 2), truth, 0.002, 0.002, nullptr), "at least 3");
	// Collinear: feature point and spheres on one line (within 1 cm).
	std::vector<Eigen::Vector3d> line{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0.005, 0),
					  Eigen::Vector3d(2, 0, 0.003), Eigen::Vector3d(3.5, 0, 0)};
	expect_input_error(make_input(line, truth, 0.002, 0.002, nullptr), "collinear");
	// Coincident points.
	std::vector<Eigen::Vector3d> same(3, Eigen::Vector3d(1, 2, 3));
	expect_input_error(make_input(same, truth, 0.002, 0.002, nullptr), "collinear");
}

// A 50 mm blunder on one TS point among 6 (σ = 2 mm per side) must be the
// point named by the largest w, and above the critical value.
static void test_outlier_found(void **state)
{
	(void)state;
	std::mt19937 rng(15);
	int found = 0;
	for (int trial = 0; trial < 100; ++trial) {
		Params truth = random_params(rng, false);
		AdjustInput in = make_input(layout(rng, 6), truth, 0.002, 0.002, &rng);
		const int bad = 1 + trial % 5;
		in.p_T[bad](trial % 3) += 0.05;
		AdjustResult r = adjust_scanner_to_ts(in);
		double wmax = 0;
		int imax = -1;
		for (size_t i = 0; i < r.w.size(); ++i)
			if (r.w[i].cwiseAbs().maxCoeff() > wmax) {
				wmax = r.w[i].cwiseAbs().maxCoeff();
				imax = (int)i;
			}
		if (imax == bad && wmax > kBaardaCritical)
			++found;
	}
	// 50 mm is ~18 σ of the combined 2.8 mm: missed only with poor geometry.
	assert_true(found >= 90);
}

// With true precisions the mean of σ0² is 1 and the w statistics are N(0,1).
static void test_sigma0_and_w_calibrated(void **state)
{
	(void)state;
	std::mt19937 rng(16);
	double s02 = 0, w2 = 0;
	long nw = 0, over = 0;
	const int runs = 2000;
	for (int trial = 0; trial < runs; ++trial) {
		Params truth = random_params(rng, false);
		AdjustResult r = adjust_scanner_to_ts(make_input(layout(rng, 5), truth, 0.003, 0.002, &rng));
		s02 += r.sigma0 * r.sigma0;
		for (const auto &w : r.w)
			for (int a = 0; a < 3; ++a) {
				w2 += w(a) * w(a);
				++nw;
				over += std::fabs(w(a)) > kBaardaCritical;
			}
	}
	// Mean of χ²(9)/9 over 2000 runs: standard error sqrt(2/9/2000) = 0.011.
	assert_near(s02 / runs, 1.0, 0.05);
	assert_near(w2 / (double)nw, 1.0, 0.05);
	// False alarm rate per coordinate 0.001 nominal: 30 000 coordinates, expect ~30.
	assert_true(over < 80);
}

// Anisotropic, correlated scanner-side covariances (a sphere centre's y is
// worse than its x and z, docs/method.md §4): the reported a priori sigmas of
// all six parameters still cover the truth at 3σ in ≥ 99 % of 1000 runs.
static void test_coverage_anisotropic(void **state)
{
	(void)state;
	std::mt19937 rng(18);
	std::normal_distribution<double> g(0, 1);
	int inside[6] = {0};
	const int runs = 1000;
	Eigen::Matrix3d L;
	L << 0.002, 0, 0, 0.003, 0.006, 0, 0, 0.001, 0.002;   // Cholesky factor of cov_S
	const Eigen::Matrix3d cov_S = L * L.transpose();
	for (int run = 0; run < runs; ++run) {
		Params truth = random_params(rng, false);
		AdjustInput in = make_input(layout(rng, 5), truth, 0.001, 0.002, nullptr);
		for (size_t i = 0; i < in.p_S.size(); ++i) {
			in.cov_S[i] = cov_S;
			in.p_S[i] += L * Eigen::Vector3d(g(rng), g(rng), g(rng));
			in.p_T[i] += 0.002 * Eigen::Vector3d(g(rng), g(rng), g(rng));
		}
		AdjustResult r = adjust_scanner_to_ts(in);
		for (int k = 0; k < 6; ++k) {
			double e = r.params(k) - truth(k);
			if (k >= 3)
				e = deg2rad(wrap180(rad2deg(e)));
			inside[k] += std::fabs(e) <= 3 * std::sqrt(r.cov(k, k));
		}
	}
	for (int k = 0; k < 6; ++k) {
		print_message("param %d inside 3 sigma: %d/%d\n", k, inside[k], runs);
		assert_true(inside[k] >= 990);
	}
}

// covariance: a_posteriori scales the a priori N⁻¹ by σ0².
static void test_a_posteriori(void **state)
{
	(void)state;
	std::mt19937 rng(17);
	Params truth = random_params(rng, false);
	AdjustInput in = make_input(layout(rng, 5), truth, 0.004, 0.002, &rng);
	AdjustResult pri = adjust_scanner_to_ts(in);
	in.a_posteriori = true;
	AdjustResult post = adjust_scanner_to_ts(in);
	assert_true(pri.sigma0 > 0.1);
	assert_true((post.cov - pri.sigma0 * pri.sigma0 * pri.cov).norm() <= 1e-12 * pri.cov.norm());
	assert_true((post.params - pri.params).norm() < 1e-12);
}

static void test_chi2(void **state)
{
	(void)state;
	// Table values (Abramowitz & Stegun 26.8).
	assert_near(chi2_quantile(0.995, 6), 18.5476, 1e-3);
	assert_near(chi2_quantile(0.005, 6), 0.675727, 1e-4);
	assert_near(chi2_quantile(0.95, 1), 3.84146, 1e-4);
	assert_near(chi2_quantile(0.999, 3), 16.2662, 1e-3);
	assert_near(chi2_quantile(0.5, 100), 99.3341, 1e-3);
	assert_near(chi2_cdf(2.0, 2), 1 - std::exp(-1.0), 1e-12);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_jacobian_vs_numeric),
		cmocka_unit_test(test_exact_recovery),
		cmocka_unit_test(test_wrap_poses),
		cmocka_unit_test(test_far_from_origin),
		cmocka_unit_test(test_degenerate),
		cmocka_unit_test(test_outlier_found),
		cmocka_unit_test(test_sigma0_and_w_calibrated),
		cmocka_unit_test(test_coverage_anisotropic),
		cmocka_unit_test(test_a_posteriori),
		cmocka_unit_test(test_chi2),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
