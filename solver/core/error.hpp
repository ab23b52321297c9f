// SPDX-License-Identifier: BSD-2-Clause
// error.hpp — the solver's input error: a message already formatted as
// `FILE:LINE: field: message` (LINE 0 when the problem is the whole file).
// Thrown by the readers and by the computation for refused geometry; main
// turns it into exit code 1.  Not for programming errors.
#pragma once

#include <stdexcept>
#include <string>

namespace lmscal {

class InputError : public std::runtime_error {
public:
	explicit InputError(const std::string &msg) : std::runtime_error(msg) {}
};

// "FILE:LINE: field: message"; the field part is left out when empty.
inline std::string input_where(const std::string &file, long line,
			       const std::string &field, const std::string &msg)
{
	std::string s = file + ":" + std::to_string(line) + ": ";
	if (!field.empty())
		s += field + ": ";
	return s + msg;
}

[[noreturn]] inline void input_fail(const std::string &file, long line,
				    const std::string &field, const std::string &msg)
{
	throw InputError(input_where(file, line, field, msg));
}

}  // namespace lmscal
