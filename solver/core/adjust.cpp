// SPDX-License-Identifier: BSD-2-Clause
// adjust.cpp — weighted Gauss-Newton for the scanner -> TS transform,
// started from Umeyama's closed form; residual statistics and data
// snooping.  The weights are block diagonal, so the normal equations are
// sums of small fixed-size terms over the points.
#include "adjust.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "frames.hpp"

namespace lmscal {

namespace {

Eigen::Matrix3d dR1(double a)
{
	const double c = std::cos(a), s = std::sin(a);
	Eigen::Matrix3d D;
	D << 0, 0, 0,
	     0, -s, c,
	     0, -c, -s;
	return D;
}

Eigen::Matrix3d dR2(double b)
{
	const double c = std::cos(b), s = std::sin(b);
	Eigen::Matrix3d D;
	D << -s, 0, -c,
	     0, 0, 0,
	     c, 0, -s;
	return D;
}

Eigen::Matrix3d dR3(double g)
{
	const double c = std::cos(g), s = std::sin(g);
	Eigen::Matrix3d D;
	D << -s, c, 0,
	     -c, -s, 0,
	     0, 0, 0;
	return D;
}

// Second singular value of the centred n x 3 coordinate matrix, from the
// eigenvalues of its 3x3 scatter (zero for collinear points).
double second_singular(const std::vector<Eigen::Vector3d> &p)
{
	Eigen::Vector3d mean = Eigen::Vector3d::Zero();
	for (const auto &q : p)
		mean += q;
	mean /= (double)p.size();
	Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
	for (const auto &q : p)
		S += (q - mean) * (q - mean).transpose();
	Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
	return std::sqrt(std::max(0.0, es.eigenvalues()(1)));   // ascending order
}

}  // namespace

Eigen::Vector3d adjust_model(const Eigen::Matrix<double, 7, 1> &th, const Eigen::Vector3d &p_S)
{
	return th.head<3>() + th(6) * rotation_from_angles(th(3), th(4), th(5)) * p_S;
}

AdjustJacobian adjust_jacobian(const Eigen::Matrix<double, 7, 1> &th, const Eigen::Vector3d &p_S,
			       int nparams)
{
	const double a = th(3), b = th(4), g = th(5), m = th(6);
	const Eigen::Matrix3d r1 = R1(a), r2 = R2(b), r3 = R3(g);
	AdjustJacobian J(3, nparams);
	J.block<3, 3>(0, 0).setIdentity();
	J.col(3) = m * (r3 * r2 * dR1(a)) * p_S;
	J.col(4) = m * (r3 * dR2(b) * r1) * p_S;
	J.col(5) = m * (dR3(g) * r2 * r1) * p_S;
	if (nparams == 7)
		J.col(6) = r3 * r2 * r1 * p_S;
	return J;
}

AdjustResult adjust_scanner_to_ts(const AdjustInput &in)
{
	const size_t n = in.p_S.size();
	if (n != in.p_T.size() || n != in.cov_S.size() || n != in.cov_T.size())
		throw std::logic_error("adjust: inconsistent input sizes");
	if (n < 3)
		throw InputError("common points: " + std::to_string(n) +
				 " given, at least 3 needed (the feature point and 2 spheres)");
	const double sv_S = second_singular(in.p_S), sv_T = second_singular(in.p_T);
	if (sv_S < in.min_spread_m || sv_T < in.min_spread_m)
		throw InputError("common points: degenerate geometry, the points are nearly collinear "
				 "(second singular value " + std::to_string(std::min(sv_S, sv_T)) +
				 " m < min_spread_m " + std::to_string(in.min_spread_m) +
				 " m); place the spheres apart, off the line through the others");
	const int u = in.estimate_scale ? 7 : 6;

	// Conditioning: a TS frame may sit on a national grid (E 500 000 m,
	// N 5 400 000 m), where a step of 1e-12 m is below the spacing of doubles
	// and absolute tolerances never trigger.  The fit is therefore iterated on
	// both point sets centred on their centroids and divided by one common
	// length L (the RMS radius of the centred sets), which leaves the
	// rotation and the scale unchanged and every coordinate of order one.
	Eigen::Vector3d c_S = Eigen::Vector3d::Zero(), c_T = Eigen::Vector3d::Zero();
	for (size_t i = 0; i < n; ++i) {
		c_S += in.p_S[i];
		c_T += in.p_T[i];
	}
	c_S /= (double)n;
	c_T /= (double)n;
	double ss = 0;
	for (size_t i = 0; i < n; ++i)
		ss += (in.p_S[i] - c_S).squaredNorm() + (in.p_T[i] - c_T).squaredNorm();
	const double L = std::sqrt(ss / (2.0 * (double)n));   // > 0: the spread check passed
	std::vector<Eigen::Vector3d> q_S(n), q_T(n);
	std::vector<Eigen::Matrix3d> qcov_S(n), qcov_T(n);
	for (size_t i = 0; i < n; ++i) {
		q_S[i] = (in.p_S[i] - c_S) / L;
		q_T[i] = (in.p_T[i] - c_T) / L;
		qcov_S[i] = in.cov_S[i] / (L * L);
		qcov_T[i] = in.cov_T[i] / (L * L);
	}

	// Closed form start (Umeyama 1991) on the centred sets: the rotation
	// from the SVD of their cross-covariance, with the sign that keeps it a
	// rotation, the scale from its singular values; the translation between
	// two centred sets is zero.
	Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
	double var_S = 0;
	for (size_t i = 0; i < n; ++i) {
		cross += q_T[i] * q_S[i].transpose();
		var_S += q_S[i].squaredNorm();
	}
	Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
	Eigen::Vector3d sign(1, 1, 1);
	if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0)
		sign(2) = -1;
	const Eigen::Matrix3d R0 = svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
	const double m0 = in.estimate_scale ? svd.singularValues().dot(sign) / var_S : 1.0;
	if (!(m0 > 0) || !std::isfinite(m0))
		throw InputError("common points: closed-form fit failed (scale " + std::to_string(m0) + ")");
	Eigen::Vector3d ang = angles_from_rotation(R0);
	if (std::fabs(std::cos(ang(1))) < 1e-6)
		throw InputError("scanner -> TS: beta is at ±90°, where the angle parameterisation "
				 "of docs/method.md §3 is singular");
	Eigen::Matrix<double, 7, 1> th;
	th << 0, 0, 0, ang(0), ang(1), ang(2), m0;

