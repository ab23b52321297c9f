// SPDX-License-Identifier: BSD-2-Clause
// test_solver_surfaces.cpp — the shared-surface half of `lmscal ground` on
// synthetic points: the segment finder recovers exact lines to 1e-9 (and
// splits collinear pieces at a gap, ignores clutter), the pairing gives
// offset 0 for two lines on one plane and exactly the shift along the plane
// normal when one is moved (nothing for a shift within the plane), its
// gates refuse parallel lines, far-apart lines and lines that meet beyond
// the segments, and its noise figure matches the scatter of repeated noisy
// fits.  Then the whole check on two scanners' points with the ground.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ground.hpp"
#include "surfaces.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

// n points evenly from p0 to p1, with Gaussian scatter sigma_m across the
// line within the scan plane (normal scan_n): how range noise looks on a
// surface seen side-on.
static void add_line(std::vector<Eigen::Vector3d> *out, const Eigen::Vector3d &p0, const Eigen::Vector3d &p1,
                     int n, const Eigen::Vector3d &scan_n, double sigma_m, std::mt19937_64 *rng)
{
	Eigen::Vector3d u = (p1 - p0).normalized();
	Eigen::Vector3d w = scan_n.cross(u).normalized();
	std::normal_distribution<double> g(0.0, 1.0);
	for (int k = 0; k < n; ++k) {
		double f = n > 1 ? double(k) / double(n - 1) : 0.0;
		Eigen::Vector3d p = p0 + f * (p1 - p0);
		if (sigma_m > 0)
			p += sigma_m * g(*rng) * w;
		out->push_back(p);
	}
}

static double cross_norm(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
	return a.normalized().cross(b.normalized()).norm();
}

// ---- the segment finder ------------------------------------------------------

static void test_segments_exact(void **)
{
	// Scan plane y = 0 through the origin; a floor-like line 4 m long and a
	// wall-like line 3 m long, apart, plus clutter far from both.
	const Eigen::Vector3d o(0, 0, 0), n(0, 1, 0);
	std::vector<Eigen::Vector3d> pts;
	std::mt19937_64 rng(1);
	add_line(&pts, Eigen::Vector3d(-3, 0, -2), Eigen::Vector3d(1, 0, -2), 401, n, 0, &rng);
	add_line(&pts, Eigen::Vector3d(2, 0, -1.5), Eigen::Vector3d(3.5, 0, 1.098076211353316), 301, n, 0, &rng);
	std::uniform_real_distribution<double> ux(-6, -4), uz(1, 3);
	for (int k = 0; k < 40; ++k)
		pts.push_back(Eigen::Vector3d(ux(rng), 0, uz(rng)));
	SurfaceOptions opt;
	std::vector<SurfaceSegment> segs;
	surface_segments(pts, o, n, opt, &segs);
	assert_int_equal(segs.size(), 2);
	// Longest first.
	assert_int_equal(segs[0].points, 401);
	assert_true(std::fabs(segs[0].length_m() - 4.0) < 1e-9);
	assert_true((segs[0].centroid - Eigen::Vector3d(-1, 0, -2)).norm() < 1e-9);
	assert_true(cross_norm(segs[0].direction, Eigen::Vector3d(1, 0, 0)) < 1e-9);
	assert_true(segs[0].rms_m < 1e-9);
	assert_int_equal(segs[1].points, 301);
	const Eigen::Vector3d e0(2, 0, -1.5), e1(3.5, 0, 1.098076211353316);
	assert_true(std::fabs(segs[1].length_m() - (e1 - e0).norm()) < 1e-9);
	assert_true((segs[1].centroid - 0.5 * (e0 + e1)).norm() < 1e-9);
	assert_true(cross_norm(segs[1].direction, e1 - e0) < 1e-9);
	// The direction's sign is fixed: largest component positive.
	assert_true(segs[1].direction.z() > 0);
	assert_true(std::fabs(segs[0].var_t_m2 - (4.0 * 4.0) * (402.0 / 400.0) / 12.0) < 1e-6);
}

