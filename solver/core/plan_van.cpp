// SPDX-License-Identifier: BSD-2-Clause
// plan_van.cpp — the field day of a whole van (plan_van.hpp).
#include "plan_van.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "error.hpp"
#include "frames.hpp"
#include "plan_survey.hpp"
#include "rigid.hpp"

namespace lmscal {

std::vector<Eigen::Vector3d> plan_van_stations_V(const std::vector<PlanSetup> &setups)
{
	if (setups.empty())
		throw InputError("no scanner to plan");
	const PlanSetup &s0 = setups[0];
	if (!s0.survey.stations_V.empty())
		return s0.survey.stations_V;
	const VehicleFrame vf = vehicle_frame_from_roof(s0.roof_T, s0.veh.antenna_height_m, s0.veh.heading);
	// Around the roof and every scanner, as plan_stations for one.
	Eigen::Vector3d c = Eigen::Vector3d::Zero();
	double scanner_z = 0;
	for (int i = 0; i < 6; ++i)
		c += vf.R_TC.transpose() * (s0.roof_T[i] - vf.O);
	for (const auto &s : setups) {
		const Eigen::Vector3d t = Rigid3d::from_pose(s.extrinsics).translation();
		c += t;
		scanner_z += t(2);
	}
	c /= (double)(6 + setups.size());
	scanner_z /= (double)setups.size();
	const double z = std::isfinite(s0.ground_z_m) ? s0.ground_z_m + s0.survey.instrument_height_m : scanner_z;
	// In the vehicle frame itself: the identity for vehicle -> TS.
	return plan_survey_stations(s0.survey, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), c, z);
}

std::vector<PlanSetup> plan_van_share_stations(std::vector<PlanSetup> setups)
{
	const std::vector<Eigen::Vector3d> st = plan_van_stations_V(setups);
	for (auto &s : setups) {
		s.survey.stations_V = st;
		s.survey.setups = (int)st.size();
	}
	return setups;
}

std::vector<PlanVanScanner> plan_van_predict(const std::vector<PlanSetup> &setups,
					     const std::vector<std::vector<PlannedSphere>> &spheres)
{
	if (setups.size() != spheres.size())
		throw InputError("plan_van_predict: one sphere list per scanner");
	std::vector<PlanVanScanner> out(setups.size());
	if (setups.empty())
		return out;
	for (size_t i = 0; i < setups.size(); ++i) {
		out[i].setup = setups[i];
		out[i].spheres = spheres[i];
	}
	if (!setups[0].survey.raw) {
		// Coordinates at ts_sigma_m: the scanners share nothing the plan models.
		for (auto &v : out)
			v.pred = plan_predict(v.setup, v.spheres);
		return out;
	}
	// The whole network: the roof, then each scanner's points in the order
	// plan_observations gives them (the feature point, the spheres that lock).
	const PlanSetup &s0 = setups[0];
	std::vector<std::string> ids = s0.veh.roof_ids();
	std::vector<Eigen::Vector3d> xyz(s0.roof_T, s0.roof_T + 6);
	std::vector<std::vector<Eigen::Index>> rows(setups.size());
	std::vector<std::vector<FixPrediction>> fixes(setups.size());
	for (size_t i = 0; i < setups.size(); ++i) {
		for (Eigen::Index r = 0; r < 18; ++r)
			rows[i].push_back(r);
		for (const auto &p : spheres[i])
			fixes[i].push_back(plan_fix(setups[i], p.p_S));
		for (const auto &o : plan_observations(setups[i], spheres[i], fixes[i])) {
			if (std::find(ids.begin(), ids.end(), o.id) != ids.end())
				throw InputError("point id '" + o.id + "' of scanner " + setups[i].sc.name +
						 " is planned twice in the van's survey: ids must be unique");
			for (Eigen::Index r = 0; r < 3; ++r)
				rows[i].push_back(3 * (Eigen::Index)ids.size() + r);
			ids.push_back(o.id);
			xyz.push_back(o.p_T);
		}
	}
	const PlanSurvey &sv = s0.survey;
	const Eigen::MatrixXd all =
		plan_survey_covariance(plan_stations(s0), ids, xyz, sv.faces, sv.rounds, sv.inst);
	for (size_t i = 0; i < setups.size(); ++i) {
		const auto &r = rows[i];
		Eigen::MatrixXd joint((Eigen::Index)r.size(), (Eigen::Index)r.size());
		for (size_t a = 0; a < r.size(); ++a)
			for (size_t b = 0; b < r.size(); ++b)
				joint((Eigen::Index)a, (Eigen::Index)b) = all(r[a], r[b]);
		out[i].pred = plan_predict_joint(setups[i], spheres[i], joint, std::move(fixes[i]));
	}
	return out;
}

