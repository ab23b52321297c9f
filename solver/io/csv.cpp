// SPDX-License-Identifier: BSD-2-Clause
// csv.cpp — cartesian and polar survey CSV (see csv.hpp): the header, its
// synonyms and dialect, quoted fields and the polar reduction of docs/method.md §5.
#include "csv.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "error.hpp"
#include "frames.hpp"
#include "textio.hpp"

namespace lmscal {

namespace {

bool is_comment_or_blank(const std::string &l)
{
	const std::string t = text_trim(l);
	return t.empty() || t[0] == '#';
}

size_t header_index(const std::vector<std::string> &lines)
{
	size_t i = 0;
	while (i < lines.size() && is_comment_or_blank(lines[i]))
		++i;
	return i;
}

char header_delimiter(const std::string &line, const CsvDialect &d)
{
	if (d.delimiter)
		return d.delimiter;
	if (line.find('\t') != std::string::npos)
		return '\t';
	if (line.find(';') != std::string::npos)
		return ';';
	return ',';
}

DecimalMark decimal_mark(char delim, const CsvDialect &d)
{
	switch (d.decimal) {
	case CsvDialect::Decimal::Point: return DecimalMark::Point;
	case CsvDialect::Decimal::Comma: return DecimalMark::Comma;
	default: return delim == ',' ? DecimalMark::Point : DecimalMark::Either;
	}
}

// A header word as the table below spells it: lower case, blanks and '-' as
// '_', a unit in brackets at the end removed ("Easting (m)" -> "easting").
// A unit other than metres is refused rather than misread.
std::string column_key(const std::string &file, long line, const std::string &name)
{
	std::string s = text_lower(text_trim(name));
	const size_t open = s.find_first_of("([");
	if (open != std::string::npos && (s.back() == ')' || s.back() == ']')) {
		const std::string unit = text_trim(s.substr(open + 1, s.size() - open - 2));
		s = text_trim(s.substr(0, open));
		if (unit != "m" && unit != "metres" && unit != "meters" && unit != "metre" && unit != "meter")
			input_fail(file, line, "header", "column " + text_quote(name) +
				   " is not in metres; this reader takes metres only");
	}
	for (auto &c : s)
		if (c == ' ' || c == '-')
			c = '_';
	return s;
}

struct Header {
	char delim = ',';
	DecimalMark comma = DecimalMark::Point;
	std::vector<std::string> names;   // as written
	std::vector<std::string> keys;    // column_key()
	long line = 0;

