// SPDX-License-Identifier: BSD-2-Clause
// plan_survey.hpp — the survey of a planned calibration (`lmscal plan`
// with set-ups, faces, rounds or an instrument): where the total station
// stands, the raw readings it would take of the roof points, the feature
// point and the spheres, and the joint covariance of those points that the
// network adjustment (network.hpp, docs/method.md §5.1) gives them.
//
// The covariance is a priori: the readings are simulated without noise at
// the planned points and adjusted with network_adjust, so it depends on the
// geometry and the instrument model, never on a draw.  The same simulation
// with noise (a random generator given) is what the tests compare it with.
//
// For the placement search, SurveyBlocks splits that covariance into the
// part of the roof and feature point and one part per candidate sphere, so
// that any set of candidates costs a small inverse instead of a network
// adjustment (exact: a reading ties one set-up to one point).
//
// No I/O.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "network.hpp"

namespace lmscal {

// How the planned survey is taken.
struct PlanSurvey {
	bool raw = false;             // false: points as coordinates at ts_sigma_m (no network)
	int setups = 2;               // automatic set-ups, when stations_V is empty
	std::vector<Eigen::Vector3d> stations_V;   // instrument centres given, vehicle frame (m)
	int faces = 2;                // 1: face I only; 2: face I and face II
	int rounds = 1;               // every target read this many times per face and set-up
	InstrumentModel inst;         // the readings' weights
	// Automatic set-ups: this far (horizontally) from the centroid of the
	// roof and the scanner, evenly spread in bearing, the first on the van's
	// −y side; the instrument this high above the ground (or at the
	// scanner's height when the ground is not known).
	double distance_m = 6.0;
	double instrument_height_m = 1.6;
};

// The instrument centres of the set-ups in the TS frame: given ones taken
// from the vehicle frame with vehicle -> TS (R_TC, O), else automatic ones
// around centre_V (vehicle frame) at height z_V.
std::vector<Eigen::Vector3d> plan_survey_stations(const PlanSurvey &sv, const Eigen::Matrix3d &R_TC,
						  const Eigen::Vector3d &O, const Eigen::Vector3d &centre_V,
						  double z_V);

// The readings of every set-up to every point: per round face I in order,
// then face II in reverse order; Hz, V and SD to the target's centre.  The
// first set-up's station is known (the datum), the others are free.  With
// rng, noise as the instrument model states it (centring one offset per
// set-up and point); without, exact readings.
RawSurvey plan_survey_readings(const std::vector<Eigen::Vector3d> &stations_T,
			       const std::vector<std::string> &ids, const std::vector<Eigen::Vector3d> &xyz_T,
			       int faces, int rounds, const InstrumentModel &inst, std::mt19937_64 *rng);

// How the plan (and its tests) adjust a planned survey: a priori, no data
// snooping, the instrument's errors estimated where the faces determine them.
NetworkOptions plan_network_options();

// The joint covariance (m², 3n square, ids in order) of the points as the
// network adjusts exact readings of them.  Throws InputError when the
// network is not determined.
Eigen::MatrixXd plan_survey_covariance(const std::vector<Eigen::Vector3d> &stations_T,
				       const std::vector<std::string> &ids,
				       const std::vector<Eigen::Vector3d> &xyz_T, int faces, int rounds,
				       const InstrumentModel &inst);

// The network's covariance cut into per-point parts.  Invariant: the core
// (free stations, orientations, the instrument's errors) is the base
// network's; a point whose network has another core is not accepted.
class SurveyBlocks {
public:
	// The network of the base points (roof and feature point).
	SurveyBlocks(const std::vector<Eigen::Vector3d> &stations_T, const std::vector<std::string> &ids,
		     const std::vector<Eigen::Vector3d> &xyz_T, int faces, int rounds,
		     const InstrumentModel &inst);
	// One more point; returns its index for joint(), −1 when it changes the core.
	int add(const Eigen::Vector3d &p_T);
	// The joint covariance of the base points, then the added points idx in
	// order: what plan_survey_covariance gives for all of them.
	Eigen::MatrixXd joint(const std::vector<int> &idx) const;

private:
	struct Part {
		Eigen::MatrixXd g;            // 3 × core
		Eigen::Matrix3d n_inv;
		Eigen::MatrixXd dM;           // the point's readings in the core's normal matrix
	};
	std::vector<Eigen::Vector3d> stations_;
	std::vector<std::string> ids_;
	std::vector<Eigen::Vector3d> xyz_;
	int faces_, rounds_;
	InstrumentModel inst_;
	Eigen::MatrixXd m0_;                  // the base network's core normal matrix
	std::vector<Part> base_, added_;
};

}  // namespace lmscal