static void test_segments_gap_and_limits(void **)
{
	const Eigen::Vector3d o(0, 0, 0), n(0, 1, 0);
	std::vector<Eigen::Vector3d> pts;
	std::mt19937_64 rng(2);
	// One line with a 1 m gap: two segments, not one across the gap.
	add_line(&pts, Eigen::Vector3d(-4, 0, -2), Eigen::Vector3d(-1, 0, -2), 301, n, 0, &rng);
	add_line(&pts, Eigen::Vector3d(0, 0, -2), Eigen::Vector3d(2, 0, -2), 201, n, 0, &rng);
	// Too short (0.3 m, though 200 points) and too few points (60 over 1 m).
	add_line(&pts, Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(3, 0, 0.3), 200, n, 0, &rng);
	add_line(&pts, Eigen::Vector3d(-3, 0, 1), Eigen::Vector3d(-3, 0, 2), 60, n, 0, &rng);
	SurfaceOptions opt;
	std::vector<SurfaceSegment> segs;
	surface_segments(pts, o, n, opt, &segs);
	assert_int_equal(segs.size(), 2);
	assert_int_equal(segs[0].points, 301);
	assert_int_equal(segs[1].points, 201);
	assert_true(std::fabs(segs[0].t1_m - segs[0].t0_m - 3.0) < 1e-9);
	assert_true(std::fabs(segs[1].length_m() - 2.0) < 1e-9);
	assert_true(segs[0].end1().x() < segs[1].end0().x() || segs[1].end1().x() < segs[0].end0().x());
	// Nothing at all, or too few points: no segment, no failure.
	segs.assign(3, SurfaceSegment{});
	surface_segments({}, o, n, opt, &segs);
	assert_int_equal(segs.size(), 0);
	std::vector<Eigen::Vector3d> few(pts.begin(), pts.begin() + 50);
	surface_segments(few, o, n, opt, &segs);
	assert_int_equal(segs.size(), 0);
}

static void test_segments_noisy(void **)
{
	// 7 mm of scatter: the line is found within a fraction of a mm (its
	// centroid error is about 7 mm / sqrt(N)), the RMS is the scatter.
	const Eigen::Vector3d o(0, 0, 0), n(0, 1, 0);
	std::vector<Eigen::Vector3d> pts;
	std::mt19937_64 rng(3);
	const Eigen::Vector3d p0(1, 0, -2), p1(4, 0, 0.5);
	add_line(&pts, p0, p1, 3000, n, 0.007, &rng);
	add_line(&pts, Eigen::Vector3d(-5, 0, -2.4), Eigen::Vector3d(-1, 0, -2.4), 2000, n, 0.007, &rng);
	SurfaceOptions opt;
	std::vector<SurfaceSegment> segs;
	surface_segments(pts, o, n, opt, &segs);
	assert_int_equal(segs.size(), 2);
	const SurfaceSegment &s = segs[0].points > 2500 ? segs[0] : segs[1];
	assert_true(s.points > 2950 && s.points <= 3000);   // 3σ cut keeps 99.7 %
	const Eigen::Vector3d u = (p1 - p0).normalized();
	Eigen::Vector3d dc = s.centroid - p0;
	assert_true((dc - dc.dot(u) * u).norm() < 0.001);
	assert_true(cross_norm(s.direction, u) < 0.001);
	assert_true(s.rms_m > 0.0063 && s.rms_m < 0.0075);
}

// ---- the pairing ---------------------------------------------------------------

// A segment of exact points from p0 to p1 (scan plane normal scan_n).
static SurfaceSegment exact_segment(const Eigen::Vector3d &p0, const Eigen::Vector3d &p1,
                                    const Eigen::Vector3d &scan_n, const Eigen::Vector3d &origin)
{
	std::vector<Eigen::Vector3d> pts;
	std::mt19937_64 rng(4);
	add_line(&pts, p0, p1, 500, scan_n, 0, &rng);
	SurfaceOptions opt;
	std::vector<SurfaceSegment> segs;
	surface_segments(pts, origin, scan_n, opt, &segs);
	assert_int_equal(segs.size(), 1);
	return segs[0];
}

struct WallPair {
	Eigen::Vector3d normal, u_a, u_b, cross_point, origin_a, origin_b, scan_a, scan_b;
};

