// SPDX-License-Identifier: BSD-2-Clause
// main.cpp — the `lmscal` command line: `solve` here, the store's
// subcommands (history, show, diff, export, repeat) and the point-cloud ones
// (cloud, ground) dispatched to their modules.  Exit codes: 0 accepted,
// 1 bad input or usage, 3 computed but flagged.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "cloud.hpp"
#include "cmd_plan.hpp"
#include "commands.hpp"
#include "error.hpp"
#include "ground_report.hpp"
#include "report_html.hpp"
#include "report_text.hpp"
#include "result.hpp"
#include "solve.hpp"

namespace {

constexpr int kExitAccepted = 0;
constexpr int kExitInput = 1;
constexpr int kExitFlagged = 3;
// LMS511 range noise (1 σ) for the ground line's inlier band, as `lmscal ground`.
constexpr double kRangeNoiseMm = 7.0;

const char kHelp[] =
	"usage:\n"
	"  lmscal solve --vehicle FILE --scanner NAME --survey FILE [--survey FILE...]\n"
	"               (--spheres LOG | --points FILE) [--match TSID=SPHEREID,...] [--scale]\n"
	"               [--store DIR] [--report FILE.html [--recording FILE]] [--json]\n"
	"               [--csv-delimiter comma|semicolon|tab] [--csv-decimal point|comma]\n"
	"  lmscal history|show|diff|export --store DIR --scanner NAME ...\n"
	"  lmscal repeat (--store DIR --scanner NAME V1 V2 ... | --runs FILE.csv) [--json]\n"
	"  lmscal plan --vehicle FILE --scanner NAME [--spheres FILE.csv] ... (see its --help)\n"
	"  lmscal cloud ...   lmscal ground ...   (see their --help)\n"
	"  lmscal --help | --version\n"
	"\n"
	"solve computes the extrinsics (scanner -> vehicle) of one scanner from the\n"
	"total-station survey (CSV with a header naming the columns, id,x,y,z or\n"
	"Name,Easting,Northing,Elevation; polar CSV; Leica GSI-8/16; LandXML CgPoint;\n"
	"docs/survey-formats.md) and either the daemon's results log (--spheres,\n"
	"spheres matched to TS points automatically by pairwise distances unless\n"
	"--match is given) or scanner-frame points\n"
	"(--points, CSV id,x,y,z, paired with the survey by id).  --scale also\n"
	"estimates a scale (7-parameter similarity).  --json prints one JSON object,\n"
	"otherwise a text report.  --store saves the result as a new version,\n"
	"--report writes an HTML report; with --recording (the scanner's raw\n"
	"device->host CoLa-B recording of a parked van) the report also draws the\n"
	"ground that recording shows, mapped with the extrinsics just computed.\n"
	"--csv-delimiter and --csv-decimal force the dialect of the survey CSV files,\n"
	"otherwise taken from each header line (a decimal comma allowed when the\n"
	"delimiter is not ',').\n"
	"\n"
	"exit codes:\n"
	"  0  accepted\n"
	"  1  bad input or usage (the message names file, line and field), or refused\n"
	"     geometry (fewer than 3 common points, nearly collinear points, ambiguous\n"
	"     sphere matching)\n"
	"  3  computed but flagged: outside the scanner's empirical range (from the\n"
	"     store's accepted history once it has 10 versions, else the vehicle file),\n"
	"     an outlier among the common points (Baarda w-test, 3.29), sigma0 outside\n"
	"     its 99% chi-square interval, or a roof that differs from the vehicle\n"
	"     file's roof_geometry; the reasons are printed under 'checks'\n";

bool take_value(int argc, char **argv, int *i, std::string *out)
{
	if (*i + 1 >= argc) {
		std::fprintf(stderr, "lmscal solve: %s needs a value\n", argv[*i]);
		return false;
	}
	*out = argv[++*i];
	return true;
}

int cmd_solve(int argc, char **argv)
{
	lmscal::SolveOptions opt;
	std::string store_dir, report_path, recording_path;
	bool json = false;
	for (int i = 0; i < argc; ++i) {
		const std::string a = argv[i];
		std::string v;
		if (a == "--vehicle" || a == "--scanner" || a == "--survey" || a == "--spheres" ||
		    a == "--points" || a == "--match" || a == "--store" || a == "--report" ||
		    a == "--recording") {
			if (!take_value(argc, argv, &i, &v))
				return kExitInput;
			std::string *dst = nullptr;
			if (a == "--vehicle") dst = &opt.vehicle_path;
			else if (a == "--scanner") dst = &opt.scanner;
			else if (a == "--spheres") dst = &opt.spheres_path;
			else if (a == "--points") dst = &opt.points_path;
			else if (a == "--match") dst = &opt.match;
			else if (a == "--store") dst = &store_dir;
			else if (a == "--report") dst = &report_path;
			else if (a == "--recording") dst = &recording_path;
			if (a == "--survey") {
				opt.survey_paths.push_back(v);
			} else {
				if (!dst->empty()) {
					std::fprintf(stderr, "lmscal solve: %s given twice\n", a.c_str());
					return kExitInput;
				}
				*dst = v;
			}
		} else if (a == "--csv-delimiter" || a == "--csv-decimal") {
			if (!take_value(argc, argv, &i, &v))
				return kExitInput;
			if (a == "--csv-delimiter") {
				if (v == "," || v == "comma") opt.csv.delimiter = ',';
				else if (v == ";" || v == "semicolon") opt.csv.delimiter = ';';
				else if (v == "tab" || v == "\t") opt.csv.delimiter = '\t';
				else {
					std::fprintf(stderr, "lmscal solve: --csv-delimiter takes comma, semicolon or tab\n");
					return kExitInput;
				}
			} else {
				if (v == "point") opt.csv.decimal = lmscal::CsvDialect::Decimal::Point;
				else if (v == "comma") opt.csv.decimal = lmscal::CsvDialect::Decimal::Comma;
				else {
					std::fprintf(stderr, "lmscal solve: --csv-decimal takes point or comma\n");
					return kExitInput;
				}
			}
		} else if (a == "--scale") {
			opt.estimate_scale = true;
		} else if (a == "--json") {
			json = true;
		} else if (a == "--help" || a == "-h") {
			std::fputs(kHelp, stdout);
			return kExitAccepted;
		} else {
			std::fprintf(stderr, "lmscal solve: unknown argument '%s' (see lmscal --help)\n", a.c_str());
			return kExitInput;
		}
	}
	if (!recording_path.empty() && report_path.empty()) {
		std::fprintf(stderr, "lmscal solve: --recording draws into the HTML report: give --report FILE.html too\n");
		return kExitInput;
	}
	if (opt.vehicle_path.empty() || opt.scanner.empty()) {
		std::fprintf(stderr, "lmscal solve: --vehicle and --scanner are required (see lmscal --help)\n");
		return kExitInput;
	}
	std::vector<std::string> warnings;
	lmscal::SolveResult r;
	opt.store_dir = store_dir;
	try {
		r = lmscal::solve_from_files(opt, &warnings);
	} catch (const lmscal::InputError &e) {
		for (const auto &w : warnings)
			std::fprintf(stderr, "lmscal: warning: %s\n", w.c_str());
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitInput;
	}
	for (const auto &w : warnings)
		std::fprintf(stderr, "lmscal: warning: %s\n", w.c_str());
	// The ground section is drawn with the extrinsics just computed; an
	// unusable recording fails the command before anything is stored.
	std::string ground_html;
	if (!recording_path.empty()) {
		std::string err;
		if (lmscal::ground_profile_section_from_recording(recording_path, r.scanner, r.extrinsics.value,
		                                                  kRangeNoiseMm, &ground_html, &err,
		                                                  &r.vehicle_to_ts.value) != 0) {
			std::fprintf(stderr, "lmscal solve: --recording %s\n", err.c_str());
			return kExitInput;
		}
	}
	// The plan's prediction beside the achieved sigmas (cmd_plan.cpp).
	if (!report_path.empty() && !opt.spheres_path.empty())
		ground_html += lmscal::plan_report_section(opt.vehicle_path, opt.spheres_path, r);
	try {
		if (!store_dir.empty())
			lmscal::store_save(store_dir, r);
		if (!report_path.empty())
			lmscal::report_html_solve_write(report_path, r, ground_html);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitInput;
	}
	if (json)
		std::cout << lmscal::to_json(r).dump(2) << "\n";
	else
		lmscal::report_text_write(std::cout, r);
	if (r.flagged) {
		for (const auto &c : r.checks)
			if (!c.ok)
				std::fprintf(stderr, "lmscal: flagged: %s: %s\n", c.name.c_str(), c.message.c_str());
		return kExitFlagged;
	}
	return kExitAccepted;
}

}  // namespace

