// SPDX-License-Identifier: BSD-2-Clause
// cmd_solve.cpp — `lmscal solve`: the extrinsics of one scanner from its
// input files (solve.hpp), stored, reported as HTML, printed as text or JSON.
#include "commands.hpp"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cloud_args.hpp"
#include "cmd_plan.hpp"
#include "error.hpp"
#include "ground_report.hpp"
#include "report_html.hpp"
#include "report_text.hpp"
#include "report_van.hpp"
#include "result.hpp"
#include "result_json.hpp"
#include "solve.hpp"
#include "solve_inputs.hpp"
#include "store.hpp"

namespace lmscal {

namespace {

// LMS511 range noise (1 σ) for the ground line's inlier band, as `lmscal ground`.
constexpr double kRangeNoiseMm = 7.0;

// "lmscal solve: MSG" and the usage exit code.
int usage_fail(const std::string &msg)
{
	std::fprintf(stderr, "lmscal solve: %s\n", msg.c_str());
	return kExitUsage;
}

void print_warnings(const std::vector<std::string> &warnings)
{
	for (const auto &w : warnings)
		std::fprintf(stderr, "lmscal: warning: %s\n", w.c_str());
}

// Without --scanner: every scanner of the vehicle file with fixes in the
// log, in one run against one survey (docs/design.md).  Each is stored as
// its own version with the run's id and the joint covariance.
int solve_van(const SolveOptions &opt, const std::string &report_path, bool json)
{
	std::vector<std::string> warnings;
	VanSolve v;
	try {
		v = solve_van_from_files(opt, &warnings);
	} catch (const InputError &e) {
		print_warnings(warnings);
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitError;
	}
	print_warnings(warnings);
	VanReport vr;
	vr.solve_id = v.solve_id;
	vr.order = v.order;
	vr.covariance = v.covariance;
	std::vector<std::string> extra;
	for (const SolveResult &r : v.results) {
		vr.results.push_back(&r);
		extra.push_back(report_path.empty() ? std::string()
						    : plan_report_section(opt.vehicle_path, opt.spheres_path, r));
	}
	bool flagged = false;
	try {
		for (SolveResult &r : v.results) {
			if (!opt.store_dir.empty())
				store_save(opt.store_dir, r);
			flagged = flagged || r.flagged;
		}
		if (!report_path.empty())
			report_html_van_write(report_path, vr, extra);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitError;
	}
	if (json) {
		nlohmann::json scanners = nlohmann::json::object(), network;
		for (const SolveResult &r : v.results) {
			nlohmann::json one = to_json(r);
			if (one.contains("network")) {
				network = one["network"];   // the same for every scanner: once, at the top
				one.erase("network");
			}
			one.erase("solve");
			scanners[r.scanner] = {{"extrinsics", pose_json(r.extrinsics)}, {"version", r.version},
					       {"flagged", r.flagged}, {"result", one}};
		}
		nlohmann::json out;
		if (v.results.size() == 1)
			out = to_json(v.results.front());   // one scanner: today's keys as well
		out["solve_id"] = v.solve_id;
		out["scanners"] = scanners;
		// Every result carries the joint covariance as it is stored.
		out["covariance"] = van_covariance_json(v.order, v.results.front().solve_covariance);
		if (!network.is_null())
			out["network"] = network;
		out["flagged"] = flagged;
		std::cout << out.dump(2) << "\n";
	} else {
		for (const SolveResult &r : v.results) {
			report_text_write(std::cout, r);
			std::cout << "\n";
		}
		std::cout << report_van_text(vr);
	}
	if (flagged) {
		for (const SolveResult &r : v.results)
			for (const auto &c : r.checks)
				if (!c.ok)
					std::fprintf(stderr, "lmscal: flagged: %s: %s: %s\n", r.scanner.c_str(), c.name.c_str(),
						     c.message.c_str());
		return kExitFlagged;
	}
	return kExitOk;
}

}  // namespace

int cmd_solve(int argc, char **argv)
{
	SolveOptions opt;
	CliArgs a;
	try {
		a = cli_parse(argc, argv,
			      {"--vehicle", "--scanner", "--spheres", "--points", "--match", "--store",
			       "--report", "--recording", "--csv-delimiter", "--csv-decimal"},
			      {"--scale", "--json", "--help"}, {"--survey"});
	} catch (const CliError &e) {
		if (e.kind == CliError::Unknown)
			return usage_fail("unknown argument '" + e.word + "' (see lmscal --help)");
		return usage_fail(e.what());
	}
	for (const std::string &w : a.positional) {
		if (w == "-h")
			a.flags.insert("--help");
		else
			return usage_fail("unknown argument '" + w + "' (see lmscal --help)");
	}
	if (a.has("--help")) {
		std::fputs(kLmscalHelp, stdout);
		return kExitOk;
	}
	opt.vehicle_path = a.get("--vehicle");
	opt.scanner = a.get("--scanner");
	opt.survey_paths = a.all("--survey");
	opt.spheres_path = a.get("--spheres");
	opt.points_path = a.get("--points");
	opt.match = a.get("--match");
	opt.estimate_scale = a.has("--scale");
	const std::string store_dir = a.get("--store"), report_path = a.get("--report"),
			  recording_path = a.get("--recording");
	const bool json = a.has("--json");
	if (a.opts.count("--csv-delimiter")) {
		const std::string v = a.get("--csv-delimiter");
		if (v == "," || v == "comma") opt.csv.delimiter = ',';
		else if (v == ";" || v == "semicolon") opt.csv.delimiter = ';';
		else if (v == "tab" || v == "\t") opt.csv.delimiter = '\t';
		else return usage_fail("--csv-delimiter takes comma, semicolon or tab");
	}
	if (a.opts.count("--csv-decimal")) {
		const std::string v = a.get("--csv-decimal");
		if (v == "point") opt.csv.decimal = CsvDialect::Decimal::Point;
		else if (v == "comma") opt.csv.decimal = CsvDialect::Decimal::Comma;
		else return usage_fail("--csv-decimal takes point or comma");
	}
	if (!recording_path.empty() && report_path.empty())
		return usage_fail("--recording draws into the HTML report: give --report FILE.html too");
	if (opt.vehicle_path.empty())
		return usage_fail("--vehicle is required (see lmscal --help)");
	opt.store_dir = store_dir;
	if (opt.scanner.empty()) {
		if (!recording_path.empty())
			return usage_fail("--recording draws one scanner's ground: give --scanner NAME too");
		return solve_van(opt, report_path, json);
	}
	std::vector<std::string> warnings;
	SolveResult r;
	try {
		r = solve_from_files(opt, &warnings);
	} catch (const InputError &e) {
		for (const auto &w : warnings)
			std::fprintf(stderr, "lmscal: warning: %s\n", w.c_str());
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitError;
	}
	for (const auto &w : warnings)
		std::fprintf(stderr, "lmscal: warning: %s\n", w.c_str());
	// The ground section is drawn with the extrinsics just computed; an
	// unusable recording fails the command before anything is stored.
	std::string ground_html;
	if (!recording_path.empty()) {
		std::string err;
		if (ground_profile_section_from_recording(recording_path, r.scanner, r.extrinsics.value,
		                                          kRangeNoiseMm, &ground_html, &err,
		                                          &r.vehicle_to_ts.value) != 0) {
			std::fprintf(stderr, "lmscal solve: --recording %s\n", err.c_str());
			return kExitError;
		}
	}
	// The plan's prediction beside the achieved sigmas (cmd_plan.cpp).
	if (!report_path.empty() && !opt.spheres_path.empty())
		ground_html += plan_report_section(opt.vehicle_path, opt.spheres_path, r);
	try {
		if (!store_dir.empty())
			store_save(store_dir, r);
		if (!report_path.empty())
			report_html_solve_write(report_path, r, ground_html);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitError;
	}
	if (json)
		std::cout << to_json(r).dump(2) << "\n";
	else
		report_text_write(std::cout, r);
	if (r.flagged) {
		for (const auto &c : r.checks)
			if (!c.ok)
				std::fprintf(stderr, "lmscal: flagged: %s: %s\n", c.name.c_str(), c.message.c_str());
		return kExitFlagged;
	}
	return kExitOk;
}

}  // namespace lmscal
