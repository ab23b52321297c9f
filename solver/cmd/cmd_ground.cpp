// SPDX-License-Identifier: BSD-2-Clause
// cmd_ground.cpp — `lmscal ground`: on a parked van, every scanner's view of
// the ground against the common ground plane (height offset and tilt), and
// the surfaces the scanners share (docs/cloud.md).
#include "commands.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloud_args.hpp"
#include "frames.hpp"
#include "ground.hpp"
#include "ground_report.hpp"
#include "recording.hpp"
#include "report_text.hpp"
#include "result.hpp"
#include "rigid.hpp"
#include "store.hpp"
#include "surfaces.hpp"

namespace lmscal {

namespace {

// The stored version each source's pose came from, read once (false where
// the pose was given on the command line or the version cannot be read).
std::vector<bool> stored_versions(const Common &c, std::vector<SolveResult> *r)
{
	std::vector<bool> ok(c.sources.size(), false);
	r->assign(c.sources.size(), SolveResult());
	for (std::size_t k = 0; k < c.sources.size(); ++k) {
		const std::string &from = c.sources[k].pose_from;
		if (from.compare(0, 6, "store ") != 0)
			continue;
		try {
			(*r)[k] = store_load(c.store, c.sources[k].name, store_parse_version(from.substr(6)));
			ok[k] = true;
		} catch (const std::exception &) {
		}
	}
	return ok;
}

// The joint covariance (m, degrees) of two scanners' extrinsics for the
// sigma of a surface they share, from their stored versions: the stored
// joint covariance when one van solve made both, else each version's own
// sigmas, independent.
Eigen::Matrix<double, 12, 12> pair_covariance(const SolveResult &ra, const SolveResult &rb, std::string *basis)
{
	const SolveResult *r[2] = {&ra, &rb};
	Eigen::Matrix<double, 12, 12> cov = Eigen::Matrix<double, 12, 12>::Zero();
	if (!ra.solve_id.empty() && ra.solve_id == rb.solve_id) {
		int at[2] = {-1, -1};
		for (size_t i = 0; i < ra.solve_order.size(); i += 6)
			for (int k = 0; k < 2; ++k)
				if (ra.solve_order[i].first == r[k]->scanner)
					at[k] = (int)i;
		if (at[0] >= 0 && at[1] >= 0) {
			for (int p = 0; p < 2; ++p)
				for (int q = 0; q < 2; ++q)
					for (int i = 0; i < 6; ++i)
						for (int j = 0; j < 6; ++j)
							cov(6 * p + i, 6 * q + j) =
								ra.solve_covariance[(size_t)(at[p] + i)][(size_t)(at[q] + j)];
			*basis = "joint solve " + ra.solve_id;
			return cov;
		}
	}
	for (int k = 0; k < 2; ++k)
		for (int i = 0; i < 6; ++i) {
			const double sg = pose_param(r[k]->extrinsics.sigma, i);
			cov(6 * k + i, 6 * k + i) = std::isfinite(sg) ? sg * sg : 0.0;
		}
	*basis = "separate solves, independent";
	return cov;
}

}  // namespace

int cmd_ground(int argc, char **argv)
{
	Common c;
	bool json = false;
	std::string report_path;
	GroundLimits lim;
	SurfaceOptions surf;
	double noise_mm = 7.0;
	CliArgs a;
	if (cloud_parse_args(argc, argv, "ground", {"--report", "--max-height-mm", "--max-tilt-deg",
	                                            "--range-noise-mm", "--max-surface-mm"},
	                     {"--json"}, &a) != 0) {
		std::fputs(kGroundUsage, stderr);
		return kExitUsage;
	}
	if (a.has("--help")) {
		std::fputs(kGroundUsage, stdout);
		return kExitOk;
	}
	json = a.has("--json");
	if (a.has("--report") && (report_path = a.get("--report")).empty()) {
		fail_msg("ground", "--report: missing value (FILE.html)");
		std::fputs(kGroundUsage, stderr);
		return kExitUsage;
	}
	// Each a number above zero.
	const std::pair<const char *, double *> numbers[] = {
		{"--max-height-mm", &lim.max_height_mm},
		{"--max-tilt-deg", &lim.max_tilt_deg},
		{"--range-noise-mm", &noise_mm},
		{"--max-surface-mm", &surf.max_surface_mm},
	};
	for (const auto &nv : numbers) {
		if (!a.has(nv.first))
			continue;
		double v;
		if (parse_double(a.get(nv.first), &v) != 0 || !(v > 0)) {
			fail_msg("ground", std::string(nv.first) + ": want a number above 0");
			std::fputs(kGroundUsage, stderr);
			return kExitUsage;
		}
		*nv.second = v;
	}
	if (parse_common(a, "ground", &c) != 0) {
		std::fputs(kGroundUsage, stderr);
		return kExitUsage;
	}
	GroundFitOptions fit;
	fit.inlier_m = 3.0 * noise_mm * 1e-3;
	surf.inlier_m = fit.inlier_m;
	std::vector<GroundScanner> scanners;
	// Every scanner's reservoir is kept for the shared surfaces (at most
	// kGroundMaxPoints each, so bounded whatever the recordings' length).
	std::vector<std::vector<Eigen::Vector3d>> all_points;
	nlohmann::json inputs = nlohmann::json::array();
	std::string err;
	Progress progress("ground");
	std::vector<Eigen::Vector3d> scan_pts;
	scan_pts.reserve(LMD_MAX_POINTS * 5);
	for (const auto &s : c.sources) {
		RecordingReader rd;
		if (rd.open(s.path, &err) != 0) {
			fail_msg("ground", err);
			return kExitError;
		}
		BeamTable beams(s.pose);
		Reservoir res(kGroundMaxPoints);
		const std::uint64_t total = file_size(s.path);
		std::uint64_t kept = 0;
		int r;
		while ((r = rd.next(&err)) == 1) {
			const std::uint32_t scan = rd.scan_counter_ext();
			if (scan < c.first || scan > c.last)
				continue;
			++kept;
			scan_pts.clear();
			cloud_scan_points(rd.scan(), beams, c.echo_mask, &scan_pts);
			for (const auto &p : scan_pts)
				res.add(p);
			progress.update(s.name, kept, res.seen(), rd.stats().bytes, total);
		}
		progress.update(s.name, kept, res.seen(), rd.stats().bytes, total, true);
		progress.done();
		if (r < 0) {
			fail_msg("ground", err);
			return kExitError;
		}
		warn_stats("ground", s, rd.stats());
		if (kept == 0) {
			fail_msg("ground", s.path + ": no LMDscandata telegram" +
			                       std::string(c.have_range ? " in the --scans range" : ""));
			return kExitError;
		}
		GroundScanner g;
		g.name = s.name;
		if (ground_fit_line(res.points(), fit, &g.line, &g.points, &err) != 0) {
			fail_msg("ground", s.name + " (" + s.path + "): no ground found: " + err);
			return kExitError;
		}
		nlohmann::json j = stats_json(s, rd.stats());
		j["scans_used"] = kept;
		j["points"] = res.seen();
		inputs.push_back(j);
		scanners.push_back(std::move(g));
		all_points.push_back(std::move(res.points()));
	}
	GroundReport rep;
	if (ground_check(scanners, lim, &rep, &err) != 0) {
		fail_msg("ground", err);
		return kExitError;
	}
	std::vector<SurfaceScanner> surf_in;
	for (std::size_t i = 0; i < scanners.size(); ++i) {
		const Pose &pose = c.sources[i].pose;
		SurfaceScanner s;
		s.name = scanners[i].name;
		s.points_vehicle = &all_points[i];
		const Rigid3d vehicle_T_scanner = Rigid3d::from_pose(pose);
		s.origin_vehicle = vehicle_T_scanner.translation();
		s.scan_normal = vehicle_T_scanner.rotation() * Eigen::Vector3d::UnitY();   // the beams lie in scanner y = 0
		surf_in.push_back(s);
	}
	SurfaceReport srep;
	surfaces_check(surf_in, rep.plane, surf, &srep);
	const bool all_ok = rep.ok() && srep.ok();
	// What the extrinsics' uncertainty makes of each shared surface's offset.
	std::vector<double> sigma_mm(srep.surfaces.size(), -1.0);
	std::vector<std::string> sigma_basis(srep.surfaces.size(), "poses given, no covariance");
	std::vector<SolveResult> stored;
	const std::vector<bool> have = srep.surfaces.empty() ? std::vector<bool>() : stored_versions(c, &stored);
	for (size_t k = 0; k < srep.surfaces.size(); ++k) {
		const SharedSurface &s = srep.surfaces[k];
		if (!have[s.a] || !have[s.b])
			continue;
		const Eigen::Matrix<double, 12, 12> cov = pair_covariance(stored[s.a], stored[s.b], &sigma_basis[k]);
		sigma_mm[k] = 1e3 * surface_offset_sigma_m(s, c.sources[s.a].pose, c.sources[s.b].pose, cov);
	}
	auto offset_sigma = [&](const SharedSurface &s) { return sigma_mm[(size_t)(&s - srep.surfaces.data())]; };
	if (!report_path.empty()) {
		std::vector<GroundProfile> profiles;
		std::vector<GroundReportInput> report_inputs;
		for (std::size_t i = 0; i < scanners.size(); ++i) {
			GroundProfile p = ground_profile_make(scanners[i], rep.scanners[i].ok);
			const Pose &pose = c.sources[i].pose;
			p.have_origin = true;
			p.origin_vehicle = Rigid3d::from_pose(pose).translation();
			profiles.push_back(std::move(p));
			report_inputs.push_back({c.sources[i].name, c.sources[i].path, c.sources[i].pose_from,
			                         inputs[i]["scans_used"].get<std::uint64_t>(),
			                         inputs[i]["points"].get<std::uint64_t>()});
		}
		try {
			report_html_ground_write(report_path, rep, lim, profiles, report_inputs, &srep,
			                         surf.max_surface_mm);
		} catch (const std::exception &e) {
			fail_msg("ground", e.what());
			return kExitError;
		}
	}
	if (json) {
		nlohmann::json js = nlohmann::json::array();
		for (std::size_t i = 0; i < rep.scanners.size(); ++i) {
			const GroundVerdict &v = rep.scanners[i];
			const GroundLine &l = scanners[i].line;
			js.push_back({{"name", v.name},
			              {"ground_points", v.points},
			              {"height_offset_mm", v.height_offset_mm},
			              {"tilt_deg", v.tilt_deg},
			              {"rms_mm", v.rms_mm},
			              {"line_length_m", l.length_m},
			              {"centroid", {l.centroid.x(), l.centroid.y(), l.centroid.z()}},
			              {"in_reference", v.in_reference},
			              {"ok", v.ok}});
		}
		nlohmann::json jsurf = nlohmann::json::array();
		for (const SharedSurface &s : srep.surfaces)
			jsurf.push_back({{"scanners", {s.name_a, s.name_b}},
			                 {"points", {s.seg_a.points, s.seg_b.points}},
			                 {"offset_mm", s.offset_mm},
			                 {"offset_sigma_mm", offset_sigma(s) >= 0 ? nlohmann::json(offset_sigma(s))
			                                                        : nlohmann::json(nullptr)},
			                 {"offset_sigma_basis", sigma_basis[(size_t)(&s - srep.surfaces.data())]},
			                 {"angle_deg", s.angle_deg},
			                 {"noise_mm", s.noise_mm},
			                 {"normal", {s.pair.normal.x(), s.pair.normal.y(), s.pair.normal.z()}},
			                 {"point", {s.pair.point.x(), s.pair.point.y(), s.pair.point.z()}},
			                 {"ok", s.ok}});
		nlohmann::json jseg = nlohmann::json::object();
		for (std::size_t i = 0; i < scanners.size(); ++i)
			jseg[scanners[i].name] = srep.segments[i];
		const GroundPlane &p = rep.plane;
		nlohmann::json j{{"ok", all_ok},
		                 {"flagged", rep.flagged},
		                 {"surfaces_flagged", srep.flagged},
		                 {"ambiguous", rep.ambiguous},
		                 {"limits", {{"max_height_mm", lim.max_height_mm},
		                             {"max_tilt_deg", lim.max_tilt_deg},
		                             {"max_surface_mm", surf.max_surface_mm}}},
		                 {"plane", {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
		                            {"d_m", p.d_m}}},
		                 {"scanners", js},
		                 {"surfaces", jsurf},
		                 {"segments", jseg},
		                 {"inputs", inputs}};
		if (!rep.note.empty())
			j["note"] = rep.note;
		std::printf("%s\n", j.dump().c_str());
	} else {
		const GroundPlane &p = rep.plane;
		double tilt = std::acos(std::min(1.0, p.normal.z())) * 180.0 / kPi;
		std::printf("common ground plane: normal (%.5f, %.5f, %.5f), %.4f m below the origin, "
		            "%.3f deg from the vehicle XY plane\n",
		            p.normal.x(), p.normal.y(), p.normal.z(), -p.d_m, tilt);
		std::printf("%-12s %8s %10s %9s %8s  %s\n", "scanner", "points", "height_mm", "tilt_deg",
		            "rms_mm", "verdict");
		for (const auto &v : rep.scanners)
			std::printf("%-12s %8zu %+10.2f %9.3f %8.2f  %s%s\n", v.name.c_str(), v.points,
			            v.height_offset_mm, v.tilt_deg, v.rms_mm, v.ok ? "ok" : "FLAGGED",
			            v.in_reference ? "" : " (not in the reference plane)");
		std::printf("limits: |height| <= %.2f mm, tilt <= %.3f deg\n", lim.max_height_mm,
		            lim.max_tilt_deg);
		if (!rep.note.empty())
			std::printf("note: %s\n", rep.note.c_str());
		if (srep.surfaces.empty()) {
			std::string segs;
			for (std::size_t i = 0; i < scanners.size(); ++i)
				segs += (i ? ", " : "") + scanners[i].name + " " + std::to_string(srep.segments[i]);
			std::printf("shared surfaces: none found (segments off the ground: %s)\n", segs.c_str());
		} else {
			std::printf("%-24s %9s %9s %10s %9s %8s %9s  %s\n", "shared surface", "points_a", "points_b",
			            "offset_mm", "angle_deg", "noise_mm", "sigma_mm", "verdict");
			for (const SharedSurface &s : srep.surfaces)
				std::printf("%-24s %9zu %9zu %+10.2f %9.1f %8.2f %9s  %s\n", (s.name_a + "+" + s.name_b).c_str(),
				            s.seg_a.points, s.seg_b.points, s.offset_mm, s.angle_deg, s.noise_mm,
				            offset_sigma(s) >= 0 ? fixed_text(offset_sigma(s), 2, false, "-").c_str() : "-",
				            s.ok ? "ok" : "FLAGGED");
			// Where each sigma_mm comes from: the extrinsics' covariance.
			for (size_t k = 0; k < srep.surfaces.size(); ++k)
				if (k == 0 || sigma_basis[k] != sigma_basis[k - 1])
					std::printf("sigma_mm: the offset's sigma from the extrinsics, %s\n", sigma_basis[k].c_str());
		}
		std::printf("limit: |surface offset| <= %.2f mm\n", surf.max_surface_mm);
	}
	if (!rep.ok()) {
		std::string names;
		for (const auto &f : rep.flagged)
			names += (names.empty() ? "" : ", ") + f;
		fail_msg("ground", "flagged: " + names);
	}
	if (!srep.ok()) {
		std::string names;
		for (const auto &f : srep.flagged)
			names += (names.empty() ? "" : ", ") + f;
		fail_msg("ground", "flagged surface: " + names);
	}
	if (!all_ok)
		return kExitFlagged;
	return kExitOk;
}


}  // namespace lmscal
