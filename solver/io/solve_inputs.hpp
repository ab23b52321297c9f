// SPDX-License-Identifier: BSD-2-Clause
// solve_inputs.hpp — `lmscal solve` from its input files.  Each input is
// read once into a buffer that is both hashed (SHA-256, stored in the
// version's `inputs`) and parsed, so the hash describes exactly the bytes the
// solve used, even of a results log the daemon is appending to.
#pragma once

#include <string>
#include <vector>

#include "result.hpp"
#include "solve.hpp"
#include "survey.hpp"
#include "vehicle.hpp"

namespace lmscal {

struct SolveOptions {
	std::string vehicle_path;
	std::string scanner;
	std::vector<std::string> survey_paths;
	std::string spheres_path;    // exactly one of spheres_path, points_path
	std::string points_path;
	std::string match;           // --match value, empty when not given
	bool estimate_scale = false;
	CsvDialect csv;              // --csv-delimiter / --csv-decimal, for the survey CSV files
	std::string store_dir;       // --store: the empirical range from its history
};

// The extrinsics of the store's accepted versions of sc, oldest first, that
// were solved against sc's current vehicle-file window (vehicle.hpp).
// Unreadable versions are skipped with a warning.
std::vector<Pose> store_history(const std::string &dir, const ScannerConfig &sc,
				std::vector<std::string> *warnings);

// Every scanner of the vehicle file with usable fixes in the --spheres log,
// solved in one run against one survey (docs/design.md): each scanner's
// result as a single solve gives it, and the joint covariance of all their
// extrinsics (order: (scanner, parameter), m and degrees) through the
// shared vehicle frame and survey.
struct VanSolve {
	std::vector<SolveResult> results;
	std::vector<std::pair<std::string, std::string>> order;
	Eigen::MatrixXd covariance;
	std::string solve_id;
};
VanSolve solve_van_from_files(const SolveOptions &opt, std::vector<std::string> *warnings);

// The whole command from files.  Warnings (skipped log lines, merged fixes)
// are appended to warnings.  Throws InputError on bad input.
SolveResult solve_from_files(const SolveOptions &opt, std::vector<std::string> *warnings);

}  // namespace lmscal
