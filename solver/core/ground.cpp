// SPDX-License-Identifier: BSD-2-Clause
// ground.cpp — RANSAC ground line per scanner, equal-weight plane fits and
// the scanner-level consensus that decides the common ground plane.
//
// Why a consensus over scanners and not a point-level robust fit: a scanner
// whose extrinsics are 10 mm off has every ground point within the range
// noise of the truth, so no point-level threshold rejects it; it would tilt
// the common plane and spread its error over the others.  Pairs of scanners
// whose ground lines are coplanar agree; the largest agreeing group defines
// the plane and the others are measured against it.
#include "ground.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace lmscal {

namespace {

constexpr double kPiG = 3.14159265358979323846;

double point_line_distance(const Eigen::Vector3d &p, const Eigen::Vector3d &c,
                           const Eigen::Vector3d &u)
{
	Eigen::Vector3d v = p - c;
	return (v - v.dot(u) * u).norm();
}

// Principal direction of the points (largest eigenvector of the scatter).
void fit_line_lsq(const std::vector<Eigen::Vector3d> &pts, GroundLine *line)
{
	Eigen::Vector3d c = Eigen::Vector3d::Zero();
	for (const auto &p : pts)
		c += p;
	c /= double(pts.size());
	Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
	for (const auto &p : pts) {
		Eigen::Vector3d v = p - c;
		S += v * v.transpose();
	}
	Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
	line->centroid = c;
	line->direction = es.eigenvectors().col(2).normalized();
}

}  // namespace

int ground_fit_line(const std::vector<Eigen::Vector3d> &pts, const GroundFitOptions &opt,
                    GroundLine *line, std::vector<Eigen::Vector3d> *ground, std::string *err)
{
	ground->clear();
	if (pts.size() < opt.min_inliers) {
		*err = "only " + std::to_string(pts.size()) + " points, need at least " +
		       std::to_string(opt.min_inliers);
		return -1;
	}
	// The lowest surface: candidates within band_m above a low quantile of Z.
	std::vector<double> z(pts.size());
	for (std::size_t i = 0; i < pts.size(); ++i)
		z[i] = pts[i].z();
	std::size_t q = std::size_t(opt.low_quantile * double(z.size() - 1));
	std::nth_element(z.begin(), z.begin() + long(q), z.end());
	const double z_low = z[q];
	std::vector<std::size_t> pool;
	for (std::size_t i = 0; i < pts.size(); ++i)
		if (pts[i].z() <= z_low + opt.band_m)
			pool.push_back(i);
	if (pool.size() < opt.min_inliers) {
		*err = "too few points near the lowest surface";
		return -1;
	}
	std::mt19937_64 rng(opt.seed);
	std::vector<std::size_t> sample = pool;
	if (sample.size() > opt.score_sample) {
		std::shuffle(sample.begin(), sample.end(), rng);
		sample.resize(opt.score_sample);
	}
	std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
	const double max_dz = std::sin(opt.max_slope_deg * kPiG / 180.0);
	std::size_t best = 0;
	Eigen::Vector3d best_c = Eigen::Vector3d::Zero(), best_u = Eigen::Vector3d::UnitY();
	for (int it = 0; it < opt.iterations; ++it) {
		const Eigen::Vector3d &a = pts[pool[pick(rng)]];
		const Eigen::Vector3d &b = pts[pool[pick(rng)]];
		Eigen::Vector3d u = b - a;
		double len = u.norm();
		if (len < 0.05)
			continue;   // too short to define a direction against 7 mm noise
		u /= len;
		if (std::fabs(u.z()) > max_dz)
			continue;   // a wall or the van body, not the ground
		std::size_t n = 0;
		for (std::size_t k : sample)
			if (point_line_distance(pts[k], a, u) <= opt.inlier_m)
				++n;
		if (n > best) {
			best = n;
			best_c = a;
			best_u = u;
		}
	}
	if (best < std::min<std::size_t>(opt.min_inliers, sample.size())) {
		*err = "no level line among the lowest points";
		return -1;
	}
	// Refine on all points: inliers of the current line, then least squares,
	// a few times (the inlier set settles in two or three rounds).
	GroundLine cur;
	cur.centroid = best_c;
	cur.direction = best_u;
	std::vector<Eigen::Vector3d> in;
	for (int round = 0; round < 4; ++round) {
		in.clear();
		for (const auto &p : pts)
			if (point_line_distance(p, cur.centroid, cur.direction) <= opt.inlier_m)
				in.push_back(p);
		if (in.size() < opt.min_inliers) {
			*err = "the ground line lost its inliers while refining";
			return -1;
		}
		fit_line_lsq(in, &cur);
	}
	double ss = 0, tmin = 0, tmax = 0;
	bool first = true;
	in.clear();
	for (const auto &p : pts) {
		double dist = point_line_distance(p, cur.centroid, cur.direction);
		if (dist > opt.inlier_m)
			continue;
		in.push_back(p);
		ss += dist * dist;
		double t = (p - cur.centroid).dot(cur.direction);
		if (first || t < tmin)
			tmin = t;
		if (first || t > tmax)
			tmax = t;
		first = false;
	}
	cur.inliers = in.size();
	cur.rms_m = in.empty() ? 0 : std::sqrt(ss / double(in.size()));
	cur.length_m = tmax - tmin;
	*line = cur;
	*ground = std::move(in);
	return 0;
}

