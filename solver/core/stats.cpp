// SPDX-License-Identifier: BSD-2-Clause
// stats.cpp — chi-square via the regularised lower incomplete gamma
// function P(a, x): power series below a + 1, Lentz continued fraction for
// Q = 1 − P above; the quantile by bisection (monotone, cheap enough).
#include "stats.hpp"

#include <cmath>

namespace lmscal {

namespace {

double gamma_p(double a, double x)
{
	if (x <= 0)
		return 0;
	const double lead = a * std::log(x) - x - std::lgamma(a);
	if (x < a + 1) {
		double sum = 1.0 / a, term = sum;
		for (int n = 1; n < 1000; ++n) {
			term *= x / (a + n);
			sum += term;
			if (std::fabs(term) < std::fabs(sum) * 1e-16)
				break;
		}
		return sum * std::exp(lead);
	}
	const double tiny = 1e-300;
	double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
	for (int i = 1; i < 1000; ++i) {
		const double an = -i * (i - a);
		b += 2;
		d = an * d + b;
		if (std::fabs(d) < tiny)
			d = tiny;
		c = b + an / c;
		if (std::fabs(c) < tiny)
			c = tiny;
		d = 1 / d;
		const double del = d * c;
		h *= del;
		if (std::fabs(del - 1) < 1e-16)
			break;
	}
	return 1 - std::exp(lead) * h;
}

}  // namespace

double chi2_cdf(double x, int k)
{
	return gamma_p(0.5 * k, 0.5 * x);
}

double chi2_quantile(double p, int k)
{
	double lo = 0, hi = k + 10.0 * std::sqrt(2.0 * k) + 50;
	while (chi2_cdf(hi, k) < p)
		hi *= 2;
	for (int i = 0; i < 200; ++i) {
		const double mid = 0.5 * (lo + hi);
		if (chi2_cdf(mid, k) < p)
			lo = mid;
		else
			hi = mid;
		if (hi - lo < 1e-12 * hi)
			break;
	}
	return 0.5 * (lo + hi);
}

}  // namespace lmscal