	int col(const std::string &k) const
	{
		for (size_t i = 0; i < keys.size(); ++i)
			if (keys[i] == k)
				return (int)i;
		return -1;
	}
	// The one column of a role given by its synonyms; two columns of one
	// role are an error naming both.
	int role(const std::string &file, std::initializer_list<const char *> syn, const char *what) const
	{
		int found = -1;
		for (const char *k : syn) {
			const int c = col(k);
			if (c < 0)
				continue;
			if (found >= 0)
				input_fail(file, line, "header", std::string("columns ") + text_quote(names[found]) +
					   " and " + text_quote(names[c]) + " both give the " + what);
			found = c;
		}
		return found;
	}
	const std::string &name(int c) const { return names[(size_t)c]; }
};

const std::initializer_list<const char *> kIdWords = {"id", "name", "point", "point_id", "pointid",
						       "point_name", "pt", "pt_id", "pnt", "pno", "point_no",
						       "point_number"};
const std::initializer_list<const char *> kNorthWords = {"x", "x_m", "n", "north", "northing"};
const std::initializer_list<const char *> kEastWords = {"y", "y_m", "e", "east", "easting"};
const std::initializer_list<const char *> kUpWords = {"z", "z_m", "h", "height", "elevation", "elev",
						       "el", "up"};

Header read_header(const std::string &file, const std::vector<std::string> &lines, size_t at,
		   const CsvDialect &d)
{
	Header h;
	h.line = (long)at + 1;
	h.delim = header_delimiter(lines[at], d);
	h.comma = decimal_mark(h.delim, d);
	if (h.comma == DecimalMark::Comma && h.delim == ',')
		input_fail(file, h.line, "header", "a decimal comma needs another delimiter than ','");
	h.names = csv_split(file, h.line, lines[at], h.delim);
	for (size_t i = 0; i < h.names.size(); ++i) {
		if (h.names[i].empty())
			input_fail(file, h.line, "header", "empty column name (column " + std::to_string(i + 1) + ")");
		h.keys.push_back(column_key(file, h.line, h.names[i]));
		for (size_t j = 0; j < i; ++j)
			if (h.keys[i] == h.keys[j])
				input_fail(file, h.line, "header", "column " + text_quote(h.names[i]) + " twice");
	}
	return h;
}

// One data row: exactly as many fields as the header names, a non-empty id.
std::vector<std::string> data_row(const std::string &file, long ln, const std::string &line,
				  const Header &h, int cid, SurveyPoint *p)
{
	auto f = csv_split(file, ln, line, h.delim);
	if (f.size() != h.names.size())
		input_fail(file, ln, "", "expected " + std::to_string(h.names.size()) + " fields, found " +
			   std::to_string(f.size()) + (h.delim == '\t' ? " (tab-separated)" :
			   std::string(" (separated by '") + h.delim + "')"));
	p->file = file;
	p->line = ln;
	p->id = f[(size_t)cid];
	if (p->id.empty())
		input_fail(file, ln, h.name(cid), "empty point id");
	return f;
}

std::vector<SurveyPoint> parse_xyz_rows(const std::string &file, const std::vector<std::string> &lines,
					size_t first, const Header &h)
{
	const int cid = h.role(file, kIdWords, "point id");
	const int cx = h.role(file, kNorthWords, "north coordinate (x)");
	const int cy = h.role(file, kEastWords, "east coordinate (y)");
	const int cz = h.role(file, kUpWords, "height (z)");
	if (cid < 0 || cx < 0 || cy < 0 || cz < 0)
		input_fail(file, h.line, "header", "expected columns naming the id, north (x), east (y) and "
			   "height (z), e.g. id,x,y,z or Name,Easting,Northing,Elevation, in any order");
	std::vector<SurveyPoint> pts;
	for (size_t i = first; i < lines.size(); ++i) {
		const long ln = (long)i + 1;
		if (is_comment_or_blank(lines[i]))
			continue;
		SurveyPoint p;
		auto f = data_row(file, ln, lines[i], h, cid, &p);
		// One after the other: a message names the first bad column.
		const double x = text_number(file, ln, h.name(cx), f[(size_t)cx], h.comma);
		const double y = text_number(file, ln, h.name(cy), f[(size_t)cy], h.comma);
		const double z = text_number(file, ln, h.name(cz), f[(size_t)cz], h.comma);
		p.xyz_m = Eigen::Vector3d(x, y, z);
		pts.push_back(std::move(p));
	}
	return pts;
}

// docs/method.md §5: a polar observation from a station.
Eigen::Vector3d polar_to_xyz(const Eigen::Vector3d &station, double hi_m, double hz_rad, double zen_rad,
			     double dist_m)
{
	return Eigen::Vector3d(station.x() + dist_m * std::sin(zen_rad) * std::cos(hz_rad),
			       station.y() + dist_m * std::sin(zen_rad) * std::sin(hz_rad),
			       station.z() + hi_m + dist_m * std::cos(zen_rad));
}

bool parse_station_comment(const std::string &file, long ln, const std::string &line, DecimalMark comma,
			   Eigen::Vector3d *st, double *hi)
{
	const std::string t = text_trim(line);
	if (t.empty() || t[0] != '#')
		return false;
	std::istringstream in(t.substr(1));
	std::string word;
	in >> word;
	if (text_lower(word) != "station")
		return false;
	std::vector<std::string> v;
	while (in >> word)
		v.push_back(word);
	if (v.size() != 4)
		input_fail(file, ln, "station", "expected '# station X Y Z HI'");
	const double sx = text_number(file, ln, "station X", v[0], comma);
	const double sy = text_number(file, ln, "station Y", v[1], comma);
	const double sz = text_number(file, ln, "station Z", v[2], comma);
	*st = Eigen::Vector3d(sx, sy, sz);
	*hi = text_number(file, ln, "station HI", v[3], comma);
	return true;
}

// The set-up of a polar row when the rows are readings of the network:
// a new one whenever the `setup` value or the station changes.
struct PolarSetups {
	RawSurvey *raw = nullptr;
	std::string key;          // what identifies the current set-up
	int setup = -1;

