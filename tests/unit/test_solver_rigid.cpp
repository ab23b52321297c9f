// SPDX-License-Identifier: BSD-2-Clause
// test_solver_rigid.cpp — the rigid transform of core/rigid.hpp: round trips
// Pose -> R -> Pose, matrix, roll-pitch-yaw and quaternion over random
// rotations, near gimbal lock (β near ±90°) and across the angle wrap; an
// independent check of the passive/active relation; the fixed values of the
// elementary cases; composition and inverse identities; and matrices that
// are not rigid transforms refused.
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "frames.hpp"
#include "rigid.hpp"
#include "solver_fixture.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

#include "solver_asserts.hpp"

using namespace lmscal;

static double max_abs_diff(const Eigen::MatrixXd &a, const Eigen::MatrixXd &b)
{
	return (a - b).cwiseAbs().maxCoeff();
}

static Eigen::Matrix3d rot(const Pose &p)
{
	return Rigid3d::from_pose(p).rotation();
}

// Random poses, angles anywhere in [0, 360) and translations of a van.
struct PoseGen {
	std::mt19937_64 rng;
	std::uniform_real_distribution<double> ang{0.0, 360.0}, pos{-5.0, 5.0};
	explicit PoseGen(uint64_t seed) : rng(seed) {}
	Pose operator()() { return fixture_pose(pos(rng), pos(rng), pos(rng), ang(rng), ang(rng), ang(rng)); }
};

static void test_rpy_round_trip_random(void **state)
{
	(void)state;
	PoseGen gen(20261214);
	double worst = 0;
	for (int i = 0; i < 100000; i++) {
		const Eigen::Matrix3d R = rot(gen());
		const Eigen::Vector3d rpy = rpy_from_rotation(R);
		assert_true(rpy[1] >= -kPi / 2 && rpy[1] <= kPi / 2);
		const double e = max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]), R);
		worst = std::max(worst, e);
	}
	std::printf("worst |R - R(rpy(R))| over 1e5 random poses: %.3g\n", worst);
	assert_true(worst < 1e-12);
}

// Passive R1(α) is the active rotation by −α, so R3(γ)R2(β)R1(α) =
// Rz(−γ)Ry(−β)Rx(−α): when cos β > 0 the rpy are (−α, −β, −γ) mod 2π.  An
// independent check that the extraction is not merely self-consistent.
static void test_rpy_matches_passive_relation(void **state)
{
	(void)state;
	std::mt19937_64 rng(7);
	std::uniform_real_distribution<double> ang(-179.0, 179.0), tilt(-89.0, 89.0);
	for (int i = 0; i < 10000; i++) {
		Pose p;
		p.alpha_deg = ang(rng);
		p.beta_deg = tilt(rng);
		p.gamma_deg = ang(rng);
		const Eigen::Vector3d rpy = Rigid3d::from_pose(p).rpy();
		assert_near(wrap180(rad2deg(rpy[0]) + p.alpha_deg), 0, 1e-9, "roll = -alpha");
		assert_near(wrap180(rad2deg(rpy[1]) + p.beta_deg), 0, 1e-9, "pitch = -beta");
		assert_near(wrap180(rad2deg(rpy[2]) + p.gamma_deg), 0, 1e-9, "yaw = -gamma");
	}
	// And the elementary cases against their matrices of docs/method.md §3.
	Pose a;
	a.alpha_deg = 30;
	const Eigen::Matrix3d R = rot(a);
	assert_near(R(1, 2), std::sin(deg2rad(30)), 1e-15, "R1(30 deg)(1,2)");   // R1 row 2: (0, cos, sin)
	assert_near(rpy_from_rotation(R)[0], deg2rad(-30), 1e-15, "roll of R1(30 deg)");
}

static void test_rpy_gimbal_lock(void **state)
{
	(void)state;
	for (double beta : {90.0, 270.0, 89.9999999, -90.0000001}) {
		for (double alpha : {0.0, 17.0, 123.0}) {
			Pose p;
			p.alpha_deg = alpha;
			p.beta_deg = beta;
			p.gamma_deg = 41.0;
			const Eigen::Matrix3d R = rot(p);
			const Eigen::Vector3d rpy = rpy_from_rotation(R);
			assert_true(max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]), R) < 1e-12);
			assert_near(std::fabs(rpy[1]), kPi / 2, 1e-6, "|pitch| at lock");
		}
	}
}

