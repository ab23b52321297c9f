// SPDX-License-Identifier: BSD-2-Clause
// test_solver_van.cpp — every scanner of a van in one solve (lmscal solve
// without --scanner): from coordinate files, three scanners solved together
// get exactly what three separate solves give, and their joint covariance
// holds those sigmas on its diagonal; from raw two-face surveys of two
// scanners, the joint sigmas cover the errors and the spread of the
// difference between the scanners matches the sigma the correlations give.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "error.hpp"
#include "frames.hpp"
#include "network.hpp"
#include "report_van.hpp"
#include "result_json.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"
#include "vehicle.hpp"

#include "network_fixture.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

#include "solver_asserts.hpp"

// A second and third scanner on the van (left and right, looking sideways),
// each with its feature point and five spheres, in the scene's TS frame.
struct Mounted {
	std::string name, feature_id;
	Eigen::Matrix3d R_CS;
	Eigen::Vector3d t_CS;
	std::vector<std::string> ids;        // feature first
	std::vector<Eigen::Vector3d> p_S;
};

static Mounted mount(Scene &sc, const std::string &name, int base, double gamma_deg, const Eigen::Vector3d &t)
{
	Mounted m;
	m.name = name;
	m.feature_id = std::to_string(base);
	m.R_CS = rotation_from_angles(deg2rad(0.4), deg2rad(-0.3), deg2rad(gamma_deg));
	m.t_CS = t;
	m.p_S.emplace_back(0, -0.063, 0);
	const double xs[5] = {-2.4, -1.1, 0.6, 1.5, 2.6}, zs[5] = {-1.3, -0.7, -1.1, -0.6, -1.4};
	for (int i = 0; i < 5; ++i)
		m.p_S.emplace_back(xs[i], 0.03, zs[i]);
	for (size_t i = 0; i < m.p_S.size(); ++i) {
		m.ids.push_back(std::to_string(base + (int)i));
		sc.ids.push_back(m.ids.back());
		sc.xyz.push_back(sc.O + sc.R_TC * (m.t_CS + m.R_CS * m.p_S[i]));
	}
	return m;
}

static std::vector<Mounted> van(Scene &sc)
{
	// The scene's own scanner (feature 201, spheres 202-209) is "rear".
	Mounted rear;
	rear.name = "rear";
	rear.feature_id = "201";
	rear.R_CS = sc.R_CS;
	rear.t_CS = sc.t_CS;
	for (size_t i = 6; i < sc.ids.size(); ++i) {
		rear.ids.push_back(sc.ids[i]);
		rear.p_S.push_back(sc.p_S[i - 6]);
	}
	std::vector<Mounted> v{rear};
	v.push_back(mount(sc, "left", 301, 0.0, Eigen::Vector3d(1.1, 0.9, -0.4)));
	v.push_back(mount(sc, "right", 401, 180.0, Eigen::Vector3d(1.1, -0.9, -0.4)));
	return v;
}

