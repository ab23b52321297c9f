// SPDX-License-Identifier: BSD-2-Clause
// solver_asserts.hpp — the checks the solver's newer tests share: a number
// within an absolute or relative tolerance (named in the failure), a text
// containing a fragment, the message of an exception, and a temporary input
// file.  Include it after <cmocka.h>: it uses cmocka's print_error, fail
// and assert macros.
#pragma once

#include <cmath>
#include <string>

#include <unistd.h>

static inline void assert_near(double a, double b, double tol, const char *what)
{
	if (!(std::fabs(a - b) <= tol)) {
		print_error("%s: %.12g != %.12g (tol %g)\n", what, a, b, tol);
		fail();
	}
}

static inline void assert_rel(double got, double want, double rel, const char *what)
{
	if (!(std::fabs(got - want) <= rel * std::fabs(want))) {
		print_error("%s: %.6g vs %.6g (rel tol %g)\n", what, got, want, rel);
		fail();
	}
}

static inline void assert_contains(const std::string &s, const std::string &frag)
{
	if (s.find(frag) == std::string::npos) {
		print_error("'%s' does not contain '%s'\n", s.c_str(), frag.c_str());
		fail();
	}
}

template <typename F> static std::string error_of(F f)
{
	try {
		f();
	} catch (const std::exception &e) {
		return e.what();
	}
	return "(no error)";
}

// Writes text to a new file under /tmp and returns its path (the caller
// removes it).
static inline std::string write_temp(const std::string &text)
{
	char path[] = "/tmp/lmscal_test_XXXXXX";
	const int fd = mkstemp(path);
	assert_true(fd >= 0);
	assert_int_equal(write(fd, text.data(), text.size()), (ssize_t)text.size());
	close(fd);
	return path;
}
