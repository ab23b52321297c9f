// SPDX-License-Identifier: BSD-2-Clause
// test_solver_network.cpp — the survey as one network (docs/method.md §5):
// the observation equations' derivatives, exact recovery of a noise-free
// network of free set-ups in both faces, the covariance against the spread
// of 300 simulated surveys (with target centring), data snooping naming
// the blunders' FILE:LINE, the messages of a network that is not
// determined, the GSI and polar CSV readers of raw readings, a single
// known station equal to the point-by-point reduction, the same readings
// against GNU GaMa's gama-local (tests/data/network), and the calibration
// fed the network's joint covariance: its sigmas against the spread of 150
// simulated calibrations, and the gain over coordinates at 1 mm per axis.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "error.hpp"
#include "frames.hpp"
#include "network.hpp"
#include "report_network.hpp"
#include "report_text.hpp"
#include "result_json.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"
#include "stats.hpp"
#include "survey_read.hpp"
#include "vehicle.hpp"

#include "network_fixture.hpp"

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

#include "solver_asserts.hpp"

using namespace lmscal;


// ---- the observation equations

static void test_derivatives(void **state)
{
	(void)state;
	const Eigen::Vector3d I(1.0, -2.0, 1.5), T(5.3, 3.1, 2.7);
	const double om = 0.7, h = 1e-6;
	// Instrument errors of a few arc seconds, exaggerated a hundredfold so
	// that their terms in the target derivative show.
	const double ie[3] = {deg2rad(0.1), deg2rad(-0.2), deg2rad(0.05)};
	for (int face = 0; face < 2; ++face)
		for (ObsKind k : {ObsKind::Hz, ObsKind::V, ObsKind::Sd}) {
			Eigen::RowVector3d dT, dI;
			double dom;
			network_predict(k, face == 1, I, T, om, &dT, &dom, ie, &dI);
			auto at = [&](const Eigen::Vector3d &t, double o, const double *e) {
				return network_predict(k, face == 1, I, t, o, nullptr, nullptr, e, nullptr);
			};
			auto diff = [&](double a, double b) { return k == ObsKind::Sd ? a - b : std::remainder(a - b, 2 * kPi); };
			for (int a = 0; a < 3; ++a) {
				Eigen::Vector3d tp = T, tm = T;
				tp(a) += h;
				tm(a) -= h;
				assert_near(diff(at(tp, om, ie), at(tm, om, ie)) / (2 * h), dT(a), 1e-7, obs_kind_name(k));
				double ep[3] = {ie[0], ie[1], ie[2]}, em[3] = {ie[0], ie[1], ie[2]};
				ep[a] += h;
				em[a] -= h;
				assert_near(diff(at(T, om, ep), at(T, om, em)) / (2 * h), dI(a), 1e-7, "instrument errors");
			}
			assert_near(diff(at(T, om + h, ie), at(T, om - h, ie)) / (2 * h), dom, 1e-7, "orientation");
		}
	// Face II reads 180° further and the zenith angle's complement to 360°.
	const double hz1 = network_predict(ObsKind::Hz, false, I, T, om, nullptr, nullptr);
	const double hz2 = network_predict(ObsKind::Hz, true, I, T, om, nullptr, nullptr);
	assert_near(std::remainder(hz2 - hz1 - kPi, 2 * kPi), 0, 1e-12, "face II Hz");
	const double v1 = network_predict(ObsKind::V, false, I, T, om, nullptr, nullptr);
	const double v2 = network_predict(ObsKind::V, true, I, T, om, nullptr, nullptr);
	assert_near(v1 + v2, 2 * kPi, 1e-12, "face II V");
}

// ---- the adjustment

static void test_exact_network(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	const std::vector<Setup> su = make_setups();
	Sim m;
	m.noise = false;
	std::mt19937 rng(1);
	const RawSurvey sv = simulate(sc, su, m, rng);
	const NetworkResult net = network_adjust(sv, instrument_of(m), {}, NetworkOptions());
	for (size_t i = 0; i < sc.ids.size(); ++i) {
		const int k = net.point_index(sc.ids[i]);
		assert_true(k >= 0);
		assert_near((net.points[(size_t)k].xyz_m - sc.xyz[i]).norm(), 0, 1e-8, sc.ids[i].c_str());
	}
	for (size_t s = 0; s < su.size(); ++s) {
		assert_near((net.setups[s].station_m - su[s].mark).norm(), 0, 1e-8, "station");
		assert_near(std::remainder(net.setups[s].orientation_rad - su[s].omega, 2 * kPi), 0, 1e-10,
			    "orientation");
	}
	assert_true(net.sigma0 < 1e-5);
	// Every reading, less the coordinates of 15 points, S3 and the free
	// station S2, the orientations of S2 and S3, and the instrument's
	// collimation, tilting axis and vertical index.
	const int nobs = (int)sv.obs.size();
	const int unknowns = 3 * (15 + 2) + 2 + 3;
	for (int k = 0; k < 3; ++k) {
		assert_true(net.instrument_estimated[k]);
		assert_near(net.instrument_rad[k], 0, 1e-11, "instrument error");
	}
	assert_int_equal(net.redundancy, nobs - unknowns);
	for (const NetObsResult &o : net.obs) {
		assert_false(o.rejected);
		assert_true(o.redundancy > 0 && o.redundancy < 1);
	}
}

