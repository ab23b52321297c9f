// SPDX-License-Identifier: BSD-2-Clause
// landxml.cpp — a minimal XML scanner and the LandXML <CgPoint> reader
// (see landxml.hpp).
#include "landxml.hpp"

#include <cctype>
#include <cstdlib>
#include <map>
#include <sstream>

#include "error.hpp"
#include "textio.hpp"

namespace lmscal {

namespace {

// One piece of the document: a start tag (with its attributes, maybe
// self-closing), an end tag or character data.
struct XmlToken {
	enum Kind { Start, End, Text } kind = Text;
	std::string name;                          // local name, prefix removed
	std::map<std::string, std::string> attrs;  // local names
	bool empty = false;                        // <a/>
	std::string text;
	long line = 0;
};

class XmlScanner {
public:
	XmlScanner(const std::string &file, const std::string &text) : file_(file), s_(text) {}

	// False at the end of the document.
	bool next(XmlToken *t)
	{
		for (;;) {
			if (i_ >= s_.size())
				return false;
			*t = XmlToken();
			t->line = line_;
			if (s_[i_] != '<') {
				t->kind = XmlToken::Text;
				while (i_ < s_.size() && s_[i_] != '<')
					t->text += take();
				t->text = decode(t->text, t->line);
				return true;
			}
			if (starts("<!--")) {
				skip_past("-->", "comment");
				continue;
			}
			if (starts("<?")) {
				skip_past("?>", "processing instruction");
				continue;
			}
			if (starts("<![CDATA[")) {
				i_ += 9;
				t->kind = XmlToken::Text;
				const size_t e = s_.find("]]>", i_);
				if (e == std::string::npos)
					fail("CDATA section not closed");
				while (i_ < e)
					t->text += take();
				i_ += 3;
				return true;
			}
			if (starts("<!")) {
				// A DOCTYPE may declare entities: nothing of that is read.
				size_t e = i_;
				while (e < s_.size() && s_[e] != '>' && s_[e] != '[')
					++e;
				if (e >= s_.size() || s_[e] == '[')
					fail("a DOCTYPE with declarations is not read");
				while (i_ <= e)
					take();
				continue;
			}
			take();   // '<'
			if (i_ < s_.size() && s_[i_] == '/') {
				take();
				t->kind = XmlToken::End;
				t->name = local(name());
				blanks();
				expect('>');
				return true;
			}
			t->kind = XmlToken::Start;
			t->name = local(name());
			for (;;) {
				blanks();
				if (i_ >= s_.size())
					fail("tag <" + t->name + "> not closed");
				if (s_[i_] == '/') {
					take();
					expect('>');
					t->empty = true;
					return true;
				}
				if (s_[i_] == '>') {
					take();
					return true;
				}
				const std::string a = local(name());
				blanks();
				expect('=');
				blanks();
				if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\''))
					fail("attribute " + a + " without a quoted value");
				const char q = take();
				std::string v;
				while (i_ < s_.size() && s_[i_] != q) {
					if (s_[i_] == '<')
						fail("'<' in the value of attribute " + a);
					v += take();
				}
				if (i_ >= s_.size())
					fail("value of attribute " + a + " not closed");
				take();
				if (t->attrs.count(a))
					fail("attribute " + a + " twice");
				t->attrs[a] = decode(v, line_);
			}
		}
	}

private:
	const std::string &file_;
	const std::string &s_;
	size_t i_ = 0;
	long line_ = 1;

