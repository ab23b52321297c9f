// SPDX-License-Identifier: BSD-2-Clause
// cli.cpp — the option parser of the subcommands.
#include "cli.hpp"

#include <cstdio>
#include <stdexcept>

namespace lmscal {

CliArgs cli_parse(int argc, char **argv, const std::set<std::string> &value_opts,
		  const std::set<std::string> &flag_opts, const std::set<std::string> &multi_opts)
{
	CliArgs a;
	for (int i = 0; i < argc; i++) {
		const std::string w = argv[i];
		if (w.size() > 2 && w.compare(0, 2, "--") == 0) {
			std::string name = w, value;
			bool inline_value = false;
			const size_t eq = w.find('=');
			if (eq != std::string::npos) {
				name = w.substr(0, eq);
				value = w.substr(eq + 1);
				inline_value = true;
			}
			if (value_opts.count(name) || multi_opts.count(name)) {
				if (!inline_value) {
					if (i + 1 >= argc)
						throw CliError(CliError::NeedsValue, name, name + " needs a value");
					value = argv[++i];
				}
				if (multi_opts.count(name)) {
					a.multi[name].push_back(value);
				} else {
					if (a.opts.count(name))
						throw CliError(CliError::Twice, name, name + " given twice");
					a.opts[name] = value;
				}
			} else if (flag_opts.count(name) && !inline_value) {
				a.flags.insert(name);
			} else {
				throw CliError(CliError::Unknown, w, "unknown option " + w);
			}
		} else {
			a.positional.push_back(w);
		}
	}
	return a;
}

int cli_fail(const char *cmd, const char *msg, int code, const char *usage)
{
	std::fprintf(stderr, "lmscal %s: %s\n", cmd, msg);
	if (usage)
		std::fputs(usage, stderr);
	return code;
}

}  // namespace lmscal