// The reported covariance against the spread of simulated surveys: the
// Mahalanobis distance of a point's error is χ²(3), so its mean is 3 and
// 99 % of runs lie below χ²₃(0.99) = 11.34.
static void test_network_coverage(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	const std::vector<Setup> su = make_setups();
	Sim m;
	std::mt19937 rng(7);
	const int runs = 300;
	const std::vector<std::string> probe = {"C1", "C3", "C6", "201", "209", "S3"};
	std::vector<double> d2sum(probe.size(), 0.0);
	std::vector<int> inside(probe.size(), 0);
	double s0sum = 0, joint_d2 = 0;
	const double q99 = chi2_quantile(0.99, 3);
	for (int run = 0; run < runs; ++run) {
		const RawSurvey sv = simulate(sc, su, m, rng);
		NetworkOptions no;
		no.snooping = false;
		const NetworkResult net = network_adjust(sv, instrument_of(m), {}, no);
		s0sum += net.sigma0 * net.sigma0;
		Eigen::VectorXd e(3 * (Eigen::Index)probe.size());
		for (size_t i = 0; i < probe.size(); ++i) {
			const int k = net.point_index(probe[i]);
			Eigen::Vector3d truth = probe[i] == "S3" ? su[2].mark : Eigen::Vector3d::Zero();
			for (size_t j = 0; j < sc.ids.size(); ++j)
				if (sc.ids[j] == probe[i])
					truth = sc.xyz[j];
			const Eigen::Vector3d err = net.points[(size_t)k].xyz_m - truth;
			e.segment<3>(3 * (Eigen::Index)i) = err;
			const double d2 = err.dot(net.points[(size_t)k].cov.inverse() * err);
			d2sum[i] += d2;
			inside[i] += d2 <= q99;
		}
		// The joint covariance: the points' errors are correlated (through
		// the free stations), and χ²(18) with the full matrix.
		joint_d2 += e.dot(net.covariance(probe).inverse() * e);
	}
	for (size_t i = 0; i < probe.size(); ++i) {
		print_message("point %s: mean d² %.3f (3), inside χ²₃(0.99) %d/%d\n", probe[i].c_str(),
			      d2sum[i] / runs, inside[i], runs);
		// se of the mean of χ²(3) over 300 runs: √(6/300) = 0.14; 4 se.
		assert_near(d2sum[i] / runs, 3.0, 0.57, probe[i].c_str());
		assert_true(inside[i] >= 290);
	}
	print_message("joint d² over 6 points %.2f (18), mean σ0² %.3f (1)\n", joint_d2 / runs, s0sum / runs);
	assert_near(joint_d2 / runs, 18.0, 4 * std::sqrt(36.0 / runs), "joint");
	assert_near(s0sum / runs, 1.0, 0.05, "sigma0²");
}

static void test_blunders_rejected(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	const std::vector<Setup> su = make_setups();
	Sim m;
	std::mt19937 rng(11);
	RawSurvey sv = simulate(sc, su, m, rng);
	// 5 mm on a distance of set-up 2, 20″ on a direction of set-up 3.
	size_t bd = 0, bh = 0;
	for (size_t i = 0; i < sv.obs.size(); ++i) {
		if (!bd && sv.obs[i].setup == 1 && sv.obs[i].point == "203" && sv.obs[i].kind == ObsKind::Sd)
			bd = i;
		if (!bh && sv.obs[i].setup == 2 && sv.obs[i].point == "C5" && sv.obs[i].kind == ObsKind::Hz)
			bh = i;
	}
	sv.obs[bd].value += 0.005;
	sv.obs[bh].value += deg2rad(20.0 / 3600);
	const NetworkResult net = network_adjust(sv, instrument_of(m), {}, NetworkOptions());
	assert_true(net.obs[bd].rejected);
	assert_true(net.obs[bh].rejected);
	int rejected = 0;
	for (const NetObsResult &o : net.obs)
		rejected += o.rejected;
	std::string notes;
	for (const std::string &n : net.notes)
		notes += n + "\n";
	print_message("%s", notes.c_str());
	assert_true(rejected <= 3);   // the two, and at most one false alarm (α0 0.001, ~700 readings)
	assert_contains(notes, "t.gsi:" + std::to_string(sv.obs[bd].line) + ": sd of point 203");
	assert_contains(notes, "t.gsi:" + std::to_string(sv.obs[bh].line) + ": hz of point C5");
	// The rejected readings' residuals show the blunders, against the other
	// readings of their set-up and point: those share the target's centring
	// (0.5 mm is 8″ at 13 m), which the blunder's own residual carries too.
	auto relative = [&](size_t b) {
		double sum = 0;
		int n = 0;
		for (size_t i = 0; i < sv.obs.size(); ++i)
			if (i != b && sv.obs[i].setup == sv.obs[b].setup && sv.obs[i].point == sv.obs[b].point &&
			    sv.obs[i].kind == sv.obs[b].kind) {
				sum += net.obs[i].residual;
				++n;
			}
		return net.obs[b].residual - sum / n;
	};
	assert_near(relative(bd), 0.005, 0.0015, "distance blunder");
	assert_near(rad2deg(relative(bh)) * 3600, 20.0, 4.0, "direction blunder");
	// Their MDB: a few sigma, of the order of the reading's own.
	assert_true(net.obs[bd].mdb > 0.002 && net.obs[bd].mdb < 0.02);
	assert_near(net.sigma0, 1.0, 0.15, "sigma0 after snooping");
}

