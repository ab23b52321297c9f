// SPDX-License-Identifier: BSD-2-Clause
// cmd_show.cpp — `lmscal show`: one stored version, as text or its JSON bytes.
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "frames.hpp"
#include "report_text.hpp"
#include "store.hpp"
#include "store_cmd.hpp"

namespace lmscal {

namespace {

void print_show(const StoreCmd &c, const SolveResult &r, int current)
{
	std::printf("scanner %s, version %s%s, %s\n", r.scanner.c_str(),
		    store_version_label(r.version).c_str(), r.version == current ? " (current)" : "",
		    r.flagged ? "FLAGGED" : "accepted");
	std::printf("time %s, software %s, supersedes %s\n", r.time_utc.c_str(),
		    r.software_version.c_str(), store_version_label(r.supersedes).c_str());
	std::printf("stored in %s/%s\n", store_scanner_dir(c.dir, c.scanner).c_str(),
		    store_version_file(r.version).c_str());
	if (!r.solve_id.empty()) {
		// Solved with the van's other scanners: their versions carry the
		// same id and the joint covariance.
		std::string with;
		for (size_t i = 0; i < r.solve_order.size(); i += 6)
			if (r.solve_order[i].first != r.scanner)
				with += (with.empty() ? "" : ", ") + r.solve_order[i].first;
		std::printf("solve %s, with %s (joint covariance stored)\n", r.solve_id.c_str(),
			    with.empty() ? "no other scanner" : with.c_str());
	}
	if (!r.inputs.empty()) {
		std::printf("inputs:\n");
		for (const InputFile &f : r.inputs)
			std::printf("  %-8s %s  sha256 %s\n", f.role.c_str(), f.path.c_str(), f.sha256.c_str());
	}
	std::printf("\n%-20s %10s %10s %10s %10s %10s %10s\n", "transform", "x_m", "y_m", "z_m",
		    "alpha_deg", "beta_deg", "gamma_deg");
	const struct {
		const char *name;
		const PoseEstimate *p;
	} rows[] = {{"vehicle -> TS", &r.vehicle_to_ts},
		    {"scanner -> TS", &r.scanner_to_ts},
		    {"scanner -> vehicle", &r.extrinsics}};
	for (const auto &row : rows) {
		std::printf("%-20s%s\n", row.name, pose_row(row.p->value, false).c_str());
		std::printf("%-20s%s\n", "  sigma", pose_row(row.p->sigma, true).c_str());
	}
	std::printf("\nresiduals (observed - fitted, TS frame, mm):\n");
	std::printf("  %-10s %8s %8s %8s %8s %7s\n", "id", "dx", "dy", "dz", "norm", "w");
	for (const Residual &e : r.residuals)
		std::printf("  %-10s %8s %8s %8s %8s %7s\n", e.id.c_str(), fixed_text(e.dx_mm, 1).c_str(),
			    fixed_text(e.dy_mm, 1).c_str(), fixed_text(e.dz_mm, 1).c_str(), fixed_text(e.norm_mm, 1).c_str(),
			    fixed_text(e.standardised, 2).c_str());
	std::printf("rms %s mm, sigma0 %s, redundancy %d, scale %s (%s)\n", fixed_text(r.rms_mm, 2).c_str(),
		    fixed_text(r.sigma0, 3).c_str(), r.redundancy, fixed_text(r.scale, 6).c_str(),
		    r.scale_estimated ? "estimated" : "fixed");
	const std::string notes = report_text_input_notes(r);
	if (!notes.empty())
		std::printf("\n%s", notes.c_str());
	const std::string ev = report_text_evidence(r);
	if (!ev.empty())
		std::printf("\n%s", ev.c_str());
	if (!r.checks.empty())
		std::printf("\nchecks:\n%s", report_text_checks(r).c_str());
}

}  // namespace

int cmd_show(int argc, char **argv)
{
	StoreCmd c;
	try {
		c = store_cmd_args(argc, argv, {}, {"--json"});
		if (c.args.positional.size() > 1)
			throw std::invalid_argument("at most one version");
		if (!c.args.positional.empty())
			store_parse_version(c.args.positional[0]);
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "show");
	}
	try {
		const int v = store_resolve(c.dir, c.scanner,
					    c.args.positional.empty() ? nullptr : &c.args.positional[0]);
		// Parse even for --json: a damaged file is reported, not echoed.
		const SolveResult r = store_load(c.dir, c.scanner, v);
		if (c.args.has("--json")) {
			const std::string text = store_read_text(c.dir, c.scanner, v);
			std::fwrite(text.data(), 1, text.size(), stdout);
		} else {
			print_show(c, r, store_current(c.dir, c.scanner));
		}
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "show");
	}
	return 0;
}

}  // namespace lmscal
