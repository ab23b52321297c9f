// SPDX-License-Identifier: BSD-2-Clause
// network.cpp — the network adjustment of network.hpp: the datum, rough
// stations and points from the readings themselves, Gauss–Newton on the
// exact observation equations with the normal equations reduced to the
// stations and orientations (every other point is a 3×3 block, eliminated
// point by point), the reliability of every reading and data snooping.
#include "network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "error.hpp"
#include "frames.hpp"

namespace lmscal {

const char *obs_kind_name(ObsKind k)
{
	switch (k) {
	case ObsKind::Hz: return "hz";
	case ObsKind::V: return "v";
	default: return "sd";
	}
}

void RawSurvey::append(const RawSurvey &other)
{
	const int base = (int)setups.size();
	setups.insert(setups.end(), other.setups.begin(), other.setups.end());
	for (RawObs o : other.obs) {
		o.setup += base;
		obs.push_back(o);
	}
	notes.insert(notes.end(), other.notes.begin(), other.notes.end());
}

double InstrumentModel::sigma(ObsKind k, double sd_m, double zen_rad) const
{
	const double sd = std::max(sd_m, 1e-3);
	if (from_instrument) {
		switch (k) {
		case ObsKind::Hz: return sigma_hz_rad;
		case ObsKind::V: return sigma_v_rad;
		default: return sigma_d_m + sigma_d_ppm * 1e-6 * sd;
		}
	}
	// One reading of each kind then gives ts_sigma_m along every axis.
	switch (k) {
	case ObsKind::Hz: return ts_sigma_m / std::max(sd * std::fabs(std::sin(zen_rad)), 1e-3);
	case ObsKind::V: return ts_sigma_m / sd;
	default: return ts_sigma_m;
	}
}

bool network_face2(double v_rad)
{
	return v_rad > kPi;
}

namespace {

constexpr double kTwoPi = 2 * kPi;
// Baarda's non-centrality for α0 = 0.001 (two-sided), β0 = 0.80: the
// minimal detectable bias is δ0·σ_v-ish, docs/method.md §5.
constexpr double kMdbDelta0 = 4.13;
constexpr int kMaxIterations = 50;
constexpr double kConverged = 1e-10;   // m; angles times 10 m
// A cluster's columns: station (3), orientation, target (3), the
// instrument's collimation, tilting axis and vertical index.
constexpr int kCols = 10;

double wrap_pi(double a)
{
	a = std::fmod(a, kTwoPi);
	if (a > kPi)
		a -= kTwoPi;
	if (a <= -kPi)
		a += kTwoPi;
	return a;
}

std::string where(const RawObs &o)
{
	return o.file + ":" + std::to_string(o.line);
}

std::string setup_name(const RawSetup &s, int k)
{
	std::string n = "set-up " + std::to_string(k + 1);
	if (!s.station_id.empty())
		n += " (station " + s.station_id + ")";
	return n + " at " + s.file + ":" + std::to_string(s.line);
}

// The instrument's own errors as two faces show them: collimation c and
// tilting axis i (Hz of face I reads c/sin z + i·cot z too much, face II as
// much too little) and the vertical index k (both faces' V read k too much).
struct InstErrors {
	double c = 0, i = 0, k = 0;
};

// The readings of one set-up to one point: the unit of the weights.
struct Cluster {
	int setup = 0, point = 0;
	std::vector<int> obs;          // indices into RawSurvey::obs
};

struct Net {
	const RawSurvey *sv = nullptr;
	std::vector<std::string> ids;              // points
	std::map<std::string, int> index;
	std::vector<int> station;                  // per set-up: its station's point
	std::vector<bool> fixed;                   // per point
	std::vector<bool> omega_fixed;             // per set-up
	std::vector<Eigen::Vector3d> xyz;          // current estimates
	std::vector<bool> have;                    // point has an approximation
	std::vector<double> omega;
	std::vector<bool> placed;                  // set-up has station and ω
	std::vector<Cluster> clusters;
	std::vector<bool> rejected;                // per reading
	std::vector<bool> face2;                   // per reading
	std::vector<double> sigma;                 // per reading, a priori
	// Parameters.
	std::vector<int> core_at;                  // per point (3 wide), -1
	std::vector<int> omega_at;                 // per set-up, -1
	std::vector<int> leaf_at;                  // per point, -1
	InstErrors inst;                           // current estimates
	int inst_at[3] = {-1, -1, -1};             // c, i, k in the core, -1: held at 0
	int ncore = 0, nleaf = 0;

