// SPDX-License-Identifier: BSD-2-Clause
// surfaces.cpp — straight segments per scanner (sequential RANSAC in beam
// order, split at gaps, least squares on the largest run) and their pairing
// into surfaces seen by two scanners.
//
// Why the line-to-line distance: a 2D scanner's line on a plane is all it
// knows of the plane, and two non-parallel lines are coplanar exactly when
// the distance along their common normal is zero.  A calibration error that
// moves one scanner's line off the other's plane shows there directly, in
// mm, whatever the surface's attitude; one that slides the line within the
// plane does not (docs/cloud.md, what it can and cannot see).
#include "surfaces.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "frames.hpp"

namespace lmscal {

namespace {

constexpr double kPiS = 3.14159265358979323846;

double line_distance(const Eigen::Vector3d &p, const Eigen::Vector3d &c, const Eigen::Vector3d &u)
{
	Eigen::Vector3d v = p - c;
	return (v - v.dot(u) * u).norm();
}

// Indices (into pts) of the largest run of points within inlier_m of the
// line (c, u), contiguous along it with no gap wider than max_gap_m; when
// window is set, only points with t in [lo, hi] count.
std::vector<std::size_t> largest_run(const std::vector<Eigen::Vector3d> &pts, const Eigen::Vector3d &c,
                                     const Eigen::Vector3d &u, const SurfaceOptions &opt, bool window,
                                     double lo, double hi)
{
	std::vector<std::pair<double, std::size_t>> in;
	for (std::size_t i = 0; i < pts.size(); ++i) {
		if (line_distance(pts[i], c, u) > opt.inlier_m)
			continue;
		double t = (pts[i] - c).dot(u);
		if (window && (t < lo || t > hi))
			continue;
		in.emplace_back(t, i);
	}
	std::sort(in.begin(), in.end());
	std::size_t best_lo = 0, best_n = 0, start = 0;
	for (std::size_t k = 1; k <= in.size(); ++k) {
		if (k == in.size() || in[k].first - in[k - 1].first > opt.max_gap_m) {
			if (k - start > best_n) {
				best_n = k - start;
				best_lo = start;
			}
			start = k;
		}
	}
	std::vector<std::size_t> run;
	run.reserve(best_n);
	for (std::size_t k = best_lo; k < best_lo + best_n; ++k)
		run.push_back(in[k].second);
	return run;
}

// Least-squares line through pts[idx]: centroid, principal direction and
// the statistics of the segment.
SurfaceSegment fit_segment(const std::vector<Eigen::Vector3d> &pts, const std::vector<std::size_t> &idx,
                           const Eigen::Vector3d &scan_normal)
{
	SurfaceSegment s;
	s.scan_normal = scan_normal;
	Eigen::Vector3d c = Eigen::Vector3d::Zero();
	for (std::size_t i : idx)
		c += pts[i];
	c /= double(idx.size());
	Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
	for (std::size_t i : idx) {
		Eigen::Vector3d v = pts[i] - c;
		S += v * v.transpose();
	}
	Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
	Eigen::Vector3d u = es.eigenvectors().col(2).normalized();
	// A fixed sign (largest component positive): the same segment reads the
	// same way whatever RANSAC drew.
	Eigen::Index big;
	u.cwiseAbs().maxCoeff(&big);
	if (u(big) < 0)
		u = -u;
	s.centroid = c;
	s.direction = u;
	s.points = idx.size();
	double ss = 0, st = 0;
	bool first = true;
	for (std::size_t i : idx) {
		double t = (pts[i] - c).dot(u);
		double d = line_distance(pts[i], c, u);
		ss += d * d;
		st += t * t;
		if (first || t < s.t0_m)
			s.t0_m = t;
		if (first || t > s.t1_m)
			s.t1_m = t;
		first = false;
	}
	s.rms_m = std::sqrt(ss / double(idx.size()));
	s.var_t_m2 = st / double(idx.size());
	return s;
}

// 1 σ of a segment's line across `normal` at position s along it (from its
// centroid): the scatter lies in the scan plane, across the line, so only
// its component along normal counts; the centroid's and the direction's
// uncertainty of a least-squares line.
double line_sigma_m(const SurfaceSegment &g, const Eigen::Vector3d &normal, double s_m)
{
	if (g.points == 0)
		return 0;
	Eigen::Vector3d across = g.scan_normal.cross(g.direction);
	double k = across.norm() > 0 ? std::fabs(normal.dot(across.normalized())) : 1.0;
	double sig = g.rms_m * k;
	double n = double(g.points);
	double var = sig * sig / n;
	if (g.var_t_m2 > 0)
		var += sig * sig * s_m * s_m / (n * g.var_t_m2);
	return std::sqrt(var);
}

}  // namespace

void surface_segments(const std::vector<Eigen::Vector3d> &pts, const Eigen::Vector3d &origin,
                      const Eigen::Vector3d &scan_normal_in, const SurfaceOptions &opt,
                      std::vector<SurfaceSegment> *segments)
{
	segments->clear();
	const Eigen::Vector3d nrm = scan_normal_in.normalized();
	const Eigen::Vector3d e1 = nrm.unitOrthogonal();
	const Eigen::Vector3d e2 = nrm.cross(e1);
	// Beam order: neighbours in this order are neighbours on the scan line,
	// so a pair drawn a few dozen points apart usually lies on one surface
	// even when that surface is a small part of the scan.
	std::vector<std::pair<double, std::size_t>> ord(pts.size());
	for (std::size_t i = 0; i < pts.size(); ++i) {
		Eigen::Vector3d v = pts[i] - origin;
		ord[i] = {std::atan2(v.dot(e2), v.dot(e1)), i};
	}
	std::sort(ord.begin(), ord.end());
	std::vector<Eigen::Vector3d> rest(pts.size());
	for (std::size_t i = 0; i < ord.size(); ++i)
		rest[i] = pts[ord[i].second];
	std::mt19937_64 rng(opt.seed);
	const std::size_t min_pts = std::max<std::size_t>(opt.min_points, 2);
	int failures = 0;
	while (int(segments->size()) < opt.max_segments && rest.size() >= min_pts && failures < 3) {
		const std::size_t n = rest.size();
		const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::size_t>(1, opt.score_sample));
		const std::size_t sep_lo = std::max<std::size_t>(1, min_pts / 2);
		const std::size_t sep_hi = std::max(sep_lo, std::min(n - 1, 4 * min_pts));
		std::uniform_int_distribution<std::size_t> pick(0, n - 1), sep(sep_lo, sep_hi);
		std::size_t best = 0;
		Eigen::Vector3d best_c = Eigen::Vector3d::Zero(), best_u = Eigen::Vector3d::UnitX();
		for (int it = 0; it < opt.iterations; ++it) {
			std::size_t k = pick(rng), d = sep(rng), j;
			if (k + d < n)
				j = k + d;
			else if (k >= d)
				j = k - d;
			else
				continue;
			Eigen::Vector3d u = rest[j] - rest[k];
			double len = u.norm();
			if (len < 0.05)
				continue;   // too short to define a direction against the noise
			u /= len;
			std::size_t cnt = 0;
			for (std::size_t m = std::size_t(it) % stride; m < n; m += stride)
				if (line_distance(rest[m], rest[k], u) <= opt.inlier_m)
					++cnt;
			if (cnt > best) {
				best = cnt;
				best_c = rest[k];
				best_u = u;
			}
		}
		if (best == 0)
			break;
		// Refine: the largest contiguous run of inliers, least squares, a
		// few rounds (the run settles in two or three).
		std::vector<std::size_t> run = largest_run(rest, best_c, best_u, opt, false, 0, 0);
		SurfaceSegment seg;
		for (int round = 0; round < 4 && run.size() >= 2; ++round) {
			seg = fit_segment(rest, run, nrm);
			run = largest_run(rest, seg.centroid, seg.direction, opt, true, seg.t0_m - opt.max_gap_m,
			                  seg.t1_m + opt.max_gap_m);
		}
		if (run.size() < 2)
			break;
		seg = fit_segment(rest, run, nrm);
		if (seg.points >= min_pts && seg.length_m() >= opt.min_length_m)
			segments->push_back(seg);
		else
			++failures;
		// Remove the run (kept or not) so that the next round seeks another line.
		std::vector<char> gone(n, 0);
		for (std::size_t i : run)
			gone[i] = 1;
		std::size_t w = 0;
		for (std::size_t i = 0; i < n; ++i)
			if (!gone[i])
				rest[w++] = rest[i];
		rest.resize(w);
	}
	std::stable_sort(segments->begin(), segments->end(), [](const SurfaceSegment &a, const SurfaceSegment &b) {
		return a.length_m() > b.length_m();
	});
}

