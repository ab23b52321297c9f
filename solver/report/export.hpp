// SPDX-License-Identifier: BSD-2-Clause
// export.hpp — a stored version's extrinsics (scanner -> vehicle) in the
// formats other software reads: YAML, JSON, a 4×4 homogeneous matrix, a URDF
// <robot> with the two links and their fixed joint, and a ROS 2
// static_transform_publisher command line (named arguments, quaternion).
// The numbers come from the transform's own conversions (rigid.hpp): the
// matrix, roll-pitch-yaw and quaternion of p_vehicle = t + R·p_scanner.
#pragma once

#include <string>

#include "result.hpp"

namespace lmscal {

enum class ExportFormat { Yaml, Json, Matrix, Urdf, Ros };
// "yaml", "json", "matrix", "urdf", "ros"; throws std::invalid_argument.
ExportFormat export_format_parse(const std::string &name);
// The text of r's extrinsics in a format; frames name the parent (vehicle)
// and child (scanner) links/frames; throws std::invalid_argument on a name
// outside [A-Za-z0-9_./-] or when both are the same.  Ends with a newline.
std::string export_text(const SolveResult &r, ExportFormat f, const std::string &parent_frame,
			const std::string &child_frame);

}  // namespace lmscal
