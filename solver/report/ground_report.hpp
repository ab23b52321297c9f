// SPDX-License-Identifier: BSD-2-Clause
// ground_report.hpp — the drawing of the fused ground profile per scanner,
// for the HTML pages: `lmscal ground --report` (the whole ground check on
// one page) and `lmscal solve --report --recording` (one scanner's ground
// mapped with the extrinsics just computed).
//
// A profile is a scanner's ground inliers (vehicle frame, m), decimated to a
// bounded number, and its fitted ground line.  They are drawn as height above
// a reference plane (mm, exaggerated vertically) against the position along
// the scanner's ground line (m), plus a plan view (vehicle X–Y) of where each
// ground line lies.  The page and SVG helpers are html.hpp's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ground.hpp"
#include "surfaces.hpp"
#include "result.hpp"

namespace lmscal {

// Points drawn per scanner at most: enough to show the scatter and its
// structure, small enough that three scanners make a page of a few 100 kB.
constexpr std::size_t kGroundProfileMaxPoints = 2000;

struct GroundProfile {
	std::string name;
	std::vector<Eigen::Vector3d> points_vehicle;   // decimated ground inliers, m
	GroundLine line;                               // fitted on all the inliers
	bool have_origin = false;
	Eigen::Vector3d origin_vehicle = Eigen::Vector3d::Zero();   // the scanner's origin
	bool ok = true;                                // false: drawn and labelled as flagged
};

// The profile of one scanner: an evenly strided subset of at most max_points
// of g.points (all of them when there are fewer), its line, ok.
GroundProfile ground_profile_make(const GroundScanner &g, bool ok,
                                  std::size_t max_points = kGroundProfileMaxPoints);

// Horizontal unit direction of a ground line within plane (its direction
// with the plane-normal part removed), signed so that its larger X/Y
// component is positive: profiles read the same way whatever RANSAC drew.
Eigen::Vector3d ground_profile_axis(const GroundLine &line, const GroundPlane &plane);

// Two SVG drawings with their captions (HTML fragment, no <h2>): the
// profiles against plane (zero line labelled plane_label; the dotted lines
// at ±limit_mm when limit_mm > 0) and the plan view.  Each scanner's points
// are one <g class="ground-scanner" data-scanner="NAME"> holding one
// <path class="ground-points"> and one <line class="ground-line">.
std::string ground_profile_svg(const std::vector<GroundProfile> &profiles, const GroundPlane &plane,
                               const std::string &plane_label, double limit_mm);

// What the ground page says about each input.
struct GroundReportInput {
	std::string name, recording, extrinsics_from;
	std::uint64_t scans_used = 0, points = 0;
};

// The `lmscal ground --report` page: verdict, common plane, verdict table,
// the shared surfaces (when surfaces is given: one table row per surface,
// data-scanners="A+B", data-verdict), the drawings, the inputs.  profiles
// and inputs in rep.scanners' order.
std::string report_html_ground(const GroundReport &rep, const GroundLimits &lim,
                               const std::vector<GroundProfile> &profiles,
                               const std::vector<GroundReportInput> &inputs,
                               const SurfaceReport *surfaces = nullptr, double max_surface_mm = 10.0);
// Writes it; throws std::runtime_error naming the path on I/O error.
void report_html_ground_write(const std::string &path, const GroundReport &rep,
                              const GroundLimits &lim, const std::vector<GroundProfile> &profiles,
                              const std::vector<GroundReportInput> &inputs,
                              const SurfaceReport *surfaces = nullptr, double max_surface_mm = 10.0);

// For the solve report: the ground of one recording mapped with
// vehicle_T_scanner, as an HTML section (<h2> and all).  One line fixes no
// plane: the zero line is the plane through the ground line that is level
// across it (the fitted line itself), the drawing shows the scatter about
// it, and the table gives the line's height and tilt in the vehicle frame.
// With vehicle_to_ts (the solve's) the section also gives a verdict on the
// line's tilt against the horizontal the levelled total station defines:
// within max_tilt_deg the extrinsics and a level ground agree; beyond it
// either the ground slopes along the scan line or the tilt is off.
// points_vehicle: the recording's vehicle-frame sample (io/recording.hpp,
// cloud_sample_recording), from `scans` scans; recording names it.  0, or -1
// with *err naming the recording (no ground line).
int ground_profile_section(const std::vector<Eigen::Vector3d> &points_vehicle, const std::string &recording,
                           std::uint64_t scans, const std::string &name, const Pose &vehicle_T_scanner,
                           double range_noise_mm, std::string *html, std::string *err,
                           const Pose *vehicle_to_ts = nullptr, double max_tilt_deg = 0.2);

}  // namespace lmscal