	[[noreturn]] void fail(const std::string &msg) { input_fail(file_, line_, "XML", msg); }
	bool starts(const char *p) const { return s_.compare(i_, std::char_traits<char>::length(p), p) == 0; }
	char take()
	{
		const char c = s_[i_++];
		if (c == '\n')
			++line_;
		return c;
	}
	void blanks()
	{
		while (i_ < s_.size() && std::isspace((unsigned char)s_[i_]))
			take();
	}
	void expect(char c)
	{
		if (i_ >= s_.size() || s_[i_] != c)
			fail(std::string("expected '") + c + "'");
		take();
	}
	void skip_past(const char *end, const char *what)
	{
		const size_t e = s_.find(end, i_);
		if (e == std::string::npos)
			fail(std::string(what) + " not closed");
		while (i_ < e + std::char_traits<char>::length(end))
			take();
	}
	std::string name()
	{
		std::string n;
		while (i_ < s_.size() && (std::isalnum((unsigned char)s_[i_]) || s_[i_] == '_' || s_[i_] == ':' ||
					  s_[i_] == '-' || s_[i_] == '.' || (unsigned char)s_[i_] >= 0x80))
			n += take();
		if (n.empty())
			fail("expected a name");
		return n;
	}
	static std::string local(const std::string &n)
	{
		const size_t c = n.rfind(':');
		return c == std::string::npos ? n : n.substr(c + 1);
	}
	std::string decode(const std::string &v, long line)
	{
		std::string out;
		for (size_t k = 0; k < v.size(); ++k) {
			if (v[k] != '&') {
				out += v[k];
				continue;
			}
			const size_t semi = v.find(';', k);
			if (semi == std::string::npos || semi - k > 10)
				input_fail(file_, line, "XML", "'&' that starts no entity");
			const std::string e = v.substr(k + 1, semi - k - 1);
			if (e == "amp") out += '&';
			else if (e == "lt") out += '<';
			else if (e == "gt") out += '>';
			else if (e == "quot") out += '"';
			else if (e == "apos") out += '\'';
			else if (e.size() > 1 && e[0] == '#') {
				const bool hex = e[1] == 'x' || e[1] == 'X';
				char *end = nullptr;
				const long cp = std::strtol(e.c_str() + (hex ? 2 : 1), &end, hex ? 16 : 10);
				if (*end || cp <= 0 || cp > 0x10FFFF)
					input_fail(file_, line, "XML", "bad character reference &" + e + ";");
				// UTF-8 of the code point.
				if (cp < 0x80) {
					out += (char)cp;
				} else if (cp < 0x800) {
					out += (char)(0xC0 | (cp >> 6));
					out += (char)(0x80 | (cp & 0x3F));
				} else if (cp < 0x10000) {
					out += (char)(0xE0 | (cp >> 12));
					out += (char)(0x80 | ((cp >> 6) & 0x3F));
					out += (char)(0x80 | (cp & 0x3F));
				} else {
					out += (char)(0xF0 | (cp >> 18));
					out += (char)(0x80 | ((cp >> 12) & 0x3F));
					out += (char)(0x80 | ((cp >> 6) & 0x3F));
					out += (char)(0x80 | (cp & 0x3F));
				}
			} else {
				input_fail(file_, line, "XML", "unknown entity &" + text_quote(e) + ";");
			}
			k = semi;
		}
		return out;
	}
};

// The order of the first two axes of an OGC WKT coordinate system, read from
// its AXIS[...] entries directly inside the outermost element (those of a
// base geographic system are deeper).  Returns true for east before north,
// false for north before east or when the WKT names no such axes.
bool wkt_east_first(const std::string &file, long line, const std::string &wkt)
{
	std::vector<std::string> dirs;
	int depth = 0;
	for (size_t i = 0; i < wkt.size(); ++i) {
		const char c = wkt[i];
		if (c == '[' || c == '(') {
			++depth;
		} else if (c == ']' || c == ')') {
			--depth;
		} else if (depth == 1 && (i == 0 || !std::isalnum((unsigned char)wkt[i - 1])) &&
			   text_lower(wkt.substr(i, 5)) == "axis[") {
			// AXIS["name",DIRECTION...]
			const size_t close = wkt.find(']', i);
			if (close == std::string::npos)
				break;
			const std::string body = wkt.substr(i + 5, close - i - 5);
			size_t comma = body.find(',', body.rfind('"') == std::string::npos ? 0 : body.rfind('"'));
			std::string d = comma == std::string::npos ? "" : text_lower(text_trim(body.substr(comma + 1)));
			d = d.substr(0, d.find(','));
			dirs.push_back(d);
		}
	}
	if (dirs.size() < 2)
		return false;
	if (dirs[0] == "east" && dirs[1] == "north")
		return true;
	if (dirs[0] == "north" && dirs[1] == "east")
		return false;
	input_fail(file, line, "CoordinateSystem", "axes '" + dirs[0] + "', '" + dirs[1] +
		   "' are neither north-east nor east-north; the TS frame needs x north, y east");
}

struct RawPoint {
	std::string name, text, ref;
	long line = 0;
};

}  // namespace

bool landxml_looks_like(const std::string &text)
{
	size_t i = text.find_first_not_of(" \t\r\n");
	if (i == std::string::npos || text[i] != '<')
		return false;
	return text.find("<LandXML", i) != std::string::npos || text.find(":LandXML", i) != std::string::npos;
}

