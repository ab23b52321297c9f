// SPDX-License-Identifier: BSD-2-Clause
// test_solver_export.cpp — the extrinsics exports: the direction of the
// transform on the worked example, and each text format read back into the
// same numbers.  The conversions themselves (matrix, roll-pitch-yaw,
// quaternion) are tested in test_solver_rigid.cpp.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "export.hpp"
#include "rigid.hpp"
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

// The export is scanner -> vehicle: the feature point 201 in scanner
// coordinates, mapped by the exported matrix, lands where the TS saw it
// (taken into the vehicle frame with vehicle -> TS), within the residual
// (5.5 mm) plus the rounding of the paper's printed values.
static void test_matrix_direction_worked_example(void **state)
{
	(void)state;
	const SolveResult r = fixture_result();
	const Eigen::Matrix4d T = Rigid3d::from_pose(r.extrinsics.value).matrix();
	const Eigen::Vector4d p_scanner(0, -0.063, 0, 1);
	const Eigen::Vector3d p_vehicle = (T * p_scanner).head<3>();
	const Rigid3d vehicle_T_ts = Rigid3d::from_pose(r.vehicle_to_ts.value).inverse();
	const Eigen::Vector3d p_ts(4.2684, 1.3639, -0.6078);
	const Eigen::Vector3d from_ts = vehicle_T_ts * p_ts;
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
	const Eigen::Matrix4d T = Rigid3d::from_pose(r.extrinsics.value).matrix();

	const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
	// matrix: 4 rows of 4, row-major, each number reads back as the same double.
	const std::vector<double> m = numbers_in(export_text(r, ExportFormat::Matrix, "vehicle", "rear"));
	assert_int_equal(m.size(), 16);
	for (int i = 0; i < 16; i++)
		assert_near(m[i], T(i / 4, i % 4), 0);

	// URDF: a <robot> with both links; origin xyz + rpy rebuild the matrix.
	const std::string urdf = export_text(r, ExportFormat::Urdf, "base_link", "rear_laser");
	assert_true(urdf.find("<?xml version=\"1.0\"?>\n") == 0);
	assert_true(urdf.find("<robot name=\"lmscal_rear_laser\">") != std::string::npos);
	assert_true(urdf.find("<link name=\"base_link\"/>") != std::string::npos);
	assert_true(urdf.find("<link name=\"rear_laser\"/>") != std::string::npos);
	assert_true(urdf.find("<joint name=\"base_link_to_rear_laser\" type=\"fixed\">") != std::string::npos);
	assert_true(urdf.find("<parent link=\"base_link\"/>") != std::string::npos);
	assert_true(urdf.find("<child link=\"rear_laser\"/>") != std::string::npos);
	assert_true(urdf.find("</robot>\n") == urdf.size() - 9);
	const std::vector<double> xyz = numbers_in(attr(urdf, "xyz"));
	const std::vector<double> rpy = numbers_in(attr(urdf, "rpy"));
	assert_int_equal(xyz.size(), 3);
	assert_int_equal(rpy.size(), 3);
	assert_near(xyz[0], 2.4884, 0);
	assert_near(xyz[2], -0.6819, 0);
	assert_true(max_abs_diff(rotation_from_rpy(rpy[0], rpy[1], rpy[2]), R) < 1e-12);

	// ROS 2: named arguments, translation and a quaternion.
	const std::string ros = export_text(r, ExportFormat::Ros, "vehicle", "rear");
	assert_true(ros.find("ros2 run tf2_ros static_transform_publisher ") == 0);
	auto arg = [&](const std::string &name) {
		const size_t a = ros.find(" --" + name + " ");
		assert_true(a != std::string::npos);
		const size_t b = a + name.size() + 4;
		return ros.substr(b, ros.find_first_of(" \n", b) - b);
	};
	assert_near(std::strtod(arg("x").c_str(), nullptr), 2.4884, 0);
	assert_near(std::strtod(arg("y").c_str(), nullptr), 0, 0);
	assert_near(std::strtod(arg("z").c_str(), nullptr), -0.6819, 0);
	const Eigen::Vector4d q_ros(std::strtod(arg("qx").c_str(), nullptr), std::strtod(arg("qy").c_str(), nullptr),
				    std::strtod(arg("qz").c_str(), nullptr), std::strtod(arg("qw").c_str(), nullptr));
	assert_near(q_ros.norm(), 1, 1e-15);
	assert_true(max_abs_diff(rotation_from_quaternion(q_ros), R) < 1e-12);
	assert_true(arg("frame-id") == "vehicle");
	assert_true(arg("child-frame-id") == "rear");
	assert_true(ros.back() == '\n' && ros.find('\n') == ros.size() - 1);

	// JSON: the pose in the contract's form plus the matrix, rpy and quaternion.
	const nlohmann::json j = nlohmann::json::parse(export_text(r, ExportFormat::Json, "vehicle", "rear"));
	assert_near(j["extrinsics"]["gamma"].get<double>(), 268.7934, 1e-12);
	assert_near(j["extrinsics"]["sigma"]["x"].get<double>(), 0.0062, 0);
	Eigen::Matrix4d Tj;
	for (int i = 0; i < 16; i++)
		Tj(i / 4, i % 4) = j["matrix"][i / 4][i % 4].get<double>();
	assert_true(max_abs_diff(Tj, T) == 0);
	const Eigen::Vector4d q_json(j["quaternion"]["x"].get<double>(), j["quaternion"]["y"].get<double>(),
				     j["quaternion"]["z"].get<double>(), j["quaternion"]["w"].get<double>());
	assert_true(max_abs_diff(rotation_from_quaternion(q_json), R) < 1e-12);
	assert_true(max_abs_diff(q_json, q_ros) == 0);
	assert_true(max_abs_diff(rotation_from_rpy(j["rpy"]["roll"].get<double>(), j["rpy"]["pitch"].get<double>(),
						   j["rpy"]["yaw"].get<double>()), R) < 1e-12);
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

	{
		// YAML's quaternion and rotation rows against the matrix.
		const size_t qa = y.find("quaternion: {");
		assert_true(qa != std::string::npos);
		std::string ql = y.substr(qa, y.find('}', qa) - qa);
		for (char &c : ql)
			if (c == ',' || c == '{' || c == ':')
				c = ' ';
		const std::vector<double> qv = numbers_in(ql);
		assert_int_equal(qv.size(), 4);
		assert_true(max_abs_diff(rotation_from_quaternion(Eigen::Vector4d(qv[0], qv[1], qv[2], qv[3])), R) < 1e-12);
		std::string rows = y.substr(y.find("rotation:\n"));
		for (char &c : rows)
			if (c == ',' || c == '[' || c == ']')
				c = ' ';
		const std::vector<double> rv = numbers_in(rows);
		assert_int_equal(rv.size(), 9);
		for (int i = 0; i < 9; i++)
			assert_near(rv[i], R(i / 3, i % 3), 0);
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
		export_text(r, ExportFormat::Urdf, "rear", "rear");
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

// check_urdf (Debian liburdfdom-tools) parses the URDF export as a robot
// with the two links joined.
static void test_urdf_check_urdf(void **state)
{
	(void)state;
	if (std::system("command -v check_urdf >/dev/null 2>&1") != 0) {
		std::printf("SKIP: check_urdf not installed (Debian package liburdfdom-tools)\n");
		skip();
	}
	SolveResult r = fixture_result();
	r.version = 3;
	char path[] = "/tmp/test_solver_export_urdf_XXXXXX";
	const int fd = mkstemp(path);
	assert_true(fd >= 0);
	const std::string urdf = export_text(r, ExportFormat::Urdf, "base_link", "rear_laser");
	assert_int_equal(write(fd, urdf.data(), urdf.size()), (ssize_t)urdf.size());
	close(fd);
	const std::string out_path = std::string(path) + ".out";
	const int rc = std::system(("check_urdf '" + std::string(path) + "' >'" + out_path + "' 2>&1").c_str());
	std::string out;
	if (std::FILE *f = std::fopen(out_path.c_str(), "r")) {
		char b[512];
		size_t n;
		while ((n = std::fread(b, 1, sizeof b, f)) > 0)
			out.append(b, n);
		std::fclose(f);
	}
	std::printf("%s", out.c_str());
	unlink(path);
	unlink(out_path.c_str());
	assert_int_equal(rc, 0);
	assert_true(out.find("root Link: base_link has 1 child(ren)") != std::string::npos);
	assert_true(out.find("child(1):  rear_laser") != std::string::npos);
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
		cmocka_unit_test(test_matrix_direction_worked_example),
		cmocka_unit_test(test_formats_read_back),
		cmocka_unit_test(test_urdf_check_urdf),
		cmocka_unit_test(test_cmd_export),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