int main(int argc, char **argv)
{
	if (argc < 2) {
		std::fputs(kHelp, stderr);
		return kExitInput;
	}
	const std::string cmd = argv[1];
	int sub_argc = argc - 2;
	char **sub_argv = argv + 2;
	try {
		if (cmd == "--help" || cmd == "-h" || cmd == "help") {
			std::fputs(kHelp, stdout);
			return kExitAccepted;
		}
		if (cmd == "--version") {
			std::printf("lmscal %s\n", LMSCAL_VERSION);
			return kExitAccepted;
		}
		if (cmd == "solve")
			return cmd_solve(sub_argc, sub_argv);
		if (cmd == "history")
			return lmscal::cmd_history(sub_argc, sub_argv);
		if (cmd == "show")
			return lmscal::cmd_show(sub_argc, sub_argv);
		if (cmd == "diff")
			return lmscal::cmd_diff(sub_argc, sub_argv);
		if (cmd == "export")
			return lmscal::cmd_export(sub_argc, sub_argv);
		if (cmd == "repeat")
			return lmscal::cmd_repeat(sub_argc, sub_argv);
		if (cmd == "plan")
			return lmscal::cmd_plan(sub_argc, sub_argv);
		if (cmd == "cloud")
			return lmscal::cmd_cloud(sub_argc, sub_argv);
		if (cmd == "ground")
			return lmscal::cmd_ground(sub_argc, sub_argv);
	} catch (const std::exception &e) {
		std::fprintf(stderr, "lmscal: %s\n", e.what());
		return kExitInput;
	}
	std::fprintf(stderr, "lmscal: unknown command '%s' (see lmscal --help)\n", cmd.c_str());
	return kExitInput;
}