std::vector<SurveyPoint> landxml_parse(const std::string &file, const std::string &text)
{
	XmlScanner sc(file, text);
	XmlToken t;
	std::vector<std::string> open;   // element stack
	double unit_m = 1.0;
	bool east_first = false, root_seen = false;
	std::vector<RawPoint> raw;
	RawPoint *cur = nullptr;
	while (sc.next(&t)) {
		if (t.kind == XmlToken::Text) {
			if (cur)
				cur->text += t.text;
			else if (open.empty() && !text_trim(t.text).empty())
				input_fail(file, t.line, "XML", "text outside the root element");
			continue;
		}
		if (t.kind == XmlToken::End) {
			if (open.empty() || open.back() != t.name)
				input_fail(file, t.line, "XML", "</" + t.name + "> does not close <" +
					   (open.empty() ? std::string("nothing") : open.back()) + ">");
			open.pop_back();
			if (t.name == "CgPoint")
				cur = nullptr;
			continue;
		}
		if (open.empty()) {
			if (root_seen)
				input_fail(file, t.line, "XML", "a second root element");
			if (t.name != "LandXML")
				input_fail(file, t.line, "XML", "root element <" + t.name + "> is not <LandXML>");
			root_seen = true;
		}
		if (t.name == "Metric" || t.name == "Imperial") {
			auto u = t.attrs.find("linearUnit");
			if (u != t.attrs.end()) {
				const std::string v = text_lower(u->second);
				if (v == "meter" || v == "metre")
					unit_m = 1.0;
				else if (v == "foot" || v == "internationalfoot")
					unit_m = 0.3048;
				else if (v == "ussurveyfoot")
					unit_m = 1200.0 / 3937.0;
				else if (v == "millimeter" || v == "millimetre")
					unit_m = 1e-3;
				else
					input_fail(file, t.line, t.name + " linearUnit",
						   text_quote(u->second) + " is not a length unit this reader knows");
			}
		} else if (t.name == "CoordinateSystem") {
			auto w = t.attrs.find("ogcWktCode");
			if (w != t.attrs.end())
				east_first = wkt_east_first(file, t.line, w->second);
		} else if (t.name == "CgPoint") {
			if (cur)
				input_fail(file, t.line, "CgPoint", "a CgPoint inside a CgPoint");
			RawPoint p;
			p.line = t.line;
			auto n = t.attrs.find("name");
			if (n == t.attrs.end())
				n = t.attrs.find("oID");
			if (n == t.attrs.end() || text_trim(n->second).empty())
				input_fail(file, t.line, "CgPoint name", "missing: every point needs a name");
			p.name = text_trim(n->second);
			auto r = t.attrs.find("pntRef");
			if (r != t.attrs.end())
				p.ref = text_trim(r->second);
			raw.push_back(p);
			cur = t.empty ? nullptr : &raw.back();
		}
		if (!t.empty)
			open.push_back(t.name);
	}
	if (!root_seen)
		input_fail(file, 0, "XML", "no <LandXML> element");
	if (!open.empty())
		input_fail(file, 0, "XML", "<" + open.back() + "> not closed at the end of the file");

	std::map<std::string, size_t> by_name;
	std::vector<SurveyPoint> pts;
	for (const auto &r : raw) {
		SurveyPoint p;
		p.id = r.name;
		p.file = file;
		p.line = r.line;
		std::string body = text_trim(r.text);
		if (body.empty() && !r.ref.empty()) {
			auto it = by_name.find(r.ref);
			if (it == by_name.end())
				input_fail(file, r.line, "CgPoint pntRef", "point " + text_quote(r.ref) +
					   " is not defined before " + text_quote(r.name));
			p.xyz_m = pts[it->second].xyz_m;
			p.unusable = pts[it->second].unusable;
		} else {
			std::istringstream in(body);
			std::vector<double> v;
			std::string w;
			while (in >> w)
				v.push_back(text_number(file, r.line, "CgPoint " + text_quote(r.name), w));
			if (v.size() < 2 || v.size() > 3)
				input_fail(file, r.line, "CgPoint " + text_quote(r.name),
					   "expected 2 or 3 coordinates, found " + std::to_string(v.size()));
			const double north = east_first ? v[1] : v[0], east = east_first ? v[0] : v[1];
			p.xyz_m = Eigen::Vector3d(north, east, v.size() == 3 ? v[2] : 0.0) * unit_m;
			if (v.size() == 2)
				p.unusable = input_where(file, r.line, "CgPoint " + text_quote(r.name),
							 "no elevation (a 2D point)");
		}
		by_name.emplace(p.id, pts.size());
		pts.push_back(std::move(p));
	}
	if (pts.empty())
		input_fail(file, 0, "", "LandXML file holds no <CgPoint>");
	return pts;
}

}  // namespace lmscal