	int at(const std::string &file, long ln, const std::string &setup_id, bool known,
	       const Eigen::Vector3d &station, double hi)
	{
		char k[160];
		std::snprintf(k, sizeof k, "|%d|%.6f|%.6f|%.6f|%.6f", known ? 1 : 0, station.x(), station.y(),
			      station.z(), hi);
		const std::string key_now = setup_id + k;
		if (setup < 0 || key_now != key) {
			RawSetup su;
			su.station_id = setup_id;
			su.file = file;
			su.line = ln;
			su.station_known = known;
			su.station_m = station;
			su.hi_m = hi;
			raw->setups.push_back(su);
			setup = (int)raw->setups.size() - 1;
			key = key_now;
		}
		return setup;
	}
};

std::vector<SurveyPoint> parse_polar_rows(const std::string &file, const std::vector<std::string> &lines,
					  size_t first, const Header &h, double sphere_radius_m, RawSurvey *raw)
{
	const int cid = h.role(file, kIdWords, "point id");
	const int chz = h.role(file, {"hz_gon", "hz_deg"}, "horizontal direction");
	const int cv = h.role(file, {"v_gon", "v_deg", "zenith_gon", "zenith_deg"}, "zenith angle");
	const int csd = h.col("sd_m");
	if (cid < 0 || chz < 0 || cv < 0 || csd < 0)
		input_fail(file, h.line, "header", "polar CSV needs id, hz_gon|hz_deg, v_gon|v_deg, sd_m");
	const double hz_scale = h.keys[(size_t)chz] == "hz_gon" ? kPi / 200.0 : kPi / 180.0;
	const double v_scale = h.keys[(size_t)cv].find("gon") != std::string::npos ? kPi / 200.0 : kPi / 180.0;
	const int cr0 = h.col("r0_m"), csph = h.col("sphere"), chr = h.col("hr_m");
	if (cr0 >= 0 && csph >= 0)
		input_fail(file, h.line, "header", "give either r0_m or sphere, not both");
	const int csetup = h.col("setup");
	if (csetup >= 0 && !raw)
		input_fail(file, h.line, "setup", "a polar CSV with set-ups is read as raw readings only");
	const int csx = h.col("stn_x"), csy = h.col("stn_y"), csz = h.col("stn_z"), chi = h.col("hi_m");
	const int nxyz = (csx >= 0) + (csy >= 0) + (csz >= 0);
	// With set-ups, the instrument height alone is fine (a free station).
	if ((nxyz != 0 && (nxyz != 3 || chi < 0)) || (nxyz == 0 && chi >= 0 && csetup < 0))
		input_fail(file, h.line, "header", "station columns need all of stn_x, stn_y, stn_z, hi_m");
	Eigen::Vector3d station = Eigen::Vector3d::Zero();
	double hi = 0;
	bool station_given = false;
	for (size_t i = 0; i < first; ++i)
		station_given |= parse_station_comment(file, (long)i + 1, lines[i], h.comma, &station, &hi);
	PolarSetups setups;
	setups.raw = raw;
	std::vector<SurveyPoint> pts;
	for (size_t i = first; i < lines.size(); ++i) {
		const long ln = (long)i + 1;
		if (parse_station_comment(file, ln, lines[i], h.comma, &station, &hi)) {
			station_given = true;
			continue;
		}
		if (is_comment_or_blank(lines[i]))
			continue;
		SurveyPoint p;
		auto f = data_row(file, ln, lines[i], h, cid, &p);
		auto num = [&](int c) { return text_number(file, ln, h.name(c), f[(size_t)c], h.comma); };
		const double hz = num(chz) * hz_scale;
		const double zen = num(cv) * v_scale;
		const double sd = num(csd);
		if (sd < 0 || (raw && sd == 0))
			input_fail(file, ln, h.name(csd), raw ? "slope distance not positive" : "negative slope distance");
		// Face II (zenith beyond 180°) is a reading of the network; a
		// point reduced on its own takes face I.
		if (raw ? (zen <= 0 || zen >= 2 * kPi) : (zen < 0 || zen > kPi))
			input_fail(file, ln, h.name(cv), raw ? "zenith angle outside 0..360 degrees"
							     : "zenith angle outside 0..180 degrees");
		double r0 = 0;
		if (cr0 >= 0)
			r0 = num(cr0);
		if (csph >= 0) {
			const std::string s = text_lower(f[(size_t)csph]);
			if (s == "1" || s == "yes" || s == "true")
				r0 = sphere_radius_m;
			else if (!(s == "0" || s == "no" || s == "false" || s.empty()))
				input_fail(file, ln, "sphere", text_quote(f[(size_t)csph]) + " is not 1/0/yes/no");
		}
		const double hr = chr >= 0 ? num(chr) : 0.0;
		Eigen::Vector3d st = station;
		double h_i = hi;
		bool known = station_given;
		if (nxyz == 3) {
			const double sx = num(csx), sy = num(csy), sz = num(csz);
			st = Eigen::Vector3d(sx, sy, sz);
			known = true;
		}
		if (chi >= 0)
			h_i = num(chi);
		if (raw) {
			std::string setup_id;
			if (csetup >= 0) {
				setup_id = f[(size_t)csetup];
				if (setup_id.empty())
					input_fail(file, ln, h.name(csetup), "empty set-up id");
			}
			const int su = setups.at(file, ln, setup_id, known, st, h_i);
			const ObsKind kinds[3] = {ObsKind::Hz, ObsKind::V, ObsKind::Sd};
			const double values[3] = {hz, zen, sd};
			for (int k = 0; k < 3; ++k) {
				RawObs o;
				o.file = file;
				o.line = ln;
				o.setup = su;
				o.point = p.id;
				o.kind = kinds[k];
				o.value = k == 0 ? std::fmod(std::fmod(values[k], 2 * kPi) + 2 * kPi, 2 * kPi) : values[k];
				o.hr_m = hr;
				o.r0_m = k == 2 ? r0 : 0.0;
				raw->obs.push_back(o);
			}
			continue;
		}
		p.xyz_m = polar_to_xyz(st, h_i, hz, zen, sd + r0) - Eigen::Vector3d(0, 0, hr);
		pts.push_back(std::move(p));
	}
	return pts;
}

}  // namespace

std::vector<std::string> csv_split(const std::string &file, long line, const std::string &text, char delim)
{
	std::vector<std::string> out;
	std::string cur;
	size_t i = 0;
	for (;;) {
		// Leading blanks before a quote are allowed (", "x"").
		size_t j = i;
		while (j < text.size() && (text[j] == ' ' || (text[j] == '\t' && delim != '\t')))
			++j;
		if (j < text.size() && text[j] == '"') {
			const size_t open = j;
			for (++j;; ++j) {
				if (j >= text.size())
					input_fail(file, line, "column " + std::to_string(open + 1),
						   "quote not closed on this line");
				if (text[j] == '"') {
					if (j + 1 < text.size() && text[j + 1] == '"') {
						cur += '"';
						++j;
						continue;
					}
					break;
				}
				cur += text[j];
			}
			++j;
			while (j < text.size() && text[j] != delim) {
				if (!std::isspace((unsigned char)text[j]))
					input_fail(file, line, "column " + std::to_string(j + 1),
						   "text after a closing quote");
				++j;
			}
			out.push_back(cur);
		} else {
			while (j < text.size() && text[j] != delim)
				cur += text[j++];
			out.push_back(text_trim(cur));
		}
		cur.clear();
		if (j >= text.size())
			break;
		i = j + 1;
	}
	return out;
}

CsvKind csv_kind(const std::vector<std::string> &lines, const CsvDialect &dialect)
{
	const size_t at = header_index(lines);
	if (at == lines.size())
		return CsvKind::NotCsv;
	Header h;
	try {
		h = read_header("", lines, at, dialect);
	} catch (const InputError &) {
		return CsvKind::NotCsv;
	}
	if (h.col("hz_gon") >= 0 || h.col("hz_deg") >= 0)
		return CsvKind::Polar;
	for (const char *k : kIdWords)
		if (h.col(k) >= 0)
			return CsvKind::Cartesian;
	return CsvKind::NotCsv;
}

std::vector<SurveyPoint> csv_parse(const std::string &file, const std::vector<std::string> &lines,
				   const CsvDialect &dialect, double sphere_radius_m, RawSurvey *raw)
{
	const size_t at = header_index(lines);
	if (at == lines.size())
		input_fail(file, 0, "", "no data (empty or only comments)");
	const Header h = read_header(file, lines, at, dialect);
	std::vector<SurveyPoint> pts;
	if (h.col("hz_gon") >= 0 || h.col("hz_deg") >= 0)
		pts = parse_polar_rows(file, lines, at + 1, h, sphere_radius_m, raw);
	else
		pts = parse_xyz_rows(file, lines, at + 1, h);
	if (pts.empty() && (!raw || raw->obs.empty()))
		input_fail(file, 0, "", "no points after the header");
	return pts;
}

}  // namespace lmscal
