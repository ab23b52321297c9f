// survey.cpp — the total-station readers: cartesian CSV, polar CSV (reduced
// with METHOD.md §5) and Leica GSI-8/16, all recognised by content.
#include "survey.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "frames.hpp"

namespace lmscal {

namespace {

constexpr double kSameTol_m = 1e-6;   // "the same point" in two places
constexpr double kFoot_m = 0.3048;    // international foot, GSI units 1 and 7

std::string trim(const std::string &s)
{
	size_t a = 0, b = s.size();
	while (a < b && std::isspace((unsigned char)s[a]))
		++a;
	while (b > a && std::isspace((unsigned char)s[b - 1]))
		--b;
	return s.substr(a, b - a);
}

std::string lower(std::string s)
{
	for (auto &c : s)
		c = (char)std::tolower((unsigned char)c);
	return s;
}

std::vector<std::string> split_lines(const std::string &text)
{
	std::vector<std::string> lines;
	std::string cur;
	for (char c : text) {
		if (c == '\n') {
			if (!cur.empty() && cur.back() == '\r')
				cur.pop_back();
			lines.push_back(cur);
			cur.clear();
		} else {
			cur += c;
		}
	}
	if (!cur.empty()) {
		if (cur.back() == '\r')
			cur.pop_back();
		lines.push_back(cur);
	}
	return lines;
}

std::vector<std::string> split_fields(const std::string &line, char delim)
{
	std::vector<std::string> out;
	std::string cur;
	for (char c : line) {
		if (c == delim) {
			out.push_back(cur);
			cur.clear();
		} else {
			cur += c;
		}
	}
	out.push_back(cur);
	for (auto &f : out) {
		f = trim(f);
		if (f.size() >= 2 && f.front() == '"' && f.back() == '"')
			f = f.substr(1, f.size() - 2);
	}
	return out;
}

double parse_number(const std::string &file, long line, const std::string &field, const std::string &s)
{
	if (s.empty())
		input_fail(file, line, field, "empty, expected a number");
	const char *p = s.c_str();
	char *end = nullptr;
	errno = 0;
	double v = std::strtod(p, &end);
	if (end == p || *end != '\0' || errno == ERANGE || !std::isfinite(v))
		input_fail(file, line, field, "'" + s + "' is not a finite number");
	return v;
}

// The points of one file with an index by id, so that a long file stays linear.
struct PointList {
	std::vector<SurveyPoint> pts;
	std::map<std::string, size_t> index;
};

void add_point(PointList &list, SurveyPoint p)
{
	auto it = list.index.find(p.id);
	if (it != list.index.end()) {
		const SurveyPoint &q = list.pts[it->second];
		if ((q.xyz_m - p.xyz_m).norm() > kSameTol_m)
			input_fail(p.file, p.line, "id",
				   "point '" + p.id + "' repeated with different coordinates (first at " +
				   q.file + ":" + std::to_string(q.line) + ")");
		return;
	}
	list.index[p.id] = list.pts.size();
	list.pts.push_back(std::move(p));
}

bool is_comment_or_blank(const std::string &l)
{
	std::string t = trim(l);
	return t.empty() || t[0] == '#';
}

struct Header {
	char delim = ',';
	std::vector<std::string> names;   // lower-case
	long line = 0;

