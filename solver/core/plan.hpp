// SPDX-License-Identifier: BSD-2-Clause
// plan.hpp — pre-analysis of a calibration (`lmscal plan`): before the data
// exist, the standard deviations a solve would report for planned sphere
// positions, the fix each sphere would give and how long it takes to lock,
// the weakest parameter and why, and a recommended placement.
//
// One covariance code path with `solve`: the planned spheres, the feature
// point and the roof points become noiseless common observations with the
// covariances the solver would give them, and solve_compute (the solver's
// own adjustment and propagation, a priori) produces the sigmas.
//
// The fix sigma of a sphere and its lock time come from the daemon's own
// model, the fix model both link (fixmodel/fixmodel.h, fm_predict): the
// beams of the scan fan that meet the sphere's cut circle, the outermost
// trim_end_beams at each end dropped, fitted by the daemon's circle fitter
// with its beam weights; the fused fix's covariance is that of one scan
// over the number of scans, σ_y follows from σ_r' as the tracker gives it;
// the lock time is the first scan at which the tracker's lock criterion
// (the same functions) holds, on its evaluation cadence; the grade is the
// tracker's.  The fix sigma adds the footprint term of the beam's spot
// (fm_spot_spread, spot_mrad) in quadrature, as the daemon's logged sigmas
// do: it does not shrink with the dwell, and the lock does not see it.
//
// With a planned survey (PlanSurvey::raw, plan_survey.hpp) the roof points,
// the feature point and the spheres get the joint covariance the network
// adjustment of the planned raw readings gives them, instead of ts_sigma_m
// per axis; solve_compute takes it as a solve of raw readings does.
//
// No I/O: cmd_plan.cpp reads the files and prints.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fixmodel.h"
#include "plan_survey.hpp"
#include "result.hpp"
#include "solve.hpp"
#include "vehicle.hpp"

namespace lmscal {

// The scanner and the daemon as the plan assumes them: the fix model's own
// description of both (fixmodel.h), defaults and all, so that a setting
// added to the model is the plan's too.  Defaults: the LMS5xx's default
// mode, field of view and range noise (fm_sensor_default, from the device
// table proto/lms5xx.h), the daemon's default detector and tracker settings
// (fm_params_default).  The ground of fm_sensor is the site's, set per
// prediction (plan.cpp), never here.
struct PlanSensor : fm_sensor, fm_params {
	PlanSensor()
	{
		fm_sensor_default(this);
		fm_params_default(this);
	}

