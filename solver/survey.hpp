// survey.hpp — total-station files (docs: SURVEY-FORMATS.md, METHOD.md §5),
// recognised by content, into points of the TS frame (x north, y east, z up).
//
// Cartesian CSV: a header naming `id`, `x`, `y`, `z` (or `x_m`, `y_m`, `z_m`)
// in any order, other columns ignored; delimiter comma, semicolon or tab
// (taken from the header); `#` comment lines; ids are strings.
//
// Polar CSV: a header naming `id`, a horizontal direction `hz_gon` or
// `hz_deg` (clockwise from x), a zenith angle `v_gon`/`v_deg` (also
// `zenith_gon`/`zenith_deg`) and the slope distance `sd_m`; optionally
// `r0_m` (added to the distance, METHOD.md §5) or `sphere` (1/0, yes/no:
// r0 = the vehicle's sphere radius when set) and the station per row as
// `stn_x`, `stn_y`, `stn_z`, `hi_m` (all four).  Without station columns the
// station is the last comment line `# station X Y Z HI` above the row, or the
// origin with HI 0 (a station-centred file).
//
// Leica GSI-8 / GSI-16: one block per line.  A block with WI 11 and
// 81/82/83 is a point (x = northing 82, y = easting 81, z = height 83); one
// with 11, 21, 22, 31 and no coordinates is reduced from the last station
// (84/85/86 and 88 of an earlier or the same block; the origin when none),
// with the reflector height 87 subtracted and r0 = 0.  Unknown word indices
// are skipped.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace lmscal {

struct SurveyPoint {
	std::string id;
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
	std::string file;
	long line = 0;
};

enum class SurveyFormat { Csv, PolarCsv, Gsi };

// Reads one file of any of the three formats; throws InputError naming file,
// line and field.  Repeating an id inside the file with coordinates that differ
// by more than 1e-6 m is an error; an identical repeat is kept once.
std::vector<SurveyPoint> survey_read(const std::string &path, double sphere_radius_m,
				     SurveyFormat *format_out = nullptr);
// The same from a string (tests); name is used in messages.
std::vector<SurveyPoint> survey_parse(const std::string &name, const std::string &text,
				      double sphere_radius_m, SurveyFormat *format_out = nullptr);

// Cartesian CSV only (the --points file); same rules.
std::vector<SurveyPoint> xyz_csv_parse(const std::string &name, const std::string &text);

// Merges several files' points by id; the same id with coordinates differing
// by more than 1e-6 m is an InputError naming both places.
std::map<std::string, SurveyPoint> survey_merge(const std::vector<std::vector<SurveyPoint>> &files);

// Parses one Leica GSI word's value (exposed for tests): length words in
// metres, angle words in radians.  Throws InputError on a malformed word.
struct GsiWord {
	int wi = 0;
	char units = '.';
	std::string data;      // without sign
	bool negative = false;
};
GsiWord gsi_split_word(const std::string &file, long line, const std::string &word, bool gsi16);
double gsi_length_m(const std::string &file, long line, const GsiWord &w);
double gsi_angle_rad(const std::string &file, long line, const GsiWord &w);

// Reads a whole file into a string; throws InputError naming it.
std::string read_text_file(const std::string &path);

}  // namespace lmscal
