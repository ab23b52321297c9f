// cloud.hpp — the `lmscal cloud` and `lmscal ground` subcommands.
//
// cmd_cloud turns raw device->host CoLa-B recordings of one or more scanners
// into a single binary PLY point cloud in the vehicle frame; cmd_ground checks,
// on a parked van, that every scanner's view of the ground agrees with the
// common ground plane (height offset and tilt).  Both take argv after the
// subcommand word and return the process exit code (0 ok, 1 bad input,
// 3 ground check flagged a scanner).
#pragma once

namespace lmscal {

int cmd_cloud(int argc, char **argv);
int cmd_ground(int argc, char **argv);

}  // namespace lmscal
