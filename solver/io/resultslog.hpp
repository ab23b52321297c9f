// SPDX-License-Identifier: BSD-2-Clause
// resultslog.hpp — the daemon's results log (JSON Lines, docs/design.md) read for
// one scanner: its sphere fixes, last record per id, then fixes of the same
// sphere under several ids (a reconnection or restart renumbers) merged.
//
// Rules: a torn or unparseable LAST line is skipped with a warning (the
// daemon may have been killed mid-write); an unparseable line elsewhere is an
// InputError naming the line.  A sphere record missing a field or with a
// wrong type is an error naming line and field; a field written as null
// makes that fix unusable (skipped with a warning), not the log.  A fix whose last state is
// not locked/update/final is skipped with a warning; quality "poor" is used
// with a warning.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct SphereFix {
	std::string id;                     // the daemon's id, as text
	std::vector<std::string> ids;       // every id merged into this fix (first = id)
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();    // scanner frame
	Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();  // standard errors
	double r_m = 0, s_m = 0, rms_m = 0, points = 0;
	long scans = 0, first_scan = 0, last_scan = 0;
	std::string quality, state, time;
	std::string end;                    // of a final record: absent, shutdown, moved ("" none)
	std::string first_time;             // time of the id's first record (its lock)
	long line = 0;
	std::string null_field;             // a field written as null: the fix is not usable
};

// Reads the fixes of scanner from path (not yet merged).  Warnings are
// appended as complete lines.
std::vector<SphereFix> spheres_read(const std::string &path, const std::string &scanner,
				    std::vector<std::string> *warnings);
// Same from text (tests).
std::vector<SphereFix> spheres_parse(const std::string &name, const std::string &text,
				     const std::string &scanner, std::vector<std::string> *warnings);

// Merges fixes that are the same sphere: distance < 3·sqrt(σa² + σb²) + 2 mm
// with σ the 3D standard error (norm of the sigma vector); merged values are
// inverse-variance weighted per axis.  A fix that ended `moved` is never
// merged: it is one position of a sphere that was then moved, and a later
// fix within that distance (its new position, the one a survey after the
// move saw) replaces it, with a warning.
std::vector<SphereFix> spheres_merge(const std::vector<SphereFix> &fixes,
				     std::vector<std::string> *warnings);

}  // namespace lmscal
