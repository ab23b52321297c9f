// test_solver_export.cpp — the extrinsics exports: METHOD.md angles -> matrix
// -> roll-pitch-yaw -> matrix round trips over many random poses (1e-12),
// gimbal lock, an independent check of the passive/active relation, the
// direction of the transform on the worked example, and each text format
// read back into the same numbers.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.hpp"
#include "export.hpp"
#include "frames.hpp"
#include "run_command.hpp"
#include "solver_fixture.hpp"
#include "store.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

static double max_abs_diff(const Eigen::MatrixXd &a, const Eigen::MatrixXd &b)
{
	return (a - b).cwiseAbs().maxCoeff();
}

static void assert_near(double a, double b, double tol)
{
	if (!(std::fabs(a - b) <= tol)) {
		std::fprintf(stderr, "%.17g != %.17g (tol %g)\n", a, b, tol);
		fail();
	}
}

static void test_rpy_round_trip_random(void **state)
{
	(void)state;
	std::mt19937_64 rng(20261214);
	std::uniform_real_distribution<double> ang(0.0, 360.0);
	double worst = 0;
	for (int i = 0; i < 100000; i++) {
		Pose p;
		p.alpha_deg = ang(rng);
		p.beta_deg = ang(rng);
		p.gamma_deg = ang(rng);
		const Eigen::Matrix3d R = pose_rotation(p);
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
		const Eigen::Vector3d rpy = rpy_from_rotation(pose_rotation(p));
		assert_near(wrap180(rad2deg(rpy[0]) + p.alpha_deg), 0, 1e-9);
		assert_near(wrap180(rad2deg(rpy[1]) + p.beta_deg), 0, 1e-9);
		assert_near(wrap180(rad2deg(rpy[2]) + p.gamma_deg), 0, 1e-9);
	}
	// And the elementary cases against their matrices of METHOD.md §3.
	Pose a;
	a.alpha_deg = 30;
	const Eigen::Matrix3d R = pose_rotation(a);
	assert_near(R(1, 2), std::sin(deg2rad(30)), 1e-15);   // R1 row 2: (0, cos, sin)
	assert_near(rpy_from_rotation(R)[0], deg2rad(-30), 1e-15);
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
			const Eigen::Matrix3d R = pose_rotation(p);
			const Eigen::Vector3d rpy = rpy_from_rotation(R);
			assert_true(max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]), R) < 1e-12);
			assert_near(std::fabs(rpy[1]), kPi / 2, 1e-6);
		}
	}
}

// The export is scanner -> vehicle: the feature point 201 in scanner
// coordinates, mapped by the exported matrix, lands where the TS saw it
// (taken into the vehicle frame with vehicle -> TS), within the residual
// (5.5 mm) plus the rounding of the paper's printed values.
static void test_matrix_direction_worked_example(void **state)
{
	(void)state;
	const SolveResult r = fixture_result();
	const Eigen::Matrix4d T = pose_matrix(r.extrinsics.value);
	const Eigen::Vector4d p_scanner(0, -0.063, 0, 1);
	const Eigen::Vector3d p_vehicle = (T * p_scanner).head<3>();
	const Eigen::Matrix3d R_vt = pose_rotation(r.vehicle_to_ts.value);
	const Eigen::Vector3d t_vt(r.vehicle_to_ts.value.x_m, r.vehicle_to_ts.value.y_m,
				   r.vehicle_to_ts.value.z_m);
	const Eigen::Vector3d p_ts(4.2684, 1.3639, -0.6078);
	const Eigen::Vector3d from_ts = R_vt.transpose() * (p_ts - t_vt);
	std::printf("201 in vehicle frame: via extrinsics (%.4f %.4f %.4f), via TS (%.4f %.4f %.4f)\n",
		    p_vehicle[0], p_vehicle[1], p_vehicle[2], from_ts[0], from_ts[1], from_ts[2]);
	assert_true((p_vehicle - from_ts).norm() < 0.010);
	// The inverse transform would be far off.
	const Eigen::Vector3d wrong = T.topLeftCorner<3, 3>().transpose() *
				      (Eigen::Vector3d(0, -0.063, 0) - T.topRightCorner<3, 1>());
	assert_true((wrong - from_ts).norm() > 1.0);
	assert_near(T(3, 3), 1, 0);
	assert_near(T(3, 0), 0, 0);
}

static std::vector<double> numbers_in(const std::string &s)
{
	std::vector<double> out;
	std::istringstream in(s);
	std::string w;
	while (in >> w) {
		char *end = nullptr;
		const double v = std::strtod(w.c_str(), &end);
		if (end != w.c_str() && *end == '\0')
			out.push_back(v);
	}
	return out;
}

static std::string attr(const std::string &xml, const std::string &name)
{
	const size_t a = xml.find(name + "=\"");
	assert_true(a != std::string::npos);
	const size_t b = xml.find('"', a + name.size() + 2);
	return xml.substr(a + name.size() + 2, b - a - name.size() - 2);
}

