// SPDX-License-Identifier: BSD-2-Clause
// bench_solver.cpp — time of one complete `lmscal solve` computation
// including file I/O (vehicle.yaml, survey CSV, points CSV, hashing the
// inputs), for the paper's 4-point problem and a simulated 20-point one.
// Target (docs/design.md): < 50 ms per solve.  Prints figures; no pass/fail.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "frames.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"

using namespace lmscal;

static double median_ms(const SolveOptions &o, int reps)
{
	std::vector<double> t;
	std::vector<std::string> warn;
	for (int i = 0; i < reps; ++i) {
		auto a = std::chrono::steady_clock::now();
		SolveResult r = solve_from_files(o, &warn);
		auto b = std::chrono::steady_clock::now();
		if (r.residuals.empty())
			return -1;
		t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
		warn.clear();
	}
	std::sort(t.begin(), t.end());
	return t[t.size() / 2];
}

// 19 spheres around the rear scanner plus the feature point, carried into the
// TS frame through the paper's vehicle and extrinsics, 2 mm noise.
static void write_20_point_problem(const std::string &survey, const std::string &points)
{
	std::mt19937 rng(5);
	std::normal_distribution<double> g(0, 0.002);
	std::uniform_real_distribution<double> ux(-3, 3), uz(-1.8, -0.5), us(0.015, 0.055);
	const Eigen::Matrix3d R_TC = rotation_from_angles(deg2rad(-0.4158), deg2rad(1.5698), deg2rad(0.4917));
	const Eigen::Vector3d O(1.6987, 1.3792, 0.0001);
	const Eigen::Matrix3d R_CS = rotation_from_angles(deg2rad(358.4226), deg2rad(0.5101), deg2rad(268.7934));
	const Eigen::Vector3d t_CS(2.4884, 0, -0.6819);
	FILE *fs = std::fopen(survey.c_str(), "w"), *fp = std::fopen(points.c_str(), "w");
	std::fprintf(fs, "id,x,y,z\n");
	std::fprintf(fp, "id,x,y,z\n");
	const double roof[6][3] = {{-0.02, -0.49, 0}, {0.96, -0.49, 0}, {-0.02, 0.48, 0},
				   {0.96, 0.48, 0}, {0, 0, 0.317}, {2.235, 0, -0.198}};
	const char *roof_ids[6] = {"C2", "C1", "C4", "C5", "C3", "C6"};
	for (int i = 0; i < 6; ++i) {
		Eigen::Vector3d p = O + R_TC * Eigen::Vector3d(roof[i][0], roof[i][1], roof[i][2]);
		std::fprintf(fs, "%s,%.5f,%.5f,%.5f\n", roof_ids[i], p.x() + g(rng), p.y() + g(rng), p.z() + g(rng));
	}
	for (int i = 0; i < 20; ++i) {
		Eigen::Vector3d s = i == 0 ? Eigen::Vector3d(0, -0.063, 0) : Eigen::Vector3d(ux(rng), us(rng), uz(rng));
		Eigen::Vector3d t = O + R_TC * (t_CS + R_CS * s);
		std::fprintf(fs, "%d,%.5f,%.5f,%.5f\n", 201 + i, t.x() + g(rng), t.y() + g(rng), t.z() + g(rng));
		std::fprintf(fp, "%d,%.5f,%.5f,%.5f\n", 201 + i, s.x() + g(rng), s.y() + g(rng), s.z() + g(rng));
	}
	std::fclose(fs);
	std::fclose(fp);
}

int main(void)
{
	SolveOptions o;
	o.vehicle_path = "etc/vehicle.yaml";
	o.scanner = "rear";
	o.survey_paths = {"tests/data/solver/paper_survey.csv"};
	o.points_path = "tests/data/solver/paper_points.csv";
	try {
		double ms4 = median_ms(o, 200);
		std::printf("solver: 4-point problem (paper), files included: %.3f ms median (target < 50 ms)\n", ms4);
		char dir[] = "/tmp/bench_solver_XXXXXX";
		if (!mkdtemp(dir))
			return 1;
		const std::string survey = std::string(dir) + "/survey.csv", points = std::string(dir) + "/points.csv";
		write_20_point_problem(survey, points);
		o.survey_paths = {survey};
		o.points_path = points;
		double ms20 = median_ms(o, 200);
		std::printf("solver: 20-point problem, files included: %.3f ms median (target < 50 ms)\n", ms20);
		o.estimate_scale = true;
		double ms20s = median_ms(o, 200);
		std::printf("solver: 20-point problem with --scale: %.3f ms median (target < 50 ms)\n", ms20s);
		unlink(survey.c_str());
		unlink(points.c_str());
		rmdir(dir);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "bench_solver: %s\n", e.what());
		return 1;
	}
	return 0;
}
