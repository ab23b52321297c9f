// SPDX-License-Identifier: BSD-2-Clause
// vehicle.hpp — the vehicle file (vehicle.yaml) and the vehicle frame from
// the roof points (docs/method.md §6).  The file names the roof point roles, the
// heading method, the sphere radius, the observation precisions the
// adjustment assumes, and per scanner its feature point and empirical range.
//
// File layout (every key below except `scanners` has the default shown;
// unknown or duplicate keys are errors):
//
//   edge_a: [C2, C1]          # long platform edge, front -> rear
//   edge_b: [C4, C5]          # the other long edge (+Y side of a), front -> rear
//   front_antenna: C3
//   rear_antenna: C6
//   antenna_height_m: 0.317   # antenna mark C3 above the platform origin
//   heading: platform         # or horizontal (the paper's)
//   sphere:
//     radius_m: 0.075
//   precision:
//     ts_sigma_m: 0.002             # every TS coordinate, 1 sigma per axis
//     sphere_sigma_floor_m: 0.001   # least sigma of a logged sphere centre axis
//     points_sigma_m: 0.005         # every --points coordinate (its feature row too)
//     feature_sigma_m: 0.001        # the feature point's scanner-frame coordinates
//     covariance: a_priori          # or a_posteriori (scaled by sigma0^2)
//     min_spread_m: 0.05            # refuse near-collinear common points
//     match_tolerance_m: 0.015      # automatic sphere matching, RMS distance mismatch
//     heading_bias_limit_deg: 0.2   # heading: horizontal, its bias at the surveyed tilt
//   instrument:                     # optional: the weights of raw readings (docs/method.md §5)
//     sigma_hz_arcsec: 1            # direction, one reading
//     sigma_v_arcsec: 1             # zenith angle (default: sigma_hz_arcsec)
//     sigma_d_mm: 1                 # distance: sigma_d_mm + sigma_d_ppm·D
//     sigma_d_ppm: 1.5
//     centring_mm: 0.5              # target centring, one offset per set-up and point
//   roof_geometry:                  # optional: nominal roof, checked against the survey
//     edge_a_m: 0.985               # length of edge a (any key may be left out)
//     edge_b_m: 0.987
//     front_width_m: 0.979          # edge_a[0] -> edge_b[0]
//     rear_width_m: 0.979           # edge_a[1] -> edge_b[1]
//     antenna_above_corners_m: [0.271, -0.26]   # front, rear antenna above the corners' plane
//     tolerance_m: 0.01             # lengths and heights
//     right_angle_tolerance_deg: 1  # the four corner angles against 90°
//   site:                           # optional: where the van is calibrated (`lmscal plan`)
//     ground_z_m: -1.74             # the ground's height in the vehicle frame
//     stand_height_m: [0.3, 1.85]   # sphere centres the stands reach, above the ground
//   scanners:
//     - name: rear
//       feature_id: "201"
//       feature_xyz_m: [0, -0.063, 0]
//       empirical_range:            # [centre, tolerance]; angles compared with wrap;
//                                   # replaced by the store's history once it has
//                                   # kWindowMinVersions accepted versions (below)
//         x_m: [2.49, 0.01]
//         y_m: [0, 0.01]
//         z_m: [-0.68, 0.01]
//         alpha_deg: [358, 1]
//         beta_deg: [360, 1]
//         gamma_deg: [268, 1]
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "network.hpp"
#include "result.hpp"

namespace lmscal {

enum class Heading { Platform, Horizontal };

struct RangeParam {
	double centre = 0, tolerance = 0;
	bool set = false;
};

struct ScannerConfig {
	std::string name;
	std::string feature_id;
	Eigen::Vector3d feature_xyz_m = Eigen::Vector3d(0, -0.063, 0);
	// x_m, y_m, z_m, alpha_deg, beta_deg, gamma_deg.
	RangeParam range[6];
	long line = 0;
};

// Nominal roof geometry; NaN = not given (only the given ones are checked).
struct RoofGeometry {
	bool set = false;              // the file has a roof_geometry block
	double edge_a_m = NAN, edge_b_m = NAN, front_width_m = NAN, rear_width_m = NAN;
	double front_antenna_above_m = NAN, rear_antenna_above_m = NAN;
	double tolerance_m = 0.01;
	double right_angle_tolerance_deg = 1.0;
	long line = 0;
};

// Where the van is calibrated: the ground under it and how high the sphere
// stands reach (`lmscal plan`).  From the vehicle file's `site:` block or a
// site file with the same keys at top level.
struct SiteConfig {
	bool ground_set = false;       // ground_z_m given
	double ground_z_m = NAN;       // vehicle frame, m
	double stand_lo_m = 0.3, stand_hi_m = 1.85;   // centre height above the ground
	std::string file;              // where it was read, "" when not given
	long line = 0;
};

struct VehicleConfig {
	std::string path;
	std::string edge_a[2] = {"C2", "C1"};
	std::string edge_b[2] = {"C4", "C5"};
	std::string front_antenna = "C3";
	std::string rear_antenna = "C6";
	double antenna_height_m = 0.317;
	Heading heading = Heading::Platform;
	double sphere_radius_m = 0.075;
	double ts_sigma_m = 0.002;
	double sphere_sigma_floor_m = 0.001;
	double points_sigma_m = 0.005;
	double feature_sigma_m = 0.001;
	bool a_posteriori = false;
	double min_spread_m = 0.05;
	double match_tolerance_m = 0.015;
	// heading: horizontal against the exact heading at the surveyed roof:
	// a larger difference is flagged (a van standing out of level).
	double heading_bias_limit_deg = 0.2;
	// The raw readings' weights: from `instrument:`, else from ts_sigma_m.
	InstrumentModel instrument;
	RoofGeometry roof_geometry;
	SiteConfig site;
	std::vector<ScannerConfig> scanners;

