// SPDX-License-Identifier: BSD-2-Clause
// run_command.hpp — runs an lmscal subcommand (cmd_export, cmd_repeat, …)
// in-process with its standard output captured, for the solver's unit tests.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <unistd.h>

// Calls fn(argc, argv) with args as argv (NULL-terminated, like main's);
// what it prints on stdout goes to *out, or is discarded when out is null.
// Returns fn's exit code.
static inline int run_command(int (*fn)(int, char **), std::vector<std::string> args,
			      std::string *out)
{
	std::vector<char *> argv;
	for (std::string &a : args)
		argv.push_back(&a[0]);
	argv.push_back(nullptr);
	std::fflush(stdout);
	char path[] = "/tmp/lmscal_test_stdout_XXXXXX";
	const int fd = mkstemp(path);
	if (fd < 0) {
		std::perror("run_command: mkstemp");
		std::abort();
	}
	const int saved = dup(STDOUT_FILENO);
	dup2(fd, STDOUT_FILENO);
	const int rc = fn((int)args.size(), argv.data());
	std::fflush(stdout);
	dup2(saved, STDOUT_FILENO);
	close(saved);
	if (out) {
		out->clear();
		lseek(fd, 0, SEEK_SET);
		char buf[4096];
		ssize_t n;
		while ((n = read(fd, buf, sizeof buf)) > 0)
			out->append(buf, (size_t)n);
	}
	close(fd);
	unlink(path);
	return rc;
}