// The quaternion against the matrix over many random poses: the matrix it
// rebuilds, its unit norm, w >= 0, and Eigen-independent agreement with the
// rotation's axis and angle on a simple case.
static void test_quaternion_random(void **state)
{
	(void)state;
	PoseGen gen(20261217);
	double worst = 0;
	for (int i = 0; i < 100000; i++) {
		const Eigen::Matrix3d R = rot(gen());
		const Eigen::Vector4d q = quaternion_from_rotation(R);
		assert_true(q[3] >= 0);
		assert_near(q.norm(), 1, 1e-15, "|q|");
		worst = std::max(worst, max_abs_diff(rotation_from_quaternion(q), R));
	}
	std::printf("worst |R - R(q(R))| over 1e5 random poses: %.3g\n", worst);
	assert_true(worst < 1e-12);
	// γ alone: R3(γ) is the active rotation by −γ about Z, so
	// q = (0, 0, −sin(γ/2), cos(γ/2)) up to the sign that makes w >= 0.
	Pose p;
	p.gamma_deg = 30;
	const Eigen::Vector4d q = Rigid3d::from_pose(p).quaternion();
	assert_near(q[0], 0, 1e-16, "qx");
	assert_near(q[1], 0, 1e-16, "qy");
	assert_near(q[2], -std::sin(deg2rad(15)), 1e-15, "qz");
	assert_near(q[3], std::cos(deg2rad(15)), 1e-15, "qw");
}

// Pose -> Rigid3d -> Pose gives the angles back, in [0, 360), where they
// are unique: |β| < 90°.  Elsewhere (α + 180°, 180° − β, γ + 180°) is the
// same rotation, and the round trip must give the same matrix.
static void test_pose_round_trip_random(void **state)
{
	(void)state;
	PoseGen gen(20261225);
	double worst_deg = 0, worst_R = 0;
	for (int i = 0; i < 100000; i++) {
		const Pose p = gen();
		const Rigid3d T = Rigid3d::from_pose(p);
		const Pose q = T.pose();
		assert_true(q.x_m == p.x_m && q.y_m == p.y_m && q.z_m == p.z_m);
		for (double a : {q.alpha_deg, q.beta_deg, q.gamma_deg})
			assert_true(a >= 0 && a < 360);
		// Near gimbal lock: test_pose_near_gimbal_lock.
		if (std::fabs(std::cos(deg2rad(p.beta_deg))) < 1e-3)
			continue;
		worst_R = std::max(worst_R, max_abs_diff(rot(q), T.rotation()));
		if (std::cos(deg2rad(p.beta_deg)) < 0.01)
			continue;
		for (int k = 3; k < 6; k++)
			worst_deg = std::max(worst_deg, std::fabs(wrap180(pose_param(q, k) - pose_param(p, k))));
	}
	std::printf("Pose round trip over 1e5 random poses: worst angle %.3g deg, worst |dR| %.3g\n",
		    worst_deg, worst_R);
	assert_true(worst_deg < 1e-9);
	assert_true(worst_R < 1e-12);
}

// The angle wrap: angles just below 360° and just above 0° come back on the
// same side of the wrap, inside [0, 360); negative and > 360° inputs
// describe the same transform as their wrapped values.
static void test_pose_wrap(void **state)
{
	(void)state;
	const double cases[][3] = {{358.4226, 0.5101, 268.7934}, {359.9999, 359.9999, 0.0001},
				   {0.0001, 0.0001, 359.9999}, {1e-9, 360 - 1e-9, 90}, {-0.5, -1.25, -90},
				   {720.5, 361.0, 1080.25}};
	for (const auto &c : cases) {
		const Pose p = fixture_pose(2.4884, 0, -0.6819, c[0], c[1], c[2]);
		const Pose q = Rigid3d::from_pose(p).pose();
		for (int k = 3; k < 6; k++) {
			const double got = pose_param(q, k);
			assert_true(got >= 0 && got < 360);
			assert_near(wrap180(got - c[k - 3]), 0, 1e-9, "wrapped angle");
		}
	}
	// Angles a full turn apart are the same rotation to rounding.
	const Pose a = fixture_pose(0, 0, 0, 10, 20, 30), b = fixture_pose(0, 0, 0, 370, -340, 390);
	assert_true(max_abs_diff(rot(a), rot(b)) < 1e-15);
}

