// SPDX-License-Identifier: BSD-2-Clause
// result.hpp — what one solve produces: the data shared by the solver's
// computation (solve.cpp), its JSON output, the version store and the
// reports.  Plain data; units in names (metres, degrees, millimetres).
#pragma once

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace lmscal {

// Six parameters of a transform source -> target (docs/method.md §3):
// p_t = (x, y, z) + R3(gamma)·R2(beta)·R1(alpha)·p_s; angles in degrees.
struct Pose {
	double x_m = 0, y_m = 0, z_m = 0;
	double alpha_deg = 0, beta_deg = 0, gamma_deg = 0;
};

// Parameter k of p in the order x, y, z, alpha, beta, gamma (k >= 5: gamma).
inline double pose_param(const Pose &p, int k)
{
	switch (k) {
	case 0: return p.x_m;
	case 1: return p.y_m;
	case 2: return p.z_m;
	case 3: return p.alpha_deg;
	case 4: return p.beta_deg;
	default: return p.gamma_deg;
	}
}

struct PoseEstimate {
	Pose value;
	Pose sigma;            // standard deviations, same units
};

struct Residual {
	std::string id;            // TS point id
	double dx_mm = 0, dy_mm = 0, dz_mm = 0; // observed − fitted, TS frame
	double norm_mm = 0;
	double standardised = 0;   // Baarda w statistic of the point (largest axis)
};

// One quantity a check compares with its accepted interval [lo, hi]
// (±infinity for a one-sided limit).
struct CheckItem {
	std::string name;          // "x_m", "sigma0", "w", "edge C2-C1", …
	std::string unit;          // "m", "deg", "mm", "" (pure number)
	double value = 0;
	double lo = -std::numeric_limits<double>::infinity();
	double hi = std::numeric_limits<double>::infinity();
	bool ok = true;
};

struct Check {
	std::string name;          // "empirical_range", "sigma0", "outlier", "roof_geometry", …
	bool ok = true;
	std::string message;       // why, in words
	std::string basis;         // where the limits come from ("" when not recorded)
	std::vector<CheckItem> items;   // value and limits of what was compared
};

struct InputFile {
	std::string role;          // "vehicle", "survey", "spheres", "points"
	std::string path;
	std::string sha256;
};

// Where a common point's scanner-frame coordinates came from, so that a
// stored version can be traced back to the daemon's fix or the file row.
struct PointEvidence {
	std::string kind;              // "sphere" (a logged fix), "points" (a --points row),
	                               // "feature" (the vehicle file's feature point); "" = not recorded
	std::string source;            // FILE:LINE of the value used
	double sigma_used_m[3] = {0, 0, 0};   // the scanner-frame sigma the fit assumed, per axis
	// kind "sphere": the fix as the results log gives it (last record of its id).
	std::string fix_id;            // the daemon's id
	std::vector<std::string> merged_ids;  // every id merged into this fix, fix_id first
	std::string scanner, state, quality;
	std::string time;              // RFC 3339, the record used
	std::string first_time;        // RFC 3339, the first record of the id (its lock); "" = not recorded
	long scans = 0, first_scan = 0, last_scan = 0;   // scans fused, device scan counters
	double points_per_scan = 0, rms_m = 0;
	double sigma_m[3] = {0, 0, 0}; // the daemon's standard errors of the centre
};

struct CommonPoint {           // for reports
	std::string id;
	double scanner[3] = {0, 0, 0};   // scanner frame, m
	double ts[3] = {0, 0, 0};        // TS frame, m
	PointEvidence evidence;
};

// The survey adjusted as one network (docs/method.md §5), as reported:
// angles in degrees, lengths in metres.
struct NetSetupSummary {
	std::string id;                // station id, or "(set-up N)"
	std::string file;
	long line = 0;
	double xyz[3] = {0, 0, 0};
	double sigma_xyz[3] = {0, 0, 0};
	double orientation_deg = 0, sigma_orientation_deg = 0;
	bool station_fixed = false, orientation_fixed = false;
};
struct NetPointSummary {
	std::string id;
	double xyz[3] = {0, 0, 0};
	double cov[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};   // m²
	bool fixed = false;
	int observations = 0;
};
struct NetObsSummary {
	std::string file;
	long line = 0;
	int setup = 0;                 // 1-based, into setups
	std::string point;
	std::string kind;              // "hz", "v", "sd"
	double residual = 0;           // observed − adjusted: degrees or m
	double redundancy = 0, w = 0;
	double mdb = 0;                // degrees or m; NaN: not detectable
	double sigma = 0;              // a priori, degrees or m
	bool rejected = false, face2 = false;
};
struct NetworkSummary {
	bool present = false;
	double sigma0 = 0;
	int redundancy = 0;
	int iterations = 0;
	double variance_component[3] = {0, 0, 0};   // hz, v, sd; NaN: no redundancy of that kind
	std::string datum;
	// The instrument's collimation, tilting-axis and vertical-index errors
	// (degrees) where both faces determine them.
	bool instrument_estimated[3] = {false, false, false};
	double instrument_deg[3] = {0, 0, 0};
	double instrument_sigma_deg[3] = {0, 0, 0};
	std::vector<NetSetupSummary> setups;
	std::vector<NetPointSummary> points;
	std::vector<NetObsSummary> observations;
	std::vector<std::string> notes;             // rejections, in words, FILE:LINE first
};

struct SolveResult {
	std::string scanner;
	std::string software_version;
	std::string time_utc;          // RFC 3339
	PoseEstimate vehicle_to_ts;
	PoseEstimate scanner_to_ts;
	PoseEstimate extrinsics;       // scanner -> vehicle
	double scale = 1.0;            // 1 unless --scale
	bool scale_estimated = false;
	std::vector<Residual> residuals;
	double rms_mm = 0;
	double sigma0 = 0;
	int redundancy = 0;
	std::vector<Check> checks;
	bool flagged = false;          // any check failed
	std::vector<InputFile> inputs;
	// What reading the inputs noted without refusing them: repeated survey
	// points merged to their mean, unusable points the solve did not need,
	// skipped records.  Kept with the version so that it can say so later.
	std::vector<std::string> input_notes;
	std::vector<CommonPoint> points;
	std::map<std::string, std::vector<double>> roof_ts; // roof id -> TS xyz, m
	std::map<std::string, double> settings;  // observation precisions assumed, …
	NetworkSummary network;        // present when the survey had raw readings
	// Solved with the vehicle's other scanners in one run (lmscal solve
	// without --scanner): the run's id, and the joint covariance of every
	// scanner's extrinsics, rows (scanner, parameter) in m and degrees.
	std::string solve_id;          // "" when solved alone
	std::vector<std::pair<std::string, std::string>> solve_order;
	std::vector<std::vector<double>> solve_covariance;
	int version = 0;               // store version number, 0 = not stored
	int supersedes = 0;            // previous accepted version, 0 = none
};


}  // namespace lmscal