	// The six roof ids in the order a0 a1 b0 b1 front rear.
	std::vector<std::string> roof_ids() const;
	const ScannerConfig *scanner(const std::string &name) const;
};


// Names of the six pose parameters as used in the file and messages.
extern const char *const kPoseParamNames[6];

// Vehicle -> TS transform: p_T = O + R_TC · p_V.
struct VehicleFrame {
	Eigen::Matrix3d R_TC;
	Eigen::Vector3d O;
	Eigen::Vector3d angles_rad;   // α, β, γ as computed (not wrapped)
};

// docs/method.md §6 from the six roof points in TS coordinates, order a0 a1 b0 b1
// front rear (VehicleConfig::roof_ids).  Throws InputError when the geometry
// admits no frame (coincident points, no heading root).
VehicleFrame vehicle_frame_from_roof(const Eigen::Vector3d roof_T[6], double antenna_height_m,
				     Heading heading);

// The roof as surveyed: edge lengths, widths, the four corner angles and the
// antennas' heights above the least-squares plane of the four corners
// (its normal on the side of TS +Z).  Order of roof_T as above.
struct RoofMeasured {
	double edge_a_m = 0, edge_b_m = 0, front_width_m = 0, rear_width_m = 0;
	double corner_angle_deg[4] = {0, 0, 0, 0};   // at a0, a1, b1, b0
	double front_antenna_above_m = 0, rear_antenna_above_m = 0;
};
RoofMeasured roof_measure(const Eigen::Vector3d roof_T[6]);

// A solve's points in the vehicle frame, for drawings: roof and common
// points taken from the TS frame with the inverse of vehicle -> TS, the
// residual vectors rotated likewise, the scanner's origin and axes from the
// extrinsics.
struct VehicleScene {
	std::vector<std::pair<std::string, Eigen::Vector3d>> roof;      // m
	std::vector<std::pair<std::string, Eigen::Vector3d>> common;    // m
	std::vector<Eigen::Vector3d> residual_m;                        // per common point
	Eigen::Vector3d scanner_origin = Eigen::Vector3d::Zero();
	Eigen::Matrix3d scanner_axes = Eigen::Matrix3d::Identity();     // columns: scanner x, y, z
	double sphere_radius_m = 0.075;
};
VehicleScene vehicle_scene(const SolveResult &r);

// ---- the empirical range ---------------------------------------------------
//
// The window the empirical-range check applies to a scanner's extrinsics.
// From the store: once at least kWindowMinVersions accepted versions were
// solved against the vehicle file's current window for that scanner, the
// window is their mean ± kWindowK sample standard deviations (n − 1, angles
// unwrapped as in `repeat`), each half-width at least kWindowMinHalfWidth;
// the most recent kWindowMaxVersions count.  Until then the vehicle file's
// window applies.  Editing the file's window (after a remount) restarts the
// history.  docs/store.md explains the choice of k.
constexpr int kWindowMinVersions = 10;
constexpr int kWindowMaxVersions = 30;
constexpr double kWindowK = 5.0;
extern const double kWindowMinHalfWidth[6];   // m, m, m, deg, deg, deg

struct EmpiricalWindow {
	bool set = false;
	std::string source;            // "vehicle file" or "store history"
	int versions = 0;              // accepted versions the history window is taken from
	double centre[6] = {0, 0, 0, 0, 0, 0};      // m and degrees
	double half_width[6] = {0, 0, 0, 0, 0, 0};
	double spread[6] = {0, 0, 0, 0, 0, 0};      // the history's standard deviations
};

// The window for sc: from history (accepted extrinsics, oldest first, each
// already known to have been solved against sc's current file window) when
// there are enough, else the vehicle file's.
EmpiricalWindow empirical_window(const ScannerConfig &sc, const std::vector<Pose> &history);

}  // namespace lmscal