	// The weight matrix is block diagonal (one 3x3 block per point), so the
	// normal equations are sums over points of UxU terms, and every matrix
	// here has a fixed upper size: no dense 3n x 3n products.
	AdjustResult out;
	std::vector<AdjustJacobian> A(n);
	std::vector<Eigen::Vector3d> v(n);
	std::vector<Eigen::Matrix3d> Qll(n), P(n);
	AdjustNormal N;
	AdjustVector b;
	const std::vector<Eigen::Vector3d> *lS = &q_S, *lT = &q_T;
	const std::vector<Eigen::Matrix3d> *lcS = &qcov_S, *lcT = &qcov_T;
	auto linearise = [&]() {
		const Eigen::Matrix3d R = rotation_from_angles(th(3), th(4), th(5));
		N = AdjustNormal::Zero(u, u);
		b = AdjustVector::Zero(u);
		for (size_t i = 0; i < n; ++i) {
			A[i] = adjust_jacobian(th, (*lS)[i], u);
			v[i] = (*lT)[i] - adjust_model(th, (*lS)[i]);
			Qll[i] = (*lcT)[i] + th(6) * th(6) * R * (*lcS)[i] * R.transpose();
			P[i] = Qll[i].inverse();
			const AdjustJacobian PA = P[i] * A[i];
			N.noalias() += A[i].transpose() * PA;
			b.noalias() += PA.transpose() * v[i];
		}
	};
	// Relative criterion: every coordinate is of order one here, so a step
	// below kStepRel (in units of L for the translation, radians for the
	// angles, parts for the scale) is at the rounding level of the data.
	constexpr double kStepRel = 1e-12;
	bool converged = false;
	for (int it = 0; it < 50; ++it) {
		linearise();
		Eigen::LDLT<AdjustNormal> ldlt(N);
		if (ldlt.info() != Eigen::Success)
			throw InputError("scanner -> TS: normal equations singular (degenerate geometry)");
		const AdjustVector dx = ldlt.solve(b);
		if (!dx.allFinite())
			throw InputError("scanner -> TS: normal equations singular (degenerate geometry)");
		th.head(u) += dx;
		out.iterations = it + 1;
		if (dx.cwiseAbs().maxCoeff() < kStepRel) {
			converged = true;
			break;
		}
	}
	if (!converged)
		throw InputError("scanner -> TS: Gauss-Newton did not converge in 50 iterations");
	// Back to metres with the TS side centred only: p_T − c_T = t' + m·R·p_S
	// with t' = c_T-relative translation; the statistics are computed there
	// (the same minimum, reparameterised), and c_T is added back at the end.
	{
		const Eigen::Matrix3d R = rotation_from_angles(th(3), th(4), th(5));
		th.head<3>() = L * th.head<3>() - th(6) * R * c_S;
	}
	std::vector<Eigen::Vector3d> r_T(n);
	for (size_t i = 0; i < n; ++i)
		r_T[i] = in.p_T[i] - c_T;
	lS = &in.p_S;
	lT = &r_T;
	lcS = &in.cov_S;
	lcT = &in.cov_T;
	linearise();
	th.head<3>() += c_T;
	if (std::fabs(std::cos(th(4))) < 1e-6)
		throw InputError("scanner -> TS: beta is at ±90°, where the angle parameterisation "
				 "of docs/method.md §3 is singular");