int surface_pair(const SurfaceSegment &a, const SurfaceSegment &b, const Eigen::Vector3d &origin_a,
                 const SurfaceOptions &opt, SurfacePair *p)
{
	*p = SurfacePair{};
	const Eigen::Vector3d &ua = a.direction, &ub = b.direction;
	const double cosang = std::min(1.0, std::fabs(ua.dot(ub)));
	p->angle_deg = std::acos(cosang) * 180.0 / kPiS;
	if (p->angle_deg < opt.min_angle_deg)
		return -1;
	Eigen::Vector3d nrm = ua.cross(ub).normalized();
	if (nrm.dot(origin_a - a.centroid) < 0)
		nrm = -nrm;
	p->normal = nrm;
	p->offset_m = (b.centroid - a.centroid).dot(nrm);
	// Closest points: minimise |ca + sa·ua − cb − sb·ub|².
	const Eigen::Vector3d w0 = a.centroid - b.centroid;
	const double bb = ua.dot(ub), d = ua.dot(w0), e = ub.dot(w0);
	const double den = 1.0 - bb * bb;
	p->s_a_m = (bb * e - d) / den;
	p->s_b_m = (e - bb * d) / den;
	p->point = 0.5 * (a.centroid + p->s_a_m * ua + b.centroid + p->s_b_m * ub);
	p->noise_m = std::hypot(line_sigma_m(a, nrm, p->s_a_m), line_sigma_m(b, nrm, p->s_b_m));
	if (std::fabs(p->offset_m) > opt.gate_m)
		return -1;
	auto within = [&](const SurfaceSegment &g, double s) {
		double m = opt.reach * g.length_m();
		return s >= g.t0_m - m && s <= g.t1_m + m;
	};
	if (!within(a, p->s_a_m) || !within(b, p->s_b_m))
		return -1;
	return 0;
}