	// The fix model's view of these (fixmodel.h), without a ground.
	fm_sensor fm_sensor_of() const;
	fm_params fm_params_of() const;
};

// What the daemon is expected to log for one sphere position.
struct FixPrediction {
	bool cut = false;          // the scan plane cuts the sphere (|y| < R)
	bool detected = false;     // enough beams on the trimmed arc for a fit
	bool locks = false;        // locks within the dwell
	int beams = 0;             // beams on the trimmed arc, per scan
	int scans = 0;             // scans fused over the dwell
	double range_m = 0;        // scanner -> centre, in the scan plane
	double angle_deg = 0;      // telegram angle of the centre
	double s_m = 0;            // |y|
	double r_cut_m = 0;        // r'
	double lock_s = -1;        // seconds from appearance to lock, −1 when none
	Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();  // final fix x, y, z, as the daemon logs them
	Eigen::Vector3d sigma_stat_m = Eigen::Vector3d::Zero();  // their statistical part (no footprint term)
	std::string quality;       // "good", or why the daemon would grade it poor
};

// With nothing near behind the sphere; plan_fix(setup, p_S) puts the
// setup's ground there.
FixPrediction plan_fix(const PlanSensor &s, const Eigen::Vector3d &p_S);

struct PlannedSphere {
	std::string id;
	Eigen::Vector3d p_S = Eigen::Vector3d::Zero();   // scanner frame, m
	long line = 0;                                   // in the planning file, 0 when none
};

// The calibration as planned: vehicle (its precisions; ts_sigma_m already
// the one to plan with), scanner, its approximate extrinsics and the roof
// points in the TS frame.
struct PlanSetup {
	VehicleConfig veh;
	ScannerConfig sc;
	Pose extrinsics;                  // scanner -> vehicle, m and degrees
	Eigen::Vector3d roof_T[6];        // order of VehicleConfig::roof_ids
	PlanSensor sensor;
	int side = 1;                     // spheres on +y (1) or −y (−1) of the scan plane
	double lever_m = 10.0;            // angles weighed as the shift they make at this range
	double ground_z_m = NAN;          // vehicle-frame height of the ground; NaN: not known
	PlanSurvey survey;                // how the TS points are surveyed
};

// The fix the daemon is expected to log for a sphere at p_S of this
// setup: its sensor, and its ground (when known) where the beams that pass
// the sphere end, which decides the silhouettes' mixed pixels.
FixPrediction plan_fix(const PlanSetup &setup, const Eigen::Vector3d &p_S);

// The set-ups' instrument centres in the TS frame (automatic ones around
// the roof and the scanner, at PlanSurvey::instrument_height_m above the
// ground, or at the scanner's height without a ground).
std::vector<Eigen::Vector3d> plan_stations(const PlanSetup &setup);

// The joint TS covariance solve_compute takes (the roof points in the order
// of VehicleConfig::roof_ids, then obs) from the planned survey's network.
Eigen::MatrixXd plan_joint_covariance(const PlanSetup &setup, const std::vector<CommonObs> &obs);

// The reference van's roof points C1..C6 (order a0 a1 b0 b1 front rear) in
// the vehicle frame: the platform corners, the antenna marks.
void plan_default_roof_vehicle(Eigen::Vector3d roof_V[6]);

struct PlanPrediction {
	bool ok = false;                  // false: the geometry is refused (see error)
	std::string error;
	Pose sigma;                       // predicted σ of the extrinsics (m, degrees)
	std::vector<FixPrediction> fixes; // one per planned sphere, in order
	std::vector<bool> used;           // whether the sphere gives a fix the solve uses
	int weakest = -1;                 // 0..5 (x y z alpha beta gamma)
	std::string why;                  // the weakest parameter explained
	double worst = 0;                 // max(σ_t, σ_angle·lever), m
	// The extrinsics' σ from the vehicle frame alone (the roof survey; the
	// common points taken as exact): the floor no sphere placement lowers.
	Pose floor;
	Pose vehicle_sigma;               // σ of vehicle -> TS
};

// Names as in the JSON: x y z alpha beta gamma.
extern const char *const kPlanParamNames[6];

// Scanner-frame coordinates -> TS frame, with the setup's extrinsics and
// the vehicle frame from its roof points.
Eigen::Vector3d plan_scanner_to_ts(const PlanSetup &setup, const Eigen::Vector3d &p_S);

// The predicted sigmas for these spheres (plus the feature point).
PlanPrediction plan_predict(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres);

// The same with the planned survey's joint covariance given (raw surveys
// only; m², the roof points in roof_ids order, then the observations in
// plan_observations' order): the van's network, of which this scanner's
// points are a part (plan_van.hpp).  fixes: the spheres' plan_fix, when the
// caller has them already (empty: computed here).
PlanPrediction plan_predict_joint(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres,
				  const Eigen::MatrixXd &joint, std::vector<FixPrediction> fixes = {});

// The common observations plan_predict gives solve_compute (noiseless; the
// feature point first), for tests that simulate around them.
std::vector<CommonObs> plan_observations(const PlanSetup &setup,
						const std::vector<PlannedSphere> &spheres,
						const std::vector<FixPrediction> &fixes);

// Where spheres can stand: on the ground on stands, inside the fan.
struct PlanReach {
	double stand_min_m = 0.3, stand_max_m = 1.85;   // centre height above the ground (site:)
	double range_min_m = 1.0, range_max_m = 4.0;    // scanner -> centre
	// |y|: 20–50 mm is what the tracker grades good with margin; the search
	// stays at or below 35 mm because nearer R the short arc's mixed end
	// pixels bias r' (measured with bench_plan: three spheres at S = 50 mm
	// gave fixes 1–2 mm low in y and alpha off by −0.12°, 5 standard errors).
	double s_min_m = 0.020, s_max_m = 0.035;
	double fan_margin_deg = 2.0;                    // kept off the fan's ends
	// Spheres on both sides of the scanner (telegram angle below and above
	// 90°): a bias the fixes share along their beams (range offset, mixed
	// pixels against one background) then largely cancels instead of moving
	// the translation; the covariance model cannot see it.
	bool both_sides = true;
	// A recommended sphere locks within this fraction of the dwell, so that
	// its fix is not at the edge of what the tracker accepts.
	double lock_fraction = 0.5;
};

// Scanner frame -> vehicle frame with the setup's extrinsics.
Eigen::Vector3d plan_scanner_to_vehicle(const PlanSetup &setup, const Eigen::Vector3d &p_S);

// Height of a scanner-frame point above the setup's ground (m).
double plan_height_above_ground(const PlanSetup &setup, const Eigen::Vector3d &p_S);

// A placement of `count` spheres among the reachable positions that
// minimises the worst predicted σ (PlanPrediction::worst): candidates on a
// grid of range, angle, stand height and S, the best set found by
// coordinate descent from several starts.  Ids R1..Rn.  Throws InputError
// when no reachable position gives a usable fix.
std::vector<PlannedSphere> plan_recommend(const PlanSetup &setup, int count, const PlanReach &reach);

// ---- the cheapest procedure for a target ------------------------------------

// One way to do the field day: how many spheres, set-ups, faces and rounds.
struct PlanProcedure {
	int spheres = 3, setups = 2, faces = 2, rounds = 1;
};

// Its cost in field minutes, the order the search tries procedures in (a
// model, docs/method.md §5.2): 3 per sphere (stand, placing, dwell), 10 per
// set-up (setting up, levelling), and 0.5 per pointing (one target, one
// face, one round, one set-up), every set-up reading the six roof points,
// the feature point and every sphere.
double plan_cost_min(const PlanProcedure &p);

// What is asked: the worst angular σ (deg) and the worst translation σ
// (mm) of the extrinsics, each NaN when not asked.
struct PlanTarget {
	double deg = NAN, mm = NAN;
	bool met_by(const Pose &sigma) const;
};

struct PlanTried {
	PlanProcedure proc;
	double cost_min = 0;
	Pose sigma;
	bool ok = false, met = false;
};

struct PlanSearch {
	bool met = false;                      // a procedure of the search space reaches the target
	PlanProcedure proc;                    // the cheapest that does (else the best tried)
	std::vector<PlannedSphere> spheres;    // its placement
	PlanPrediction pred;
	std::vector<PlanTried> tried;          // in cost order, up to the one found
};

// Tries the procedures of 2–max_spheres spheres, 1–4 set-ups (or the
// set-ups given), 1–2 faces and 1–3 rounds in order of plan_cost_min and
// returns the first that reaches the target.  The placement for each count
// is plan_recommend's under setup.survey as given (one search per count);
// the survey of each procedure is then adjusted in full.
PlanSearch plan_cheapest(const PlanSetup &setup, const PlanReach &reach, const PlanTarget &target,
			 int max_spheres = 6);

// ---- heading bias -------------------------------------------------------------

// With heading: horizontal the heading is the antenna line's horizontal
// bearing (docs/method.md §6), which differs from the platform's exact
// heading once the van stands out of level and its antennas are not equally
// high above the platform.  The bias (horizontal − platform) at the roof's
// own tilt, and over every direction of a tilt of tilt_deg.
struct HeadingBias {
	double roll_deg = 0, pitch_deg = 0;    // the roof's tilt as surveyed
	double measured_deg = 0;               // the bias at that tilt
	double tilt_deg = 0;
	double rms_deg = 0, max_deg = 0;       // over the tilt's directions
};
HeadingBias plan_heading_bias(const VehicleConfig &veh, const Eigen::Vector3d roof_T[6], double tilt_deg);

}  // namespace lmscal
