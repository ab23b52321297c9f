// SPDX-License-Identifier: BSD-2-Clause
// test_solver_frames.cpp — the rotation convention of docs/method.md §3: the
// elementary matrices as printed, their equality with Eigen's AngleAxis of
// the negated angle, angles back from R over the whole range (including
// β near 0/360 and α near 360), and the wrapping helpers at their edges.
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "frames.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

static void assert_near(double a, double b, double tol)
{
	if (!(std::fabs(a - b) <= tol)) {
		print_error("%.15g != %.15g (tol %g)\n", a, b, tol);
		fail();
	}
}

static void assert_mat_near(const Eigen::Matrix3d &A, const Eigen::Matrix3d &B, double tol)
{
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			assert_near(A(i, j), B(i, j), tol);
}

static void test_elementary_as_printed(void **state)
{
	(void)state;
	const double a = 0.3, c = std::cos(a), s = std::sin(a);
	Eigen::Matrix3d e1, e2, e3;
	e1 << 1, 0, 0, 0, c, s, 0, -s, c;
	e2 << c, 0, -s, 0, 1, 0, s, 0, c;
	e3 << c, s, 0, -s, c, 0, 0, 0, 1;
	assert_mat_near(R1(a), e1, 1e-15);
	assert_mat_near(R2(a), e2, 1e-15);
	assert_mat_near(R3(a), e3, 1e-15);
	assert_mat_near(R1(a), Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitX()).toRotationMatrix(), 1e-15);
	assert_mat_near(R2(a), Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitY()).toRotationMatrix(), 1e-15);
	assert_mat_near(R3(a), Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-15);
	Eigen::Matrix3d R = rotation_from_angles(0.1, 0.2, 0.3);
	assert_mat_near(R, R3(0.3) * R2(0.2) * R1(0.1), 1e-15);
	assert_near(R.determinant(), 1.0, 1e-14);
	assert_mat_near(R * R.transpose(), Eigen::Matrix3d::Identity(), 1e-14);
}

// angles -> R -> angles over random angles with |β| < 90°.
static void test_round_trip_random(void **state)
{
	(void)state;
	std::mt19937 rng(7);
	std::uniform_real_distribution<double> ua(-kPi, kPi), ub(-1.55, 1.55);
	for (int i = 0; i < 10000; ++i) {
		const double a = ua(rng), b = ub(rng), g = ua(rng);
		Eigen::Vector3d ang = angles_from_rotation(rotation_from_angles(a, b, g));
		assert_near(wrap180(rad2deg(ang(0) - a)), 0, 1e-9);
		assert_near(rad2deg(ang(1) - b), 0, 1e-9);
		assert_near(wrap180(rad2deg(ang(2) - g)), 0, 1e-9);
	}
}

// The paper's extrinsics sit near the wrap: α 358.42°, β 0.51°, and the
// rear scanner's β may come out at 359.9° as easily as 0.1°.
static void test_wrap_cases(void **state)
{
	(void)state;
	const double cases[][3] = {
		{358.4233, 0.5072, 268.9005}, {359.9999, 359.9999, 0.0001}, {0.0001, 0.0001, 359.9999},
		{359.5, 359.2, 180.0}, {1e-9, 360 - 1e-9, 90}, {270.0, 45.0, 359.0}};
	for (const auto &c : cases) {
		Eigen::Matrix3d R = rotation_from_angles(deg2rad(c[0]), deg2rad(c[1]), deg2rad(c[2]));
		Eigen::Vector3d ang = angles_from_rotation(R);
		for (int k = 0; k < 3; ++k) {
			const double got = wrap360(rad2deg(ang(k)));
			assert_true(got >= 0 && got < 360);
			assert_near(wrap180(got - c[k]), 0, 1e-9);
		}
	}
}

static void test_wrap_helpers(void **state)
{
	(void)state;
	assert_near(wrap360(0), 0, 0);
	assert_near(wrap360(360), 0, 0);
	assert_near(wrap360(-1), 359, 1e-12);
	assert_near(wrap360(721), 1, 1e-12);
	assert_near(wrap360(-720), 0, 0);
	// A tiny negative angle must not come back as 360.
	double w = wrap360(-1e-17);
	assert_true(w >= 0 && w < 360);
	assert_near(wrap180(180), 180, 0);
	assert_near(wrap180(-180), 180, 0);
	assert_near(wrap180(181), -179, 1e-12);
	assert_near(wrap180(359.55 - 0.51), -0.96, 1e-9);
	assert_near(wrap180(0.51 - 359.55), 0.96, 1e-9);
	assert_near(wrap180(-540), 180, 0);
	assert_true(std::isnan(wrap360(NAN)));
}

// |R(2,0)| slightly above 1 from rounding must not give NaN.
static void test_asin_clamp(void **state)
{
	(void)state;
	Eigen::Matrix3d R = rotation_from_angles(0.2, kPi / 2, 0.1);
	R(2, 0) = 1.0 + 1e-15;
	Eigen::Vector3d ang = angles_from_rotation(R);
	assert_false(std::isnan(ang(1)));
	assert_near(ang(1), kPi / 2, 1e-12);
}

// Near β = ±90° every digit stays: asin(R(2,0)) would be off by about
// ε/δ (10⁻⁸ rad at δ = 10⁻⁸ rad from 90°, ε the rounding of R(2,0)).  At
// 90° itself only α + γ is defined (α − γ at −90°): the angles found give
// the same R.
static void test_near_gimbal(void **state)
{
	(void)state;
	for (double d : {1e-4, 1e-6, 1e-8, 1e-10})
		for (double sgn : {1.0, -1.0}) {
			const double b = sgn * (kPi / 2 - d);
			const Eigen::Vector3d ang = angles_from_rotation(rotation_from_angles(0.3, b, -1.1));
			assert_near(ang(1) - b, 0, 1e-15);
			assert_near(ang(0), 0.3, 1e-15 / d + 1e-12);
			assert_near(ang(2), -1.1, 1e-15 / d + 1e-12);
		}
	for (double sgn : {1.0, -1.0}) {
		const Eigen::Matrix3d R = rotation_from_angles(0.3, sgn * kPi / 2, -1.1);
		const Eigen::Vector3d ang = angles_from_rotation(R);
		assert_near(ang(1), sgn * kPi / 2, 1e-15);
		assert_near(ang(2), 0, 0);
		assert_mat_near(rotation_from_angles(ang(0), ang(1), ang(2)), R, 1e-15);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_elementary_as_printed),
		cmocka_unit_test(test_round_trip_random),
		cmocka_unit_test(test_wrap_cases),
		cmocka_unit_test(test_wrap_helpers),
		cmocka_unit_test(test_near_gimbal),
		cmocka_unit_test(test_asin_clamp),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
