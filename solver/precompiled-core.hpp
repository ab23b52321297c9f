// SPDX-License-Identifier: BSD-2-Clause
// precompiled-core.hpp — the third-party headers that every file of
// solver/core parses, compiled once per build into a precompiled header
// (Makefile, PCH).  Eigen's headers alone take about two seconds to parse in
// each translation unit, several times the file's own code.
//
// Only what core may use: the C++ library and Eigen.  Each source still
// includes what it uses itself, so a build without the precompiled header
// (make PCH=) compiles the same.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
