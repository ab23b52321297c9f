// SPDX-License-Identifier: BSD-2-Clause
// stats.hpp — the few distribution functions the solver's checks need:
// the chi-square CDF and its quantile (σ0 plausibility bounds).
#pragma once

namespace lmscal {

// P(X ≤ x) for X ~ χ²(k), k ≥ 1.
double chi2_cdf(double x, int k);
// x with chi2_cdf(x, k) = p, 0 < p < 1.
double chi2_quantile(double p, int k);

}  // namespace lmscal