std::vector<PlanVanScanner> plan_van_recommend(const std::vector<PlanSetup> &setups, int count,
					       const PlanReach &reach)
{
	std::vector<std::vector<PlannedSphere>> spheres;
	for (const auto &s : setups) {
		std::vector<PlannedSphere> sp;
		try {
			sp = plan_recommend(s, count, reach);
		} catch (const InputError &e) {
			throw InputError("scanner " + s.sc.name + ": " + e.what());
		}
		for (auto &p : sp)
			p.id = s.sc.name + "-" + p.id;
		spheres.push_back(sp);
	}
	return plan_van_predict(setups, spheres);
}

double plan_van_cost_min(int setups, int faces, int rounds, const std::vector<int> &spheres)
{
	double targets = 6, placing = 0;
	for (int n : spheres) {
		targets += 1 + n;
		placing += 3.0 * n;
	}
	return placing + setups * (10.0 + 0.5 * faces * rounds * targets);
}

PlanVanSearch plan_van_cheapest(const std::vector<PlanSetup> &setups, const PlanReach &reach,
				const PlanTarget &target, int max_spheres)
{
	if (setups.empty())
		throw InputError("no scanner to plan");
	const size_t ns = setups.size();
	const bool given = !setups[0].survey.stations_V.empty();
	const int n_given = (int)setups[0].survey.stations_V.size();
	if (given && n_given > 4)
		throw InputError("--setups: the target search needs 1–4 set-ups");
	struct Proc {
		PlanProcedure p;
		double cost;
	};
	std::vector<Proc> all;
	for (int n = 2; n <= max_spheres; ++n)
		for (int su = 1; su <= 4; ++su)
			for (int f = 1; f <= 2; ++f)
				for (int r = 1; r <= 3; ++r) {
					if (given && su != n_given)
						continue;
					PlanProcedure p;
					p.spheres = n;
					p.setups = given ? n_given : su;
					p.faces = f;
					p.rounds = r;
					all.push_back({p, plan_van_cost_min(p.setups, f, r, std::vector<int>(ns, n))});
				}
	std::stable_sort(all.begin(), all.end(), [](const Proc &a, const Proc &b) { return a.cost < b.cost; });

	// The placement per count under the survey as set up (one search per count).
	const std::vector<PlanSetup> shared = plan_van_share_stations(setups);
	std::map<int, std::vector<std::vector<PlannedSphere>>> placement;
	PlanVanSearch out;
	double best_worst = std::numeric_limits<double>::infinity();
	for (const Proc &pc : all) {
		const PlanProcedure &p = pc.p;
		if (!placement.count(p.spheres)) {
			std::vector<std::vector<PlannedSphere>> sp;
			try {
				for (const auto &v : plan_van_recommend(shared, p.spheres, reach))
					sp.push_back(v.spheres);
			} catch (const InputError &) {
				sp.clear();
			}
			placement[p.spheres] = sp;
		}
		const auto &sp = placement[p.spheres];
		PlanVanTried t;
		t.proc = p;
		t.cost_min = pc.cost;
		if (!sp.empty()) {
			std::vector<PlanSetup> s2 = setups;
			for (auto &s : s2) {
				s.survey.raw = true;
				s.survey.setups = p.setups;
				s.survey.faces = p.faces;
				s.survey.rounds = p.rounds;
			}
			std::vector<PlanVanScanner> pred;
			try {
				pred = plan_van_predict(plan_van_share_stations(s2), sp);
			} catch (const InputError &) {
				pred.clear();
			}
			t.ok = !pred.empty();
			double w = 0;
			t.met = t.ok;
			for (const auto &v : pred) {
				t.ok = t.ok && v.pred.ok;
				if (!v.pred.ok)
					continue;
				t.sigma.push_back(v.pred.sigma);
				t.met = t.met && target.met_by(v.pred.sigma);
				for (int k = 0; k < 6; ++k) {
					const double lim = k < 3 ? (std::isfinite(target.mm) ? target.mm * 1e-3 : 1e9)
								 : (std::isfinite(target.deg) ? target.deg : 1e9);
					w = std::max(w, pose_param(v.pred.sigma, k) / lim);
				}
			}
			t.met = t.met && t.ok;
			if (t.ok && (t.met || w < best_worst)) {
				best_worst = std::min(best_worst, w);
				out.proc = p;
				out.scanners = pred;
			}
		}
		out.tried.push_back(t);
		if (t.met) {
			out.met = true;
			break;
		}
	}
	if (out.scanners.empty())
		throw InputError("no procedure of the search gives a solvable geometry for every scanner");
	return out;
}

}  // namespace lmscal