// A wall (normal pointing at scanner a) and two lines on it crossing at
// cross_point at 70°, each line in the scan plane of its scanner.
static WallPair wall_pair()
{
	WallPair w;
	w.normal = Eigen::Vector3d(0.5, -0.85, 0.1).normalized();
	w.cross_point = Eigen::Vector3d(1.5, 4.5, -1.2);
	Eigen::Vector3d e1 = w.normal.cross(Eigen::Vector3d::UnitZ()).normalized();
	Eigen::Vector3d e2 = w.normal.cross(e1).normalized();
	const double a = 55 * M_PI / 180, b = 125 * M_PI / 180;
	w.u_a = std::cos(a) * e1 + std::sin(a) * e2;
	w.u_b = std::cos(b) * e1 + std::sin(b) * e2;
	w.origin_a = w.cross_point + 4.0 * w.normal + Eigen::Vector3d(0.3, 0, 0.5);
	w.origin_b = w.cross_point + 4.2 * w.normal + Eigen::Vector3d(-0.4, 0.1, 0.6);
	w.scan_a = w.u_a.cross(w.cross_point - w.origin_a).normalized();
	w.scan_b = w.u_b.cross(w.cross_point - w.origin_b).normalized();
	return w;
}

static void test_pair_offset(void **)
{
	const WallPair w = wall_pair();
	// a from 1 m before to 2 m after the crossing, b from 1.5 m before to 1 m after.
	SurfaceSegment a = exact_segment(w.cross_point - 1.0 * w.u_a, w.cross_point + 2.0 * w.u_a, w.scan_a, w.origin_a);
	SurfaceSegment b = exact_segment(w.cross_point - 1.5 * w.u_b, w.cross_point + 1.0 * w.u_b, w.scan_b, w.origin_b);
	SurfaceOptions opt;
	SurfacePair p;
	assert_int_equal(surface_pair(a, b, w.origin_a, opt, &p), 0);
	assert_true(std::fabs(p.offset_m) < 1e-9);
	assert_true(std::fabs(p.angle_deg - 70.0) < 1e-6);
	assert_true(cross_norm(p.normal, w.normal) < 1e-9);
	assert_true(p.normal.dot(w.normal) > 0);   // towards a's scanner
	assert_true((p.point - w.cross_point).norm() < 1e-9);
	assert_true(p.noise_m < 1e-9);   // exact points: no scatter

	// b moved 10 mm along the wall's normal (towards a): +10 mm; away: −10 mm.
	SurfaceSegment b_in = b, b_out = b;
	b_in.centroid += 0.010 * w.normal;
	b_out.centroid -= 0.010 * w.normal;
	assert_int_equal(surface_pair(a, b_in, w.origin_a, opt, &p), 0);
	assert_true(std::fabs(p.offset_m - 0.010) < 1e-9);
	assert_int_equal(surface_pair(a, b_out, w.origin_a, opt, &p), 0);
	assert_true(std::fabs(p.offset_m + 0.010) < 1e-9);
	// Moved within the wall (any in-plane direction): invisible.
	SurfaceSegment b_slide = b;
	b_slide.centroid += 0.3 * w.normal.cross(Eigen::Vector3d(0.2, 0.9, 0.4)).normalized();
	assert_int_equal(surface_pair(a, b_slide, w.origin_a, opt, &p), 0);
	assert_true(std::fabs(p.offset_m) < 1e-9);
	// b's line turned by 1 mrad about the wall's in-plane axis through its
	// centroid, perpendicular to it: its line leaves the plane by
	// 1e-3·s at the crossing, s its distance from b's centroid there.
	SurfaceSegment b_rot = b;
	Eigen::Vector3d axis = w.normal.cross(b.direction).normalized();
	b_rot.direction = Eigen::AngleAxisd(1e-3, axis) * b.direction;
	assert_int_equal(surface_pair(a, b_rot, w.origin_a, opt, &p), 0);
	const double s_b = (w.cross_point - b.centroid).dot(b.direction);
	assert_true(std::fabs(std::fabs(p.offset_m) - std::fabs(std::sin(1e-3) * s_b)) < 1e-6);
}