static void test_not_determined(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	std::vector<Setup> su = make_setups();
	su.resize(2);
	Sim m;
	m.noise = false;
	std::mt19937 rng(3);
	RawSurvey sv = simulate(sc, su, m, rng);
	// Set-up 2 keeps its readings to one point only.
	RawSurvey one;
	one.setups = sv.setups;
	for (const RawObs &o : sv.obs)
		if (o.setup == 0 || o.point == "C1")
			one.obs.push_back(o);
	const std::string e = error_of([&] { network_adjust(one, instrument_of(m), {}, NetworkOptions()); });
	assert_contains(e, "t.gsi:" + std::to_string(sv.setups[1].line) + ": set-up: the network is not determined");
	assert_contains(e, "station S2");
	// A point seen by one direction only, without a distance.
	RawSurvey dir = sv;
	RawObs o = sv.obs[0];
	o.point = "X9";
	o.line = 999;
	o.kind = ObsKind::Hz;
	dir.obs.push_back(o);
	assert_contains(error_of([&] { network_adjust(dir, instrument_of(m), {}, NetworkOptions()); }),
			"t.gsi:999: point X9: the network is not determined");
}

// An instrument with collimation, tilting-axis and vertical-index errors of
// a few arc seconds (two faces cancel them in the mean, one face does not):
// estimated within their sigma's bounds; ignored, they fail the survey.
static void test_instrument_errors(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	const std::vector<Setup> su = make_setups();
	Sim m;
	m.collimation_rad = deg2rad(6.0 / 3600);
	m.tilting_axis_rad = deg2rad(-12.0 / 3600);
	m.index_rad = deg2rad(4.0 / 3600);
	std::mt19937 rng(17);
	const RawSurvey sv = simulate(sc, su, m, rng);
	const NetworkResult net = network_adjust(sv, instrument_of(m), {}, NetworkOptions());
	const double truth[3] = {m.collimation_rad, m.tilting_axis_rad, m.index_rad};
	for (int k = 0; k < 3; ++k) {
		print_message("instrument error %d: %.2f″ ± %.2f″ (truth %.2f″)\n", k, rad2deg(net.instrument_rad[k]) * 3600,
			      rad2deg(net.instrument_sigma_rad[k]) * 3600, rad2deg(truth[k]) * 3600);
		assert_true(net.instrument_estimated[k]);
		assert_true(std::fabs(net.instrument_rad[k] - truth[k]) < 4 * net.instrument_sigma_rad[k]);
	}
	assert_near(net.sigma0, 1.0, 0.15, "sigma0 with the instrument's errors");
	// The same readings with a perfect instrument assumed: face I and II
	// disagree by 2·(c/sin z + i·cot z) and 2k, far beyond 1″.
	NetworkOptions perfect;
	perfect.instrument_errors = false;
	perfect.snooping = false;
	const NetworkResult bad = network_adjust(sv, instrument_of(m), {}, perfect);
	print_message("sigma0 with a perfect instrument assumed: %.2f\n", bad.sigma0);
	assert_true(bad.sigma0 > 2.0);
	// One face only: nothing to tell them by, so nothing is estimated.
	Sim one = m;
	one.faces = 1;
	const NetworkResult f1 = network_adjust(simulate(sc, su, one, rng), instrument_of(one), {}, NetworkOptions());
	for (int k = 0; k < 3; ++k)
		assert_false(f1.instrument_estimated[k]);
}

// ---- the readers

// GSI-16 as a two-face network export writes it: a code block per set-up
// (WI 41, the station in 42, its instrument height in 43 without a unit),
// then the targets in face I and back in face II.
static const char kGsiNet[] =
	"*410001+0000000000000021 42....+00000000000000S1 43....+0000000000001520\n"
	"*110002+00000000000000P1 21.322+0000000005000000 22.322+0000000009500000 31..08+0000000001000000 51..1.+00000008+0000000 87..10+0000000000000000 71....+00000000000-----\n"
	"*110003+00000000000000P2 21.322+0000000015000000 22.322+0000000010500000 31..08+0000000001200000 87..10+0000000000000000\n"
	"*110004+00000000000000P2 21.322+0000000035000000 22.322+0000000029500000 31..08+0000000001200000 87..10+0000000000000000\n"
	"*110005+00000000000000P1 21.322+0000000025000000 22.322+0000000030500000 31..08+0000000001000000 87..10+0000000000000000\n"
	"*410006+0000000000000021 42....+00000000000000S2 43....+0000000000001480\n"
	"*110007+00000000000000P1 21.322+0000000010000000 22.322+0000000009800000 31..08+0000000000800000 87..10+0000000000000150\n"
	"*110008+00000000000000S1 21.322+0000000020000000 22.322+0000000010100000 31..08+0000000001500000\n";

