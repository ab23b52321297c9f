// SPDX-License-Identifier: BSD-2-Clause
// cmd_repeat.cpp — `lmscal repeat`: repeatability of stored versions or of
// the runs in a CSV file.
#include "commands.hpp"

#include <cstdio>
#include <set>
#include <stdexcept>

#include "repeat.hpp"
#include "repeat_csv.hpp"
#include "repeat_report.hpp"
#include "report_html.hpp"
#include "store.hpp"

namespace lmscal {

int cmd_repeat(int argc, char **argv)
{
	static const char kUsage[] =
		"usage: lmscal repeat (--store DIR --scanner NAME V1 V2 ... | --runs FILE.csv)\n"
		"                     [--json] [--report FILE.html]\n";
	CliArgs a;
	try {
		a = cli_parse(argc, argv, {"--store", "--scanner", "--runs", "--report"}, {"--json"});
		const bool from_store = a.has("--store") || a.has("--scanner");
		if (from_store == a.has("--runs"))
			throw std::invalid_argument("give either --store DIR --scanner NAME V1 V2 ... or --runs FILE.csv");
		if (from_store) {
			if (!a.has("--store") || !a.has("--scanner"))
				throw std::invalid_argument("--store DIR and --scanner NAME go together");
			if (!store_scanner_name_ok(a.get("--scanner")))
				throw std::invalid_argument("--scanner '" + a.get("--scanner") + "': not of [a-z0-9_-]+");
			if (a.positional.size() < 2)
				throw std::invalid_argument("name at least two versions");
			for (const std::string &v : a.positional)
				store_parse_version(v);
		} else if (!a.positional.empty()) {
			throw std::invalid_argument("unexpected argument '" + a.positional[0] + "'");
		}
	} catch (const std::invalid_argument &e) {
		return cli_fail("repeat", e.what(), kExitUsage, kUsage);
	}
	try {
		std::vector<RepeatRun> runs;
		std::string title;
		if (a.has("--runs")) {
			runs = repeat_read_csv(a.get("--runs"));
			title = a.get("--runs");
		} else {
			const std::string dir = a.get("--store"), scanner = a.get("--scanner");
			title = "scanner " + scanner;
			std::set<int> seen;
			for (const std::string &vs : a.positional) {
				const int v = store_parse_version(vs);
				if (!seen.insert(v).second)
					throw std::runtime_error(store_version_label(v) + " named twice");
				const SolveResult r = store_load(dir, scanner, v);
				if (r.flagged)
					std::fprintf(stderr, "lmscal repeat: warning: %s is flagged (failed checks)\n",
						     store_version_label(v).c_str());
				runs.push_back({store_version_label(v), r.extrinsics.value});
			}
		}
		if (runs.size() < 2)
			throw std::runtime_error((a.has("--runs") ? a.get("--runs") + ": " : std::string()) +
						 "repeatability needs at least 2 runs, got " +
						 std::to_string(runs.size()));
		const RepeatSummary s = repeat_compute(runs);
		if (a.has("--report"))
			report_html_repeat_write(a.get("--report"), s, title);
		if (a.has("--json"))
			std::printf("%s\n", repeat_json(s).dump().c_str());
		else
			std::fputs(repeat_text(s).c_str(), stdout);
	} catch (const std::runtime_error &e) {
		return cli_fail("repeat", e.what(), kExitError);
	} catch (const std::invalid_argument &e) {
		return cli_fail("repeat", e.what(), kExitError);
	}
	return 0;
}

}  // namespace lmscal
