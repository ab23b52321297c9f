// SPDX-License-Identifier: BSD-2-Clause
// gsi.cpp — the Leica GSI-8/16 reader (see gsi.hpp): words, units, the
// station state carried from block to block, and the polar reduction.
#include "gsi.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "error.hpp"
#include "frames.hpp"
#include "textio.hpp"

namespace lmscal {

namespace {

constexpr double kFoot_m = 0.3048;    // international foot, GSI units 1 and 7

bool all_digits(const std::string &s)
{
	if (s.empty())
		return false;
	for (char c : s)
		if (!std::isdigit((unsigned char)c))
			return false;
	return true;
}

// The word indices this reader uses; every other word is skipped unread.
bool wi_used(int wi)
{
	switch (wi) {
	case 11: case 21: case 22: case 31: case 41: case 42: case 43:
	case 81: case 82: case 83: case 84: case 85: case 86: case 87: case 88:
		return true;
	default:
		return false;
	}
}

const char *wi_name(int wi)
{
	switch (wi) {
	case 21: return "Hz (WI 21)";
	case 22: return "zenith angle (WI 22)";
	case 31: return "slope distance (WI 31)";
	case 42: return "station id (WI 42)";
	case 43: return "instrument height (WI 43)";
	case 81: return "easting (WI 81)";
	case 82: return "northing (WI 82)";
	case 83: return "height (WI 83)";
	case 84: return "station easting (WI 84)";
	case 85: return "station northing (WI 85)";
	case 86: return "station height (WI 86)";
	case 87: return "reflector height (WI 87)";
	case 88: return "instrument height (WI 88)";
	default: return "word";
	}
}

// The instrument's state as the blocks set it: the station (x north, y
// east, z height), instrument and reflector heights.  A missing value is
// carried as the reason it is missing.
struct Station {
	Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
	double hi_m = 0, hr_m = 0;
	std::string xyz_missing, hi_missing, hr_missing;
	long line = 0;   // of the last station block, 0: none (the instrument frame)
};

}  // namespace

bool gsi_looks_like(const std::string &first)
{
	const std::string t = text_trim(first);
	if (!t.empty() && t[0] == '*')
		return true;
	// A GSI-8 word: 2-3 digit WI, 4 info chars, sign, 8 data chars.
	const std::string w = t.substr(0, t.find(' '));
	if (w.size() != 15 && w.size() != 16)
		return false;
	const size_t wi = w.size() - 13;
	for (size_t i = 0; i < wi; ++i)
		if (!std::isdigit((unsigned char)w[i]))
			return false;
	return w[wi + 4] == '+' || w[wi + 4] == '-';
}

GsiWord gsi_split_word(const std::string &file, long line, const std::string &word, bool gsi16)
{
	const size_t data_len = gsi16 ? 16 : 8;
	GsiWord g;
	const std::string field = "GSI word " + text_quote(word);
	if (word.size() < data_len + 7 || word.size() > data_len + 8)
		input_fail(file, line, field, std::string("wrong length for ") + (gsi16 ? "GSI-16" : "GSI-8"));
	const size_t wi_len = word.size() - data_len - 5;
	const std::string wi = word.substr(0, wi_len);
	if (!all_digits(wi))
		input_fail(file, line, field, "word index is not numeric");
	g.wi = std::atoi(wi.c_str());
	g.units = word[wi_len + 3];
	const char sign = word[wi_len + 4];
	if (sign != '+' && sign != '-')
		input_fail(file, line, field, "sign is not + or -");
	g.negative = sign == '-';
	g.data = word.substr(wi_len + 5);
	return g;
}

bool gsi_missing(const GsiWord &w)
{
	return w.data.find('-') != std::string::npos;
}

static void check_value(const std::string &file, long line, const GsiWord &w, const std::string &field)
{
	if (gsi_missing(w))
		input_fail(file, line, field, "not measured (dashes)");
	if (!all_digits(w.data))
		input_fail(file, line, field, "data " + text_quote(w.data) + " is not numeric");
}

double gsi_length_m(const std::string &file, long line, const GsiWord &w)
{
	const std::string field = "GSI WI " + std::to_string(w.wi);
	check_value(file, line, w, field);
	// At most 16 digits: exact in a double before the unit scaling.
	double v = std::strtod(w.data.c_str(), nullptr);
	// The code block's instrument height (WI 43) is written without a unit
	// ("43....+0000000000001538" for 1.538 m): millimetres, as the code
	// block of the instruments and programs that write it.
	const char units = w.units == '.' && w.wi == 43 ? '0' : w.units;
	switch (units) {
	case '0': v *= 1e-3; break;
	case '1': v *= 1e-3 * kFoot_m; break;
	case '6': v *= 1e-4; break;
	case '7': v *= 1e-4 * kFoot_m; break;
	case '8': v *= 1e-5; break;
	default:
		input_fail(file, line, field, "units code " + text_quote(std::string(1, w.units)) +
			   " is not a length");
	}
	return w.negative ? -v : v;
}

double gsi_angle_rad(const std::string &file, long line, const GsiWord &w)
{
	const std::string field = "GSI WI " + std::to_string(w.wi);
	check_value(file, line, w, field);
	const double v = std::strtod(w.data.c_str(), nullptr);
	double rad = 0;
	switch (w.units) {
	case '2': rad = v * 1e-5 * kPi / 200.0; break;
	case '3': rad = v * 1e-5 * kPi / 180.0; break;
	case '5': rad = v * 1e-4 * 2 * kPi / 6400.0; break;
	case '4': {
		const std::string d = w.data.substr(w.data.size() - 8);
		const int deg = std::atoi(d.substr(0, 3).c_str());
		const int min = std::atoi(d.substr(3, 2).c_str());
		const int sec = std::atoi(d.substr(5, 2).c_str());
		const int tenth = d[7] - '0';
		if (min > 59 || sec > 59)
			input_fail(file, line, field, "sexagesimal '" + d + "' has minutes or seconds > 59");
		rad = (deg + min / 60.0 + (sec + tenth / 10.0) / 3600.0) * kPi / 180.0;
		break;
	}
	default:
		input_fail(file, line, field, "units code " + text_quote(std::string(1, w.units)) +
			   " is not an angle");
	}
	return w.negative ? -rad : rad;
}

namespace {

// The words of one block that this reader uses, by word index.
std::map<int, GsiWord> block_words(const std::string &file, long ln, const std::string &t, bool gsi16)
{
	std::istringstream in(t);
	std::string word;
	std::map<int, GsiWord> w;
	while (in >> word) {
		// The word index is read from the length the format gives a
		// word; a word of another length is only an error when its
		// leading digits name a word this reader uses.
		const size_t data_len = gsi16 ? 16 : 8;
		if (word.size() != data_len + 7 && word.size() != data_len + 8) {
			if (word.size() >= 2 && all_digits(word.substr(0, 2)) &&
			    wi_used(std::atoi(word.substr(0, 2).c_str())))
				gsi_split_word(file, ln, word, gsi16);   // throws: wrong length
			if (word.size() < 2 || !std::isdigit((unsigned char)word[0]))
				input_fail(file, ln, "GSI word " + text_quote(word), "not a GSI word");
			continue;
		}
		const size_t wi_len = word.size() - data_len - 5;
		const std::string wi = word.substr(0, wi_len);
		if (!all_digits(wi))
			input_fail(file, ln, "GSI word " + text_quote(word), "word index is not numeric");
		if (!wi_used(std::atoi(wi.c_str())))
			continue;
		GsiWord g = gsi_split_word(file, ln, word, gsi16);
		w[g.wi] = g;
	}
	return w;
}

// GSI pads ids with zeros on the left.
std::string gsi_id(const GsiWord &w)
{
	const size_t nz = w.data.find_first_not_of('0');
	return nz == std::string::npos ? "0" : w.data.substr(nz);
}

// The readings of the file's set-ups (docs/survey-formats.md, "Raw
// readings"): which set-up is current and the readings a block adds.
struct RawState {
	RawSurvey *raw = nullptr;
	int setup = -1;          // index into raw->setups, -1 before the first
	bool has_readings = false;

