// SPDX-License-Identifier: BSD-2-Clause
// bench_network.cpp — figures for the survey network adjustment
// (docs/method.md §5), printed against the targets, no pass/fail on timing:
//   1. 2 free set-ups × 200 readings (a van's survey in two faces):
//      target < 50 ms for the whole adjustment with reliability;
//   2. 20 000 readings (20 set-ups around 167 points, 2 faces): target < 2 s;
//   3. the same 20 000 readings' memory: the normal equations are held as
//      the free stations' block and one 3×3 block per point.
// Each figure is the median of several runs (shared, noisy machines).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <time.h>

#include "frames.hpp"
#include "network.hpp"

using namespace lmscal;

static double now_s()
{
	timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// nsetups stations on a circle of radius_m around a square field of
// npoints marks, each reading every point within range_m in both faces.
static RawSurvey make_network(int nsetups, int npoints, double field_m, double radius_m, double range_m,
			      std::mt19937 &rng)
{
	std::normal_distribution<double> g(0, 1);
	std::uniform_real_distribution<double> u(-field_m / 2, field_m / 2), z(0, 2.5), om(0, 2 * kPi);
	std::vector<Eigen::Vector3d> pts;
	for (int i = 0; i < npoints; ++i)
		pts.emplace_back(u(rng), u(rng), z(rng));
	const double s_ang = deg2rad(1.0 / 3600);
	RawSurvey sv;
	long line = 0;
	for (int s = 0; s < nsetups; ++s) {
		const double a = 2 * kPi * s / nsetups;
		const Eigen::Vector3d mark(radius_m * std::cos(a), radius_m * std::sin(a), 0), I = mark + Eigen::Vector3d(0, 0, 1.5);
		const double omega = s == 0 ? 0.0 : om(rng);
		RawSetup su;
		su.station_id = "S" + std::to_string(s + 1);
		su.file = "bench.gsi";
		su.line = ++line;
		su.hi_m = 1.5;
		sv.setups.push_back(su);
		std::vector<Eigen::Vector3d> centring((size_t)npoints);
		for (auto &c : centring)
			c = 0.0005 * Eigen::Vector3d(g(rng), g(rng), g(rng));
		for (int f = 0; f < 2; ++f)
			for (int i = 0; i < npoints; ++i) {
				const Eigen::Vector3d d = pts[(size_t)i] + centring[(size_t)i] - I;
				if (d.norm() > range_m)
					continue;
				++line;
				RawObs o;
				o.file = "bench.gsi";
				o.line = line;
				o.setup = s;
				o.point = "P" + std::to_string(i + 1);
				const double hz = std::atan2(d.y(), d.x()) - omega + (f ? kPi : 0) + s_ang * g(rng);
				const double zen = std::atan2(d.head<2>().norm(), d.z());
				o.kind = ObsKind::Hz;
				o.value = std::fmod(std::fmod(hz, 2 * kPi) + 2 * kPi, 2 * kPi);
				sv.obs.push_back(o);
				o.kind = ObsKind::V;
				o.value = (f ? 2 * kPi - zen : zen) + s_ang * g(rng);
				sv.obs.push_back(o);
				o.kind = ObsKind::Sd;
				o.value = d.norm() + (0.001 + 1.5e-6 * d.norm()) * g(rng);
				sv.obs.push_back(o);
			}
	}
	return sv;
}

static double median_time(const RawSurvey &sv, int runs, NetworkResult *out)
{
	InstrumentModel im;
	im.from_instrument = true;
	im.sigma_hz_rad = im.sigma_v_rad = deg2rad(1.0 / 3600);
	im.sigma_d_m = 0.001;
	im.sigma_d_ppm = 1.5;
	im.centring_m = 0.0005;
	std::vector<double> t;
	for (int r = 0; r < runs; ++r) {
		const double t0 = now_s();
		*out = network_adjust(sv, im, {}, NetworkOptions());
		t.push_back(now_s() - t0);
	}
	std::sort(t.begin(), t.end());
	return t[t.size() / 2];
}

int main(void)
{
	std::mt19937 rng(42);
	NetworkResult net;
	// 2 set-ups: 34 marks each, two faces: 204 readings per set-up.
	const RawSurvey small = make_network(2, 34, 3.0, 5.0, 100, rng);
	const double t_small = median_time(small, 21, &net);
	std::printf("network adjustment, 2 free set-ups x %zu readings (2 faces, centring, snooping): "
		    "%.1f ms median of 21 (target < 50 ms); sigma0 %.3f, %d iterations\n",
		    small.obs.size() / 2, 1e3 * t_small, net.sigma0, net.iterations);
	const RawSurvey large = make_network(20, 167, 40.0, 30.0, 1e3, rng);
	const double t_large = median_time(large, 3, &net);
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	std::printf("network adjustment, %zu readings, 20 set-ups, %zu points: %.2f s median of 3 (target < 2 s); "
		    "sigma0 %.3f, redundancy %d, %d iterations; peak memory %.0f MiB\n",
		    large.obs.size(), net.points.size(), t_large, net.sigma0, net.redundancy, net.iterations,
		    ru.ru_maxrss / 1024.0);
	return 0;
}
