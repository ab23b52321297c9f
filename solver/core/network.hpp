// SPDX-License-Identifier: BSD-2-Clause
// network.hpp — the survey as one network (docs/method.md §5): raw
// total-station readings (horizontal direction, zenith angle, slope
// distance) from any number of set-ups, both faces and repeated rounds,
// adjusted by least squares for every point's coordinates and, per free
// set-up, its station and orientation; with the reliability of every
// observation (residual, redundancy number, w-test, minimal detectable bias)
// and data snooping.  The readers (io/gsi, io/csv) fill a RawSurvey; this
// module knows no file formats.
//
// Model (levelled instrument, TS frame x north, y east, z up):
//   instrument centre  I = S + (0, 0, hi)     S the station mark of the set-up
//   target centre      T = P + (0, 0, hr)     P the point's mark
//   d = T − I:  azimuth a = atan2(d_y, d_x), zenith z = atan2(|d_xy|, d_z)
//   Hz = a − ω (face I), a − ω + π (face II), ω the set-up's orientation,
//        plus ± (c/sin z + i·cot z): collimation c, tilting axis i (+ face I)
//   V  = z (face I), 2π − z (face II), plus the vertical index k
//   SD = |d| − r0 (r0: the distance the reading stops short of the centre,
//        e.g. a sphere's radius measured on its surface)
// Target centring: one random offset per set-up and point, N(0, c²·I₃),
// shared by every face and round of that set-up: the readings of one set-up
// to one point form a cluster with covariance D + A·c²·Aᵀ (A their
// derivative with respect to the target), never independent noise.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "result.hpp"

namespace lmscal {

enum class ObsKind { Hz, V, Sd };
const char *obs_kind_name(ObsKind k);   // "hz", "v", "sd"

// One set-up of the instrument.
struct RawSetup {
	std::string station_id;       // the station's point id ("" when the file names none)
	std::string file;
	long line = 0;                // where the set-up starts
	bool station_known = false;   // station coordinates given (GSI 84-86, CSV stn_*)
	Eigen::Vector3d station_m = Eigen::Vector3d::Zero();
	double hi_m = 0;              // instrument height above the station mark
};

// One reading as the file has it.
struct RawObs {
	std::string file;
	long line = 0;
	int setup = 0;                // index into RawSurvey::setups
	std::string point;
	ObsKind kind = ObsKind::Hz;
	double value = 0;             // rad (Hz, V) or m (SD), as read
	double hr_m = 0;              // reflector height above the point's mark
	double r0_m = 0;              // SD only: reading short of the target centre
};

struct RawSurvey {
	std::vector<RawSetup> setups;
	std::vector<RawObs> obs;
	std::vector<std::string> notes;   // readings skipped by the readers, and why
	bool empty() const { return obs.empty(); }
	// Appends other, renumbering its set-ups after ours.
	void append(const RawSurvey &other);
};

// Weights (docs/method.md §5).  From the vehicle file's `instrument:` block,
// or derived from ts_sigma_m so that one polar reading gives a point of σ
// ts_sigma_m per axis, as a point surveyed as coordinates has.
struct InstrumentModel {
	bool from_instrument = false;
	double sigma_hz_rad = 0, sigma_v_rad = 0;
	double sigma_d_m = 0, sigma_d_ppm = 0;
	double centring_m = 0;
	double ts_sigma_m = 0.002;    // used when !from_instrument
	// σ of one reading at slope distance sd_m, zenith zen_rad.
	double sigma(ObsKind k, double sd_m, double zen_rad) const;
};

// A point the datum holds fixed (known coordinates, given as such).
struct KnownPoint {
	std::string id;
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
};

struct NetworkOptions {
	bool a_posteriori = false;    // scale the covariance by σ0²
	bool snooping = true;         // reject at most one observation per pass
	double w_critical = 3.29;     // Baarda, α0 = 0.001 two-sided
	int max_rejections = -1;      // -1: up to a tenth of the observations
	// Estimate the instrument's collimation, tilting-axis and vertical-index
	// errors where both faces determine them (docs/method.md §5.1).
	bool instrument_errors = true;
};

struct NetObsResult {
	double residual = 0;          // observed − adjusted (rad or m)
	double redundancy = 0;        // r_i, 0..1
	double w = 0;                 // Baarda's normalised residual (σ0 = 1 a priori)
	double mdb = 0;               // minimal detectable bias (rad or m), α0 0.001, β 0.80
	double sigma = 0;             // the reading's a-priori σ (without centring)
	bool rejected = false;
	bool face2 = false;
};

struct NetSetupResult {
	Eigen::Vector3d station_m = Eigen::Vector3d::Zero();
	double orientation_rad = 0;
	Eigen::Vector3d sigma_station_m = Eigen::Vector3d::Zero();
	double sigma_orientation_rad = 0;
	bool station_fixed = false, orientation_fixed = false;
};

struct NetPoint {
	std::string id;
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
	Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();   // m²
	bool fixed = false;
	int observations = 0;         // readings not rejected
};

struct NetworkResult {
	std::vector<NetPoint> points;           // every point, first-seen order
	std::vector<NetSetupResult> setups;     // as RawSurvey::setups
	std::vector<NetObsResult> obs;          // as RawSurvey::obs
	double sigma0 = 0;                      // sqrt(vᵀPv / r)
	int redundancy = 0;
	double variance_component[3] = {0, 0, 0};   // σ̂² per kind hz, v, sd (NaN: no redundancy)
	int iterations = 0;
	std::vector<std::string> notes;         // rejections, datum, in words
	std::string datum;                      // how the datum was fixed, in words
	// The instrument's errors: collimation, tilting axis, vertical index
	// (rad), estimated where both faces determine them, else 0.
	bool instrument_estimated[3] = {false, false, false};
	double instrument_rad[3] = {0, 0, 0};
	double instrument_sigma_rad[3] = {0, 0, 0};