static void test_formats_read_back(void **state)
{
	(void)state;
	SolveResult r = fixture_result();
	r.version = 4;
	const Eigen::Matrix4d T = pose_matrix(r.extrinsics.value);

	// matrix: 4 rows of 4, row-major.
	const std::vector<double> m = numbers_in(export_text(r, ExportFormat::Matrix, "vehicle", "rear"));
	assert_int_equal(m.size(), 16);
	for (int i = 0; i < 16; i++)
		assert_near(m[i], T(i / 4, i % 4), 1e-14);

	// URDF: origin xyz + rpy rebuild the matrix.
	const std::string urdf = export_text(r, ExportFormat::Urdf, "base_link", "rear_laser");
	assert_true(urdf.find("<joint name=\"base_link_to_rear_laser\" type=\"fixed\">") == 0);
	assert_true(urdf.find("<parent link=\"base_link\"/>") != std::string::npos);
	assert_true(urdf.find("<child link=\"rear_laser\"/>") != std::string::npos);
	const std::vector<double> xyz = numbers_in(attr(urdf, "xyz"));
	const std::vector<double> rpy = numbers_in(attr(urdf, "rpy"));
	assert_int_equal(xyz.size(), 3);
	assert_int_equal(rpy.size(), 3);
	assert_near(xyz[0], 2.4884, 0);
	assert_near(xyz[2], -0.6819, 0);
	assert_true(max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]), T.topLeftCorner<3, 3>()) < 1e-14);

	// ROS: x y z yaw pitch roll parent child.
	const std::string ros = export_text(r, ExportFormat::Ros, "vehicle", "rear");
	const std::vector<double> rv = numbers_in(ros);
	assert_int_equal(rv.size(), 6);
	assert_near(rv[0], 2.4884, 0);
	assert_near(rv[3], rpy[2], 0);
	assert_near(rv[5], rpy[0], 0);
	const std::string tail = " vehicle rear\n";
	assert_true(ros.size() > tail.size() && ros.compare(ros.size() - tail.size(), tail.size(), tail) == 0);
	assert_true(max_abs_diff(rotation_from_rpy(rv[5], rv[4], rv[3]), T.topLeftCorner<3, 3>()) < 1e-14);

	// JSON: the pose in the contract's form plus the matrix.
	const nlohmann::json j = nlohmann::json::parse(export_text(r, ExportFormat::Json, "vehicle", "rear"));
	assert_near(j["extrinsics"]["gamma"].get<double>(), 268.7934, 1e-12);
	assert_near(j["extrinsics"]["sigma"]["x"].get<double>(), 0.0062, 0);
	assert_near(j["matrix"][1][2].get<double>(), T(1, 2), 0);
	assert_int_equal(j["version"].get<int>(), 4);

	// YAML: the keys a reader looks for.
	const std::string y = export_text(r, ExportFormat::Yaml, "vehicle", "rear");
	for (const char *k : {"scanner: rear\n", "version: 4\n", "parent_frame: vehicle\n",
			      "translation_m: {x: 2.4884, y: 0, z: -0.6819}", "gamma: 268.7934",
			      "flagged: false\n"})
		if (y.find(k) == std::string::npos) {
			std::fprintf(stderr, "missing '%s' in\n%s", k, y.c_str());
			fail();
		}

	// Frame names that would break the XML or YAML are refused.
	bool threw = false;
	try {
		export_text(r, ExportFormat::Urdf, "a\"b", "rear");
	} catch (const std::invalid_argument &) {
		threw = true;
	}
	assert_true(threw);
	threw = false;
	try {
		export_format_parse("xml");
	} catch (const std::invalid_argument &e) {
		threw = std::strstr(e.what(), "xml") != nullptr;
	}
	assert_true(threw);
}

static int run_export(std::vector<std::string> args, std::string *out)
{
	return run_command(cmd_export, std::move(args), out);
}

static void test_cmd_export(void **state)
{
	(void)state;
	char tmpl[] = "/tmp/test_solver_export_d_XXXXXX";
	const std::string dir = mkdtemp(tmpl);
	SolveResult a = fixture_result();
	store_save(dir, a);
	SolveResult b = fixture_result();
	b.extrinsics.value.x_m = 2.5;
	b.flagged = true;
	store_save(dir, b);
	std::string out;
	// Default: current (v1, since v2 is flagged), YAML.
	assert_int_equal(run_export({"--store", dir, "--scanner", "rear"}, &out), 0);
	assert_true(out.find("version: 1\n") != std::string::npos);
	assert_int_equal(run_export({"--store", dir, "--scanner", "rear", "v2", "--format", "matrix"}, &out), 0);
	assert_near(numbers_in(out)[3], 2.5, 0);
	assert_int_equal(run_export({"--store", dir, "--scanner", "rear", "--format", "pdf"}, &out), kExitUsage);
	assert_int_equal(run_export({"--store", dir, "--scanner", "rear", "5"}, &out), kExitError);
	const std::string cmd = "rm -rf '" + dir + "'";
	assert_int_equal(std::system(cmd.c_str()), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rpy_round_trip_random),
		cmocka_unit_test(test_rpy_matches_passive_relation),
		cmocka_unit_test(test_rpy_gimbal_lock),
		cmocka_unit_test(test_matrix_direction_worked_example),
		cmocka_unit_test(test_formats_read_back),
		cmocka_unit_test(test_cmd_export),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
