// SPDX-License-Identifier: BSD-2-Clause
// network_fixture.hpp — a van in a depot hall and raw total-station surveys
// of it, for the solver's network and van tests: the roof marks, a
// scanner's feature point and sphere centres, three set-ups (the first the
// datum, the others free), readings in both faces and repeated rounds with
// the instrument's noise, target centring and, if asked, its own errors.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "frames.hpp"
#include "network.hpp"
#include "result.hpp"
#include "solve.hpp"
#include "rigid.hpp"

using namespace lmscal;

// ---- a van in a depot hall, TS frame of the first set-up (x north, y
// east, z up): six roof marks on a platform 2.4 m up, the scanner's feature
// point and eight sphere centres around the van.

static const char *const kRoofIds[6] = {"C2", "C1", "C4", "C5", "C3", "C6"};
static const double kRoofV[6][3] = {{-0.02, -0.49, 0}, {0.96, -0.49, 0}, {-0.02, 0.48, 0},
				    {0.96, 0.48, 0}, {0, 0, 0.317}, {2.235, 0, -0.198}};

struct Scene {
	std::vector<std::string> ids;
	std::vector<Eigen::Vector3d> xyz;
	Eigen::Matrix3d R_TC;           // vehicle -> TS
	Eigen::Vector3d O;
	Eigen::Matrix3d R_CS;           // scanner -> vehicle
	Eigen::Vector3d t_CS;
	std::vector<Eigen::Vector3d> p_S;   // feature + spheres in the scanner frame
};

static inline Scene make_scene(void)
{
	Scene s;
	s.R_TC = rotation_from_angles(deg2rad(0.3), deg2rad(-0.2), deg2rad(35));
	s.O = Eigen::Vector3d(7.0, 5.0, 1.1);
	s.R_CS = rotation_from_angles(deg2rad(358.42), deg2rad(0.51), deg2rad(268.9));
	s.t_CS = Eigen::Vector3d(2.49, 0, -0.68);
	for (int i = 0; i < 6; ++i) {
		s.ids.push_back(kRoofIds[i]);
		s.xyz.push_back(s.O + s.R_TC * Eigen::Vector3d(kRoofV[i][0], kRoofV[i][1], kRoofV[i][2]));
	}
	s.p_S.emplace_back(0, -0.063, 0);
	const double xs[8] = {-2.8, -2.0, -1.2, -0.6, 0.7, 1.3, 2.1, 2.9};
	const double zs[8] = {-0.9, -1.5, -0.7, -1.3, -1.2, -0.6, -1.4, -0.8};
	for (int i = 0; i < 8; ++i)
		s.p_S.emplace_back(xs[i], 0.03, zs[i]);
	for (size_t i = 0; i < s.p_S.size(); ++i) {
		s.ids.push_back(std::to_string(201 + i));
		s.xyz.push_back(s.O + s.R_TC * (s.t_CS + s.R_CS * s.p_S[i]));
	}
	return s;
}

struct Setup {
	std::string id;
	Eigen::Vector3d mark;
	double hi, omega;
};

// Three set-ups around the van: the first the datum (origin, ω 0), the
// others free; one stands on a mark the first observes ("S3").
static inline std::vector<Setup> make_setups(void)
{
	return {{"S1", Eigen::Vector3d(0, 0, 0), 1.52, 0.0},
		{"S2", Eigen::Vector3d(13.5, 10.8, 0.05), 1.47, deg2rad(217.3)},
		{"S3", Eigen::Vector3d(12.0, -1.5, -0.02), 1.61, deg2rad(81.9)}};
}

struct Sim {
	double sigma_angle_rad = deg2rad(1.0 / 3600), sigma_d_m = 0.001, ppm = 1.5, centring_m = 0.0005;
	int faces = 2, rounds = 2;
	bool noise = true;
	double collimation_rad = 0, tilting_axis_rad = 0, index_rad = 0;   // the instrument's errors
};

static inline InstrumentModel instrument_of(const Sim &m)
{
	InstrumentModel im;
	im.from_instrument = true;
	im.sigma_hz_rad = im.sigma_v_rad = m.sigma_angle_rad;
	im.sigma_d_m = m.sigma_d_m;
	im.sigma_d_ppm = m.ppm;
	im.centring_m = m.centring_m;
	return im;
}