static void test_pair_gates(void **)
{
	const WallPair w = wall_pair();
	SurfaceSegment a = exact_segment(w.cross_point - 1.0 * w.u_a, w.cross_point + 2.0 * w.u_a, w.scan_a, w.origin_a);
	SurfaceSegment b = exact_segment(w.cross_point - 1.5 * w.u_b, w.cross_point + 1.0 * w.u_b, w.scan_b, w.origin_b);
	SurfaceOptions opt;
	SurfacePair p;
	// 0.2 m apart: beyond the 0.1 m gate (two surfaces, not one).
	SurfaceSegment far = b;
	far.centroid += 0.2 * w.normal;
	assert_int_equal(surface_pair(a, far, w.origin_a, opt, &p), -1);
	assert_true(std::fabs(p.offset_m - 0.2) < 1e-9);   // measured all the same
	// Nearly parallel lines (5°) on the plane: always coplanar, refused.
	Eigen::Vector3d u5 = Eigen::AngleAxisd(5 * M_PI / 180, w.normal) * w.u_a;
	SurfaceSegment par = exact_segment(w.cross_point - 1.0 * u5 + 0.5 * w.normal.cross(u5),
	                                   w.cross_point + 1.0 * u5 + 0.5 * w.normal.cross(u5), w.scan_b, w.origin_b);
	assert_int_equal(surface_pair(a, par, w.origin_a, opt, &p), -1);
	assert_true(std::fabs(p.angle_deg - 5.0) < 1e-6);
	// The crossing far beyond b's end (b 2..3 m from it, reach 0.5·1 m): refused.
	SurfaceSegment beyond = exact_segment(w.cross_point + 2.0 * w.u_b, w.cross_point + 3.0 * w.u_b, w.scan_b, w.origin_b);
	assert_int_equal(surface_pair(a, beyond, w.origin_a, opt, &p), -1);
	assert_true(std::fabs(p.offset_m) < 1e-9);
	// ... and accepted with a longer reach.
	opt.reach = 2.5;
	assert_int_equal(surface_pair(a, beyond, w.origin_a, opt, &p), 0);
}

static void test_pair_noise(void **)
{
	// The reported 1σ against the scatter of the offset over repeated noisy
	// fits (7 mm across the line, as a wall seen side-on): within the
	// statistical spread of 60 trials.
	const WallPair w = wall_pair();
	SurfaceOptions opt;
	std::mt19937_64 rng(5);
	double sum = 0, sum2 = 0, noise = 0;
	const int trials = 60;
	for (int t = 0; t < trials; ++t) {
		std::vector<Eigen::Vector3d> pa, pb;
		add_line(&pa, w.cross_point - 1.0 * w.u_a, w.cross_point + 2.0 * w.u_a, 800, w.scan_a, 0.007, &rng);
		add_line(&pb, w.cross_point - 0.5 * w.u_b, w.cross_point + 2.5 * w.u_b, 600, w.scan_b, 0.007, &rng);
		std::vector<SurfaceSegment> sa, sb;
		surface_segments(pa, w.origin_a, w.scan_a, opt, &sa);
		surface_segments(pb, w.origin_b, w.scan_b, opt, &sb);
		assert_int_equal(sa.size(), 1);
		assert_int_equal(sb.size(), 1);
		SurfacePair p;
		assert_int_equal(surface_pair(sa[0], sb[0], w.origin_a, opt, &p), 0);
		sum += p.offset_m;
		sum2 += p.offset_m * p.offset_m;
		noise += p.noise_m;
	}
	const double mean = sum / trials;
	const double sd = std::sqrt(sum2 / trials - mean * mean);
	noise /= trials;
	// ~0.3 mm expected; the sample sd of 60 trials is within ±30 % (3σ).
	assert_true(noise > 1e-4 && noise < 1e-3);
	assert_true(sd > 0.7 * noise && sd < 1.3 * noise);
	assert_true(std::fabs(mean) < 3 * noise / std::sqrt(double(trials)) + 1e-5);
}

// ---- the check -----------------------------------------------------------------

