// SPDX-License-Identifier: BSD-2-Clause
// repeat.cpp — repeatability statistics (docs/method.md §8).
#include "repeat.hpp"

#include <cmath>
#include <stdexcept>

#include "frames.hpp"

namespace lmscal {

Params6 repeat_params(const Pose &p)
{
	return {p.x_m, p.y_m, p.z_m, p.alpha_deg, p.beta_deg, p.gamma_deg};
}

RepeatSummary repeat_compute(const std::vector<RepeatRun> &runs)
{
	if (runs.size() < 2)
		throw std::invalid_argument("repeatability needs at least 2 runs, got " +
					    std::to_string(runs.size()));
	RepeatSummary s;
	s.runs = runs;
	const size_t n = runs.size();
	const Params6 first = repeat_params(runs[0].pose);
	// Each parameter on one branch: translations in mm, angles continued
	// from the first run's value so that 359.55° and 0.51° are 0.96° apart.
	std::vector<Params6> cont(n);
	for (size_t i = 0; i < n; i++) {
		const Params6 p = repeat_params(runs[i].pose);
		Params6 d{};
		for (int k = 0; k < 6; k++) {
			if (k < 3) {
				d[k] = (p[k] - first[k]) * 1000.0;
				cont[i][k] = p[k] * 1000.0;
			} else {
				d[k] = wrap180(p[k] - first[k]);
				cont[i][k] = first[k] + d[k];
			}
		}
		s.differences.push_back(d);
	}
	Params6 mean{};
	for (int k = 0; k < 6; k++) {
		double sum = 0;
		for (size_t i = 0; i < n; i++)
			sum += cont[i][k];
		mean[k] = sum / (double)n;
		double ss = 0;   // two passes: the values are large next to their spread
		for (size_t i = 0; i < n; i++)
			ss += (cont[i][k] - mean[k]) * (cont[i][k] - mean[k]);
		s.std_dev[k] = std::sqrt(ss / (double)(n - 1));
	}
	s.mean.x_m = mean[0] / 1000.0;
	s.mean.y_m = mean[1] / 1000.0;
	s.mean.z_m = mean[2] / 1000.0;
	s.mean.alpha_deg = wrap360(mean[3]);
	s.mean.beta_deg = wrap360(mean[4]);
	s.mean.gamma_deg = wrap360(mean[5]);
	return s;
}

}  // namespace lmscal