	void start(const std::string &file, long ln, const std::string &id, bool known, const Station &st)
	{
		RawSetup su;
		su.station_id = id;
		su.file = file;
		su.line = ln;
		su.station_known = known;
		su.station_m = st.xyz_m;
		su.hi_m = st.hi_m;
		raw->setups.push_back(su);
		setup = (int)raw->setups.size() - 1;
		has_readings = false;
	}
	// A new instrument height after readings were taken is a new set-up
	// over the same mark; before any, it belongs to the set-up.
	void height(const std::string &file, long ln, const Station &st)
	{
		if (setup < 0)
			return;
		RawSetup &su = raw->setups[(size_t)setup];
		if (su.hi_m == st.hi_m)
			return;
		if (!has_readings) {
			su.hi_m = st.hi_m;
			return;
		}
		const RawSetup old = su;
		start(file, ln, old.station_id, old.station_known, st);
		raw->setups.back().station_m = old.station_m;
	}
};

}  // namespace

std::vector<SurveyPoint> gsi_parse(const std::string &file, const std::vector<std::string> &lines,
				   RawSurvey *raw)
{
	std::vector<SurveyPoint> pts;
	Station st;
	RawState rs;
	rs.raw = raw;
	for (size_t i = 0; i < lines.size(); ++i) {
		const long ln = (long)i + 1;
		std::string t = text_trim(lines[i]);
		if (t.empty() || t[0] == '#')
			continue;   // '#' lines: notes some tools put above the blocks
		bool gsi16 = false;
		if (t[0] == '*') {
			gsi16 = true;
			t = t.substr(1);
		}
		std::map<int, GsiWord> w = block_words(file, ln, t, gsi16);
		auto where = [&](int wi) { return input_where(file, ln, wi_name(wi), "not measured (dashes)"); };
		auto len = [&](int wi, std::string *missing) {
			if (gsi_missing(w[wi])) {
				*missing = where(wi);
				return 0.0;
			}
			return gsi_length_m(file, ln, w[wi]);
		};
		// A station block sets the station and both heights afresh.
		const int nst = (int)w.count(84) + (int)w.count(85) + (int)w.count(86);
		const bool polar = w.count(21) && w.count(22) && w.count(31);
		if (nst) {
			if (nst != 3)
				input_fail(file, ln, "WI 84/85/86", "incomplete station coordinates");
			st = Station();
			st.line = ln;
			std::string m;
			const double e = len(84, &m), n = len(85, &m), h = len(86, &m);
			st.xyz_m = Eigen::Vector3d(n, e, h);
			st.xyz_missing = m;
		}
		// A code block (WI 41) naming a station (WI 42) starts a free
		// set-up: the station is fixed by what it observes, or by its
		// coordinates when they are given elsewhere.
		const bool code_setup = raw && w.count(41) && w.count(42);
		if (code_setup) {
			st = Station();
			st.line = ln;
			st.xyz_missing = input_where(file, ln, wi_name(42), "a free station");
			if (w.count(43))
				st.hi_m = len(43, &st.hi_missing);
		}
		if (w.count(88)) {
			st.hi_missing.clear();
			st.hi_m = len(88, &st.hi_missing);
		}
		// The reflector height stays set until a block changes it.
		if (w.count(87)) {
			st.hr_missing.clear();
			st.hr_m = len(87, &st.hr_missing);
		}
		if (raw) {
			if (code_setup)
				rs.start(file, ln, gsi_id(w[42]), false, st);
			else if (nst) {
				if (!st.xyz_missing.empty() || !st.hi_missing.empty())
					input_fail(file, ln, st.xyz_missing.empty() ? wi_name(88) : "WI 84/85/86",
						   "station block with a value not measured (dashes): its set-up "
						   "cannot be used");
				rs.start(file, ln, w.count(11) && !polar ? gsi_id(w[11]) : "", true, st);
			} else if (w.count(88))
				rs.height(file, ln, st);
		}
		if (!w.count(11) || code_setup)
			continue;
		SurveyPoint p;
		p.file = file;
		p.line = ln;
		p.id = gsi_id(w[11]);
		const int ncoord = (int)w.count(81) + (int)w.count(82) + (int)w.count(83);
		if (ncoord != 0 && ncoord != 3)
			input_fail(file, ln, "WI 81/82/83", "incomplete target coordinates of point " + text_quote(p.id));
		std::string coord_missing;
		if (ncoord == 3) {
			const double e = len(81, &coord_missing), n = len(82, &coord_missing),
				     h = len(83, &coord_missing);
			p.xyz_m = Eigen::Vector3d(n, e, h);
		}
		if (ncoord == 3 && (coord_missing.empty() || !polar)) {
			// The instrument's own coordinates win over its polar words.
			p.unusable = coord_missing;
		} else if (raw && (w.count(21) || w.count(22) || w.count(31))) {
			// Raw readings for the network: each word that was measured.
			if (rs.setup < 0)
				rs.start(file, ln, "", false, st);   // the file's own set-up
			if (!st.hr_missing.empty())
				input_fail(file, ln, wi_name(87), "readings to point " + text_quote(p.id) +
					   " with a reflector height not measured (" + st.hr_missing + ")");
			int added = 0;
			for (int wi : {21, 22, 31}) {
				if (!w.count(wi))
					continue;
				if (gsi_missing(w[wi])) {
					raw->notes.push_back(where(wi) + ": reading of point " + text_quote(p.id) +
							     " skipped");
					continue;
				}
				RawObs o;
				o.file = file;
				o.line = ln;
				o.setup = rs.setup;
				o.point = p.id;
				o.hr_m = st.hr_m;
				if (wi == 31) {
					o.kind = ObsKind::Sd;
					o.value = gsi_length_m(file, ln, w[wi]);
					if (o.value <= 0)
						input_fail(file, ln, wi_name(31), "slope distance not positive");
				} else {
					o.kind = wi == 21 ? ObsKind::Hz : ObsKind::V;
					o.value = gsi_angle_rad(file, ln, w[wi]);
					if (wi == 22 && (o.value <= 0 || o.value >= 2 * kPi))
						input_fail(file, ln, wi_name(22), "zenith angle outside 0..360 degrees");
					if (wi == 21)
						o.value = std::fmod(std::fmod(o.value, 2 * kPi) + 2 * kPi, 2 * kPi);
				}
				raw->obs.push_back(o);
				++added;
			}
			rs.has_readings = rs.has_readings || added > 0;
			continue;
		} else if (polar) {
			std::string m;
			double hz = 0, zen = 0, sd = 0;
			for (int wi : {21, 22}) {
				if (gsi_missing(w[wi]))
					m = where(wi);
			}
			if (m.empty()) {
				hz = gsi_angle_rad(file, ln, w[21]);
				zen = gsi_angle_rad(file, ln, w[22]);
				if (zen < 0 || zen > kPi)
					input_fail(file, ln, wi_name(22), "zenith angle outside 0..180 degrees");
			}
			sd = len(31, &m);
			if (sd < 0)
				input_fail(file, ln, wi_name(31), "negative slope distance");
			for (const std::string *s : {&st.xyz_missing, &st.hi_missing, &st.hr_missing})
				if (m.empty() && !s->empty())
					m = *s;
			p.unusable = m;
			// docs/method.md §5 with r0 = 0, the reflector height taken off.
			p.xyz_m = Eigen::Vector3d(st.xyz_m.x() + sd * std::sin(zen) * std::cos(hz),
						  st.xyz_m.y() + sd * std::sin(zen) * std::sin(hz),
						  st.xyz_m.z() + st.hi_m + sd * std::cos(zen) - st.hr_m);
		} else if (nst) {
			continue;   // a station set-up block names the station point
		} else {
			// A direction only (a backsight), a code block: no position.
			p.unusable = input_where(file, ln, "", "point " + text_quote(p.id) +
						 " has neither coordinates (WI 81/82/83) nor a polar observation "
						 "(WI 21/22/31)");
		}
		pts.push_back(std::move(p));
	}
	if (pts.empty() && (!raw || raw->obs.empty()))
		input_fail(file, 0, "", "GSI file holds no points (no block with a point id, WI 11)");
	return pts;
}

}  // namespace lmscal