static void test_check(void **)
{
	// Two scanners' points: their ground lines (on the plane z = −2.4) and
	// their lines on one wall; one scanner also sees a second, distant wall
	// alone.  The ground points are dropped, the wall pairs, the lone wall
	// does not.
	const WallPair w = wall_pair();
	GroundPlane ground;
	ground.normal = Eigen::Vector3d::UnitZ();
	ground.d_m = -2.4;
	std::mt19937_64 rng(6);
	auto scanner_points = [&](const Eigen::Vector3d &u, const Eigen::Vector3d &scan_n, const Eigen::Vector3d &gx,
	                          double shift_m, bool lone) {
		std::vector<Eigen::Vector3d> pts;
		add_line(&pts, Eigen::Vector3d(gx.x(), -6, -2.4), Eigen::Vector3d(gx.x(), 3, -2.4), 3000, scan_n, 0.0, &rng);
		add_line(&pts, w.cross_point - 1.0 * u + shift_m * w.normal, w.cross_point + 1.0 * u + shift_m * w.normal,
		         1500, scan_n, 0.007, &rng);
		if (lone)
			add_line(&pts, Eigen::Vector3d(-8, -9, -2), Eigen::Vector3d(-8, -9, 0), 900, scan_n, 0.007, &rng);
		return pts;
	};
	std::vector<Eigen::Vector3d> pa = scanner_points(w.u_a, w.scan_a, Eigen::Vector3d(2, 0, 0), 0, true);
	std::vector<Eigen::Vector3d> pb = scanner_points(w.u_b, w.scan_b, Eigen::Vector3d(0.8, 0, 0), 0, false);
	std::vector<SurfaceScanner> sc(2);
	sc[0].name = "a";
	sc[0].points_vehicle = &pa;
	sc[0].origin_vehicle = w.origin_a;
	sc[0].scan_normal = w.scan_a;
	sc[1].name = "b";
	sc[1].points_vehicle = &pb;
	sc[1].origin_vehicle = w.origin_b;
	sc[1].scan_normal = w.scan_b;
	SurfaceOptions opt;
	SurfaceReport rep;
	surfaces_check(sc, ground, opt, &rep);
	assert_int_equal(rep.segments.size(), 2);
	assert_int_equal(rep.segments[0], 2);   // the wall and the lone wall; no ground
	assert_int_equal(rep.segments[1], 1);
	assert_int_equal(rep.surfaces.size(), 1);
	const SharedSurface &s = rep.surfaces[0];
	assert_string_equal(s.name_a.c_str(), "a");
	assert_string_equal(s.name_b.c_str(), "b");
	assert_true(s.seg_a.points > 1480 && s.seg_b.points > 1480);
	assert_true(std::fabs(s.offset_mm) < 4 * s.noise_mm + 0.01);
	assert_true(s.noise_mm > 0.05 && s.noise_mm < 1.0);
	assert_true(s.ok && rep.ok());
	// b's wall points 15 mm towards a: flagged, naming the pair.
	pb = scanner_points(w.u_b, w.scan_b, Eigen::Vector3d(0.8, 0, 0), 0.015, false);
	surfaces_check(sc, ground, opt, &rep);
	assert_int_equal(rep.surfaces.size(), 1);
	assert_true(std::fabs(rep.surfaces[0].offset_mm - 15.0) < 4 * rep.surfaces[0].noise_mm + 0.01);
	assert_false(rep.surfaces[0].ok);
	assert_int_equal(rep.flagged.size(), 1);
	assert_string_equal(rep.flagged[0].c_str(), "a+b");
	// The same against a 20 mm limit: ok.
	opt.max_surface_mm = 20;
	surfaces_check(sc, ground, opt, &rep);
	assert_true(rep.ok());
	// Only ground: no segment, no surface, ok.
	std::vector<Eigen::Vector3d> ga, gb;
	add_line(&ga, Eigen::Vector3d(2, -6, -2.4), Eigen::Vector3d(2, 3, -2.4), 3000, w.scan_a, 0.007, &rng);
	add_line(&gb, Eigen::Vector3d(0.8, -6, -2.4), Eigen::Vector3d(0.8, 3, -2.4), 3000, w.scan_b, 0.007, &rng);
	sc[0].points_vehicle = &ga;
	sc[1].points_vehicle = &gb;
	surfaces_check(sc, ground, opt, &rep);
	assert_int_equal(rep.segments[0], 0);
	assert_int_equal(rep.segments[1], 0);
	assert_true(rep.surfaces.empty() && rep.ok());
}

