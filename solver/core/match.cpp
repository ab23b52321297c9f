// SPDX-License-Identifier: BSD-2-Clause
// match.cpp — exhaustive search over injective assignments with pruning on
// the running sum of squared distance mismatches.  A calibration has 2–6
// spheres; the search is capped so that a log full of fixes cannot stall it.
#include "match.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "error.hpp"

namespace lmscal {

namespace {

constexpr long kMaxNodes = 20000000;   // search nodes; ~1 s in the worst case

struct Search {
	// Index 0 is the feature point on both sides.
	std::vector<Eigen::Vector3d> a, b;   // a: the smaller set, b: the larger
	std::vector<int> assign;             // a index -> b index
	std::vector<bool> used;
	size_t m = 0;
	long npairs = 0;
	long nodes = 0;
	double best = INFINITY, second = INFINITY;
	std::vector<int> best_assign, second_assign;

	void run(size_t k, double ssq)
	{
		if (++nodes > kMaxNodes)
			return;
		if (ssq >= second)
			return;
		if (k == m) {
			if (ssq < best) {
				second = best;
				second_assign = best_assign;
				best = ssq;
				best_assign = assign;
			} else {
				second = ssq;
				second_assign = assign;
			}
			return;
		}
		for (size_t j = 1; j < b.size(); ++j) {
			if (used[j])
				continue;
			double add = 0;
			for (size_t i = 0; i < k; ++i) {
				const double da = (a[k] - a[i]).norm();
				const double db = (b[j] - b[assign[i]]).norm();
				add += (da - db) * (da - db);
			}
			used[j] = true;
			assign[k] = (int)j;
			run(k + 1, ssq + add);
			used[j] = false;
		}
	}
};

}  // namespace

MatchResult match_spheres(const Eigen::Vector3d &feature_S, const Eigen::Vector3d &feature_T,
			  const std::vector<std::string> &sphere_ids,
			  const std::vector<Eigen::Vector3d> &spheres_S,
			  const std::vector<std::string> &cand_ids,
			  const std::vector<Eigen::Vector3d> &cands_T, double tolerance_m)
{
	std::ostringstream cands;
	cands << "TS candidates:";
	for (const auto &c : cand_ids)
		cands << " " << c;
	cands << "; logged spheres:";
	for (const auto &s : sphere_ids)
		cands << " " << s;
	const std::string hint = " (" + cands.str() + "); pass --match TSID=SPHEREID,…";
	if (spheres_S.empty() || cands_T.empty())
		throw InputError("matching: no " + std::string(spheres_S.empty() ? "logged spheres" :
				 "TS sphere candidates") + hint);
	const bool spheres_smaller = spheres_S.size() <= cands_T.size();
	Search s;
	s.a.push_back(spheres_smaller ? feature_S : feature_T);
	s.b.push_back(spheres_smaller ? feature_T : feature_S);
	for (const auto &p : spheres_smaller ? spheres_S : cands_T)
		s.a.push_back(p);
	for (const auto &p : spheres_smaller ? cands_T : spheres_S)
		s.b.push_back(p);
	s.m = s.a.size();
	s.assign.assign(s.m, 0);
	s.used.assign(s.b.size(), false);
	s.used[0] = true;
	s.npairs = (long)(s.m * (s.m - 1) / 2);
	s.run(1, 0.0);
	if (s.nodes > kMaxNodes)
		throw InputError("matching: too many assignments to try" + hint);
	MatchResult r;
	r.best_rms_m = std::sqrt(s.best / (double)s.npairs);
	r.second_rms_m = std::isfinite(s.second) ? std::sqrt(s.second / (double)s.npairs) : -1;
	auto describe = [&](const std::vector<int> &as) {
		std::ostringstream o;
		for (size_t i = 1; i < as.size(); ++i) {
			size_t sp = spheres_smaller ? i - 1 : (size_t)as[i] - 1;
			size_t ca = spheres_smaller ? (size_t)as[i] - 1 : i - 1;
			o << (i > 1 ? "," : "") << cand_ids[ca] << "=" << sphere_ids[sp];
		}
		return o.str();
	};
	char buf[160];
	if (r.best_rms_m > tolerance_m) {
		std::snprintf(buf, sizeof buf, "matching: best assignment %s mismatches distances by %.1f mm RMS "
			      "(tolerance %.1f mm)", describe(s.best_assign).c_str(),
			      r.best_rms_m * 1e3, tolerance_m * 1e3);
		throw InputError(buf + hint);
	}
	// Ambiguous when the runner-up also fits, or is not clearly (2x) worse.
	if (r.second_rms_m >= 0 && (r.second_rms_m <= tolerance_m || r.second_rms_m <= 2 * r.best_rms_m)) {
		std::snprintf(buf, sizeof buf, "matching: ambiguous, %s (%.1f mm RMS) and ",
			      describe(s.best_assign).c_str(), r.best_rms_m * 1e3);
		std::string msg = buf;
		std::snprintf(buf, sizeof buf, "%s (%.1f mm RMS) both fit", describe(s.second_assign).c_str(),
			      r.second_rms_m * 1e3);
		throw InputError(msg + buf + hint);
	}
	for (size_t i = 1; i < s.m; ++i) {
		size_t sp = spheres_smaller ? i - 1 : (size_t)s.best_assign[i] - 1;
		size_t ca = spheres_smaller ? (size_t)s.best_assign[i] - 1 : i - 1;
		r.pairs.emplace_back(sp, ca);
	}
	std::sort(r.pairs.begin(), r.pairs.end());
	return r;
}

std::vector<std::pair<std::string, std::string>> match_parse_option(const std::string &spec)
{
	std::vector<std::pair<std::string, std::string>> out;
	std::string item;
	std::istringstream in(spec);
	while (std::getline(in, item, ',')) {
		size_t eq = item.find('=');
		if (item.empty() || eq == std::string::npos || eq == 0 || eq + 1 == item.size())
			throw InputError("--match: '" + item + "' is not TSID=SPHEREID");
		std::string ts = item.substr(0, eq), sp = item.substr(eq + 1);
		for (const auto &p : out)
			if (p.first == ts || p.second == sp)
				throw InputError("--match: '" + item + "' repeats an id");
		out.emplace_back(ts, sp);
	}
	if (out.empty())
		throw InputError("--match: empty");
	return out;
}

}  // namespace lmscal