static void test_gsi_raw_readings(void **state)
{
	(void)state;
	RawSurvey raw;
	const auto pts = survey_parse("net.gsi", kGsiNet, 0.075, nullptr, CsvDialect(), &raw);
	assert_int_equal(pts.size(), 0);
	assert_int_equal(raw.setups.size(), 2);
	assert_string_equal(raw.setups[0].station_id.c_str(), "S1");
	assert_near(raw.setups[0].hi_m, 1.520, 1e-12, "WI 43");
	assert_false(raw.setups[0].station_known);
	assert_int_equal(raw.setups[1].line, 6);
	assert_near(raw.setups[1].hi_m, 1.480, 1e-12, "WI 43");
	assert_int_equal(raw.obs.size(), 18);
	// Face II as read: 295 gon, not refused.
	const RawObs &v2 = raw.obs[7];
	assert_int_equal(v2.line, 4);
	assert_true(v2.kind == ObsKind::V);
	assert_near(v2.value, 295.0 * kPi / 200, 1e-12, "face II V");
	assert_true(network_face2(v2.value));
	// The reflector height stays set until changed; the last block reads S1
	// (the first set-up's station) from S2.
	assert_near(raw.obs[12].hr_m, 0.150, 1e-12, "WI 87");
	assert_int_equal(raw.obs.back().setup, 1);
	assert_string_equal(raw.obs.back().point.c_str(), "S1");
	// Read point by point (no network), face II is still refused there: the
	// reduction takes face I only.
	assert_contains(error_of([] { survey_parse("net.gsi", kGsiNet, 0.075); }),
			"net.gsi:4: zenith angle (WI 22): zenith angle outside 0..180 degrees");
}

static void test_polar_csv_setups(void **state)
{
	(void)state;
	RawSurvey raw;
	const std::string csv = "setup,id,hz_gon,v_gon,sd_m,hi_m,hr_m\n"
				"A,P1,10,95,10,1.5,0\n"
				"A,P1,210,305,10,1.5,0\n"
				"B,P1,50,97,9,1.6,0.1\n"
				"A,P2,20,96,8,1.5,0\n";
	survey_parse("p.csv", csv, 0.075, nullptr, CsvDialect(), &raw);
	assert_int_equal(raw.setups.size(), 3);   // A, B, then A again: a new set-up
	assert_string_equal(raw.setups[1].station_id.c_str(), "B");
	assert_near(raw.setups[1].hi_m, 1.6, 1e-12, "hi_m");
	assert_int_equal(raw.obs.size(), 12);
	assert_near(raw.obs[4].value, 305 * kPi / 200, 1e-12, "face II");
	assert_near(raw.obs[6].hr_m, 0.1, 1e-12, "hr_m");
	assert_contains(error_of([] { survey_parse("p.csv", "setup,id,hz_gon,v_gon,sd_m\nA,P1,10,95,10\n", 0.075); }),
			"p.csv:1: setup: a polar CSV with set-ups is read as raw readings only");
	assert_contains(error_of([&] {
		RawSurvey r;
		survey_parse("p.csv", "setup,id,hz_gon,v_gon,sd_m\n,P1,10,95,10\n", 0.075, nullptr, CsvDialect(), &r);
	}), "p.csv:2: setup: empty set-up id");
}

// One known station: the network is the point-by-point reduction, with
// ts_sigma per axis when no instrument block is given.
static void test_single_station_is_reduction(void **state)
{
	(void)state;
	const std::string csv = "# station 100 200 50 1.55\n"
				"id,hz_gon,v_gon,sd_m,sphere\n"
				"P1,12.3456,95.4321,12.345,0\n"
				"P2,112.3456,101.2345,7.654,1\n"
				"P3,312.0001,99.9999,15.001,0\n";
	const auto reduced = survey_parse("s.csv", csv, 0.075);
	RawSurvey raw;
	survey_parse("s.csv", csv, 0.075, nullptr, CsvDialect(), &raw);
	assert_int_equal(raw.setups.size(), 1);
	assert_true(raw.setups[0].station_known);
	InstrumentModel im;
	im.ts_sigma_m = 0.002;
	const NetworkResult net = network_adjust(raw, im, {}, NetworkOptions());
	assert_int_equal(net.redundancy, 0);
	for (const SurveyPoint &p : reduced) {
		const int k = net.point_index(p.id);
		assert_true(k >= 0);
		assert_near((net.points[(size_t)k].xyz_m - p.xyz_m).norm(), 0, 1e-9, p.id.c_str());
		const Eigen::Matrix3d d = net.points[(size_t)k].cov - 4e-6 * Eigen::Matrix3d::Identity();
		assert_near(d.cwiseAbs().maxCoeff(), 0, 1e-12, "ts_sigma per axis");
	}
}

