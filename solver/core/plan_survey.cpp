// SPDX-License-Identifier: BSD-2-Clause
// plan_survey.cpp — the planned survey (plan_survey.hpp): set-up positions,
// simulated readings, their network covariance, and its per-point parts.
#include "plan_survey.hpp"

#include <cmath>

#include "error.hpp"
#include "frames.hpp"

namespace lmscal {

std::vector<Eigen::Vector3d> plan_survey_stations(const PlanSurvey &sv, const Eigen::Matrix3d &R_TC,
						  const Eigen::Vector3d &O, const Eigen::Vector3d &centre_V,
						  double z_V)
{
	std::vector<Eigen::Vector3d> out;
	if (!sv.stations_V.empty()) {
		for (const auto &p : sv.stations_V)
			out.push_back(O + R_TC * p);
		return out;
	}
	for (int k = 0; k < sv.setups; ++k) {
		// The first on the −y side (where the default station of the
		// coordinate model stands), the others evenly spread from there.
		const double b = -kPi / 2 + 2 * kPi * k / sv.setups;
		const Eigen::Vector3d p_V(centre_V(0) + sv.distance_m * std::cos(b),
					  centre_V(1) + sv.distance_m * std::sin(b), z_V);
		out.push_back(O + R_TC * p_V);
	}
	return out;
}

RawSurvey plan_survey_readings(const std::vector<Eigen::Vector3d> &stations_T,
			       const std::vector<std::string> &ids, const std::vector<Eigen::Vector3d> &xyz_T,
			       int faces, int rounds, const InstrumentModel &inst, std::mt19937_64 *rng)
{
	std::normal_distribution<double> g(0, 1);
	auto n = [&](double s) { return rng ? s * g(*rng) : 0.0; };
	RawSurvey sv;
	long line = 0;
	for (size_t s = 0; s < stations_T.size(); ++s) {
		RawSetup rs;
		rs.station_id = "TS" + std::to_string(s + 1);
		rs.file = "plan";
		rs.line = ++line;
		rs.station_known = s == 0;
		rs.station_m = stations_T[s];
		sv.setups.push_back(rs);
		std::vector<Eigen::Vector3d> centring(ids.size());
		for (auto &c : centring)
			c = Eigen::Vector3d(n(inst.centring_m), n(inst.centring_m), n(inst.centring_m));
		const Eigen::Vector3d &I = stations_T[s];
		for (int r = 0; r < rounds; ++r)
			for (int f = 0; f < faces; ++f)
				for (size_t k = 0; k < ids.size(); ++k) {
					const size_t p = f ? ids.size() - 1 - k : k;
					const Eigen::Vector3d d = xyz_T[p] + centring[p] - I;
					const double az = std::atan2(d.y(), d.x());
					const double zen = std::atan2(d.head<2>().norm(), d.z());
					const double sd = d.norm();
					RawObs o;
					o.file = "plan";
					o.line = ++line;
					o.setup = (int)s;
					o.point = ids[p];
					o.kind = ObsKind::Hz;
					const double hz = az + (f ? kPi : 0) + n(inst.sigma(ObsKind::Hz, sd, zen));
					o.value = std::fmod(std::fmod(hz, 2 * kPi) + 2 * kPi, 2 * kPi);
					sv.obs.push_back(o);
					o.kind = ObsKind::V;
					o.value = (f ? 2 * kPi - zen : zen) + n(inst.sigma(ObsKind::V, sd, zen));
					sv.obs.push_back(o);
					o.kind = ObsKind::Sd;
					o.value = sd + n(inst.sigma(ObsKind::Sd, sd, zen));
					sv.obs.push_back(o);
				}
	}
	return sv;
}

NetworkOptions plan_network_options()
{
	NetworkOptions no;
	no.a_posteriori = false;
	no.snooping = false;
	return no;
}

Eigen::MatrixXd plan_survey_covariance(const std::vector<Eigen::Vector3d> &stations_T,
				       const std::vector<std::string> &ids,
				       const std::vector<Eigen::Vector3d> &xyz_T, int faces, int rounds,
				       const InstrumentModel &inst)
{
	const RawSurvey sv = plan_survey_readings(stations_T, ids, xyz_T, faces, rounds, inst, nullptr);
	return network_adjust(sv, inst, {}, plan_network_options()).covariance(ids);
}

namespace {

// The core's normal matrix (the inverse of its covariance; empty core: 0×0).
Eigen::MatrixXd core_normal(const NetworkResult &net)
{
	const Eigen::Index nc = net.q_core.rows();
	if (nc == 0)
		return Eigen::MatrixXd::Zero(0, 0);
	return net.q_core.ldlt().solve(Eigen::MatrixXd::Identity(nc, nc));
}

}  // namespace

SurveyBlocks::SurveyBlocks(const std::vector<Eigen::Vector3d> &stations_T, const std::vector<std::string> &ids,
			   const std::vector<Eigen::Vector3d> &xyz_T, int faces, int rounds,
			   const InstrumentModel &inst)
	: stations_(stations_T), ids_(ids), xyz_(xyz_T), faces_(faces), rounds_(rounds), inst_(inst)
{
	const RawSurvey sv = plan_survey_readings(stations_, ids_, xyz_, faces_, rounds_, inst_, nullptr);
	const NetworkResult net = network_adjust(sv, inst_, {}, plan_network_options());
	m0_ = core_normal(net);
	for (const auto &id : ids_) {
		const int p = net.point_index(id);
		const NetworkResult::Leaf &lf = net.leaves[(size_t)net.leaf_at[(size_t)p]];
		base_.push_back({lf.g, lf.n_inv, Eigen::MatrixXd::Zero(m0_.rows(), m0_.cols())});
	}
}

int SurveyBlocks::add(const Eigen::Vector3d &p_T)
{
	std::vector<std::string> ids = ids_;
	std::vector<Eigen::Vector3d> xyz = xyz_;
	const std::string id = "+";   // no planned id is a single plus sign
	ids.push_back(id);
	xyz.push_back(p_T);
	NetworkResult net;
	try {
		const RawSurvey sv = plan_survey_readings(stations_, ids, xyz, faces_, rounds_, inst_, nullptr);
		net = network_adjust(sv, inst_, {}, plan_network_options());
	} catch (const InputError &) {
		return -1;
	}
	if (net.q_core.rows() != m0_.rows())
		return -1;
	const int p = net.point_index(id);
	const NetworkResult::Leaf &lf = net.leaves[(size_t)net.leaf_at[(size_t)p]];
	added_.push_back({lf.g, lf.n_inv, core_normal(net) - m0_});
	return (int)added_.size() - 1;
}

Eigen::MatrixXd SurveyBlocks::joint(const std::vector<int> &idx) const
{
	std::vector<const Part *> parts;
	for (const auto &b : base_)
		parts.push_back(&b);
	Eigen::MatrixXd m = m0_;
	for (int i : idx) {
		parts.push_back(&added_[(size_t)i]);
		m += added_[(size_t)i].dM;
	}
	const Eigen::Index nc = m.rows(), n = (Eigen::Index)parts.size();
	Eigen::MatrixXd q = Eigen::MatrixXd::Zero(nc, nc);
	if (nc > 0)
		q = m.ldlt().solve(Eigen::MatrixXd::Identity(nc, nc));
	// Cov(p, q) = g_p·Q·g_qᵀ, plus N⁻¹ of the point on its diagonal (network.cpp).
	Eigen::MatrixXd gq(3 * n, nc);
	for (Eigen::Index i = 0; i < n; ++i)
		gq.middleRows(3 * i, 3) = nc > 0 ? Eigen::MatrixXd(parts[(size_t)i]->g * q) : Eigen::MatrixXd(3, 0);
	Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * n, 3 * n);
	for (Eigen::Index i = 0; i < n; ++i) {
		for (Eigen::Index j = i; j < n; ++j) {
			Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
			if (nc > 0)
				b = gq.middleRows(3 * i, 3) * parts[(size_t)j]->g.transpose();
			if (i == j)
				b += parts[(size_t)i]->n_inv;
			c.block<3, 3>(3 * i, 3 * j) = b;
			c.block<3, 3>(3 * j, 3 * i) = b.transpose();
		}
	}
	return c;
}

}  // namespace lmscal
