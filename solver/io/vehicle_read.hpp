// SPDX-License-Identifier: BSD-2-Clause
// vehicle_read.hpp — vehicle.yaml (its keys: vehicle.hpp) read and
// validated into a VehicleConfig.
#pragma once

#include <string>

#include "vehicle.hpp"

namespace lmscal {

// Reads and validates path; throws InputError (`FILE:LINE:COL: field: message`).
VehicleConfig vehicle_load(const std::string &path);
// The same from the file's bytes; path is used in messages.
VehicleConfig vehicle_parse(const std::string &path, const std::string &text);
// A site file (`lmscal plan --site`): the keys of the vehicle file's `site:`
// block at top level; errors as vehicle_load's.
SiteConfig site_load(const std::string &path);
SiteConfig site_parse(const std::string &path, const std::string &text);

}  // namespace lmscal