// The files a crew brings back: the vehicle file naming the three scanners,
// the survey as coordinates (noisy), the daemon's log with every scanner's
// fixes (noisy).
static void test_van_equals_separate_solves(void **state)
{
	(void)state;
	Scene sc = make_scene();
	const std::vector<Mounted> scanners = van(sc);
	std::mt19937 rng(3);
	std::normal_distribution<double> g(0, 1);
	std::string veh = "heading: platform\nprecision:\n  ts_sigma_m: 0.001\nscanners:\n";
	for (const Mounted &m : scanners) {
		char buf[200];
		std::snprintf(buf, sizeof buf, "  - name: %s\n    feature_id: \"%s\"\n    feature_xyz_m: [0, -0.063, 0]\n",
			      m.name.c_str(), m.feature_id.c_str());
		veh += buf;
	}
	std::string survey = "id,x,y,z\n";
	for (size_t i = 0; i < sc.ids.size(); ++i) {
		char buf[160];
		std::snprintf(buf, sizeof buf, "%s,%.5f,%.5f,%.5f\n", sc.ids[i].c_str(), sc.xyz[i].x() + 0.001 * g(rng),
			      sc.xyz[i].y() + 0.001 * g(rng), sc.xyz[i].z() + 0.001 * g(rng));
		survey += buf;
	}
	std::string log;
	int id = 1;
	for (const Mounted &m : scanners)
		for (size_t i = 1; i < m.p_S.size(); ++i) {
			const Eigen::Vector3d p = m.p_S[i] + 0.0007 * Eigen::Vector3d(g(rng), g(rng), g(rng));
			char buf[600];
			std::snprintf(buf, sizeof buf,
				      "{\"event\":\"sphere\",\"time\":\"2026-12-14T20:07:55.123456Z\",\"scanner\":\"%s\",\"id\":%d,"
				      "\"state\":\"final\",\"x\":%.7f,\"y\":%.7f,\"z\":%.7f,\"r\":0.0674,\"s\":0.03,"
				      "\"sigma_x\":0.0007,\"sigma_y\":0.0007,\"sigma_z\":0.0007,\"scans\":250,\"points\":17.2,"
				      "\"rms\":0.0068,\"first_scan\":1,\"last_scan\":250,\"quality\":\"good\",\"end\":\"absent\"}\n",
				      m.name.c_str(), id++, p.x(), p.y(), p.z());
			log += buf;
		}
	const std::string vf = write_temp(veh), sf = write_temp(survey), lf = write_temp(log);
	SolveOptions o;
	o.vehicle_path = vf;
	o.survey_paths = {sf};
	o.spheres_path = lf;
	std::vector<std::string> w;
	const VanSolve v = solve_van_from_files(o, &w);
	assert_int_equal(v.results.size(), 3);
	assert_int_equal(v.covariance.rows(), 18);
	for (size_t s = 0; s < 3; ++s) {
		SolveOptions one = o;
		one.scanner = scanners[s].name;
		std::vector<std::string> w1;
		const SolveResult r = solve_from_files(one, &w1);
		const SolveResult &j = v.results[s];
		assert_string_equal(j.scanner.c_str(), r.scanner.c_str());
		assert_int_equal(j.points.size(), scanners[s].ids.size());   // feature and every sphere
		for (int k = 0; k < 6; ++k) {
			assert_near(pose_param(j.extrinsics.value, k), pose_param(r.extrinsics.value, k), 1e-9, "extrinsics");
			assert_near(pose_param(j.extrinsics.sigma, k), pose_param(r.extrinsics.sigma, k), 1e-12, "sigma");
			// The joint covariance holds each scanner's own on its diagonal.
			const double var = v.covariance(6 * (Eigen::Index)s + k, 6 * (Eigen::Index)s + k);
			assert_near(std::sqrt(var), pose_param(r.extrinsics.sigma, k), 1e-6 * pose_param(r.extrinsics.sigma, k),
				    "joint diagonal");
		}
		assert_string_equal(j.solve_id.c_str(), v.solve_id.c_str());
	}
	// Symmetric and positive definite; the roof correlates the scanners.
	assert_true((v.covariance - v.covariance.transpose()).cwiseAbs().maxCoeff() < 1e-15);
	Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(v.covariance);
	assert_true(es.eigenvalues().minCoeff() > 0);
	VanReport vr;
	vr.solve_id = v.solve_id;
	for (const SolveResult &r : v.results)
		vr.results.push_back(&r);
	vr.order = v.order;
	vr.covariance = v.covariance;
	double rho_max = 0;
	for (int k = 0; k < 6; ++k) {
		const double c = v.covariance(k, 6 + k) / std::sqrt(v.covariance(k, k) * v.covariance(6 + k, 6 + k));
		rho_max = std::max(rho_max, std::fabs(c));
	}
	print_message("largest correlation rear-left %.2f\n%s", rho_max, report_van_text(vr).c_str());
	assert_true(rho_max > 0.1);
	// Stored with each version and read back.
	const SolveResult back = result_from_json(to_json(v.results[1]));
	assert_string_equal(back.solve_id.c_str(), v.solve_id.c_str());
	assert_int_equal(back.solve_order.size(), 18);
	assert_near(back.solve_covariance[3][9], v.covariance(3, 9), 1e-18, "stored covariance");
	// One table of points cannot say which scanner: --points needs --scanner.
	SolveOptions pts = o;
	pts.spheres_path.clear();
	pts.points_path = sf;
	bool refused = false;
	try {
		solve_van_from_files(pts, &w);
	} catch (const InputError &e) {
		refused = std::string(e.what()).find("--points holds one scanner's points") != std::string::npos;
	}
	assert_true(refused);
	unlink(vf.c_str());
	unlink(sf.c_str());
	unlink(lf.c_str());
}

