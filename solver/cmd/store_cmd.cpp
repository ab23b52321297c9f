// SPDX-License-Identifier: BSD-2-Clause
// store_cmd.cpp — helpers of the store's reading subcommands.
#include "store_cmd.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "frames.hpp"
#include "report_text.hpp"
#include "store.hpp"

namespace lmscal {

// Common options; throws std::invalid_argument on bad usage.
StoreCmd store_cmd_args(int argc, char **argv, std::set<std::string> value_opts,
			std::set<std::string> flag_opts)
{
	value_opts.insert("--store");
	value_opts.insert("--scanner");
	StoreCmd c;
	c.args = cli_parse(argc, argv, value_opts, flag_opts);
	c.dir = c.args.get("--store");
	c.scanner = c.args.get("--scanner");
	if (c.dir.empty())
		throw std::invalid_argument("--store DIR is required");
	if (c.scanner.empty())
		throw std::invalid_argument("--scanner NAME is required");
	if (!store_scanner_name_ok(c.scanner))
		throw std::invalid_argument("--scanner '" + c.scanner + "': not of [a-z0-9_-]+");
	return c;
}

const char *const kStoreParamNames[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

void pose_values(const Pose &p, double v[6])
{
	v[0] = p.x_m;
	v[1] = p.y_m;
	v[2] = p.z_m;
	v[3] = p.alpha_deg;
	v[4] = p.beta_deg;
	v[5] = p.gamma_deg;
}

std::string pose_row(const Pose &p, bool sigma)
{
	double v[6];
	pose_values(p, v);
	std::string s;
	char b[64];
	for (int i = 0; i < 6; i++) {
		if (!sigma)
			std::snprintf(b, sizeof b, " %10s", fixed_text(i < 3 ? v[i] : wrap360(v[i]), 4).c_str());
		else if (i < 3)   // sigmas of translations in mm read better
			std::snprintf(b, sizeof b, " %10s", (fixed_text(v[i] * 1000.0, 2) + "mm").c_str());
		else
			std::snprintf(b, sizeof b, " %10s", fixed_text(v[i], 4).c_str());
		s += b;
	}
	return s;
}

int report_error(const std::exception &e, bool usage, const char *cmd)
{
	if (!usage)
		return cli_fail(cmd, e.what(), kExitError);
	const std::string u = std::string("usage: lmscal ") + cmd + " --store DIR --scanner NAME " +
			      (std::strcmp(cmd, "history") == 0 ? "" :
			       std::strcmp(cmd, "show") == 0   ? "[V] [--json]" :
								 "V1 V2 [--json]") + "\n";
	return cli_fail(cmd, e.what(), kExitUsage, u.c_str());
}

}  // namespace lmscal