// ---- against an established network adjustment: GNU GaMa's gama-local on
// the same readings (tests/data/network/README.md): 2 and 3 free set-ups
// on known floor marks, both faces, two rounds, with and without target
// centring, and blunders.

struct GamaRef {
	std::map<std::string, std::array<double, 6>> points;    // x y z sx sy sz
	std::vector<std::array<double, 3>> omega;               // ω, σ_ω (rad)
	struct Obs {
		int setup;
		std::string id, kind;
		double residual, redundancy, w;
	};
	std::vector<Obs> obs;
	double sigma0 = 0;
	int redundancy = 0;
};

static GamaRef read_ref(const std::string &path)
{
	GamaRef r;
	std::ifstream in(path);
	assert_true(in.good());
	std::string line;
	while (std::getline(in, line)) {
		if (line.empty() || line[0] == '#')
			continue;
		std::vector<std::string> f;
		std::stringstream ss(line);
		std::string x;
		while (std::getline(ss, x, ','))
			f.push_back(x);
		if (f[0] == "point")
			r.points[f[1]] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5]),
					  std::stod(f[6]), std::stod(f[7])};
		else if (f[0] == "orientation")
			r.omega.push_back({(double)std::stoi(f[1]), std::stod(f[3]), std::stod(f[4])});
		else if (f[0] == "obs")
			r.obs.push_back({std::stoi(f[1]), f[2], f[3], std::stod(f[4]), std::stod(f[5]), std::stod(f[6])});
		else if (f[0] == "sigma0")
			r.sigma0 = std::stod(f[1]);
		else if (f[0] == "redundancy")
			r.redundancy = std::stoi(f[1]);
	}
	return r;
}

struct GamaCase {
	std::vector<KnownPoint> known;
	InstrumentModel im;
	NetworkOptions no;
};

static GamaCase gama_case(const std::string &known_csv, double centring_mm, bool snooping)
{
	const std::string D = "tests/data/network/";
	GamaCase g;
	for (const SurveyPoint &p : xyz_csv_parse(D + known_csv, read_text_file(D + known_csv)))
		g.known.push_back({p.id, p.xyz_m});
	g.im.from_instrument = true;
	g.im.sigma_hz_rad = g.im.sigma_v_rad = deg2rad(1.0 / 3600);
	g.im.sigma_d_m = 0.001;
	g.im.sigma_d_ppm = 1.5;
	g.im.centring_m = centring_mm * 1e-3;
	g.no.snooping = snooping;
	g.no.instrument_errors = false;   // GaMa's model: a perfect instrument
	return g;
}

static NetworkResult adjust_case(const std::string &survey, const std::string &known_csv, double centring_mm,
				 bool snooping, RawSurvey *raw)
{
	const std::string D = "tests/data/network/";
	survey_parse(D + survey, read_text_file(D + survey), 0.075, nullptr, CsvDialect(), raw);
	const GamaCase g = gama_case(known_csv, centring_mm, snooping);
	return network_adjust(*raw, g.im, g.known, g.no);
}

