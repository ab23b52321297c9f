// SPDX-License-Identifier: BSD-2-Clause
// ground.hpp — the ground consistency check of a parked van: each scanner's
// ground line found robustly among its lowest points (RANSAC, then least
// squares on the inliers), a common ground plane from the scanners that
// agree with each other, and per scanner the height offset (mm) and the
// tilt (deg) of its ground against that plane.
//
// All points are in the vehicle frame (metres, Z up).  Pure computation: no
// I/O, no knowledge of telegrams; cloud.cpp feeds it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct GroundFitOptions {
	double inlier_m = 3 * 0.007;   // 3 σ_r of the LMS511 (docs/method.md §4)
	double band_m = 0.5;           // candidates: points within this of the lowest
	double low_quantile = 0.02;    // "the lowest" = this quantile of Z (ignores a few strays below)
	double max_slope_deg = 20.0;   // the ground is nearly level in the vehicle frame
	int iterations = 500;          // RANSAC pairs drawn
	std::size_t score_sample = 4000; // candidate points scored per pair at most
	std::size_t min_inliers = 30;
	std::uint64_t seed = 0x6c6d7363616cull;
};

// A 3D line: centroid and unit direction, with its inlier statistics.
struct GroundLine {
	Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
	Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
	std::size_t inliers = 0;
	double rms_m = 0;               // RMS distance of the inliers to the line
	double length_m = 0;            // extent of the inliers along the line
};

// Ground line of one scanner's points; the inliers go to *ground.  0, or -1
// with *err when there are too few points or no level line among the lowest.
int ground_fit_line(const std::vector<Eigen::Vector3d> &points_vehicle,
                    const GroundFitOptions &opt, GroundLine *line,
                    std::vector<Eigen::Vector3d> *ground, std::string *err);

// Plane normal·p = d_m, unit normal with normal.z > 0.
struct GroundPlane {
	Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
	double d_m = 0;
	double spread_m = 0;   // RMS extent of the points in the plane's weaker in-plane direction
	double distance_m(const Eigen::Vector3d &p) const { return normal.dot(p) - d_m; }
};

// Least-squares plane through several point sets, each set weighted
// equally whatever its size (a scanner with more points does not dominate).
// -1 when the sets do not span a plane (weaker in-plane spread < min_spread_m).
int ground_fit_plane(const std::vector<const std::vector<Eigen::Vector3d> *> &sets,
                     double min_spread_m, GroundPlane *plane);

struct GroundScanner {
	std::string name;
	std::vector<Eigen::Vector3d> points;   // its ground points (inliers of its line)
	GroundLine line;
};

struct GroundLimits {
	double max_height_mm = 10.0;
	double max_tilt_deg = 0.2;
	double min_spread_m = 0.25;    // a reference plane must be spanned this well
};

struct GroundVerdict {
	std::string name;
	std::size_t points = 0;
	double height_offset_mm = 0;   // its ground above (+) / below (−) the common plane, at its centroid
	double tilt_deg = 0;           // angle between its ground line and the common plane, >= 0
	double rms_mm = 0;             // scatter of its ground points about its own line
	bool in_reference = false;     // used to fit the common plane
	bool ok = true;
};

struct GroundReport {
	GroundPlane plane;
	std::vector<GroundVerdict> scanners;   // input order
	std::vector<std::string> flagged;
	bool ambiguous = false;   // the data cannot say which scanner is wrong
	std::string note;         // why, when ambiguous
	bool ok() const { return flagged.empty(); }
};

// The check.  Needs >= 2 scanners whose ground spans a plane; -1 with *err
// otherwise.  A scanner is flagged when |height| > max_height_mm or tilt >
// max_tilt_deg against the plane of the largest group of scanners that
// agree with each other (pairs are tried as minimal samples).
int ground_check(const std::vector<GroundScanner> &scanners, const GroundLimits &lim,
                 GroundReport *report, std::string *err);

}  // namespace lmscal