// Near gimbal lock the §3 angles are ill-conditioned: β = asin(R(2,0))
// loses digits as cos β -> 0, and α, γ come from terms of size cos β.  The
// matrix rebuilt from the pose stays within 1e-8 all the way, within 1e-12
// while cos β >= 1e-3 (β up to 89.94°); roll-pitch-yaw and the quaternion,
// taken from the matrix without asin, stay within 1e-12 throughout.
static void test_pose_near_gimbal_lock(void **state)
{
	(void)state;
	std::mt19937_64 rng(90);
	std::uniform_real_distribution<double> ang(0.0, 360.0);
	for (double off : {1.0, 0.1, 1e-2, 1e-4, 1e-6, 1e-8, 0.0}) {
		double worst = 0, worst_rpy = 0, worst_q = 0;
		for (double lock : {90.0, -90.0, 270.0}) {
			for (int i = 0; i < 2000; i++) {
				const double beta = lock > 0 ? lock - off : lock + off;
				const Rigid3d T = Rigid3d::from_pose(fixture_pose(0, 0, 0, ang(rng), beta, ang(rng)));
				const Pose q = T.pose();
				assert_true(std::isfinite(q.alpha_deg) && std::isfinite(q.beta_deg) &&
					    std::isfinite(q.gamma_deg));
				worst = std::max(worst, max_abs_diff(rot(q), T.rotation()));
				const Eigen::Vector3d rpy = T.rpy();
				worst_rpy = std::max(worst_rpy, max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
									     T.rotation()));
				worst_q = std::max(worst_q, max_abs_diff(rotation_from_quaternion(T.quaternion()),
									 T.rotation()));
			}
		}
		std::printf("beta %g deg from lock: |dR| via pose %.3g, via rpy %.3g, via quaternion %.3g\n", off,
			    worst, worst_rpy, worst_q);
		assert_true(worst < (std::sin(deg2rad(off)) >= 1e-3 ? 1e-12 : 1e-8));
		assert_true(worst_rpy < 1e-12);
		assert_true(worst_q < 1e-12);
	}
}

// Matrix -> Rigid3d -> matrix is exact; the matrix of a pose is [R t; 0 1];
// roll-pitch-yaw and quaternion forms rebuild the same transform.
static void test_matrix_rpy_quaternion_round_trips(void **state)
{
	(void)state;
	PoseGen gen(4);
	for (int i = 0; i < 20000; i++) {
		const Pose p = gen();
		const Rigid3d T = Rigid3d::from_pose(p);
		const Eigen::Matrix4d M = T.matrix();
		assert_true(M.row(3) == Eigen::RowVector4d(0, 0, 0, 1));
		assert_true((M.topLeftCorner<3, 3>() == T.rotation()));
		assert_true(M(0, 3) == p.x_m && M(1, 3) == p.y_m && M(2, 3) == p.z_m);
		const Rigid3d Tm = Rigid3d::from_matrix(M);
		assert_true(Tm.matrix() == M);
		const Rigid3d Tr = Rigid3d::from_rpy(T.rpy(), T.translation());
		const Rigid3d Tq = Rigid3d::from_quaternion(T.quaternion(), T.translation());
		assert_true(max_abs_diff(Tr.matrix(), M) < 1e-12);
		assert_true(max_abs_diff(Tq.matrix(), M) < 1e-12);
		// Pose of the rebuilt transforms: the same rotation again.
		assert_true(max_abs_diff(rot(Tq.pose()), T.rotation()) < 1e-12 ||
			    std::fabs(std::cos(deg2rad(p.beta_deg))) < 1e-3);
		// The quaternion of the rebuilt rotation is the same unit
		// quaternion (same sign: w >= 0).
		assert_true(max_abs_diff(Tq.quaternion(), T.quaternion()) < 1e-12 || T.quaternion()[3] < 1e-6);
	}
}