	int point(const std::string &id)
	{
		auto it = index.find(id);
		if (it != index.end())
			return it->second;
		const int k = (int)ids.size();
		index[id] = k;
		ids.push_back(id);
		return k;
	}
	Eigen::Vector3d instrument(int s) const
	{
		return xyz[(size_t)station[(size_t)s]] + Eigen::Vector3d(0, 0, sv->setups[(size_t)s].hi_m);
	}
	Eigen::Vector3d target(const RawObs &o) const
	{
		return xyz[(size_t)index.at(o.point)] + Eigen::Vector3d(0, 0, o.hr_m);
	}
};

double predict(ObsKind k, bool face2, const Eigen::Vector3d &I, const Eigen::Vector3d &T, double om,
	       const InstErrors &ie, Eigen::RowVector3d *dT, double *dom, Eigen::RowVector3d *dinst)
{
	const Eigen::Vector3d d = T - I;
	const double h2 = d.x() * d.x() + d.y() * d.y();
	const double h = std::sqrt(h2);
	const double s2 = h2 + d.z() * d.z();
	const double s = std::sqrt(s2);
	// dz/dT = (d_z·d_xy/h, −h) / s²
	const Eigen::RowVector3d gz(d.z() * d.x() / (h * s2), d.z() * d.y() / (h * s2), -h / s2);
	if (dinst)
		dinst->setZero();
	switch (k) {
	case ObsKind::Hz: {
		const double sz = h / s, cz = d.z() / s;   // sin, cos of the zenith angle
		const double f = face2 ? -1.0 : 1.0;
		if (dT) {
			// d(c/sin z + i·cot z)/dz = −(c·cos z + i) / sin² z
			*dT = Eigen::RowVector3d(-d.y() / h2, d.x() / h2, 0) - f * (ie.c * cz + ie.i) / (sz * sz) * gz;
		}
		if (dom)
			*dom = -1;
		if (dinst)
			*dinst = Eigen::RowVector3d(f / sz, f * cz / sz, 0);
		const double a = std::atan2(d.y(), d.x()) - om + (face2 ? kPi : 0) + f * (ie.c / sz + ie.i * cz / sz);
		double r = std::fmod(a, kTwoPi);
		return r < 0 ? r + kTwoPi : r;
	}
	case ObsKind::V: {
		const double z = std::atan2(h, d.z());
		if (dT)
			*dT = face2 ? Eigen::RowVector3d(-gz) : gz;
		if (dom)
			*dom = 0;
		if (dinst)
			*dinst = Eigen::RowVector3d(0, 0, 1);
		return (face2 ? kTwoPi - z : z) + ie.k;
	}
	default:
		if (dT)
			*dT = (d / s).transpose();
		if (dom)
			*dom = 0;
		return s;
	}
}

// A reading reduced to face I: the direction and zenith angle a face-I
// reading of the same ray would show.
double face1_hz(double hz, bool f2) { return f2 ? wrap_pi(hz - kPi) : hz; }
double face1_v(double v, bool f2) { return f2 ? kTwoPi - v : v; }

// Mean face-I readings of a cluster (angles averaged as unit vectors).
struct Polar {
	bool hz = false, v = false, sd = false;
	double hz_rad = 0, v_rad = 0, sd_m = 0;
};

Polar cluster_polar(const Net &n, const Cluster &c)
{
	Polar p;
	double cs = 0, sn = 0, vs = 0, ds = 0;
	int nv = 0, nd = 0;
	for (int i : c.obs) {
		if (n.rejected[(size_t)i])
			continue;
		const RawObs &o = n.sv->obs[(size_t)i];
		switch (o.kind) {
		case ObsKind::Hz: {
			const double a = face1_hz(o.value, n.face2[(size_t)i]);
			cs += std::cos(a);
			sn += std::sin(a);
			p.hz = true;
			break;
		}
		case ObsKind::V:
			vs += face1_v(o.value, network_face2(o.value));
			++nv;
			p.v = true;
			break;
		default:
			ds += o.value + o.r0_m;
			++nd;
			p.sd = true;
		}
	}
	if (p.hz)
		p.hz_rad = std::atan2(sn, cs);
	if (p.v)
		p.v_rad = vs / nv;
	else
		p.v_rad = kPi / 2;
	if (p.sd)
		p.sd_m = ds / nd;
	return p;
}

// Target centre relative to the instrument centre, in the set-up's own
// (unoriented) frame.
Eigen::Vector3d local_of(const Polar &p)
{
	return Eigen::Vector3d(p.sd_m * std::sin(p.v_rad) * std::cos(p.hz_rad),
			       p.sd_m * std::sin(p.v_rad) * std::sin(p.hz_rad), p.sd_m * std::cos(p.v_rad));
}

Eigen::Vector3d rot_z(double om, const Eigen::Vector3d &v)
{
	const double c = std::cos(om), s = std::sin(om);
	return Eigen::Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
}

// Mean hr of a cluster's readings (the reflector height of the target).
double cluster_hr(const Net &n, const Cluster &c)
{
	return n.sv->obs[(size_t)c.obs.front()].hr_m;
}

// Rough values from the readings: stations placed from points already
// placed (at least two, or its own station and one), points reduced from
// placed set-ups, then points seen only by directions intersected.
void approximate(Net &n)
{
	const size_t ns = n.sv->setups.size();
	std::vector<std::vector<int>> by_setup(ns);
	for (size_t c = 0; c < n.clusters.size(); ++c)
		by_setup[(size_t)n.clusters[c].setup].push_back((int)c);
	bool progress = true;
	while (progress) {
		progress = false;
		// Points from placed set-ups.
		for (size_t s = 0; s < ns; ++s) {
			if (!n.placed[s])
				continue;
			for (int c : by_setup[s]) {
				const Cluster &cl = n.clusters[(size_t)c];
				if (n.have[(size_t)cl.point])
					continue;
				const Polar p = cluster_polar(n, cl);
				if (!(p.hz && p.sd))
					continue;
				n.xyz[(size_t)cl.point] = n.instrument((int)s) + rot_z(n.omega[s], local_of(p)) -
							  Eigen::Vector3d(0, 0, cluster_hr(n, cl));
				n.have[(size_t)cl.point] = true;
				progress = true;
			}
		}
		// Set-ups from placed points.
		for (size_t s = 0; s < ns && !progress; ++s) {
			if (n.placed[s])
				continue;
			const int st = n.station[s];
			const double hi = n.sv->setups[s].hi_m;
			std::vector<Eigen::Vector3d> q, t;   // local, target centre (datum)
			std::vector<double> hz_only_az;      // for a placed station: ω candidates
			for (int c : by_setup[s]) {
				const Cluster &cl = n.clusters[(size_t)c];
				if (!n.have[(size_t)cl.point] || cl.point == st)
					continue;
				const Polar p = cluster_polar(n, cl);
				if (!p.hz)
					continue;
				const Eigen::Vector3d T = n.xyz[(size_t)cl.point] + Eigen::Vector3d(0, 0, cluster_hr(n, cl));
				if (n.have[(size_t)st]) {
					const Eigen::Vector3d d = T - n.xyz[(size_t)st] - Eigen::Vector3d(0, 0, hi);
					hz_only_az.push_back(wrap_pi(std::atan2(d.y(), d.x()) - p.hz_rad));
				}
				if (p.sd) {
					q.push_back(local_of(p));
					t.push_back(T);
				}
			}
			if (n.have[(size_t)st] && !hz_only_az.empty()) {
				double cs = 0, sn = 0;
				for (double a : hz_only_az) {
					cs += std::cos(a);
					sn += std::sin(a);
				}
				n.omega[s] = n.omega_fixed[s] ? 0.0 : std::atan2(sn, cs);
				n.placed[s] = true;
				progress = true;
				continue;
			}
			if (q.size() < 2)
				continue;
			// 2D rigid fit t = I + Rz(ω)·q (levelled: rotation about the vertical only).
			Eigen::Vector3d qm = Eigen::Vector3d::Zero(), tm = Eigen::Vector3d::Zero();
			for (size_t i = 0; i < q.size(); ++i) {
				qm += q[i] / (double)q.size();
				tm += t[i] / (double)t.size();
			}
			double sxx = 0, sxy = 0, spread = 0;
			for (size_t i = 0; i < q.size(); ++i) {
				const Eigen::Vector3d a = q[i] - qm, b = t[i] - tm;
				sxx += a.x() * b.x() + a.y() * b.y();
				sxy += a.x() * b.y() - a.y() * b.x();
				spread = std::max(spread, std::hypot(a.x(), a.y()));
			}
			if (spread < 1e-3)
				continue;
			const double om = n.omega_fixed[s] ? 0.0 : std::atan2(sxy, sxx);
			const Eigen::Vector3d I = tm - rot_z(om, qm);
			n.omega[s] = om;
			if (!n.fixed[(size_t)st] && !n.have[(size_t)st])
				n.xyz[(size_t)st] = I - Eigen::Vector3d(0, 0, hi);
			n.have[(size_t)st] = true;
			n.placed[s] = true;
			progress = true;
		}
		if (progress)
			continue;
		// Points seen by directions only: two rays from placed set-ups.
		std::map<int, std::vector<std::pair<int, Polar>>> rays;
		for (const Cluster &cl : n.clusters)
			if (!n.have[(size_t)cl.point] && n.placed[(size_t)cl.setup]) {
				const Polar p = cluster_polar(n, cl);
				if (p.hz)
					rays[cl.point].push_back({cl.setup, p});
			}
		for (auto &kv : rays) {
			if (kv.second.size() < 2)
				continue;
			const int s1 = kv.second[0].first, s2 = kv.second[1].first;
			const Eigen::Vector3d I1 = n.instrument(s1), I2 = n.instrument(s2);
			const double a1 = kv.second[0].second.hz_rad + n.omega[(size_t)s1];
			const double a2 = kv.second[1].second.hz_rad + n.omega[(size_t)s2];
			const Eigen::Vector2d u1(std::cos(a1), std::sin(a1)), u2(std::cos(a2), std::sin(a2));
			Eigen::Matrix2d M;
			M << u1, -u2;
			if (std::fabs(M.determinant()) < 1e-3)
				continue;
			const Eigen::Vector2d lam = M.inverse() * (I2 - I1).head<2>();
			const double h = lam(0);
			const Eigen::Vector3d T(I1.x() + h * u1.x(), I1.y() + h * u1.y(),
						I1.z() + h / std::tan(kv.second[0].second.v_rad));
			n.xyz[(size_t)kv.first] = T;
			n.have[(size_t)kv.first] = true;
			progress = true;
		}
	}
	for (size_t s = 0; s < ns; ++s) {
		if (n.placed[s])
			continue;
		int tied = 0;
		for (int c : by_setup[s])
			tied += n.have[(size_t)n.clusters[(size_t)c].point] ? 1 : 0;
		const RawSetup &su = n.sv->setups[s];
		input_fail(su.file, su.line, "set-up", "the network is not determined: " + setup_name(su, (int)s) +
			   " is tied to the rest by " + std::to_string(tied) +
			   " point(s) with a position; a free set-up needs at least two common points "
			   "with distances (or its station and one point)");
	}
	for (const Cluster &cl : n.clusters) {
		if (n.have[(size_t)cl.point])
			continue;
		const RawObs &o = n.sv->obs[(size_t)cl.obs.front()];
		input_fail(o.file, o.line, "point " + o.point,
			   "the network is not determined: point '" + o.point +
			   "' has no distance and is seen by directions from fewer than two set-ups");
	}
}

struct System {
	Eigen::MatrixXd ncc;                        // core × core
	Eigen::VectorXd bc;
	std::vector<Eigen::Matrix3d> nll;           // per leaf
	std::vector<Eigen::MatrixXd> nlc;           // per leaf, 3 × core
	std::vector<Eigen::Vector3d> bl;
	double vtpv = 0;
};

// Per cluster: its readings' residuals, the design rows over the cluster's
// parameters [station point (3), ω (1), target point (3)] and its weight.
struct ClusterEq {
	std::vector<int> rows;                      // reading indices used
	Eigen::VectorXd l;                          // observed − predicted
	Eigen::MatrixXd a;                          // rows × kCols
	Eigen::MatrixXd q;                          // cofactor (rows × rows), m² / rad²
	Eigen::MatrixXd p;                          // its inverse
	std::vector<bool> face2;
};

ClusterEq cluster_eq(const Net &n, const Cluster &c, double centring_m, const std::vector<bool> &face2)
{
	ClusterEq e;
	for (int i : c.obs)
		if (!n.rejected[(size_t)i])
			e.rows.push_back(i);
	const int m = (int)e.rows.size();
	e.l.resize(m);
	e.a = Eigen::MatrixXd::Zero(m, kCols);
	e.q = Eigen::MatrixXd::Zero(m, m);
	Eigen::MatrixXd at(m, 3);
	for (int r = 0; r < m; ++r) {
		const RawObs &o = n.sv->obs[(size_t)e.rows[(size_t)r]];
		Eigen::RowVector3d dT, dinst;
		double dom;
		double pred = predict(o.kind, face2[(size_t)e.rows[(size_t)r]], n.instrument(o.setup), n.target(o),
				      n.omega[(size_t)o.setup], n.inst, &dT, &dom, &dinst);
		if (o.kind == ObsKind::Sd)
			pred -= o.r0_m;
		double l = o.value - pred;
		if (o.kind != ObsKind::Sd)
			l = wrap_pi(l);
		e.l(r) = l;
		e.a.block<1, 3>(r, 0) = -dT;     // the station moves the instrument centre
		e.a(r, 3) = dom;
		e.a.block<1, 3>(r, 4) = dT;
		e.a.block<1, 3>(r, 7) = dinst;
		at.row(r) = dT;
		const double s = n.sigma[(size_t)e.rows[(size_t)r]];
		e.q(r, r) = s * s;
	}
	if (centring_m > 0)
		e.q += centring_m * centring_m * at * at.transpose();
	e.p = e.q.inverse();
	return e;
}

// Which parameters a cluster's columns map to: core offsets (or -1), and
// whether the target is a leaf.
void cluster_params(const Net &n, const Cluster &c, int col[kCols], int *leaf)
{
	const int st = n.station[(size_t)c.setup];
	for (int k = 0; k < 3; ++k)
		col[k] = n.core_at[(size_t)st] >= 0 ? n.core_at[(size_t)st] + k : -1;
	col[3] = n.omega_at[(size_t)c.setup];
	*leaf = n.leaf_at[(size_t)c.point];
	for (int k = 0; k < 3; ++k)
		col[4 + k] = n.core_at[(size_t)c.point] >= 0 ? n.core_at[(size_t)c.point] + k : -1;
	for (int k = 0; k < 3; ++k)
		col[7 + k] = n.inst_at[k];
}

// The columns other than the target's: those a leaf couples to the core by.
constexpr int kCoupling[7] = {0, 1, 2, 3, 7, 8, 9};

System build(const Net &n, const std::vector<ClusterEq> &eqs)
{
	System sy;
	sy.ncc = Eigen::MatrixXd::Zero(n.ncore, n.ncore);
	sy.bc = Eigen::VectorXd::Zero(n.ncore);
	sy.nll.assign((size_t)n.nleaf, Eigen::Matrix3d::Zero());
	sy.nlc.assign((size_t)n.nleaf, Eigen::MatrixXd::Zero(3, n.ncore));
	sy.bl.assign((size_t)n.nleaf, Eigen::Vector3d::Zero());
	for (size_t ci = 0; ci < n.clusters.size(); ++ci) {
		const ClusterEq &e = eqs[ci];
		if (e.rows.empty())
			continue;
		int col[kCols], leaf;
		cluster_params(n, n.clusters[ci], col, &leaf);
		const Eigen::MatrixXd atp = e.a.transpose() * e.p;   // kCols × m
		const Eigen::MatrixXd nn = atp * e.a;                // kCols × kCols
		const Eigen::VectorXd bb = atp * e.l;
		sy.vtpv += e.l.dot(e.p * e.l);
		for (int i = 0; i < kCols; ++i) {
			if (col[i] >= 0) {
				sy.bc(col[i]) += bb(i);
				for (int j = 0; j < kCols; ++j)
					if (col[j] >= 0)
						sy.ncc(col[i], col[j]) += nn(i, j);
			}
		}
		if (leaf >= 0) {
			sy.nll[(size_t)leaf] += nn.block<3, 3>(4, 4);
			sy.bl[(size_t)leaf] += bb.segment<3>(4);
			for (int j : kCoupling)
				if (col[j] >= 0)
					sy.nlc[(size_t)leaf].col(col[j]) += nn.block<3, 1>(4, j);
		}
	}
	return sy;
}

struct Solution {
	Eigen::VectorXd xc;
	std::vector<Eigen::Vector3d> xl;
	Eigen::MatrixXd q_core;
	std::vector<Eigen::Matrix3d> n_inv;
	std::vector<Eigen::MatrixXd> g;
};

Solution solve_system(const Net &n, const System &sy)
{
	Solution so;
	Eigen::MatrixXd red = sy.ncc;
	Eigen::VectorXd rhs = sy.bc;
	so.n_inv.resize((size_t)n.nleaf);
	so.g.resize((size_t)n.nleaf);
	std::vector<int> leaf_point((size_t)n.nleaf, -1);
	for (size_t p = 0; p < n.leaf_at.size(); ++p)
		if (n.leaf_at[p] >= 0)
			leaf_point[(size_t)n.leaf_at[p]] = (int)p;
	for (int l = 0; l < n.nleaf; ++l) {
		const Eigen::Matrix3d &N = sy.nll[(size_t)l];
		Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
		const double ev_max = std::max(es.eigenvalues().maxCoeff(), 1e-300);
		if (es.eigenvalues().minCoeff() <= 1e-12 * ev_max)
			throw InputError("the network is not determined: point '" + n.ids[(size_t)leaf_point[(size_t)l]] +
					 "' is not fixed in all three coordinates by its readings (one direction "
					 "only, or rays that do not intersect)");
		so.n_inv[(size_t)l] = N.inverse();
		so.g[(size_t)l] = so.n_inv[(size_t)l] * sy.nlc[(size_t)l];
		red.noalias() -= sy.nlc[(size_t)l].transpose() * so.g[(size_t)l];
		rhs.noalias() -= so.g[(size_t)l].transpose() * sy.bl[(size_t)l];
	}
	so.xc = Eigen::VectorXd::Zero(n.ncore);
	so.q_core = Eigen::MatrixXd::Zero(n.ncore, n.ncore);
	if (n.ncore) {
		Eigen::LDLT<Eigen::MatrixXd> ldlt(red);
		const Eigen::VectorXd d = ldlt.vectorD();
		const double dmax = std::max(d.cwiseAbs().maxCoeff(), 1e-300);
		if (ldlt.info() != Eigen::Success || d.minCoeff() <= 1e-12 * dmax)
			throw InputError("the network is not determined: the stations and orientations are not fixed by "
					 "the readings (a set-up tied by fewer than two common points, or all of them in "
					 "one line)");
		so.xc = ldlt.solve(rhs);
		so.q_core = ldlt.solve(Eigen::MatrixXd::Identity(n.ncore, n.ncore));
	}
	so.xl.resize((size_t)n.nleaf);
	for (int l = 0; l < n.nleaf; ++l)
		so.xl[(size_t)l] = so.n_inv[(size_t)l] * sy.bl[(size_t)l] - so.g[(size_t)l] * so.xc;
	return so;
}

// The covariance of a cluster's parameters.
Eigen::Matrix<double, kCols, kCols> cluster_qxx(const Net &n, const Cluster &c, const Solution &so)
{
	int col[kCols], leaf;
	cluster_params(n, c, col, &leaf);
	Eigen::Matrix<double, kCols, kCols> q = Eigen::Matrix<double, kCols, kCols>::Zero();
	for (int i = 0; i < kCols; ++i)
		for (int j = 0; j < kCols; ++j)
			if (col[i] >= 0 && col[j] >= 0)
				q(i, j) = so.q_core(col[i], col[j]);
	if (leaf >= 0) {
		const Eigen::MatrixXd &g = so.g[(size_t)leaf];
		const Eigen::MatrixXd gq = g * so.q_core;   // 3 × core
		q.block<3, 3>(4, 4) = so.n_inv[(size_t)leaf] + gq * g.transpose();
		for (int j : kCoupling)
			if (col[j] >= 0) {
				const Eigen::Vector3d x = -gq.col(col[j]);
				q.block<3, 1>(4, j) = x;
				q.block<1, 3>(j, 4) = x.transpose();
			}
	}
	return q;
}

// Which of the instrument's errors the readings determine (docs/method.md
// §5.1): the vertical index where a target's zenith angle is read in both
// faces, the collimation where its direction is, the tilting axis besides
// only where the sights' steepness varies enough to tell it from the
// collimation (c/sin z and i·cot z are alike for level sights).  Marks them
// -2 (to estimate); returns what was left out, in words.
std::string choose_instrument_errors(Net &n, bool wanted)
{
	for (int &a : n.inst_at)
		a = -1;
	if (!wanted)
		return "";
	bool v_both = false;
	double s11 = 0, s12 = 0, s22 = 0;
	int hz_both = 0;
	for (const Cluster &c : n.clusters) {
		bool hz[2] = {false, false}, v[2] = {false, false};
		for (int i : c.obs) {
			const RawObs &o = n.sv->obs[(size_t)i];
			const int f = n.face2[(size_t)i] ? 1 : 0;
			if (o.kind == ObsKind::Hz)
				hz[f] = true;
			else if (o.kind == ObsKind::V)
				v[f] = true;
		}
		v_both = v_both || (v[0] && v[1]);
		if (hz[0] && hz[1]) {
			const Eigen::Vector3d d = n.xyz[(size_t)c.point] - n.instrument(c.setup);
			const double sz = d.head<2>().norm() / d.norm(), cz = d.z() / d.norm();
			const double x1 = 1 / std::max(sz, 1e-3), x2 = cz / std::max(sz, 1e-3);
			s11 += x1 * x1;
			s12 += x1 * x2;
			s22 += x2 * x2;
			++hz_both;
		}
	}
	std::string note;
	if (v_both)
		n.inst_at[2] = -2;
	if (hz_both) {
		n.inst_at[0] = -2;
		// Correlation of the two patterns over the targets read in both faces.
		const double r2 = s22 > 0 ? s12 * s12 / (s11 * s22) : 1.0;
		if (r2 < 0.98)
			n.inst_at[1] = -2;
		else
			note = "the tilting-axis error is not estimated: the sights read in both faces are too alike "
			       "in steepness to tell it from the collimation";
	}
	return note;
}

void assign_parameters(Net &n)
{
	const size_t np = n.ids.size();
	std::vector<bool> is_station(np, false);
	for (int st : n.station)
		is_station[(size_t)st] = true;
	n.core_at.assign(np, -1);
	n.leaf_at.assign(np, -1);
	n.omega_at.assign(n.sv->setups.size(), -1);
	n.ncore = 0;
	n.nleaf = 0;
	for (size_t p = 0; p < np; ++p) {
		if (n.fixed[p])
			continue;
		if (is_station[p]) {
			n.core_at[p] = n.ncore;
			n.ncore += 3;
		} else {
			n.leaf_at[p] = n.nleaf++;
		}
	}
	for (size_t s = 0; s < n.sv->setups.size(); ++s)
		if (!n.omega_fixed[s])
			n.omega_at[s] = n.ncore++;
	for (int k = 0; k < 3; ++k)
		n.inst_at[k] = n.inst_at[k] == -2 ? n.ncore++ : -1;
}

void apply(Net &n, const Solution &so, double *max_step)
{
	double m = 0;
	for (size_t p = 0; p < n.ids.size(); ++p) {
		Eigen::Vector3d dx = Eigen::Vector3d::Zero();
		if (n.core_at[p] >= 0)
			dx = so.xc.segment<3>(n.core_at[p]);
		else if (n.leaf_at[p] >= 0)
			dx = so.xl[(size_t)n.leaf_at[p]];
		n.xyz[p] += dx;
		m = std::max(m, dx.cwiseAbs().maxCoeff());
	}
	double *inst[3] = {&n.inst.c, &n.inst.i, &n.inst.k};
	for (int k = 0; k < 3; ++k)
		if (n.inst_at[k] >= 0) {
			const double d = so.xc(n.inst_at[k]);
			*inst[k] += d;
			m = std::max(m, std::fabs(d) * 10.0);
		}
	for (size_t s = 0; s < n.omega.size(); ++s)
		if (n.omega_at[s] >= 0) {
			const double d = so.xc(n.omega_at[s]);
			n.omega[s] += d;
			m = std::max(m, std::fabs(d) * 10.0);
		}
	*max_step = m;
}

}  // namespace

double network_predict(ObsKind k, bool face2, const Eigen::Vector3d &instrument_m,
		       const Eigen::Vector3d &target_m, double orientation_rad,
		       Eigen::RowVector3d *d_target, double *d_orientation, const double *instrument_rad,
		       Eigen::RowVector3d *d_instrument)
{
	InstErrors ie;
	if (instrument_rad) {
		ie.c = instrument_rad[0];
		ie.i = instrument_rad[1];
		ie.k = instrument_rad[2];
	}
	return predict(k, face2, instrument_m, target_m, orientation_rad, ie, d_target, d_orientation, d_instrument);
}

int NetworkResult::point_index(const std::string &id) const
{
	for (size_t i = 0; i < points.size(); ++i)
		if (points[i].id == id)
			return (int)i;
	return -1;
}

Eigen::MatrixXd NetworkResult::covariance(const std::vector<std::string> &ids) const
{
	const size_t n = ids.size();
	std::vector<int> at(n);
	for (size_t i = 0; i < n; ++i) {
		at[i] = point_index(ids[i]);
		if (at[i] < 0)
			throw InputError("network: point '" + ids[i] + "' is not in the network");
	}
	const Eigen::Index nc = q_core.rows();
	// Each point's rows of the parameter covariance against the core:
	// core points pick their rows, leaves −g·Q_cc.
	std::vector<Eigen::MatrixXd> vs(n);
	for (size_t i = 0; i < n; ++i) {
		const size_t p = (size_t)at[i];
		if (core_at[p] >= 0)
			vs[i] = q_core.middleRows(core_at[p], 3);
		else if (leaf_at[p] >= 0)
			vs[i] = -leaves[(size_t)leaf_at[p]].g * q_core;
		else
			vs[i] = Eigen::MatrixXd::Zero(3, nc);
	}
	Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * (Eigen::Index)n, 3 * (Eigen::Index)n);
	for (size_t i = 0; i < n; ++i) {
		const size_t p = (size_t)at[i];
		for (size_t j = 0; j < n; ++j) {
			const size_t q = (size_t)at[j];
			Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
			if (core_at[q] >= 0)
				b = vs[i].middleCols(core_at[q], 3);
			else if (leaf_at[q] >= 0) {
				const Leaf &lf = leaves[(size_t)leaf_at[q]];
				// Cov(p, leaf q) = −V_p·g_qᵀ, plus N⁻¹ on the diagonal of a leaf.
				b = -vs[i] * lf.g.transpose();
				if (leaf_at[p] >= 0 && p == q)
					b += lf.n_inv;
			}
			if (core_at[p] < 0 && leaf_at[p] < 0)
				b.setZero();
			c.block<3, 3>(3 * (Eigen::Index)i, 3 * (Eigen::Index)j) = b;
		}
	}
	return cov_scale * c;
}

