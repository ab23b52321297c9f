// SPDX-License-Identifier: BSD-2-Clause
// cmd_export.cpp — `lmscal export`: a stored version's extrinsics in the
// formats other software reads (export.hpp).
#include "commands.hpp"

#include <cstdio>
#include <stdexcept>

#include "export.hpp"
#include "store.hpp"

namespace lmscal {

int cmd_export(int argc, char **argv)
{
	static const char kUsage[] =
		"usage: lmscal export --store DIR --scanner NAME [V] [--format yaml|json|matrix|urdf|ros]\n"
		"                     [--parent FRAME] [--child FRAME]\n";
	CliArgs a;
	ExportFormat fmt = ExportFormat::Yaml;
	std::string dir, scanner;
	try {
		a = cli_parse(argc, argv, {"--store", "--scanner", "--format", "--parent", "--child"}, {});
		dir = a.get("--store");
		scanner = a.get("--scanner");
		if (dir.empty() || scanner.empty())
			throw std::invalid_argument("--store DIR and --scanner NAME are required");
		if (!store_scanner_name_ok(scanner))
			throw std::invalid_argument("--scanner '" + scanner + "': not of [a-z0-9_-]+");
		if (a.positional.size() > 1)
			throw std::invalid_argument("at most one version");
		if (!a.positional.empty())
			store_parse_version(a.positional[0]);
		if (a.has("--format"))
			fmt = export_format_parse(a.get("--format"));
	} catch (const std::invalid_argument &e) {
		return cli_fail("export", e.what(), kExitUsage, kUsage);
	}
	try {
		const int v = store_resolve(dir, scanner, a.positional.empty() ? nullptr : &a.positional[0]);
		const SolveResult r = store_load(dir, scanner, v);
		const std::string text = export_text(r, fmt, a.get("--parent", "vehicle"), a.get("--child", scanner));
		if (r.flagged)
			std::fprintf(stderr, "lmscal export: warning: %s of %s is flagged (failed checks)\n",
				     store_version_label(v).c_str(), scanner.c_str());
		std::fwrite(text.data(), 1, text.size(), stdout);
	} catch (const std::invalid_argument &e) {
		return cli_fail("export", e.what(), kExitUsage, kUsage);
	} catch (const std::runtime_error &e) {
		return cli_fail("export", e.what(), kExitError);
	}
	return 0;
}

}  // namespace lmscal
