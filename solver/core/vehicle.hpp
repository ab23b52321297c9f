// vehicle.hpp — the vehicle file (vehicle.yaml) and the vehicle frame from
// the roof points (METHOD.md §6).  The file names the roof point roles, the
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
//   scanners:
//     - name: rear
//       feature_id: "201"
//       feature_xyz_m: [0, -0.063, 0]
//       empirical_range:            # [centre, tolerance]; angles compared with wrap
//         x_m: [2.49, 0.01]
//         y_m: [0, 0.01]
//         z_m: [-0.68, 0.01]
//         alpha_deg: [358, 1]
//         beta_deg: [360, 1]
//         gamma_deg: [268, 1]
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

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
	std::vector<ScannerConfig> scanners;

	// The six roof ids in the order a0 a1 b0 b1 front rear.
	std::vector<std::string> roof_ids() const;
	const ScannerConfig *scanner(const std::string &name) const;
};

// Reads and validates path; throws InputError (`FILE:LINE: field: message`).
VehicleConfig vehicle_load(const std::string &path);

// Names of the six pose parameters as used in the file and messages.
extern const char *const kPoseParamNames[6];

// Vehicle -> TS transform: p_T = O + R_TC · p_V.
struct VehicleFrame {
	Eigen::Matrix3d R_TC;
	Eigen::Vector3d O;
	Eigen::Vector3d angles_rad;   // α, β, γ as computed (not wrapped)
};

// METHOD.md §6 from the six roof points in TS coordinates, order a0 a1 b0 b1
// front rear (VehicleConfig::roof_ids).  Throws InputError when the geometry
// admits no frame (coincident points, no heading root).
VehicleFrame vehicle_frame_from_roof(const Eigen::Vector3d roof_T[6], double antenna_height_m,
				     Heading heading);

}  // namespace lmscal