namespace {

// The network before its first iteration: points, the datum, clusters,
// faces, approximate values, parameters and the readings' a priori sigmas.
struct PreparedNet {
	Net n;
	Eigen::Vector3d origin = Eigen::Vector3d::Zero();
	std::string datum, inst_note;
	std::vector<int> obs_point;
	double centring = 0;
};

void prepare_net(const RawSurvey &sv, const InstrumentModel &inst, const std::vector<KnownPoint> &known,
		 const NetworkOptions &opt, PreparedNet *pn)
{
	Net &n = pn->n;
	Eigen::Vector3d &origin = pn->origin;
	std::string &datum = pn->datum;
	std::vector<int> &obs_point = pn->obs_point;

	if (sv.obs.empty())
		throw InputError("network: no readings");
	n.sv = &sv;
	const size_t ns = sv.setups.size();
	// Points in first-seen order, a set-up's station before its readings.
	n.station.assign(ns, -1);
	obs_point.assign(sv.obs.size(), 0);
	auto station_point = [&](size_t s) {
		if (n.station[s] < 0)
			n.station[s] = n.point(sv.setups[s].station_id.empty()
					       ? "(set-up " + std::to_string(s + 1) + ")" : sv.setups[s].station_id);
	};
	for (size_t i = 0; i < sv.obs.size(); ++i) {
		const RawObs &o = sv.obs[i];
		if (o.setup < 0 || (size_t)o.setup >= ns)
			input_fail(o.file, o.line, "set-up", "reading outside any set-up");
		station_point((size_t)o.setup);
		obs_point[i] = n.point(o.point);
	}
	for (size_t s = 0; s < ns; ++s)
		station_point(s);
	const size_t np = n.ids.size();
	n.fixed.assign(np, false);
	n.have.assign(np, false);
	n.xyz.assign(np, Eigen::Vector3d::Zero());
	n.omega.assign(ns, 0.0);
	n.omega_fixed.assign(ns, false);
	n.placed.assign(ns, false);
	n.rejected.assign(sv.obs.size(), false);

	// Computed relative to a known point or station: on a national grid
	// (N 5 400 000 m) a step of 1e-10 m is below the spacing of doubles.
	{
		bool set = false;
		for (const KnownPoint &k : known)
			if (!set && n.index.count(k.id)) {
				origin = k.xyz_m;
				set = true;
			}
		for (size_t s = 0; s < ns && !set; ++s)
			if (sv.setups[s].station_known) {
				origin = sv.setups[s].station_m;
				set = true;
			}
	}
	// The datum.
	int nfixed = 0;
	for (const KnownPoint &k : known) {
		auto it = n.index.find(k.id);
		if (it == n.index.end())
			continue;
		n.fixed[(size_t)it->second] = true;
		n.have[(size_t)it->second] = true;
		n.xyz[(size_t)it->second] = k.xyz_m - origin;
		++nfixed;
	}
	for (size_t s = 0; s < ns; ++s) {
		const RawSetup &su = sv.setups[s];
		if (!su.station_known)
			continue;
		const size_t st = (size_t)n.station[s];
		if (n.fixed[st] && (n.xyz[st] - (su.station_m - origin)).norm() > 1e-6)
			input_fail(su.file, su.line, "station", "station '" + n.ids[st] +
				   "' given with coordinates that differ from another place in the survey");
		if (!n.fixed[st])
			++nfixed;
		n.fixed[st] = true;
		n.have[st] = true;
		n.xyz[st] = su.station_m - origin;
		// The instrument was oriented on its known station: Hz are azimuths.
		n.omega_fixed[s] = true;
		n.placed[s] = true;
	}
	int oriented = 0;
	for (size_t s = 0; s < ns; ++s)
		oriented += n.omega_fixed[s] ? 1 : 0;
	if (nfixed == 0) {
		const size_t st = (size_t)n.station[0];
		n.fixed[st] = true;
		n.have[st] = true;
		n.xyz[st] = Eigen::Vector3d::Zero();
		n.omega_fixed[0] = true;
		n.placed[0] = true;
		datum = "the first set-up: its station at (0, 0, 0) and its orientation 0 (" +
			setup_name(sv.setups[0], 0) + ")";
	} else {
		if (oriented == 0 && nfixed < 2) {
			n.omega_fixed[0] = true;
			datum = "the known point and the orientation of the first set-up";
		} else if (oriented) {
			datum = "the known stations (set-ups on them oriented: Hz readings are azimuths)";
			if (nfixed > oriented)
				datum += " and the known points";
		} else {
			datum = "the known points";
		}
		// A set-up whose station is fixed and that has a fixed ω is placed.
		for (size_t s = 0; s < ns; ++s)
			if (n.fixed[(size_t)n.station[s]] && n.omega_fixed[s])
				n.placed[s] = true;
	}

	// Clusters: the readings of one set-up to one point.
	{
		std::map<std::pair<int, int>, int> at;
		for (size_t i = 0; i < sv.obs.size(); ++i) {
			const RawObs &o = sv.obs[i];
			if (obs_point[i] == n.station[(size_t)o.setup])
				input_fail(o.file, o.line, "point " + o.point,
					   "a set-up observes its own station");
			const auto key = std::make_pair(o.setup, obs_point[i]);
			auto it = at.find(key);
			if (it == at.end()) {
				at[key] = (int)n.clusters.size();
				Cluster c;
				c.setup = o.setup;
				c.point = obs_point[i];
				n.clusters.push_back(c);
				it = at.find(key);
			}
			n.clusters[(size_t)it->second].obs.push_back((int)i);
		}
	}
	// Face of each reading: a zenith reading by its value; a direction by
	// the zenith reading of its block (same line), else face I.
	std::vector<bool> &face2 = n.face2;
	face2.assign(sv.obs.size(), false);
	{
		std::map<std::pair<std::string, long>, bool> block_face;
		for (const RawObs &o : sv.obs)
			if (o.kind == ObsKind::V)
				block_face[{o.file, o.line}] = network_face2(o.value);
		for (size_t i = 0; i < sv.obs.size(); ++i) {
			const RawObs &o = sv.obs[i];
			if (o.kind == ObsKind::V)
				face2[i] = network_face2(o.value);
			else if (o.kind == ObsKind::Hz) {
				auto it = block_face.find({o.file, o.line});
				face2[i] = it != block_face.end() && it->second;
			}
		}
	}
	approximate(n);
	pn->inst_note = choose_instrument_errors(n, opt.instrument_errors);
	assign_parameters(n);

	// A priori sigmas from the rough geometry.
	n.sigma.assign(sv.obs.size(), 0.0);
	for (size_t i = 0; i < sv.obs.size(); ++i) {
		const RawObs &o = sv.obs[i];
		const Eigen::Vector3d d = n.target(o) - n.instrument(o.setup);
		n.sigma[i] = inst.sigma(o.kind, d.norm(), std::atan2(d.head<2>().norm(), d.z()));
		if (!(n.sigma[i] > 0))
			input_fail(o.file, o.line, obs_kind_name(o.kind), "reading with no positive sigma");
	}
	pn->centring = inst.from_instrument ? inst.centring_m : 0.0;
}

}  // namespace