int ground_fit_plane(const std::vector<const std::vector<Eigen::Vector3d> *> &sets,
                     double min_spread_m, GroundPlane *plane)
{
	// Each set gets total weight 1: weights 1/N_i per point.
	Eigen::Vector3d c = Eigen::Vector3d::Zero();
	double wsum = 0;
	for (const auto *s : sets) {
		if (s->empty())
			continue;
		double w = 1.0 / double(s->size());
		for (const auto &p : *s)
			c += w * p;
		wsum += 1.0;
	}
	if (wsum < 1.0)
		return -1;
	c /= wsum;
	Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
	for (const auto *s : sets) {
		if (s->empty())
			continue;
		double w = 1.0 / double(s->size());
		for (const auto &p : *s) {
			Eigen::Vector3d v = p - c;
			S += w * v * v.transpose();
		}
	}
	S /= wsum;
	Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
	// Eigenvalues ascending: [0] the normal's, [1] the weaker in-plane spread.
	double spread = std::sqrt(std::max(0.0, es.eigenvalues()(1)));
	Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
	if (n.z() < 0)
		n = -n;
	plane->normal = n;
	plane->d_m = n.dot(c);
	plane->spread_m = spread;
	return spread >= min_spread_m ? 0 : -1;
}

namespace {

struct Measure {
	double height_mm, tilt_deg, cost;
};

Measure measure(const GroundScanner &s, const GroundPlane &pl, const GroundLimits &lim)
{
	Eigen::Vector3d c = Eigen::Vector3d::Zero();
	for (const auto &p : s.points)
		c += p;
	c /= double(s.points.size());
	Measure m;
	m.height_mm = pl.distance_m(c) * 1000.0;
	double sn = std::min(1.0, std::fabs(pl.normal.dot(s.line.direction)));
	m.tilt_deg = std::asin(sn) * 180.0 / kPiG;
	m.cost = std::max(std::fabs(m.height_mm) / lim.max_height_mm, m.tilt_deg / lim.max_tilt_deg);
	return m;
}

}  // namespace