namespace {

// The ground, as far as the surface check is concerned: nearly level and near
// the ground plane (a perturbed scanner's far ground can escape the exclusion band).
bool is_ground(const Eigen::Vector3d &normal, const Eigen::Vector3d &point, const GroundPlane &g,
               const SurfaceOptions &opt)
{
	double ang = std::acos(std::min(1.0, std::fabs(normal.dot(g.normal)))) * 180.0 / kPiS;
	return ang < opt.ground_angle_deg && std::fabs(g.distance_m(point)) < opt.ground_near_m;
}

bool segment_is_ground(const SurfaceSegment &s, const GroundPlane &g, const SurfaceOptions &opt)
{
	double slope = std::asin(std::min(1.0, std::fabs(s.direction.dot(g.normal)))) * 180.0 / kPiS;
	return slope < opt.ground_angle_deg && std::fabs(g.distance_m(s.end0())) < opt.ground_near_m &&
	       std::fabs(g.distance_m(s.end1())) < opt.ground_near_m;
}

}  // namespace

void surfaces_check(const std::vector<SurfaceScanner> &sc, const GroundPlane &ground, const SurfaceOptions &opt,
                    SurfaceReport *rep)
{
	*rep = SurfaceReport{};
	std::vector<std::vector<SurfaceSegment>> segs(sc.size());
	std::vector<Eigen::Vector3d> off;
	for (std::size_t i = 0; i < sc.size(); ++i) {
		off.clear();
		if (sc[i].points_vehicle)
			for (const auto &p : *sc[i].points_vehicle)
				if (ground.distance_m(p) > opt.ground_exclude_m)
					off.push_back(p);
		std::vector<SurfaceSegment> found;
		surface_segments(off, sc[i].origin_vehicle, sc[i].scan_normal, opt, &found);
		for (const auto &s : found)
			if (!segment_is_ground(s, ground, opt))
				segs[i].push_back(s);
		rep->segments.push_back(segs[i].size());
		rep->names.push_back(sc[i].name);
		rep->origins_vehicle.push_back(sc[i].origin_vehicle);
	}
	for (std::size_t i = 0; i < sc.size(); ++i) {
		for (std::size_t j = i + 1; j < sc.size(); ++j) {
			std::vector<SharedSurface> cand;
			for (std::size_t ka = 0; ka < segs[i].size(); ++ka) {
				for (std::size_t kb = 0; kb < segs[j].size(); ++kb) {
					SurfacePair p;
					if (surface_pair(segs[i][ka], segs[j][kb], sc[i].origin_vehicle, opt, &p) != 0)
						continue;
					if (is_ground(p.normal, p.point, ground, opt))
						continue;
					SharedSurface s;
					s.a = ka;   // segment indices for now
					s.b = kb;
					s.pair = p;
					cand.push_back(s);
				}
			}
			std::sort(cand.begin(), cand.end(), [](const SharedSurface &x, const SharedSurface &y) {
				return std::fabs(x.pair.offset_m) < std::fabs(y.pair.offset_m);
			});
			std::vector<char> used_a(segs[i].size(), 0), used_b(segs[j].size(), 0);
			for (SharedSurface s : cand) {
				if (used_a[s.a] || used_b[s.b])
					continue;
				used_a[s.a] = used_b[s.b] = 1;
				s.seg_a = segs[i][s.a];
				s.seg_b = segs[j][s.b];
				s.a = i;
				s.b = j;
				s.name_a = sc[i].name;
				s.name_b = sc[j].name;
				s.offset_mm = s.pair.offset_m * 1000.0;
				s.angle_deg = s.pair.angle_deg;
				s.noise_mm = s.pair.noise_m * 1000.0;
				s.ok = std::fabs(s.offset_mm) <= opt.max_surface_mm;
				rep->surfaces.push_back(s);
				if (!s.ok) {
					std::string tag = s.name_a + "+" + s.name_b;
					if (std::find(rep->flagged.begin(), rep->flagged.end(), tag) == rep->flagged.end())
						rep->flagged.push_back(tag);
				}
			}
		}
	}
}


