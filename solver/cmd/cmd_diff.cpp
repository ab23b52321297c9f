// SPDX-License-Identifier: BSD-2-Clause
// cmd_diff.cpp — `lmscal diff`: the extrinsics of two versions, their
// difference and its sigma.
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

int cmd_diff(int argc, char **argv)
{
	StoreCmd c;
	int v1 = 0, v2 = 0;
	try {
		c = store_cmd_args(argc, argv, {}, {"--json"});
		if (c.args.positional.size() != 2)
			throw std::invalid_argument("needs two versions");
		v1 = store_parse_version(c.args.positional[0]);
		v2 = store_parse_version(c.args.positional[1]);
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "diff");
	}
	try {
		const SolveResult a = store_load(c.dir, c.scanner, v1);
		const SolveResult b = store_load(c.dir, c.scanner, v2);
		double va[6], vb[6], sa[6], sb[6];
		pose_values(a.extrinsics.value, va);
		pose_values(b.extrinsics.value, vb);
		pose_values(a.extrinsics.sigma, sa);
		pose_values(b.extrinsics.sigma, sb);
		double d[6], s[6];
		for (int i = 0; i < 6; i++) {
			// Translations in mm; angles as the shorter way round.
			d[i] = i < 3 ? (vb[i] - va[i]) * 1000.0 : wrap180(vb[i] - va[i]);
			s[i] = std::sqrt(sa[i] * sa[i] + sb[i] * sb[i]) * (i < 3 ? 1000.0 : 1.0);
		}
		if (c.args.has("--json")) {
			nlohmann::json j;
			j["scanner"] = c.scanner;
			j["from"] = v1;
			j["to"] = v2;
			nlohmann::json dj, sj;
			for (int i = 0; i < 6; i++) {
				const std::string k = std::string(kStoreParamNames[i]) + (i < 3 ? "_mm" : "_deg");
				dj[k] = d[i];
				sj[k] = std::isfinite(s[i]) ? nlohmann::json(s[i]) : nlohmann::json(nullptr);
			}
			j["differences"] = dj;
			j["sigma"] = sj;
			std::printf("%s\n", j.dump().c_str());
			return 0;
		}
		std::printf("%s: scanner -> vehicle, %s (%s) -> %s (%s)\n", c.scanner.c_str(),
			    store_version_label(v1).c_str(), a.flagged ? "flagged" : "accepted",
			    store_version_label(v2).c_str(), b.flagged ? "flagged" : "accepted");
		std::printf("%-6s %12s %12s %12s %12s %8s\n", "param", store_version_label(v1).c_str(),
			    store_version_label(v2).c_str(), "difference", "sigma", "ratio");
		for (int i = 0; i < 6; i++) {
			const bool lin = i < 3;
			const std::string unit = lin ? " mm" : " deg";
			std::printf("%-6s %12s %12s %12s %12s %8s\n", kStoreParamNames[i],
				    (fixed_text(lin ? va[i] : wrap360(va[i]), 4) + (lin ? " m" : "")).c_str(),
				    (fixed_text(lin ? vb[i] : wrap360(vb[i]), 4) + (lin ? " m" : "")).c_str(),
				    (fixed_text(d[i], lin ? 2 : 4, true) + unit).c_str(),
				    (fixed_text(s[i], lin ? 2 : 4) + unit).c_str(),
				    s[i] > 0 ? fixed_text(std::fabs(d[i]) / s[i], 2).c_str() : "-");
		}
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "diff");
	}
	return 0;
}

}  // namespace lmscal