int ground_check(const std::vector<GroundScanner> &sc, const GroundLimits &lim,
                 GroundReport *rep, std::string *err)
{
	*rep = GroundReport{};
	const std::size_t n = sc.size();
	if (n < 2) {
		*err = "the ground check needs at least two scanners (one line does not fix a plane)";
		return -1;
	}
	for (const auto &s : sc) {
		if (s.points.empty()) {
			*err = s.name + ": no ground points";
			return -1;
		}
	}
	// Minimal samples: every pair that spans a plane.  Consensus: the
	// scanners within the limits of that pair's plane.  Best: the largest
	// consensus, then the smallest summed cost.
	struct Candidate {
		std::vector<std::size_t> set;
		double cost;
	};
	std::vector<Candidate> cands;
	for (std::size_t i = 0; i < n; ++i) {
		for (std::size_t j = i + 1; j < n; ++j) {
			GroundPlane pl;
			if (ground_fit_plane({&sc[i].points, &sc[j].points}, lim.min_spread_m, &pl) != 0)
				continue;
			Candidate c{{}, 0.0};
			for (std::size_t k = 0; k < n; ++k) {
				Measure m = measure(sc[k], pl, lim);
				if (m.cost <= 1.0) {
					c.set.push_back(k);
					c.cost += m.cost;
				}
			}
			if (c.set.size() < 2)
				continue;
			auto same = std::find_if(cands.begin(), cands.end(),
			                         [&](const Candidate &o) { return o.set == c.set; });
			if (same == cands.end())
				cands.push_back(c);
			else
				same->cost = std::min(same->cost, c.cost);
		}
	}
	std::sort(cands.begin(), cands.end(), [](const Candidate &a, const Candidate &b) {
		return a.set.size() != b.set.size() ? a.set.size() > b.set.size() : a.cost < b.cost;
	});
	std::vector<std::size_t> best_set;
	if (!cands.empty())
		best_set = cands[0].set;
	// Two different groups of the same size, neither with everybody, that
	// agree about equally well (summed cost within a quarter of the limits):
	// which scanner is the odd one out depends on which group is right.
	// (Two ground lines that cross are always coplanar, so with three
	// scanners a rotated one can pair up with either of the others.)
	constexpr double kTieMargin = 0.25;
	bool tie = cands.size() > 1 && cands[1].set.size() == best_set.size() && best_set.size() < n &&
	           cands[1].cost < cands[0].cost + kTieMargin;
	std::vector<const std::vector<Eigen::Vector3d> *> ref;
	std::vector<bool> in_ref(n, false);
	if (best_set.size() >= 2) {
		for (std::size_t k : best_set) {
			ref.push_back(&sc[k].points);
			in_ref[k] = true;
		}
	}
	GroundPlane plane;
	if (ref.empty() || ground_fit_plane(ref, lim.min_spread_m, &plane) != 0) {
		// No two scanners agree (or the agreeing ones span no plane): the
		// plane of all of them is the only reference left.
		ref.clear();
		for (std::size_t k = 0; k < n; ++k) {
			ref.push_back(&sc[k].points);
			in_ref[k] = true;
		}
		if (ground_fit_plane(ref, lim.min_spread_m, &plane) != 0) {
			*err = "the scanners' ground lines do not span a plane (all along one line?)";
			return -1;
		}
		if (best_set.size() < 2) {
			rep->ambiguous = true;
			rep->note = n == 2 ? "two scanners disagree: the data cannot tell which one is wrong"
			                   : "no two scanners agree with each other";
		}
	}
	if (tie) {
		rep->ambiguous = true;
		rep->note = "two groups of scanners agree equally well; the flagged scanner is uncertain";
	}
	rep->plane = plane;
	for (std::size_t k = 0; k < n; ++k) {
		// A reference scanner is measured against the plane of the other
		// reference scanners when they span one: its own points would pull
		// the plane towards it and hide part of its offset.
		GroundPlane against = plane;
		if (in_ref[k]) {
			std::vector<const std::vector<Eigen::Vector3d> *> others;
			for (std::size_t o = 0; o < n; ++o)
				if (o != k && in_ref[o])
					others.push_back(&sc[o].points);
			GroundPlane loo;
			if (others.size() >= 2 && ground_fit_plane(others, lim.min_spread_m, &loo) == 0)
				against = loo;
		}
		Measure m = measure(sc[k], against, lim);
		GroundVerdict v;
		v.name = sc[k].name;
		v.points = sc[k].points.size();
		v.height_offset_mm = m.height_mm;
		v.tilt_deg = m.tilt_deg;
		v.rms_mm = sc[k].line.rms_m * 1000.0;
		v.in_reference = in_ref[k];
		v.ok = m.cost <= 1.0;
		rep->scanners.push_back(v);
	}
	// When nobody can be singled out, every scanner of the disagreement is suspect.
	bool any_bad = false;
	for (const auto &v : rep->scanners)
		any_bad = any_bad || !v.ok;
	if (rep->ambiguous && best_set.size() < 2 && any_bad)
		for (auto &v : rep->scanners)
			v.ok = false;
	for (const auto &v : rep->scanners)
		if (!v.ok)
			rep->flagged.push_back(v.name);
	return 0;
}

}  // namespace lmscal