	int point_index(const std::string &id) const;   // -1 when not a point
	// The joint covariance (m²) of the named points, in order: 3n × 3n
	// (rows of a fixed point are zero).  Throws InputError for an id that is
	// not a point of the network.
	Eigen::MatrixXd covariance(const std::vector<std::string> &ids) const;

	// What covariance() needs: the parameters split into the core (free
	// stations and orientations) and the leaves (points only observed), as
	// the adjustment solved them (docs/method.md §5, "sparse").
	struct Leaf {
		Eigen::Matrix3d n_inv;        // N_ll⁻¹ of the point
		Eigen::MatrixXd g;            // N_ll⁻¹·N_lc, 3 × core
	};
	Eigen::MatrixXd q_core;
	std::vector<int> core_at;             // per point: its offset in the core, -1
	std::vector<int> leaf_at;             // per point: its index in leaves, -1
	std::vector<Leaf> leaves;
	double cov_scale = 1.0;               // σ0² a posteriori, else 1
};

// Adjusts the network.  Datum: points in known (coordinates given as such)
// and stations given with coordinates are fixed, a set-up on a known station
// keeps orientation 0 (the instrument was oriented on it); without either,
// the first set-up's station is the origin and its orientation 0.  Throws
// InputError naming FILE:LINE when the network is not determined (a set-up
// tied by fewer than two points, a point seen by one direction only) or
// does not converge.
NetworkResult network_adjust(const RawSurvey &survey, const InstrumentModel &inst,
			     const std::vector<KnownPoint> &known, const NetworkOptions &opt);

// Predicted reading of kind k (face from the reading itself) and its
// derivatives with respect to the target centre, ω and, given the
// instrument's errors (collimation, tilting axis, vertical index; rad),
// with respect to those (exposed for the derivative test).  sd excludes r0.
double network_predict(ObsKind k, bool face2, const Eigen::Vector3d &instrument_m,
		       const Eigen::Vector3d &target_m, double orientation_rad,
		       Eigen::RowVector3d *d_target, double *d_orientation,
		       const double *instrument_rad = nullptr, Eigen::RowVector3d *d_instrument = nullptr);

// vᵀPv of the readings (no rejections, a perfect instrument) with the
// points at the given coordinates (ids not given keep their approximate
// values) and the set-ups at the given orientations (rad): how far another
// program's solution is from this adjustment's minimum under the same
// weights (tests/data/network).
double network_weighted_sum(const RawSurvey &survey, const InstrumentModel &inst,
			    const std::vector<KnownPoint> &known, const NetworkOptions &opt,
			    const std::map<std::string, Eigen::Vector3d> &points,
			    const std::vector<double> &orientation_rad);

// The result as reported and stored (result.hpp): degrees for angles.
NetworkSummary network_summary(const RawSurvey &survey, const NetworkResult &net);

// Whether a zenith reading is of face II (V > 180°).
bool network_face2(double v_rad);

}  // namespace lmscal
