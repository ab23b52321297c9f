// SPDX-License-Identifier: BSD-2-Clause
// survey_read.hpp — reading total-station files (survey.hpp) of any of the
// formats, recognised by content, and joining the files' points.
//
// A reader returns every record as the file has it, repeats included, and a
// point it cannot use (a value written as dashes, a polar block without its
// distance) as a record with `unusable` saying why: that is an error only
// if the calibration needs the point.  survey_merge() then joins repeated ids
// of all files: within the TS precision they become their mean (with a
// note), further apart the point is unusable, naming both places.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "network.hpp"
#include "survey.hpp"

namespace lmscal {

// Reads one file of any format; throws InputError naming file, line and field.
std::vector<SurveyPoint> survey_read(const std::string &path, double sphere_radius_m,
				     SurveyFormat *format_out = nullptr,
				     const CsvDialect &dialect = CsvDialect());
// The same from a string (tests); name is used in messages.  With raw, the
// polar readings (GSI polar blocks, polar CSV rows) are appended to *raw as
// readings of the network instead of being reduced to points; the points
// returned are those given as coordinates (docs/survey-formats.md).
std::vector<SurveyPoint> survey_parse(const std::string &name, const std::string &text,
				      double sphere_radius_m, SurveyFormat *format_out = nullptr,
				      const CsvDialect &dialect = CsvDialect(), RawSurvey *raw = nullptr);

// Cartesian CSV only (the --points file), same header rules; an id repeated
// with coordinates more than 1e-6 m apart is an error, an identical repeat
// is kept once.
std::vector<SurveyPoint> xyz_csv_parse(const std::string &name, const std::string &text,
				       const CsvDialect &dialect = CsvDialect());

// The tolerance for two measurements of one point with σ per axis each:
// 99 % of their distances are below it (√2·σ·√χ²₃(0.99) ≈ 4.76·σ).
double survey_repeat_tolerance_m(double ts_sigma_m);

// Joins the files' records by id.  Usable records of one id within
// same_tol_m of each other become their mean (a note in *notes when they were
// not identical); further apart, the point is kept with `unusable` naming
// both places and their distance.  Unusable records are dropped when the id
// has a usable one.
std::map<std::string, SurveyPoint> survey_merge(const std::vector<std::vector<SurveyPoint>> &files,
						double same_tol_m, std::vector<std::string> *notes);

// Reads a whole file into a string, refusing files over max_bytes (0: no
// limit); throws InputError naming it.
std::string read_text_file(const std::string &path, size_t max_bytes = 0);

}  // namespace lmscal