	int col(const std::string &n) const
	{
		for (size_t i = 0; i < names.size(); ++i)
			if (names[i] == n)
				return (int)i;
		return -1;
	}
	int col_any(std::initializer_list<const char *> ns, std::string *which) const
	{
		for (const char *n : ns) {
			int c = col(n);
			if (c >= 0) {
				if (which)
					*which = n;
				return c;
			}
		}
		return -1;
	}
};

Header read_header(const std::string &file, const std::string &line, long lineno)
{
	Header h;
	h.line = lineno;
	if (line.find('\t') != std::string::npos)
		h.delim = '\t';
	else if (line.find(';') != std::string::npos)
		h.delim = ';';
	else
		h.delim = ',';
	for (auto &n : split_fields(line, h.delim))
		h.names.push_back(lower(n));
	for (size_t i = 0; i < h.names.size(); ++i) {
		if (h.names[i].empty())
			input_fail(file, lineno, "header", "empty column name (column " +
				   std::to_string(i + 1) + ")");
		for (size_t j = 0; j < i; ++j)
			if (h.names[i] == h.names[j])
				input_fail(file, lineno, "header", "column '" + h.names[i] + "' twice");
	}
	return h;
}

// One data row of a CSV with a named header: its fields, exactly as many
// as the header names, and *p started with the row's place and its id,
// which must not be empty.
std::vector<std::string> data_row(const std::string &file, long ln, const std::string &line,
				  const Header &h, size_t cid, SurveyPoint *p)
{
	auto f = split_fields(line, h.delim);
	if (f.size() != h.names.size())
		input_fail(file, ln, "", "expected " + std::to_string(h.names.size()) +
			   " fields, found " + std::to_string(f.size()));
	p->file = file;
	p->line = ln;
	p->id = f[cid];
	if (p->id.empty())
		input_fail(file, ln, "id", "empty");
	return f;
}

bool looks_gsi(const std::string &first)
{
	std::string t = trim(first);
	if (!t.empty() && t[0] == '*')
		return true;
	// A GSI-8 word: 2-3 digit WI, 4 info chars, sign, 8 data chars.
	size_t sp = t.find(' ');
	std::string w = t.substr(0, sp);
	if (w.size() != 15 && w.size() != 16)
		return false;
	size_t wi = w.size() - 13;
	for (size_t i = 0; i < wi; ++i)
		if (!std::isdigit((unsigned char)w[i]))
			return false;
	return w[wi + 4] == '+' || w[wi + 4] == '-';
}

// Cartesian rows after the header.
std::vector<SurveyPoint> parse_xyz_rows(const std::string &file, const std::vector<std::string> &lines,
					size_t first, const Header &h)
{
	std::string wx, wy, wz;
	int cid = h.col("id");
	int cx = h.col_any({"x", "x_m"}, &wx), cy = h.col_any({"y", "y_m"}, &wy),
	    cz = h.col_any({"z", "z_m"}, &wz);
	if (cid < 0 || cx < 0 || cy < 0 || cz < 0)
		input_fail(file, h.line, "header", "expected columns id,x,y,z (any order)");
	PointList pts;
	for (size_t i = first; i < lines.size(); ++i) {
		long ln = (long)i + 1;
		if (is_comment_or_blank(lines[i]))
			continue;
		SurveyPoint p;
		auto f = data_row(file, ln, lines[i], h, cid, &p);
		p.xyz_m = Eigen::Vector3d(parse_number(file, ln, wx, f[cx]),
					  parse_number(file, ln, wy, f[cy]),
					  parse_number(file, ln, wz, f[cz]));
		add_point(pts, std::move(p));
	}
	return pts.pts;
}

// METHOD.md §5: a polar observation from a station.
Eigen::Vector3d polar_to_xyz(const Eigen::Vector3d &station, double hi_m, double hz_rad,
			     double zen_rad, double dist_m)
{
	return Eigen::Vector3d(station.x() + dist_m * std::sin(zen_rad) * std::cos(hz_rad),
			       station.y() + dist_m * std::sin(zen_rad) * std::sin(hz_rad),
			       station.z() + hi_m + dist_m * std::cos(zen_rad));
}

bool parse_station_comment(const std::string &file, long ln, const std::string &line,
			   Eigen::Vector3d *st, double *hi)
{
	std::string t = trim(line);
	if (t.empty() || t[0] != '#')
		return false;
	std::istringstream in(t.substr(1));
	std::string word;
	in >> word;
	if (lower(word) != "station")
		return false;
	std::vector<std::string> v;
	while (in >> word)
		v.push_back(word);
	if (v.size() != 4)
		input_fail(file, ln, "station", "expected '# station X Y Z HI'");
	*st = Eigen::Vector3d(parse_number(file, ln, "station X", v[0]),
			      parse_number(file, ln, "station Y", v[1]),
			      parse_number(file, ln, "station Z", v[2]));
	*hi = parse_number(file, ln, "station HI", v[3]);
	return true;
}

std::vector<SurveyPoint> parse_polar_rows(const std::string &file, const std::vector<std::string> &lines,
					  size_t first, const Header &h, double sphere_radius_m)
{
	std::string whz, wv;
	int cid = h.col("id");
	int chz = h.col_any({"hz_gon", "hz_deg"}, &whz);
	int cv = h.col_any({"v_gon", "v_deg", "zenith_gon", "zenith_deg"}, &wv);
	int csd = h.col("sd_m");
	if (cid < 0 || chz < 0 || cv < 0 || csd < 0)
		input_fail(file, h.line, "header",
			   "polar CSV needs id, hz_gon|hz_deg, v_gon|v_deg, sd_m");
	const double hz_scale = whz == "hz_gon" ? kPi / 200.0 : kPi / 180.0;
	const double v_scale = wv.find("gon") != std::string::npos ? kPi / 200.0 : kPi / 180.0;
	int cr0 = h.col("r0_m"), csph = h.col("sphere");
	if (cr0 >= 0 && csph >= 0)
		input_fail(file, h.line, "header", "give either r0_m or sphere, not both");
	int csx = h.col("stn_x"), csy = h.col("stn_y"), csz = h.col("stn_z"), chi = h.col("hi_m");
	int nst = (csx >= 0) + (csy >= 0) + (csz >= 0) + (chi >= 0);
	if (nst != 0 && nst != 4)
		input_fail(file, h.line, "header", "station columns need all of stn_x, stn_y, stn_z, hi_m");
	Eigen::Vector3d station = Eigen::Vector3d::Zero();
	double hi = 0;
	for (size_t i = 0; i < first; ++i)
		parse_station_comment(file, (long)i + 1, lines[i], &station, &hi);
	PointList pts;
	for (size_t i = first; i < lines.size(); ++i) {
		long ln = (long)i + 1;
		if (parse_station_comment(file, ln, lines[i], &station, &hi))
			continue;
		if (is_comment_or_blank(lines[i]))
			continue;
		SurveyPoint p;
		auto f = data_row(file, ln, lines[i], h, cid, &p);
		double hz = parse_number(file, ln, whz, f[chz]) * hz_scale;
		double zen = parse_number(file, ln, wv, f[cv]) * v_scale;
		double sd = parse_number(file, ln, "sd_m", f[csd]);
		if (sd < 0)
			input_fail(file, ln, "sd_m", "negative slope distance");
		if (zen < 0 || zen > kPi)
			input_fail(file, ln, wv, "zenith angle outside 0..180 degrees");
		double r0 = 0;
		if (cr0 >= 0)
			r0 = parse_number(file, ln, "r0_m", f[cr0]);
		if (csph >= 0) {
			std::string s = lower(f[csph]);
			if (s == "1" || s == "yes" || s == "true")
				r0 = sphere_radius_m;
			else if (!(s == "0" || s == "no" || s == "false" || s.empty()))
				input_fail(file, ln, "sphere", "'" + f[csph] + "' is not 1/0/yes/no");
		}
		Eigen::Vector3d st = station;
		double h_i = hi;
		if (nst == 4) {
			st = Eigen::Vector3d(parse_number(file, ln, "stn_x", f[csx]),
					     parse_number(file, ln, "stn_y", f[csy]),
					     parse_number(file, ln, "stn_z", f[csz]));
			h_i = parse_number(file, ln, "hi_m", f[chi]);
		}
		p.xyz_m = polar_to_xyz(st, h_i, hz, zen, sd + r0);
		add_point(pts, std::move(p));
	}
	return pts.pts;
}

bool all_digits(const std::string &s)
{
	if (s.empty())
		return false;
	for (char c : s)
		if (!std::isdigit((unsigned char)c))
			return false;
	return true;
}

std::vector<SurveyPoint> parse_gsi(const std::string &file, const std::vector<std::string> &lines)
{
	PointList pts;
	Eigen::Vector3d station = Eigen::Vector3d::Zero();   // x north, y east, z height
	double hi = 0;
	for (size_t i = 0; i < lines.size(); ++i) {
		long ln = (long)i + 1;
		std::string t = trim(lines[i]);
		if (t.empty() || t[0] == '#')
			continue;
		bool gsi16 = false;
		if (t[0] == '*') {
			gsi16 = true;
			t = t.substr(1);
		}
		std::istringstream in(t);
		std::string word;
		std::map<int, GsiWord> w;
		while (in >> word) {
			GsiWord g = gsi_split_word(file, ln, word, gsi16);
			w[g.wi] = g;
		}
		// Station words may come alone (set-up block) or with a point.
		bool have_st = w.count(84) && w.count(85) && w.count(86);
		if (w.count(84) || w.count(85) || w.count(86)) {
			if (!have_st)
				input_fail(file, ln, "WI 84/85/86", "incomplete station coordinates");
			station = Eigen::Vector3d(gsi_length_m(file, ln, w[85]), gsi_length_m(file, ln, w[84]),
						  gsi_length_m(file, ln, w[86]));
			hi = 0;
		}
		if (w.count(88))
			hi = gsi_length_m(file, ln, w[88]);
		if (!w.count(11))
			continue;
		SurveyPoint p;
		p.file = file;
		p.line = ln;
		std::string id = w[11].data;
		size_t nz = id.find_first_not_of('0');
		p.id = nz == std::string::npos ? "0" : id.substr(nz);
		int ncoord = (int)w.count(81) + (int)w.count(82) + (int)w.count(83);
		if (ncoord == 3) {
			p.xyz_m = Eigen::Vector3d(gsi_length_m(file, ln, w[82]), gsi_length_m(file, ln, w[81]),
						  gsi_length_m(file, ln, w[83]));
		} else if (ncoord != 0) {
			input_fail(file, ln, "WI 81/82/83", "incomplete target coordinates of point '" +
				   p.id + "'");
		} else if (w.count(21) && w.count(22) && w.count(31)) {
			double hz = gsi_angle_rad(file, ln, w[21]);
			double zen = gsi_angle_rad(file, ln, w[22]);
			double sd = gsi_length_m(file, ln, w[31]);
			double hr = w.count(87) ? gsi_length_m(file, ln, w[87]) : 0.0;
			p.xyz_m = polar_to_xyz(station, hi, hz, zen, sd);
			p.xyz_m.z() -= hr;
		} else {
			if (have_st)
				continue;   // a station set-up block names the station point
			input_fail(file, ln, "", "point '" + p.id +
				   "' has neither coordinates (81/82/83) nor a polar observation (21/22/31)");
		}
		add_point(pts, std::move(p));
	}
	if (pts.pts.empty())
		input_fail(file, 0, "", "GSI file holds no points");
	return pts.pts;
}

}  // namespace

GsiWord gsi_split_word(const std::string &file, long line, const std::string &word, bool gsi16)
{
	const size_t data_len = gsi16 ? 16 : 8;
	GsiWord g;
	if (word.size() < data_len + 7 || word.size() > data_len + 8)
		input_fail(file, line, "GSI word '" + word + "'",
			   std::string("wrong length for ") + (gsi16 ? "GSI-16" : "GSI-8"));
	const size_t wi_len = word.size() - data_len - 5;
	std::string wi = word.substr(0, wi_len);
	if (!all_digits(wi))
		input_fail(file, line, "GSI word '" + word + "'", "word index is not numeric");
	g.wi = std::atoi(wi.c_str());
	g.units = word[wi_len + 3];
	char sign = word[wi_len + 4];
	if (sign != '+' && sign != '-')
		input_fail(file, line, "GSI word '" + word + "'", "sign is not + or -");
	g.negative = sign == '-';
	g.data = word.substr(wi_len + 5);
	return g;
}

double gsi_length_m(const std::string &file, long line, const GsiWord &w)
{
	const std::string field = "GSI WI " + std::to_string(w.wi);
	if (!all_digits(w.data))
		input_fail(file, line, field, "data '" + w.data + "' is not numeric");
	double v = std::strtod(w.data.c_str(), nullptr);
	switch (w.units) {
	case '0': v *= 1e-3; break;
	case '1': v *= 1e-3 * kFoot_m; break;
	case '6': v *= 1e-4; break;
	case '7': v *= 1e-4 * kFoot_m; break;
	case '8': v *= 1e-5; break;
	default:
		input_fail(file, line, field, std::string("units code '") + w.units + "' is not a length");
	}
	return w.negative ? -v : v;
}

double gsi_angle_rad(const std::string &file, long line, const GsiWord &w)
{
	const std::string field = "GSI WI " + std::to_string(w.wi);
	if (!all_digits(w.data))
		input_fail(file, line, field, "data '" + w.data + "' is not numeric");
	double v = std::strtod(w.data.c_str(), nullptr);
	double rad = 0;
	switch (w.units) {
	case '2': rad = v * 1e-5 * kPi / 200.0; break;
	case '3': rad = v * 1e-5 * kPi / 180.0; break;
	case '5': rad = v * 1e-4 * 2 * kPi / 6400.0; break;
	case '4': {
		std::string d = w.data.substr(w.data.size() - 8);
		int deg = std::atoi(d.substr(0, 3).c_str());
		int min = std::atoi(d.substr(3, 2).c_str());
		int sec = std::atoi(d.substr(5, 2).c_str());
		int tenth = d[7] - '0';
		if (min > 59 || sec > 59)
			input_fail(file, line, field, "sexagesimal '" + d + "' has minutes or seconds > 59");
		rad = (deg + min / 60.0 + (sec + tenth / 10.0) / 3600.0) * kPi / 180.0;
		break;
	}
	default:
		input_fail(file, line, field, std::string("units code '") + w.units + "' is not an angle");
	}
	return w.negative ? -rad : rad;
}

std::string read_text_file(const std::string &path)
{
	std::ifstream in(path, std::ios::binary);
	if (!in)
		input_fail(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
	std::ostringstream ss;
	ss << in.rdbuf();
	if (in.bad())
		input_fail(path, 0, "", "read error");
	return ss.str();
}

std::vector<SurveyPoint> survey_parse(const std::string &name, const std::string &text,
				      double sphere_radius_m, SurveyFormat *format_out)
{
	if (text.find('\0') != std::string::npos)
		input_fail(name, 0, "", "binary data, not a survey file");
	auto lines = split_lines(text);
	size_t first = 0;
	while (first < lines.size() && is_comment_or_blank(lines[first]))
		++first;
	if (first == lines.size())
		input_fail(name, 0, "", "no data (empty or only comments)");
	if (looks_gsi(lines[first])) {
		if (format_out)
			*format_out = SurveyFormat::Gsi;
		return parse_gsi(name, lines);
	}
	Header h = read_header(name, lines[first], (long)first + 1);
	std::vector<SurveyPoint> pts;
	if (h.col("hz_gon") >= 0 || h.col("hz_deg") >= 0) {
		if (format_out)
			*format_out = SurveyFormat::PolarCsv;
		pts = parse_polar_rows(name, lines, first + 1, h, sphere_radius_m);
	} else if (h.col("id") >= 0) {
		if (format_out)
			*format_out = SurveyFormat::Csv;
		pts = parse_xyz_rows(name, lines, first + 1, h);
	} else {
		input_fail(name, (long)first + 1, "header",
			   "not a survey header: expected id,x,y,z or id,hz_*,v_*,sd_m, or a Leica GSI block");
	}
	if (pts.empty())
		input_fail(name, 0, "", "no points after the header");
	return pts;
}

std::vector<SurveyPoint> survey_read(const std::string &path, double sphere_radius_m,
				     SurveyFormat *format_out)
{
	return survey_parse(path, read_text_file(path), sphere_radius_m, format_out);
}

std::vector<SurveyPoint> xyz_csv_parse(const std::string &name, const std::string &text)
{
	auto lines = split_lines(text);
	size_t first = 0;
	while (first < lines.size() && is_comment_or_blank(lines[first]))
		++first;
	if (first == lines.size())
		input_fail(name, 0, "", "no data (empty or only comments)");
	Header h = read_header(name, lines[first], (long)first + 1);
	auto pts = parse_xyz_rows(name, lines, first + 1, h);
	if (pts.empty())
		input_fail(name, 0, "", "no points after the header");
	return pts;
}

std::map<std::string, SurveyPoint> survey_merge(const std::vector<std::vector<SurveyPoint>> &files)
{
	std::map<std::string, SurveyPoint> out;
	for (const auto &f : files)
		for (const auto &p : f) {
			auto it = out.find(p.id);
			if (it == out.end()) {
				out[p.id] = p;
				continue;
			}
			if ((it->second.xyz_m - p.xyz_m).norm() > kSameTol_m)
				input_fail(p.file, p.line, "id",
					   "point '" + p.id + "' conflicts with " + it->second.file + ":" +
					   std::to_string(it->second.line) + " (" +
					   std::to_string((it->second.xyz_m - p.xyz_m).norm() * 1000) +
					   " mm apart)");
		}
	return out;
}

}  // namespace lmscal
