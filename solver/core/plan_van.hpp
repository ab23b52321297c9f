// SPDX-License-Identifier: BSD-2-Clause
// plan_van.hpp — the field day of a whole van (`lmscal plan` without
// --scanner): every scanner of the vehicle file planned at once, under one
// survey whose set-ups they share.
//
// One network: the set-ups stand around the roof and every scanner, and
// each reads the six roof points and every scanner's feature point and
// spheres.  A scanner's prediction takes its part of that network's joint
// covariance (the roof, its feature point, its spheres), so the readings of
// the other scanners' points, which strengthen the stations and the
// orientations, count as they will in the adjustment.
//
// The placement of each scanner is searched with the shared set-ups but in
// a network of the roof and that scanner's points alone (plan_recommend):
// the other scanners' readings change its sigmas a little, never the
// ranking of placements by much, and one search per scanner keeps the
// field day's search as cheap as the scanners' searches together.  The
// prediction printed is then the exact one of the whole network.
//
// No I/O.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "plan.hpp"

namespace lmscal {

// One scanner of the van: its set-up (sharing roof_T, survey and ground
// with the others), its spheres and what the van's network predicts.
struct PlanVanScanner {
	PlanSetup setup;
	std::vector<PlannedSphere> spheres;
	PlanPrediction pred;
};

// The automatic set-ups of the van's survey in the vehicle frame: as
// plan_stations places them for one scanner, around the centroid of the
// roof and every scanner.  Given set-ups (survey.stations_V) are kept.
std::vector<Eigen::Vector3d> plan_van_stations_V(const std::vector<PlanSetup> &setups);

// The setups with the van's set-ups written into each survey (stations_V),
// so that every scanner's plan reads from the same instrument centres.
std::vector<PlanSetup> plan_van_share_stations(std::vector<PlanSetup> setups);

// The predictions of every scanner for its spheres under the van's survey
// (coordinates: each scanner as plan_predict gives it; raw readings: one
// network of every scanner's points).  The setups must share roof_T and
// the survey (plan_van_share_stations).
std::vector<PlanVanScanner> plan_van_predict(const std::vector<PlanSetup> &setups,
					     const std::vector<std::vector<PlannedSphere>> &spheres);

// A placement of `count` spheres per scanner (plan_recommend under the
// shared set-ups), ids "<scanner>-R1".. so that they are unique in the
// survey file; then plan_van_predict.
std::vector<PlanVanScanner> plan_van_recommend(const std::vector<PlanSetup> &setups, int count,
					       const PlanReach &reach);

// The field minutes of a van's procedure (docs/method.md §5.2): as
// plan_cost_min, with every set-up reading the roof once and each scanner's
// feature point and spheres.
double plan_van_cost_min(int setups, int faces, int rounds, const std::vector<int> &spheres);

struct PlanVanTried {
	PlanProcedure proc;                 // spheres: per scanner
	double cost_min = 0;
	bool ok = false, met = false;
	std::vector<Pose> sigma;            // per scanner, when ok
};

struct PlanVanSearch {
	bool met = false;
	PlanProcedure proc;                 // the cheapest that reaches the target for every scanner
	std::vector<PlanVanScanner> scanners;
	std::vector<PlanVanTried> tried;    // in cost order, up to the one found
};

// The cheapest procedure (the same count of spheres at every scanner, 2–6;
// 1–4 set-ups or those given; 1–2 faces; 1–3 rounds) with which every
// scanner reaches the target, the procedures tried in plan_van_cost_min
// order.  Placements per count as plan_van_recommend gives them under the
// survey as set up; each procedure's shared network is then adjusted in full.
PlanVanSearch plan_van_cheapest(const std::vector<PlanSetup> &setups, const PlanReach &reach,
				const PlanTarget &target, int max_spheres = 6);

}  // namespace lmscal
