// SPDX-License-Identifier: BSD-2-Clause
// surfaces.hpp — surfaces seen by two scanners, the second half of
// `lmscal ground` (docs/cloud.md): after the ground is found, each scanner's
// remaining points are cut into straight segments (a 2D scanner sees a plane
// as a line in its scan plane), and two segments of two scanners that lie on
// one common plane are one surface seen by both.  Two non-parallel lines fix
// that plane; the consistency measure is the distance between the two lines
// where they pass closest (along the common normal), in mm per surface.
//
// All points are in the vehicle frame (metres).  Pure computation: no I/O;
// cloud.cpp feeds it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "result.hpp"

#include "ground.hpp"

namespace lmscal {

struct SurfaceOptions {
	// Segment finder.
	double inlier_m = 3 * 0.007;      // 3 σ_r of the LMS511, as for the ground line
	double ground_exclude_m = 0.10;   // points this close to (or below) the ground plane are ground
	std::size_t min_points = 100;     // a segment has at least this many points ...
	double min_length_m = 0.5;        // ... and is at least this long
	double max_gap_m = 0.5;           // a gap wider than this along a line splits it
	int max_segments = 8;             // per scanner
	int iterations = 400;             // RANSAC pairs per segment
	std::size_t score_sample = 4000;  // points scored per pair at most
	std::uint64_t seed = 0x73757266616365ull;
	// Pairing.
	double gate_m = 0.10;             // two lines closer than this may be one surface
	double min_angle_deg = 10.0;      // nearly parallel lines are always coplanar: no information
	double reach = 0.5;               // the closest points lie within reach·length beyond a segment's ends
	double ground_angle_deg = 10.0;   // a shared plane this close to the ground's attitude ...
	double ground_near_m = 0.30;      // ... and this close to it is the ground, not a surface
	// Verdict.
	double max_surface_mm = 10.0;
};

// One straight segment of one scanner's points.
struct SurfaceSegment {
	Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
	Eigen::Vector3d direction = Eigen::Vector3d::UnitX();   // unit
	Eigen::Vector3d scan_normal = Eigen::Vector3d::UnitY(); // the scan plane's unit normal
	std::size_t points = 0;
	double t0_m = 0, t1_m = 0;   // extent along direction from the centroid
	double var_t_m2 = 0;         // variance of the points' positions along the line
	double rms_m = 0;            // RMS distance of its points to the line
	double length_m() const { return t1_m - t0_m; }
	Eigen::Vector3d end0() const { return centroid + t0_m * direction; }
	Eigen::Vector3d end1() const { return centroid + t1_m * direction; }
};

// Segments of one scanner's points (the scan plane through origin_vehicle
// with unit normal scan_normal; the points are ordered by beam angle about
// the origin so that RANSAC draws pairs of neighbours).  Sequential RANSAC:
// the line with most inliers, split at gaps wider than max_gap_m, its
// largest contiguous run refitted by least squares and kept when it has
// min_points over min_length_m; its points are removed and the next line
// sought.  Longest first.  Never fails: no segment is an empty list.
void surface_segments(const std::vector<Eigen::Vector3d> &points_vehicle,
                      const Eigen::Vector3d &origin_vehicle, const Eigen::Vector3d &scan_normal,
                      const SurfaceOptions &opt, std::vector<SurfaceSegment> *segments);

// The geometry of two segments taken as one surface.
struct SurfacePair {
	Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, ua × ub, towards a's scanner side
	Eigen::Vector3d point = Eigen::Vector3d::Zero();     // midway between the closest points
	double offset_m = 0;     // b's line minus a's along normal (signed)
	double angle_deg = 0;    // between the two lines, 0…90
	double s_a_m = 0, s_b_m = 0;   // the closest points along each line from its centroid
	double noise_m = 0;      // 1 σ of offset_m from the two line fits' scatter
};

// The pair's geometry; 0 when a and b pass the gates of one surface (angle
// ≥ min_angle_deg, |offset| ≤ gate_m, closest points within reach), -1 not.
// origin_a: a's scanner, to orient the normal.
int surface_pair(const SurfaceSegment &a, const SurfaceSegment &b, const Eigen::Vector3d &origin_a,
                 const SurfaceOptions &opt, SurfacePair *pair);

// One scanner's input: its points (all of them, ground included: the points
// near the ground plane are dropped here), its origin and scan plane normal
// from its extrinsics.
struct SurfaceScanner {
	std::string name;
	const std::vector<Eigen::Vector3d> *points_vehicle = nullptr;
	Eigen::Vector3d origin_vehicle = Eigen::Vector3d::Zero();
	Eigen::Vector3d scan_normal = Eigen::Vector3d::UnitY();
};

struct SharedSurface {
	std::size_t a = 0, b = 0;        // scanner indices, a < b
	std::string name_a, name_b;
	SurfaceSegment seg_a, seg_b;
	SurfacePair pair;
	double offset_mm = 0;            // pair.offset_m in mm
	double angle_deg = 0;
	double noise_mm = 0;
	bool ok = true;                  // |offset_mm| ≤ max_surface_mm
};

struct SurfaceReport {
	std::vector<std::string> names;           // per scanner, input order
	std::vector<Eigen::Vector3d> origins_vehicle;   // per scanner (for drawings)
	std::vector<std::size_t> segments;        // per scanner: segments found off the ground
	std::vector<SharedSurface> surfaces;      // by scanner pair, then |offset|
	std::vector<std::string> flagged;         // "a+b" per flagged surface
	bool ok() const { return flagged.empty(); }
};

// The standard deviation (m) of a shared surface's offset that the two
// scanners' extrinsics carry: cov12 is the joint covariance of (pose_a,
// pose_b), x, y, z in m and α, β, γ in degrees, the cross blocks those of a
// van solved in one run (zero for two separate solves).  Each segment moves
// rigidly with its scanner's pose; the offset is re-measured along the
// normal the two moved lines span (central differences).
double surface_offset_sigma_m(const SharedSurface &s, const Pose &pose_a, const Pose &pose_b,
                              const Eigen::Matrix<double, 12, 12> &cov12);

// The check: segments per scanner off `ground`, every pair of scanners'
// segments matched (each segment used once per scanner pair, closest
// matches first), each surface judged against opt.max_surface_mm.
void surfaces_check(const std::vector<SurfaceScanner> &scanners, const GroundPlane &ground,
                    const SurfaceOptions &opt, SurfaceReport *report);

}  // namespace lmscal
