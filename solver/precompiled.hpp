// SPDX-License-Identifier: BSD-2-Clause
// precompiled.hpp — the third-party headers parsed by the solver's io,
// report and cmd layers and by its tests, compiled once per build into a
// precompiled header (Makefile, PCH): those of core plus nlohmann-json, the
// store's file format, whose header costs about three seconds per file.
//
// Each source still includes what it uses itself, so a build without the
// precompiled header (make PCH=) compiles the same.
#include "precompiled-core.hpp"

#include <nlohmann/json.hpp>