static void test_against_gama(void **state)
{
	(void)state;
	const struct {
		const char *survey, *known, *ref;
		double centring_mm;
	} cases[] = {
		{"case1.gsi", "case1.known.csv", "case1.ref.csv", 0},
		{"case1.csv", "case1.known.csv", "case1.ref.csv", 0},
		{"case2.gsi", "case2.known.csv", "case2.ref.csv", 0.5},
		{"case3.csv", "case3.known.csv", "case3.ref.csv", 0.5},
		{"case4.gsi", "case4.known.csv", "case4.ref.csv", 0.5},
	};
	for (const auto &c : cases) {
		const GamaRef ref = read_ref(std::string("tests/data/network/") + c.ref);
		RawSurvey raw;
		const NetworkResult net = adjust_case(c.survey, c.known, c.centring_mm, false, &raw);
		double dx = 0, ds = 0, dv = 0, dr = 0, dw = 0;
		for (const auto &kv : ref.points) {
			const int k = net.point_index(kv.first);
			assert_true(k >= 0);
			const NetPoint &p = net.points[(size_t)k];
			for (int a = 0; a < 3; ++a) {
				dx = std::max(dx, std::fabs(p.xyz_m(a) - kv.second[(size_t)a]));
				const double s = std::sqrt(std::max(0.0, p.cov(a, a))), sr = kv.second[(size_t)a + 3];
				if (sr > 0)
					ds = std::max(ds, std::fabs(s / sr - 1));
				else
					assert_true(s == 0);
			}
		}
		for (const auto &o : ref.omega) {
			const NetSetupResult &su = net.setups[(size_t)o[0] - 1];
			dx = std::max(dx, std::fabs(std::remainder(su.orientation_rad - o[1], 2 * kPi)) * 10.0);   // rad at 10 m
			ds = std::max(ds, std::fabs(su.sigma_orientation_rad / o[2] - 1));
		}
		assert_int_equal(ref.obs.size(), raw.obs.size());
		for (size_t i = 0; i < raw.obs.size(); ++i) {
			const GamaRef::Obs &g = ref.obs[i];
			assert_string_equal(g.id.c_str(), raw.obs[i].point.c_str());
			assert_string_equal(g.kind.c_str(), obs_kind_name(raw.obs[i].kind));
			assert_int_equal(g.setup, raw.obs[i].setup + 1);
			const double scale = raw.obs[i].kind == ObsKind::Sd ? 1.0 : 206264.8;   // m, arc seconds
			dv = std::max(dv, std::fabs(net.obs[i].residual - g.residual) * scale);
			dr = std::max(dr, std::fabs(net.obs[i].redundancy - g.redundancy));
			dw = std::max(dw, std::fabs(net.obs[i].w - g.w));
		}
		print_message("%-10s vs gama-local: coordinates %.1e m, sigmas %.2f %%, residuals %.1e (m or \"), "
			      "redundancy numbers %.1e, w %.1e; sigma0 %.5f / %.5f, redundancy %d / %d\n",
			      c.survey, dx, 100 * ds, dv, dr, dw, net.sigma0, ref.sigma0, net.redundancy, ref.redundancy);
		// GaMa's coordinates converged to 0.2 µm; its sigmas and redundancy
		// numbers moved by 0.08 % and 3e-4 between its last two runs.
		// GaMa's coordinates converged to 0.2 µm; its sigmas and redundancy
		// numbers moved by 0.08 % and 3e-4 between its last two runs.
		assert_true(ds < 0.005);
		assert_true(dw < 0.05);
		assert_int_equal(net.redundancy, ref.redundancy);
		assert_near(net.sigma0, ref.sigma0, 1e-4 * ref.sigma0, "sigma0");
		if (c.centring_mm == 0) {
			assert_true(dx < 2e-7);
			assert_true(dv < 2e-5);   // m or arc seconds
			assert_true(dr < 1e-4);
		} else {
			// With centring the readings of one target are correlated:
			// the adjusted points agree to 0.05 of their sigma (0.4 mm);
			// residuals follow them (12 µm is 0.5″ at 5 m), and a
			// correlated reading's redundancy number is not GaMa's (its
			// whitened observations, README.md), so neither is compared.
			assert_true(dx < 2e-5);
		}
		// Where the two differ, this adjustment is the least-squares
		// minimum under the very weights GaMa was given: vᵀPv at GaMa's
		// coordinates and orientations is not below ours, and above it by
		// what a shift of a few hundredths of a sigma costs.
		std::map<std::string, Eigen::Vector3d> at;
		for (const auto &kv : ref.points)
			at[kv.first] = Eigen::Vector3d(kv.second[0], kv.second[1], kv.second[2]);
		std::vector<double> om(net.setups.size(), 0.0);
		for (const auto &o : ref.omega)
			om[(size_t)o[0] - 1] = o[1];
		const GamaCase g = gama_case(c.known, c.centring_mm, false);
		const double ours = net.sigma0 * net.sigma0 * net.redundancy;
		std::map<std::string, Eigen::Vector3d> mine;
		for (const NetPoint &p : net.points)
			mine[p.id] = p.xyz_m;
		std::vector<double> my_om;
		for (const NetSetupResult &su : net.setups)
			my_om.push_back(su.orientation_rad);
		assert_near(network_weighted_sum(raw, g.im, g.known, g.no, mine, my_om), ours, 1e-9 * ours, "our vTPv");
		const double theirs = network_weighted_sum(raw, g.im, g.known, g.no, at, om);
		print_message("  vTPv at gama-local's solution %.6f, at ours %.6f\n", theirs, ours);
		assert_true(theirs >= ours - 1e-6);
		assert_true(theirs - ours < 0.02);
	}
	// With data snooping, case 4's two blunders go, named by line: the 20″
	// direction to 203 from R and the 5 mm distance to C2 from L.
	RawSurvey raw;
	const NetworkResult net = adjust_case("case4.gsi", "case4.known.csv", 0.5, true, &raw);
	std::string notes;
	for (const std::string &n : net.notes)
		notes += n + "\n";
	print_message("%s", notes.c_str());
	// At most one false alarm besides (α0 = 0.001 per test, 336 readings).
	assert_true(net.notes.size() >= 2 && net.notes.size() <= 3);
	assert_contains(net.notes[0], ": hz of point 203 from set-up 2 (station R)");
	assert_contains(net.notes[1], ": sd of point C2 from set-up 1 (station L)");
	assert_contains(notes, "tests/data/network/case4.gsi:");
	assert_near(net.sigma0, 1.0, 0.15, "sigma0 after snooping");
}

// ---- the whole command from files: the demo van's raw survey (case 2)
// and the same readings with a 5 mm and a 20″ blunder (case 4, the same
// noise), the scanner's side from the scene's truth.

