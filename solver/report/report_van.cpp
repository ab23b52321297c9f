// SPDX-License-Identifier: BSD-2-Clause
// report_van.cpp — the van's joint solve in the reports (see report_van.hpp).
#include "report_van.hpp"

#include <cmath>
#include <cstdio>

#include "html.hpp"
#include "report_text.hpp"

namespace lmscal {

namespace {

const char *const kParams[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

double corr(const VanReport &v, size_t a, size_t b, int k)
{
	const Eigen::Index i = 6 * (Eigen::Index)a + k, j = 6 * (Eigen::Index)b + k;
	const double d = std::sqrt(v.covariance(i, i) * v.covariance(j, j));
	return d > 0 ? v.covariance(i, j) / d : 0.0;
}

// A difference as the report prints it: mm for positions, degrees for angles.
std::string diff_text(const VanReport &v, size_t a, size_t b, int k)
{
	const double s = van_difference_sigma(v, a, b, k);
	return k < 3 ? fixed_text(s * 1e3, 2, false, "-") : fixed_text(s, 4, false, "-");
}

}  // namespace

double van_difference_sigma(const VanReport &v, size_t a, size_t b, int k)
{
	const Eigen::Index i = 6 * (Eigen::Index)a + k, j = 6 * (Eigen::Index)b + k;
	return std::sqrt(std::max(0.0, v.covariance(i, i) + v.covariance(j, j) - 2 * v.covariance(i, j)));
}

std::string report_van_text(const VanReport &v)
{
	std::string s = "van solve " + v.solve_id + ": " + std::to_string(v.results.size()) +
			" scanner(s) against one vehicle frame and one survey\n";
	if (v.results.size() < 2)
		return s;
	s += "correlation of the scanners' extrinsics (same parameter)    sigma of the difference (mm, deg)\n";
	s += "pair                    x      y      z  alpha   beta  gamma      x      y      z   alpha    beta   gamma\n";
	for (size_t a = 0; a < v.results.size(); ++a)
		for (size_t b = a + 1; b < v.results.size(); ++b) {
			char buf[64];
			std::snprintf(buf, sizeof buf, "%-18s", (v.results[a]->scanner + "-" + v.results[b]->scanner).c_str());
			s += buf;
			for (int k = 0; k < 6; ++k) {
				std::snprintf(buf, sizeof buf, " %6.2f", corr(v, a, b, k));
				s += buf;
			}
			for (int k = 0; k < 6; ++k) {
				std::snprintf(buf, sizeof buf, " %*s", k < 3 ? 6 : 7, diff_text(v, a, b, k).c_str());
				s += buf;
			}
			s += "\n";
		}
	return s;
}

std::string report_van_html(const VanReport &v)
{
	using namespace html;
	std::string h = "<h2>The van: " + std::to_string(v.results.size()) + " scanner(s) solved together</h2>\n<p>Solve " +
			html_escape(v.solve_id) + ": one vehicle frame, one survey. Their extrinsics are correlated "
			"through both; a comparison of two scanners must use the difference's own sigma below, not "
			"the two sigmas as if independent.</p>\n";
	if (v.results.size() < 2)
		return h;
	h += "<table>\n<tr><th class=\"l\">pair</th>";
	for (int k = 0; k < 6; ++k)
		h += std::string("<th>ρ ") + kParams[k] + "</th>";
	for (int k = 0; k < 6; ++k)
		h += std::string("<th>σ Δ") + kParams[k] + (k < 3 ? " (mm)" : " (°)") + "</th>";
	h += "</tr>\n";
	for (size_t a = 0; a < v.results.size(); ++a)
		for (size_t b = a + 1; b < v.results.size(); ++b) {
			h += "<tr><td class=\"l\">" + html_escape(v.results[a]->scanner + " – " + v.results[b]->scanner) + "</td>";
			for (int k = 0; k < 6; ++k)
				h += "<td>" + fx(corr(v, a, b, k), 2) + "</td>";
			for (int k = 0; k < 6; ++k)
				h += "<td>" + diff_text(v, a, b, k) + "</td>";
			h += "</tr>\n";
		}
	h += "</table>\n";
	return h;
}

}  // namespace lmscal