// Raw two-face surveys from three set-ups, two scanners: the joint sigmas
// against the spread of 150 simulated calibrations, per scanner and for
// the difference of the two (what comparing two scanners needs).
static void test_van_from_network(void **state)
{
	(void)state;
	Scene sc = make_scene();
	std::vector<Mounted> scanners = van(sc);
	scanners.resize(2);
	const std::vector<Setup> su = make_setups();
	Sim m;
	std::mt19937 rng(9);
	std::normal_distribution<double> g(0, 1);
	const double sigma_S = 0.001;
	VehicleConfig veh;
	veh.heading = Heading::Platform;
	const int runs = 150;
	double z2[12] = {0}, d2[6] = {0}, dsig[6] = {0};
	int inside[12] = {0};
	std::vector<std::string> roof(kRoofIds, kRoofIds + 6);
	for (int run = 0; run < runs; ++run) {
		Eigen::Vector3d rf[6];
		const NetworkResult net = adjust_simulated(sc, su, m, rng, rf);
		std::vector<SolveSensitivity> sens(2);
		std::vector<std::vector<std::string>> ids(2);
		Eigen::Matrix<double, 12, 1> err;
		for (size_t s = 0; s < 2; ++s) {
			const Mounted &mt = scanners[s];
			ScannerConfig scn;
			scn.name = mt.name;
			const std::vector<CommonObs> obs = network_common_points(net, mt.ids, mt.p_S, sigma_S, rng);
			ids[s] = mt.ids;
			std::vector<std::string> one = roof;
			one.insert(one.end(), mt.ids.begin(), mt.ids.end());
			const Eigen::MatrixXd joint = net.covariance(one);
			const SolveResult r = solve_compute(veh, scn, rf, obs, false, nullptr, &joint, &sens[s]);
			const Eigen::Vector3d a = angles_from_rotation(mt.R_CS);
			const double truth[6] = {mt.t_CS.x(), mt.t_CS.y(), mt.t_CS.z(), rad2deg(a(0)), rad2deg(a(1)), rad2deg(a(2))};
			for (int k = 0; k < 6; ++k) {
				double e = pose_param(r.extrinsics.value, k) - truth[k];
				if (k >= 3)
					e = wrap180(e);
				err(6 * (Eigen::Index)s + k) = e;
			}
		}
		const std::vector<std::string> all = van_point_ids(roof, ids);
		const Eigen::MatrixXd cov = van_covariance(sens, ids, all, net.covariance(all));
		for (int q = 0; q < 12; ++q) {
			const double sg = std::sqrt(cov(q, q));
			z2[q] += (err(q) / sg) * (err(q) / sg);
			inside[q] += std::fabs(err(q)) <= 3 * sg;
		}
		for (int k = 0; k < 6; ++k) {
			const double d = err(6 + k) - err(k);
			d2[k] += d * d;
			dsig[k] += std::sqrt(cov(k, k) + cov(6 + k, 6 + k) - 2 * cov(k, 6 + k)) / runs;
		}
	}
	for (int q = 0; q < 12; ++q) {
		// 3σ in ≥ 95 % of runs; mean z² = 1 within 4 se (√(2/150) = 0.115).
		assert_true(inside[q] >= runs * 95 / 100);
		assert_near(z2[q] / runs, 1.0, 0.46, "joint z²");
	}
	for (int k = 0; k < 6; ++k) {
		const double spread = std::sqrt(d2[k] / runs);
		print_message("left - rear %s: spread %.5f, predicted %.5f (ratio %.2f)\n", kPoseParamNames[k], spread,
			      dsig[k], spread / dsig[k]);
		assert_near(spread / dsig[k], 1.0, 0.25, "difference spread");
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_van_equals_separate_solves),
		cmocka_unit_test(test_van_from_network),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