NetworkResult network_adjust(const RawSurvey &sv, const InstrumentModel &inst,
			     const std::vector<KnownPoint> &known, const NetworkOptions &opt)
{
	PreparedNet pn;
	prepare_net(sv, inst, known, opt, &pn);
	Net &n = pn.n;
	const Eigen::Vector3d &origin = pn.origin;
	const std::string &datum = pn.datum, &inst_note = pn.inst_note;
	const std::vector<int> &obs_point = pn.obs_point;
	const double centring = pn.centring;
	const size_t ns = sv.setups.size(), np = n.ids.size();
	std::vector<bool> &face2 = n.face2;

	NetworkResult res;
	res.obs.resize(sv.obs.size());
	const int max_rej = opt.max_rejections >= 0 ? opt.max_rejections : (int)sv.obs.size() / 10;
	int rejections = 0;
	Solution so;
	std::vector<ClusterEq> eqs(n.clusters.size());
	for (;;) {
		// Gauss–Newton to convergence.
		int it = 0;
		for (;; ++it) {
			if (it >= kMaxIterations)
				throw InputError("network: the adjustment did not converge in " +
						 std::to_string(kMaxIterations) + " iterations");
			for (size_t c = 0; c < n.clusters.size(); ++c)
				eqs[c] = cluster_eq(n, n.clusters[c], centring, face2);
			const System sy = build(n, eqs);
			so = solve_system(n, sy);
			double step;
			apply(n, so, &step);
			if (step < kConverged)
				break;
		}
		res.iterations += it + 1;
		// Residuals and reliability at the solution.
		for (size_t c = 0; c < n.clusters.size(); ++c)
			eqs[c] = cluster_eq(n, n.clusters[c], centring, face2);
		int nused = 0;
		double vtpv = 0;
		double kind_vpv[3] = {0, 0, 0}, kind_r[3] = {0, 0, 0};
		int worst = -1;
		double worst_w = 0;
		for (size_t c = 0; c < n.clusters.size(); ++c) {
			const ClusterEq &e = eqs[c];
			if (e.rows.empty())
				continue;
			const Eigen::Matrix<double, kCols, kCols> qx = cluster_qxx(n, n.clusters[c], so);
			const Eigen::MatrixXd qvv = e.q - e.a * qx * e.a.transpose();
			const Eigen::MatrixXd pqvvp = e.p * qvv * e.p;
			const Eigen::MatrixXd r = qvv * e.p;
			const Eigen::VectorXd pv = e.p * e.l;
			vtpv += e.l.dot(pv);
			for (size_t k = 0; k < e.rows.size(); ++k) {
				const int i = e.rows[k];
				const RawObs &o = sv.obs[(size_t)i];
				NetObsResult &or_ = res.obs[(size_t)i];
				or_.residual = e.l((Eigen::Index)k);
				or_.redundancy = r((Eigen::Index)k, (Eigen::Index)k);
				const double d = pqvvp((Eigen::Index)k, (Eigen::Index)k);
				or_.w = d > 1e-18 && or_.redundancy > 1e-6 ? pv((Eigen::Index)k) / std::sqrt(d) : 0.0;
				or_.mdb = d > 1e-18 && or_.redundancy > 1e-6 ? kMdbDelta0 / std::sqrt(d)
									   : std::numeric_limits<double>::infinity();
				or_.sigma = n.sigma[(size_t)i];
				or_.face2 = face2[(size_t)i];
				const int kk = (int)o.kind;
				kind_vpv[kk] += e.l((Eigen::Index)k) * pv((Eigen::Index)k);
				kind_r[kk] += or_.redundancy;
				++nused;
				if (std::fabs(or_.w) > worst_w) {
					worst_w = std::fabs(or_.w);
					worst = i;
				}
			}
		}
		const int nparams = n.ncore + 3 * n.nleaf;
		res.redundancy = nused - nparams;
		res.sigma0 = res.redundancy > 0 ? std::sqrt(vtpv / res.redundancy) : 0.0;
		for (int k = 0; k < 3; ++k)
			res.variance_component[k] = kind_r[k] > 1e-9 ? kind_vpv[k] / kind_r[k]
								     : std::numeric_limits<double>::quiet_NaN();
		if (opt.snooping && worst >= 0 && worst_w > opt.w_critical && rejections < max_rej) {
			n.rejected[(size_t)worst] = true;
			res.obs[(size_t)worst].rejected = true;
			++rejections;
			const RawObs &o = sv.obs[(size_t)worst];
			char buf[200];
			const double shown = o.kind == ObsKind::Sd ? res.obs[(size_t)worst].residual * 1e3
								   : rad2deg(res.obs[(size_t)worst].residual) * 3600;
			std::snprintf(buf, sizeof buf, ": %s of point %s from %s rejected: w = %.2f > %.2f, residual %.2f %s",
				      obs_kind_name(o.kind), o.point.c_str(),
				      setup_name(sv.setups[(size_t)o.setup], o.setup).c_str(), res.obs[(size_t)worst].w,
				      opt.w_critical, shown, o.kind == ObsKind::Sd ? "mm" : "arcsec");
			res.notes.push_back(where(o) + buf);
			continue;
		}
		break;
	}
	for (size_t i = 0; i < sv.obs.size(); ++i)
		if (n.rejected[i]) {
			// The residual against the final network, for the report.
			const RawObs &o = sv.obs[i];
			double pred = predict(o.kind, face2[i], n.instrument(o.setup), n.target(o),
					      n.omega[(size_t)o.setup], n.inst, nullptr, nullptr, nullptr);
			if (o.kind == ObsKind::Sd)
				pred -= o.r0_m;
			res.obs[i].residual = o.kind == ObsKind::Sd ? o.value - pred : wrap_pi(o.value - pred);
			res.obs[i].rejected = true;
			res.obs[i].sigma = n.sigma[i];
			res.obs[i].face2 = face2[i];
		}

	res.cov_scale = opt.a_posteriori && res.redundancy > 0 ? res.sigma0 * res.sigma0 : 1.0;
	res.q_core = so.q_core;
	res.core_at = n.core_at;
	res.leaf_at = n.leaf_at;
	res.leaves.resize((size_t)n.nleaf);
	for (int l = 0; l < n.nleaf; ++l) {
		res.leaves[(size_t)l].n_inv = so.n_inv[(size_t)l];
		res.leaves[(size_t)l].g = so.g[(size_t)l];
	}
	res.datum = datum;
	if (!inst_note.empty())
		res.notes.push_back(inst_note);
	{
		const double v[3] = {n.inst.c, n.inst.i, n.inst.k};
		for (int k = 0; k < 3; ++k) {
			res.instrument_estimated[k] = n.inst_at[k] >= 0;
			res.instrument_rad[k] = v[k];
			res.instrument_sigma_rad[k] =
				n.inst_at[k] >= 0 ? std::sqrt(std::max(0.0, res.cov_scale * so.q_core(n.inst_at[k], n.inst_at[k])))
						  : 0.0;
		}
	}
	for (size_t p = 0; p < np; ++p) {
		NetPoint pt;
		pt.id = n.ids[p];
		pt.xyz_m = n.xyz[p] + origin;
		pt.fixed = n.fixed[p];
		res.points.push_back(pt);
	}
	for (size_t i = 0; i < sv.obs.size(); ++i)
		if (!n.rejected[i])
			res.points[(size_t)obs_point[i]].observations++;
	for (size_t p = 0; p < np; ++p)
		res.points[p].cov = res.covariance({n.ids[p]});
	res.setups.resize(ns);
	for (size_t s = 0; s < ns; ++s) {
		NetSetupResult &r = res.setups[s];
		const size_t st = (size_t)n.station[s];
		r.station_m = n.xyz[st] + origin;
		r.sigma_station_m = res.points[st].cov.diagonal().cwiseMax(0).cwiseSqrt();
		r.orientation_rad = n.omega[s];
		r.station_fixed = n.fixed[st];
		r.orientation_fixed = n.omega_fixed[s];
		if (n.omega_at[s] >= 0)
			r.sigma_orientation_rad = std::sqrt(std::max(0.0, res.cov_scale * so.q_core(n.omega_at[s], n.omega_at[s])));
	}
	return res;
}