// The worked example (docs/method.md §9): the export's numbers for the rear
// scanner's extrinsics, the point 201 at (0, −0.063, 0) in the scanner frame.
static void test_worked_example_values(void **state)
{
	(void)state;
	const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(fixture_pose(2.4884, 0.0, -0.6819, 358.4226, 0.5101, 268.7934));
	const Eigen::Vector3d p_vehicle = vehicle_T_scanner * Eigen::Vector3d(0, -0.063, 0);
	const Eigen::Vector4d h = vehicle_T_scanner.matrix() * Eigen::Vector4d(0, -0.063, 0, 1);
	assert_true(max_abs_diff(p_vehicle, h.head<3>()) < 1e-15);
	// Scanner −y is the vehicle's x to within the small tilts (γ ≈ 270°).
	assert_near(p_vehicle.x(), 2.4884 + 0.063, 2e-4, "201 vehicle x");
	// (roll, pitch, yaw) = (−α, −β, −γ) mod 360° since cos β > 0.
	const Eigen::Vector3d rpy = vehicle_T_scanner.rpy();
	assert_near(wrap180(rad2deg(rpy[0]) + 358.4226), 0, 1e-10, "roll");
	assert_near(wrap180(rad2deg(rpy[1]) + 0.5101), 0, 1e-10, "pitch");
	assert_near(wrap180(rad2deg(rpy[2]) + 268.7934), 0, 1e-10, "yaw");
}

// (a·b)·c = a·(b·c), T·T⁻¹ = T⁻¹·T = identity, (a·b)⁻¹ = b⁻¹·a⁻¹, and the
// product applied to a point is the two applied in turn, as with matrices.
static void test_composition_inverse(void **state)
{
	(void)state;
	PoseGen gen(11);
	std::uniform_real_distribution<double> pos(-50.0, 50.0);
	const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
	assert_true(Rigid3d().matrix() == I);
	for (int i = 0; i < 20000; i++) {
		const Rigid3d a = Rigid3d::from_pose(gen()), b = Rigid3d::from_pose(gen()), c = Rigid3d::from_pose(gen());
		const Eigen::Vector3d p(pos(gen.rng), pos(gen.rng), pos(gen.rng));
		assert_true(max_abs_diff(((a * b) * c).matrix(), (a * (b * c)).matrix()) < 1e-13);
		assert_true(max_abs_diff((a * a.inverse()).matrix(), I) < 1e-14);
		assert_true(max_abs_diff((a.inverse() * a).matrix(), I) < 1e-14);
		assert_true(max_abs_diff((a * b).inverse().matrix(), (b.inverse() * a.inverse()).matrix()) < 1e-13);
		assert_true(max_abs_diff((a * b).matrix(), a.matrix() * b.matrix()) < 1e-14);
		assert_true(max_abs_diff(a.inverse().matrix(), a.matrix().inverse()) < 1e-13);
		assert_true(((a * b) * p - a * (b * p)).norm() < 1e-12);
		assert_true((a.inverse() * (a * p) - p).norm() < 1e-12);
		assert_true(max_abs_diff((a * Rigid3d() * a.inverse() * Rigid3d() * b).matrix(), b.matrix()) < 1e-13);
	}
}

// A 4×4 matrix that is not a rigid transform is refused: a wrong last row,
// a scale, a shear, a reflection.
static void test_from_matrix_refuses(void **state)
{
	(void)state;
	const Eigen::Matrix4d good = Rigid3d::from_pose(fixture_pose(1, 2, 3, 10, 20, 30)).matrix();
	Eigen::Matrix4d bad[4] = {good, good, good, good};
	bad[0](3, 0) = 1e-3;
	bad[1].topLeftCorner<3, 3>() *= 1.001;
	bad[2](0, 1) += 1e-6;
	bad[3].col(0) = -bad[3].col(0);
	bad[3](3, 0) = 0;
	for (const Eigen::Matrix4d &m : bad) {
		bool threw = false;
		try {
			Rigid3d::from_matrix(m);
		} catch (const std::invalid_argument &) {
			threw = true;
		}
		assert_true(threw);
	}
	Rigid3d::from_matrix(good);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rpy_round_trip_random),
		cmocka_unit_test(test_rpy_matches_passive_relation),
		cmocka_unit_test(test_rpy_gimbal_lock),
		cmocka_unit_test(test_quaternion_random),
		cmocka_unit_test(test_pose_round_trip_random),
		cmocka_unit_test(test_pose_wrap),
		cmocka_unit_test(test_pose_near_gimbal_lock),
		cmocka_unit_test(test_matrix_rpy_quaternion_round_trips),
		cmocka_unit_test(test_worked_example_values),
		cmocka_unit_test(test_composition_inverse),
		cmocka_unit_test(test_from_matrix_refuses),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