static SolveResult solve_case(const std::string &survey, const std::string &points_csv)
{
	SolveOptions o;
	o.vehicle_path = "etc/demo/vehicle.yaml";
	o.scanner = "rear";
	o.survey_paths = {"tests/data/network/" + survey, "tests/data/network/case2.known.csv"};
	o.points_path = points_csv;
	std::vector<std::string> warn;
	return solve_from_files(o, &warn);
}

static void test_solve_from_raw_files(void **state)
{
	(void)state;
	// The demo scene's truth (etc/demo/scene.yaml, lms511-sim --truth).
	const Eigen::Vector3d O_v(1.6987, 1.3792, 0.0001), t_CS(2.4884, 0, -0.6819);
	const Eigen::Matrix3d R_v = rotation_from_angles(deg2rad(359.5842), deg2rad(1.5698), deg2rad(0.4917));
	const Eigen::Matrix3d R_CS = rotation_from_angles(deg2rad(358.4226), deg2rad(0.5101), deg2rad(268.7934));
	std::string pts = "id,x,y,z\n";
	for (const SurveyPoint &p : xyz_csv_parse("points.csv", read_text_file("tests/data/network/points.csv"))) {
		if (p.id != "202" && p.id != "203" && p.id != "204")
			continue;
		const Eigen::Vector3d s = R_CS.transpose() * (R_v.transpose() * (p.xyz_m - O_v) - t_CS);
		char buf[160];
		std::snprintf(buf, sizeof buf, "%s,%.7f,%.7f,%.7f\n", p.id.c_str(), s.x(), s.y(), s.z());
		pts += buf;
	}
	const std::string points_csv = write_temp(pts);
	const SolveResult clean = solve_case("case2.gsi", points_csv);
	const SolveResult blunder = solve_case("case4.gsi", points_csv);
	unlink(points_csv.c_str());
	assert_true(clean.network.present);
	assert_int_equal(clean.network.setups.size(), 2);
	// The blunders are rejected, named, and leave the extrinsics within 1σ
	// of the survey without them.
	int rejected = 0;
	for (const NetObsSummary &o : blunder.network.observations)
		rejected += o.rejected;
	assert_true(rejected >= 2);
	assert_contains(blunder.network.notes[0], "tests/data/network/case4.gsi:78: hz of point 203");
	assert_contains(blunder.network.notes[1], "tests/data/network/case4.gsi:3: sd of point C2");
	const Pose truth = pose_of(t_CS, R_CS);
	for (int k = 0; k < 6; ++k) {
		const double s = pose_param(clean.extrinsics.sigma, k);
		const double moved = wrap180(pose_param(blunder.extrinsics.value, k) - pose_param(clean.extrinsics.value, k));
		const double err = wrap180(pose_param(clean.extrinsics.value, k) - pose_param(truth, k));
		print_message("%s: error %.4f (σ %.4f), moved by the blunders %.4f\n", kPoseParamNames[k], err, s, moved);
		assert_true(std::fabs(moved) < s);
		// The scanner side is exact here: the error is the survey's alone.
		assert_true(std::fabs(err) < 4 * s);
	}
	// The JSON keeps the network, and reads back as written.
	const nlohmann::json j = to_json(blunder);
	assert_true(j.contains("network"));
	assert_int_equal(j["network"]["observations"].size(), blunder.network.observations.size());
	assert_true(j["network"]["observations"][0].contains("mdb"));
	const SolveResult back = result_from_json(j);
	assert_true(back.network.present);
	assert_int_equal(back.network.redundancy, blunder.network.redundancy);
	assert_near(back.network.observations[5].w, blunder.network.observations[5].w, 1e-12, "w read back");
	assert_string_equal(back.network.notes[1].c_str(), blunder.network.notes[1].c_str());
	// The text report names the rejections; the check of σ0 is there.
	std::ostringstream text;
	report_text_write(text, blunder);
	assert_contains(text.str(), "rejected: tests/data/network/case4.gsi:78: hz of point 203");
	assert_contains(text.str(), "survey_sigma0");
	assert_contains(report_network_html(blunder.network), "hz (rejected)");

	// The same readings without the control marks, beside a file of
	// coordinates none of them reads: two frames, said in a warning.
	const std::string loose = write_temp("id,x,y,z\nX1,100,200,3\n");
	SolveOptions o;
	o.vehicle_path = "etc/demo/vehicle.yaml";
	o.scanner = "rear";
	o.survey_paths = {"tests/data/network/case2.gsi", loose};
	o.points_path = write_temp(pts);
	std::vector<std::string> warn;
	try {
		solve_from_files(o, &warn);
	} catch (const InputError &) {
		// the solve itself may refuse the geometry; the warning came first
	}
	unlink(loose.c_str());
	unlink(o.points_path.c_str());
	std::string all;
	for (const std::string &w : warn)
		all += w + "\n";
	assert_contains(all, "no point given as coordinates is read by the raw readings");
}

// ---- into the calibration