double network_weighted_sum(const RawSurvey &sv, const InstrumentModel &inst, const std::vector<KnownPoint> &known,
			    const NetworkOptions &opt, const std::map<std::string, Eigen::Vector3d> &points,
			    const std::vector<double> &orientation_rad)
{
	NetworkOptions perfect = opt;
	perfect.instrument_errors = false;
	PreparedNet pn;
	prepare_net(sv, inst, known, perfect, &pn);
	Net &n = pn.n;
	for (const auto &kv : points) {
		auto it = n.index.find(kv.first);
		if (it != n.index.end() && !n.fixed[(size_t)it->second])
			n.xyz[(size_t)it->second] = kv.second - pn.origin;
	}
	for (size_t s = 0; s < orientation_rad.size() && s < n.omega.size(); ++s)
		if (!n.omega_fixed[s])
			n.omega[s] = orientation_rad[s];
	double vtpv = 0;
	for (const Cluster &c : n.clusters) {
		const ClusterEq e = cluster_eq(n, c, pn.centring, n.face2);
		if (!e.rows.empty())
			vtpv += e.l.dot(e.p * e.l);
	}
	return vtpv;
}

NetworkSummary network_summary(const RawSurvey &sv, const NetworkResult &net)
{
	NetworkSummary n;
	n.present = true;
	n.sigma0 = net.redundancy > 0 ? net.sigma0 : std::numeric_limits<double>::quiet_NaN();
	n.redundancy = net.redundancy;
	n.iterations = net.iterations;
	for (int k = 0; k < 3; ++k)
		n.variance_component[k] = net.variance_component[k];
	n.datum = net.datum;
	n.notes = net.notes;
	for (int k = 0; k < 3; ++k) {
		n.instrument_estimated[k] = net.instrument_estimated[k];
		n.instrument_deg[k] = rad2deg(net.instrument_rad[k]);
		n.instrument_sigma_deg[k] = rad2deg(net.instrument_sigma_rad[k]);
	}
	for (size_t s = 0; s < sv.setups.size(); ++s) {
		const RawSetup &su = sv.setups[s];
		const NetSetupResult &r = net.setups[s];
		NetSetupSummary o;
		o.id = su.station_id.empty() ? "(set-up " + std::to_string(s + 1) + ")" : su.station_id;
		o.file = su.file;
		o.line = su.line;
		for (int a = 0; a < 3; ++a) {
			o.xyz[a] = r.station_m(a);
			o.sigma_xyz[a] = r.sigma_station_m(a);
		}
		o.orientation_deg = rad2deg(wrap_pi(r.orientation_rad));
		if (o.orientation_deg < 0)
			o.orientation_deg += 360;
		o.sigma_orientation_deg = rad2deg(r.sigma_orientation_rad);
		o.station_fixed = r.station_fixed;
		o.orientation_fixed = r.orientation_fixed;
		n.setups.push_back(o);
	}
	for (const NetPoint &p : net.points) {
		NetPointSummary o;
		o.id = p.id;
		for (int a = 0; a < 3; ++a) {
			o.xyz[a] = p.xyz_m(a);
			for (int b = 0; b < 3; ++b)
				o.cov[a][b] = p.cov(a, b);
		}
		o.fixed = p.fixed;
		o.observations = p.observations;
		n.points.push_back(o);
	}
	for (size_t i = 0; i < sv.obs.size(); ++i) {
		const RawObs &ro = sv.obs[i];
		const NetObsResult &r = net.obs[i];
		const bool angle = ro.kind != ObsKind::Sd;
		auto unit = [&](double v) { return angle ? rad2deg(v) : v; };
		NetObsSummary o;
		o.file = ro.file;
		o.line = ro.line;
		o.setup = ro.setup + 1;
		o.point = ro.point;
		o.kind = obs_kind_name(ro.kind);
		o.residual = unit(r.residual);
		o.redundancy = r.redundancy;
		o.w = r.w;
		o.mdb = std::isfinite(r.mdb) ? unit(r.mdb) : std::numeric_limits<double>::quiet_NaN();
		o.sigma = unit(r.sigma);
		o.rejected = r.rejected;
		o.face2 = r.face2;
		n.observations.push_back(o);
	}
	return n;
}

}  // namespace lmscal