namespace {

// Where a segment of a scanner at pose p0 lies when the pose is p0 + d
// (x, y, z in m, angles in degrees): it moves rigidly with the scanner.
void moved_segment(const Pose &p0, const double d[6], const SurfaceSegment &seg, Eigen::Vector3d *c,
                   Eigen::Vector3d *u)
{
	const Eigen::Matrix3d R0 = rotation_from_angles(deg2rad(p0.alpha_deg), deg2rad(p0.beta_deg), deg2rad(p0.gamma_deg));
	const Eigen::Matrix3d R1 = rotation_from_angles(deg2rad(p0.alpha_deg + d[3]), deg2rad(p0.beta_deg + d[4]),
	                                                deg2rad(p0.gamma_deg + d[5]));
	const Eigen::Vector3d t0(p0.x_m, p0.y_m, p0.z_m), t1 = t0 + Eigen::Vector3d(d[0], d[1], d[2]);
	*c = t1 + R1 * (R0.transpose() * (seg.centroid - t0));
	*u = R1 * (R0.transpose() * seg.direction);
}

}  // namespace

double surface_offset_sigma_m(const SharedSurface &s, const Pose &pose_a, const Pose &pose_b,
                              const Eigen::Matrix<double, 12, 12> &cov12)
{
	auto offset = [&](const double *da, const double *db) {
		Eigen::Vector3d ca, ua, cb, ub;
		moved_segment(pose_a, da, s.seg_a, &ca, &ua);
		moved_segment(pose_b, db, s.seg_b, &cb, &ub);
		Eigen::Vector3d n = ua.cross(ub).normalized();
		if (n.dot(s.pair.normal) < 0)
			n = -n;
		return (cb - ca).dot(n);
	};
	Eigen::Matrix<double, 1, 12> J;
	for (int k = 0; k < 12; ++k) {
		double dp[12] = {0}, dm[12] = {0};
		const double h = k % 6 < 3 ? 1e-5 : 1e-4;   // m, degrees
		dp[k] = h;
		dm[k] = -h;
		J(k) = (offset(dp, dp + 6) - offset(dm, dm + 6)) / (2 * h);
	}
	return std::sqrt(std::max(0.0, (J * cov12 * J.transpose())(0, 0)));
}

}  // namespace lmscal