static void test_calibration_from_network(void **state)
{
	(void)state;
	const Scene sc = make_scene();
	const std::vector<Setup> su = make_setups();
	Sim m;
	std::mt19937 rng(5);
	std::normal_distribution<double> g(0, 1);
	const double sigma_S = 0.001;
	VehicleConfig veh;
	veh.heading = Heading::Platform;
	ScannerConfig scn;
	scn.name = "rear";
	const Pose truth = pose_of(sc.t_CS, sc.R_CS);
	const int runs = 150;
	double z2[6] = {0}, sig[6] = {0}, floor_net = 0;
	int inside[6] = {0};
	std::vector<std::string> ids(kRoofIds, kRoofIds + 6);
	for (size_t i = 6; i < sc.ids.size(); ++i)
		ids.push_back(sc.ids[i]);
	for (int run = 0; run < runs; ++run) {
		Eigen::Vector3d roof[6];
		const NetworkResult net = adjust_simulated(sc, su, m, rng, roof);
		const std::vector<CommonObs> obs = network_common_points(
			net, std::vector<std::string>(ids.begin() + 6, ids.end()), sc.p_S, sigma_S, rng);
		const Eigen::MatrixXd joint = net.covariance(ids);
		const SolveResult r = solve_compute(veh, scn, roof, obs, false, nullptr, &joint);
		for (int k = 3; k < 5; ++k)
			floor_net = std::max(floor_net, pose_param(r.vehicle_to_ts.sigma, k));
		for (int k = 0; k < 6; ++k) {
			double e = pose_param(r.extrinsics.value, k) - pose_param(truth, k);
			if (k >= 3)
				e = wrap180(e);
			const double s = pose_param(r.extrinsics.sigma, k);
			z2[k] += (e / s) * (e / s);
			inside[k] += std::fabs(e) <= 3 * s;
			sig[k] += s / runs;
		}
	}
	for (int k = 0; k < 6; ++k) {
		print_message("extrinsic %s: mean z² %.3f, inside 3σ %d/%d, σ %.5f %s\n", kPoseParamNames[k],
			      z2[k] / runs, inside[k], runs, k < 3 ? sig[k] * 1e3 : sig[k], k < 3 ? "mm" : "deg");
		// se of mean z² over 150 runs: √(2/150) = 0.115; 4 se.
		assert_near(z2[k] / runs, 1.0, 0.46, kPoseParamNames[k]);
		assert_true(inside[k] >= runs - 5);
	}
	// The same spheres with the survey as coordinates at 1 mm per axis: the
	// vehicle frame alone then costs about 0.06° in roll and pitch, a floor
	// no sphere placement lowers.  From the raw readings of three set-ups
	// it is bounded by the target centring, 0.5 mm shared by the readings
	// of one set-up, so by 0.5 / √3 ≈ 0.29 of the 1 mm coordinates' floor,
	// plus the readings' own part: it must fall to 0.4 of it at most, and
	// no extrinsic angle may be worse.
	VehicleConfig coord = veh;
	coord.ts_sigma_m = 0.001;
	Eigen::Vector3d roof[6];
	for (int i = 0; i < 6; ++i)
		roof[i] = sc.xyz[(size_t)i];
	std::vector<CommonObs> obs;
	for (size_t i = 6; i < sc.ids.size(); ++i) {
		CommonObs o;
		o.id = sc.ids[i];
		o.p_T = sc.xyz[i];
		o.cov_T = 1e-6 * Eigen::Matrix3d::Identity();
		o.p_S = sc.p_S[i - 6];
		o.cov_S = sigma_S * sigma_S * Eigen::Matrix3d::Identity();
		obs.push_back(o);
	}
	const SolveResult rc = solve_compute(coord, scn, roof, obs, false);
	double floor_coord = 0;
	for (int k = 3; k < 5; ++k)
		floor_coord = std::max(floor_coord, pose_param(rc.vehicle_to_ts.sigma, k));
	print_message("vehicle frame roll/pitch σ: network %.4f°, coordinates at 1 mm %.4f°\n", floor_net,
		      floor_coord);
	assert_true(floor_net <= 0.4 * floor_coord);
	for (int k = 3; k < 6; ++k) {
		print_message("extrinsic %s σ: network %.4f°, coordinates at 1 mm %.4f°\n", kPoseParamNames[k], sig[k],
			      pose_param(rc.extrinsics.sigma, k));
		assert_true(sig[k] < pose_param(rc.extrinsics.sigma, k));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_derivatives),
		cmocka_unit_test(test_exact_network),
		cmocka_unit_test(test_network_coverage),
		cmocka_unit_test(test_blunders_rejected),
		cmocka_unit_test(test_instrument_errors),
		cmocka_unit_test(test_not_determined),
		cmocka_unit_test(test_gsi_raw_readings),
		cmocka_unit_test(test_polar_csv_setups),
		cmocka_unit_test(test_single_station_is_reduction),
		cmocka_unit_test(test_against_gama),
		cmocka_unit_test(test_solve_from_raw_files),
		cmocka_unit_test(test_calibration_from_network),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
