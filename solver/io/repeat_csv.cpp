// SPDX-License-Identifier: BSD-2-Clause
// repeat_csv.cpp — the runs CSV of `lmscal repeat --runs`.
#include "repeat_csv.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "error.hpp"

namespace lmscal {

namespace {

const char *const kParam[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

std::string trim(const std::string &s)
{
	size_t a = 0, b = s.size();
	while (a < b && (s[a] == ' ' || s[a] == '\t'))
		a++;
	while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r'))
		b--;
	return s.substr(a, b - a);
}

std::vector<std::string> split_commas(const std::string &line)
{
	std::vector<std::string> out;
	size_t start = 0;
	for (;;) {
		const size_t c = line.find(',', start);
		out.push_back(trim(line.substr(start, c == std::string::npos ? std::string::npos : c - start)));
		if (c == std::string::npos)
			break;
		start = c + 1;
	}
	return out;
}

}  // namespace

std::vector<RepeatRun> repeat_read_csv(const std::string &path)
{
	errno = 0;
	std::ifstream in(path, std::ios::binary);
	if (!in)
		input_fail(path, 0, "", errno ? std::strerror(errno) : "cannot open");
	std::string line;
	long lineno = 0;
	std::map<std::string, size_t> col;   // column name -> index
	size_t ncols = 0;
	std::vector<RepeatRun> runs;
	std::set<std::string> names;
	while (std::getline(in, line)) {
		lineno++;
		if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
			line.erase(0, 3);   // UTF-8 byte order mark from spreadsheet exports
		const std::string t = trim(line);
		if (t.empty() || t[0] == '#')
			continue;
		const std::vector<std::string> f = split_commas(t);
		if (col.empty()) {
			for (size_t i = 0; i < f.size(); i++) {
				std::string name = f[i];
				for (char &c : name)
					c = (char)std::tolower((unsigned char)c);
				static const std::set<std::string> known = {"run", "x", "y", "z",
									    "alpha", "beta", "gamma"};
				if (!known.count(name))
					input_fail(path, lineno, "header",
						   "unknown column '" + f[i] + "' (want run,x,y,z,alpha,beta,gamma)");
				if (col.count(name))
					input_fail(path, lineno, "header", "column '" + name + "' twice");
				col[name] = i;
			}
			for (const char *need : {"run", "x", "y", "z", "alpha", "beta", "gamma"})
				if (!col.count(need))
					input_fail(path, lineno, "header",
						   std::string("missing column '") + need +
							   "' (header run,x,y,z,alpha,beta,gamma required)");
			ncols = f.size();
			continue;
		}
		if (f.size() != ncols)
			input_fail(path, lineno, "", std::to_string(f.size()) + " fields, header has " +
							     std::to_string(ncols));
		RepeatRun r;
		r.name = f[col["run"]];
		if (r.name.empty())
			input_fail(path, lineno, "run", "empty");
		if (!names.insert(r.name).second)
			input_fail(path, lineno, "run", "'" + r.name + "' appears twice");
		double v[6];
		for (int k = 0; k < 6; k++) {
			const std::string &s = f[col[kParam[k]]];
			char *end = nullptr;
			errno = 0;
			v[k] = std::strtod(s.c_str(), &end);
			if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v[k]))
				input_fail(path, lineno, kParam[k], "'" + s + "' is not a number");
		}
		r.pose.x_m = v[0];
		r.pose.y_m = v[1];
		r.pose.z_m = v[2];
		r.pose.alpha_deg = v[3];
		r.pose.beta_deg = v[4];
		r.pose.gamma_deg = v[5];
		runs.push_back(r);
	}
	if (in.bad())
		input_fail(path, lineno, "", "read error");
	if (col.empty())
		input_fail(path, lineno, "header", "no header run,x,y,z,alpha,beta,gamma");
	return runs;
}

}  // namespace lmscal