// The offset's sigma from the scanners' extrinsic covariance: b's position
// uncertain by 2 mm per axis moves the offset by 2 mm (only the normal
// component counts); the same uncertain shift of both scanners (a van's
// joint solve, correlation 1) moves neither against the other; a 0.1°
// heading error of b turns its line about b's scanner.
static void test_offset_sigma(void **)
{
	const WallPair w = wall_pair();
	SharedSurface s;
	s.seg_a = exact_segment(w.cross_point - 1.0 * w.u_a, w.cross_point + 2.0 * w.u_a, w.scan_a, w.origin_a);
	s.seg_b = exact_segment(w.cross_point - 1.5 * w.u_b, w.cross_point + 1.0 * w.u_b, w.scan_b, w.origin_b);
	SurfaceOptions opt;
	assert_int_equal(surface_pair(s.seg_a, s.seg_b, w.origin_a, opt, &s.pair), 0);
	Pose pa, pb;
	pa.x_m = w.origin_a.x();
	pa.y_m = w.origin_a.y();
	pa.z_m = w.origin_a.z();
	pb.x_m = w.origin_b.x();
	pb.y_m = w.origin_b.y();
	pb.z_m = w.origin_b.z();
	pb.gamma_deg = 30;
	Eigen::Matrix<double, 12, 12> c = Eigen::Matrix<double, 12, 12>::Zero();
	c.block<3, 3>(6, 6) = 4e-6 * Eigen::Matrix3d::Identity();
	assert_true(std::fabs(surface_offset_sigma_m(s, pa, pb, c) - 0.002) < 1e-7);
	c.block<3, 3>(0, 0) = 4e-6 * Eigen::Matrix3d::Identity();
	c.block<3, 3>(0, 6) = c.block<3, 3>(6, 0) = 4e-6 * Eigen::Matrix3d::Identity();
	assert_true(surface_offset_sigma_m(s, pa, pb, c) < 1e-7);
	// Independent instead: √2 · 2 mm.
	c.block<3, 3>(0, 6).setZero();
	c.block<3, 3>(6, 0).setZero();
	assert_true(std::fabs(surface_offset_sigma_m(s, pa, pb, c) - 0.002 * std::sqrt(2.0)) < 1e-7);
	// Heading of b uncertain by 0.1°: against b's segment turned by 0.01°
	// about b's origin and measured again by surface_pair.
	Eigen::Matrix<double, 12, 12> g = Eigen::Matrix<double, 12, 12>::Zero();
	g(11, 11) = 0.01;
	const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.01 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
	SurfaceSegment turned = s.seg_b;
	turned.centroid = w.origin_b + Rz * (s.seg_b.centroid - w.origin_b);
	turned.direction = Rz * s.seg_b.direction;
	SurfacePair tp;
	assert_int_equal(surface_pair(s.seg_a, turned, w.origin_a, opt, &tp), 0);
	const double expect = std::fabs(tp.offset_m - s.pair.offset_m) / 0.01 * 0.1;
	print_message("heading 0.1 deg: sigma %.4f mm (re-measured %.4f mm)\n",
		      1e3 * surface_offset_sigma_m(s, pa, pb, g), 1e3 * expect);
	assert_true(std::fabs(surface_offset_sigma_m(s, pa, pb, g) - expect) < 1e-3 * expect);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(test_segments_exact),  cmocka_unit_test(test_segments_gap_and_limits),
	    cmocka_unit_test(test_segments_noisy),  cmocka_unit_test(test_pair_offset),
	    cmocka_unit_test(test_pair_gates),      cmocka_unit_test(test_pair_noise),
	    cmocka_unit_test(test_check),           cmocka_unit_test(test_offset_sigma),
	};
	return cmocka_run_group_tests(tests, nullptr, nullptr);
}