	// N⁻¹ column by column from its LDLT (N is symmetric positive definite:
	// the iteration's factorisation succeeded).
	AdjustNormal Ninv(u, u);
	{
		const Eigen::LDLT<AdjustNormal> ldlt(N);
		for (int k = 0; k < u; ++k)
			Ninv.col(k) = ldlt.solve(AdjustVector::Unit(u, k));
	}
	out.params = th;
	out.R_TS = rotation_from_angles(th(3), th(4), th(5));
	out.t_TS = th.head<3>();
	out.scale = th(6);
	out.redundancy = (int)(3 * n) - u;
	out.vtpv = 0;
	for (size_t i = 0; i < n; ++i)
		out.vtpv += v[i].dot(P[i] * v[i]);
	out.sigma0 = out.redundancy > 0 ? std::sqrt(out.vtpv / out.redundancy) : 0.0;
	out.cov = in.a_posteriori ? Eigen::MatrixXd(out.sigma0 * out.sigma0 * Ninv) : Eigen::MatrixXd(Ninv);

	// Data snooping: w_j = (Pv)_j / sqrt((P Qvv P)_jj), a priori σ0 = 1.
	// Qvv = Qll − A N⁻¹ Aᵀ; with P block diagonal only its diagonal blocks
	// enter (P Qvv P)_jj.
	for (size_t i = 0; i < n; ++i) {
		out.v_T.push_back(v[i]);
		const Eigen::Matrix3d Qvv = Qll[i] - A[i] * Ninv * A[i].transpose();
		const Eigen::Matrix3d PQP = P[i] * Qvv * P[i];
		const Eigen::Vector3d Pv = P[i] * v[i];
		Eigen::Vector3d w;
		for (int k = 0; k < 3; ++k) {
			const double d = PQP(k, k);
			// A coordinate with no redundancy (d ≈ 0) cannot be tested.
			w(k) = d > 1e-12 * P[i](k, k) ? Pv(k) / std::sqrt(d) : 0.0;
		}
		out.w.push_back(w);
	}
	return out;
}

}  // namespace lmscal
