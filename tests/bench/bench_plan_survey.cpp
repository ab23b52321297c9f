// SPDX-License-Identifier: BSD-2-Clause
// bench_plan_survey.cpp — figures of the plan of the field day (plan.hpp,
// plan_survey.hpp) on the demo van: for the demo's spheres and the
// recommended ones on two grounds, the predicted σ of a raw two-face survey
// from two free set-ups (1″, 1 mm + 1.5 ppm, 0.5 mm centring) next to the
// spread of BENCH_PLAN_SURVEY_RUNS (default 300) calibrations from noisy
// simulated readings; the floors of coordinates and of the raw survey; the
// cheapest procedure for 0.045° and for 0.8 mm; and the time a recommendation
// under the raw survey takes.  Targets: every predicted σ within 25 % of
// the spread; the recommendation at least 20 % better than the demo's
// spheres under the same survey.  Figures only: exit 1 only on a failure.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "frames.hpp"
#include "network.hpp"
#include "plan.hpp"
#include "plan_survey.hpp"
#include "solve.hpp"

#include "../unit/plan_fixture.hpp"

using namespace lmscal;

int main()
{
	const char *e = std::getenv("BENCH_PLAN_SURVEY_RUNS");
	const int M = e ? std::max(10, std::atoi(e)) : 300;
	const std::vector<PlannedSphere> demo_sp = demo_plan_spheres();
	bool within = true;
	double demo_worst = 0, rec_worst = 0;
	for (double ground : {-1.74, -2.35}) {
		const PlanSetup s = demo_plan_setup(ground);
		const auto t0 = std::chrono::steady_clock::now();
		const auto rec = plan_recommend(s, 3, PlanReach());
		const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
		std::printf("ground %.2f: recommendation under the raw survey in %.0f ms\n", ground, ms);
		for (int geo = 0; geo < 2; ++geo) {
			if (geo == 0 && ground != -1.74)
				continue;
			const auto &sp = geo == 0 ? demo_sp : rec;
			const PlanPrediction pr = plan_predict(s, sp);
			double rms[6];
			plan_monte_carlo(s, sp, M, 77 + geo + (uint64_t)(ground * -100), rms);
			std::printf("  %s, %d runs: param predicted measured ratio\n",
				    geo == 0 ? "demo spheres" : "recommended", M);
			for (int k = 0; k < 6; ++k) {
				const double p = pose_param(pr.sigma, k), f = k < 3 ? 1e3 : 1;
				std::printf("    %-5s %8.4f %8.4f %s  %.3f\n", kPlanParamNames[k], p * f, rms[k] * f,
					    k < 3 ? "mm " : "deg", p / rms[k]);
				within = within && std::fabs(p / rms[k] - 1) <= 0.25;
			}
			if (ground == -1.74)
				(geo == 0 ? demo_worst : rec_worst) = plan_worst_angle(pr.sigma);
			std::printf("    floor: alpha %.4f beta %.4f gamma %.4f deg, x %.3f y %.3f z %.3f mm\n",
				    pr.floor.alpha_deg, pr.floor.beta_deg, pr.floor.gamma_deg, pr.floor.x_m * 1e3,
				    pr.floor.y_m * 1e3, pr.floor.z_m * 1e3);
		}
	}
	PlanSetup c = demo_plan_setup(-1.74);
	c.survey.raw = false;
	const PlanPrediction pc = plan_predict(c, demo_sp);
	std::printf("coordinates at 1 mm per axis, demo spheres: worst angle %.4f deg, floor alpha %.4f beta %.4f "
		    "gamma %.4f deg\n",
		    plan_worst_angle(pc.sigma), pc.floor.alpha_deg, pc.floor.beta_deg, pc.floor.gamma_deg);
	std::printf("raw survey: recommended worst angle %.4f deg vs demo spheres %.4f deg: %.0f %% better "
		    "(target >= 20 %%: %s)\n",
		    rec_worst, demo_worst, 100 * (1 - rec_worst / demo_worst),
		    rec_worst <= 0.8 * demo_worst ? "met" : "missed");
	std::printf("every predicted sigma within 25 %% of the spread: %s\n", within ? "met" : "missed");
	for (int which = 0; which < 2; ++which) {
		PlanTarget t;
		(which == 0 ? t.deg : t.mm) = which == 0 ? 0.045 : 0.8;
		const auto t0 = std::chrono::steady_clock::now();
		const PlanSearch r = plan_cheapest(demo_plan_setup(-1.74), PlanReach(), t);
		const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
		std::printf("target %s: %s %d spheres, %d set-ups, %d faces, %d rounds, %.0f field min "
			    "(worst %.4f deg, %.3f mm; %zu tried, %.0f ms)\n",
			    which == 0 ? "0.045 deg" : "0.8 mm", r.met ? "met by" : "NOT met, best", r.proc.spheres,
			    r.proc.setups, r.proc.faces, r.proc.rounds, plan_cost_min(r.proc), plan_worst_angle(r.pred.sigma),
			    1e3 * std::max(r.pred.sigma.x_m, std::max(r.pred.sigma.y_m, r.pred.sigma.z_m)), r.tried.size(),
			    ms);
	}
	return 0;
}