// The readings of every set-up to every point (and S1 to S3's mark),
// rounds of face I then face II, one block (line) per target.
static inline RawSurvey simulate(const Scene &sc, const std::vector<Setup> &su, const Sim &m, std::mt19937 &rng)
{
	std::normal_distribution<double> g(0, 1);
	auto n = [&](double s) { return m.noise ? s * g(rng) : 0.0; };
	RawSurvey sv;
	long line = 0;
	for (size_t s = 0; s < su.size(); ++s) {
		RawSetup rs;
		rs.station_id = su[s].id;
		rs.file = "t.gsi";
		rs.line = ++line;
		rs.hi_m = su[s].hi;
		sv.setups.push_back(rs);
		std::vector<std::string> ids = sc.ids;
		std::vector<Eigen::Vector3d> xyz = sc.xyz;
		if (s == 0) {
			ids.push_back("S3");
			xyz.push_back(su[2].mark);
		}
		std::vector<Eigen::Vector3d> centring(ids.size());
		for (auto &c : centring)
			c = Eigen::Vector3d(n(m.centring_m), n(m.centring_m), n(m.centring_m));
		const Eigen::Vector3d I = su[s].mark + Eigen::Vector3d(0, 0, su[s].hi);
		for (int r = 0; r < m.rounds; ++r)
			for (int f = 0; f < m.faces; ++f)
				for (size_t k = 0; k < ids.size(); ++k) {
					const size_t p = f ? ids.size() - 1 - k : k;
					const Eigen::Vector3d d = xyz[p] + centring[p] - I;
					const double az = std::atan2(d.y(), d.x());
					const double zen = std::atan2(d.head<2>().norm(), d.z());
					const double sd = d.norm();
					++line;
					RawObs o;
					o.file = "t.gsi";
					o.line = line;
					o.setup = (int)s;
					o.point = ids[p];
					o.kind = ObsKind::Hz;
					const double sgn = f ? -1.0 : 1.0;
					double hz = az - su[s].omega + (f ? kPi : 0) + n(m.sigma_angle_rad) +
						    sgn * (m.collimation_rad / std::sin(zen) + m.tilting_axis_rad / std::tan(zen));
					o.value = std::fmod(std::fmod(hz, 2 * kPi) + 2 * kPi, 2 * kPi);
					sv.obs.push_back(o);
					o.kind = ObsKind::V;
					o.value = (f ? 2 * kPi - zen : zen) + m.index_rad + n(m.sigma_angle_rad);
					sv.obs.push_back(o);
					o.kind = ObsKind::Sd;
					o.value = sd + n(m.sigma_d_m + m.ppm * 1e-6 * sd);
					sv.obs.push_back(o);
				}
	}
	return sv;
}

// The pose (m, degrees in [0, 360)) of a translation and rotation.
static inline Pose pose_of(const Eigen::Vector3d &t, const Eigen::Matrix3d &R)
{
	return Rigid3d(R, t).pose();
}

// One simulated survey adjusted (no snooping), and its six roof points.
static inline NetworkResult adjust_simulated(const Scene &sc, const std::vector<Setup> &su, const Sim &m,
					     std::mt19937 &rng, Eigen::Vector3d roof[6])
{
	const RawSurvey sv = simulate(sc, su, m, rng);
	NetworkOptions no;
	no.snooping = false;
	NetworkResult net = network_adjust(sv, instrument_of(m), {}, no);
	for (int i = 0; i < 6; ++i)
		roof[i] = net.points[(size_t)net.point_index(kRoofIds[i])].xyz_m;
	return net;
}

// Common points: the network's adjusted points ids (with their covariance)
// beside scanner-frame points p_S read with sigma_S per axis.
static inline std::vector<CommonObs> network_common_points(const NetworkResult &net,
							   const std::vector<std::string> &ids,
							   const std::vector<Eigen::Vector3d> &p_S, double sigma_S,
							   std::mt19937 &rng)
{
	std::normal_distribution<double> g(0, 1);
	std::vector<CommonObs> obs;
	for (size_t i = 0; i < ids.size(); ++i) {
		CommonObs o;
		o.id = ids[i];
		const NetPoint &p = net.points[(size_t)net.point_index(o.id)];
		o.p_T = p.xyz_m;
		o.cov_T = p.cov;
		const double a = g(rng), b = g(rng), c = g(rng);
		o.p_S = p_S[i] + sigma_S * Eigen::Vector3d(a, b, c);
		o.cov_S = sigma_S * sigma_S * Eigen::Matrix3d::Identity();
		obs.push_back(o);
	}
	return obs;
}
