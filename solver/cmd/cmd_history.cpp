// SPDX-License-Identifier: BSD-2-Clause
// cmd_history.cpp — `lmscal history`: the versions of one scanner, one line each.
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "frames.hpp"
#include "store.hpp"
#include "store_cmd.hpp"

namespace lmscal {

int cmd_history(int argc, char **argv)
{
	StoreCmd c;
	try {
		c = store_cmd_args(argc, argv, {}, {});
		if (!c.args.positional.empty())
			throw std::invalid_argument("unexpected argument '" + c.args.positional[0] + "'");
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "history");
	}
	try {
		const std::vector<int> versions = store_versions(c.dir, c.scanner);
		const int current = store_current(c.dir, c.scanner);
		if (versions.empty())
			throw std::runtime_error(store_scanner_dir(c.dir, c.scanner) + ": no versions stored");
		std::printf("%-7s %-27s %-8s %10s %10s %10s %10s %10s %10s  %-20s %s\n", "version",
			    "time", "status", "x_m", "y_m", "z_m", "alpha_deg", "beta_deg", "gamma_deg",
			    "supersedes", "solve");
		int bad_files = 0;
		for (int v : versions) {
			SolveResult r;
			try {
				r = store_load(c.dir, c.scanner, v);
			} catch (const std::runtime_error &e) {
				std::fprintf(stderr, "lmscal history: %s\n", e.what());
				bad_files++;
				continue;
			}
			std::string sup = store_version_label(r.supersedes);
			if (v == current)
				sup += std::string(sup.size() < 10 ? 10 - sup.size() : 0, ' ') + " current";
			// A van's joint solve: the id its scanners' versions share.
			std::printf("%-7s %-27s %-8s%s  %-20s %s\n", store_version_label(v).c_str(),
				    r.time_utc.c_str(), r.flagged ? "flagged" : "accepted",
				    pose_row(r.extrinsics.value, false).c_str(), sup.c_str(),
				    r.solve_id.empty() ? "-" : r.solve_id.c_str());
		}
		if (current != 0 && !std::binary_search(versions.begin(), versions.end(), current))
			throw std::runtime_error(store_scanner_dir(c.dir, c.scanner) + "/current: names " +
						 store_version_label(current) + ", which does not exist");
		if (bad_files)
			throw std::runtime_error(std::to_string(bad_files) + " unreadable version file(s)");
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "history");
	}
	return 0;
}

}  // namespace lmscal
