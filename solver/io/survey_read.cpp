// SPDX-License-Identifier: BSD-2-Clause
// survey_read.cpp — a survey file recognised by content and handed to its
// reader (csv, gsi, landxml), and the merge of repeated ids.
#include "survey_read.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "csv.hpp"
#include "error.hpp"
#include "gsi.hpp"
#include "landxml.hpp"
#include "stats.hpp"
#include "textio.hpp"

namespace lmscal {

namespace {

constexpr double kIdenticalTol_m = 1e-6;   // "the same value" written twice

std::string place(const SurveyPoint &p)
{
	return p.file + ":" + std::to_string(p.line);
}

std::string mm(double d_m)
{
	char buf[32];
	std::snprintf(buf, sizeof buf, "%.1f mm", d_m * 1e3);
	return buf;
}

}  // namespace

std::string read_text_file(const std::string &path, size_t max_bytes)
{
	std::ifstream in(path, std::ios::binary);
	if (!in)
		input_fail(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
	if (max_bytes) {
		in.seekg(0, std::ios::end);
		const std::streamoff size = in.tellg();
		if (size > (std::streamoff)max_bytes)
			input_fail(path, 0, "", "file of " + std::to_string((long long)size) +
				   " bytes is larger than the " + std::to_string(max_bytes >> 20) +
				   " MiB accepted for this input");
		in.seekg(0, std::ios::beg);
	}
	std::ostringstream ss;
	ss << in.rdbuf();
	if (in.bad())
		input_fail(path, 0, "", "read error");
	return ss.str();
}

std::vector<SurveyPoint> survey_parse(const std::string &name, const std::string &raw,
				      double sphere_radius_m, SurveyFormat *format_out,
				      const CsvDialect &dialect, RawSurvey *readings)
{
	const std::string text = text_checked(name, raw, kMaxInputBytes);
	if (landxml_looks_like(text)) {
		if (format_out)
			*format_out = SurveyFormat::LandXml;
		return landxml_parse(name, text);
	}
	const auto lines = text_lines(text);
	size_t first = 0;
	while (first < lines.size() && (text_trim(lines[first]).empty() || text_trim(lines[first])[0] == '#'))
		++first;
	if (first == lines.size())
		input_fail(name, 0, "", "no data (empty or only comments)");
	if (gsi_looks_like(lines[first])) {
		if (format_out)
			*format_out = SurveyFormat::Gsi;
		return gsi_parse(name, lines, readings);
	}
	const CsvKind kind = csv_kind(lines, dialect);
	if (kind == CsvKind::NotCsv) {
		// Still read it as CSV when it may be one, for the precise message.
		if (lines[first].find_first_of(",;\t") == std::string::npos)
			input_fail(name, (long)first + 1, "header",
				   "not a survey header: expected a CSV header naming the columns (id,x,y,z, "
				   "Name,Easting,Northing,Elevation or a polar id,hz_*,v_*,sd_m), a Leica GSI "
				   "block or LandXML");
	}
	if (format_out)
		*format_out = kind == CsvKind::Polar ? SurveyFormat::PolarCsv : SurveyFormat::Csv;
	return csv_parse(name, lines, dialect, sphere_radius_m, readings);
}

std::vector<SurveyPoint> survey_read(const std::string &path, double sphere_radius_m,
				     SurveyFormat *format_out, const CsvDialect &dialect)
{
	return survey_parse(path, read_text_file(path, kMaxInputBytes), sphere_radius_m, format_out, dialect);
}

std::vector<SurveyPoint> xyz_csv_parse(const std::string &name, const std::string &raw,
				       const CsvDialect &dialect)
{
	const std::string text = text_checked(name, raw, kMaxInputBytes);
	const auto lines = text_lines(text);
	if (csv_kind(lines, dialect) == CsvKind::Polar)
		input_fail(name, 0, "header", "a polar CSV here; this file takes cartesian id,x,y,z");
	const auto all = csv_parse(name, lines, dialect, 0.0);
	std::vector<SurveyPoint> out;
	std::map<std::string, size_t> seen;
	for (const auto &p : all) {
		auto it = seen.find(p.id);
		if (it == seen.end()) {
			seen[p.id] = out.size();
			out.push_back(p);
			continue;
		}
		const SurveyPoint &q = out[it->second];
		if ((q.xyz_m - p.xyz_m).norm() > kIdenticalTol_m)
			input_fail(p.file, p.line, "id", "point " + text_quote(p.id) +
				   " repeated with different coordinates (first at " + place(q) + ")");
	}
	return out;
}

double survey_repeat_tolerance_m(double ts_sigma_m)
{
	return std::sqrt(2.0 * chi2_quantile(0.99, 3)) * ts_sigma_m;
}

std::map<std::string, SurveyPoint> survey_merge(const std::vector<std::vector<SurveyPoint>> &files,
						double same_tol_m, std::vector<std::string> *notes)
{
	std::map<std::string, std::vector<const SurveyPoint *>> by_id;
	std::vector<std::string> order;
	for (const auto &f : files)
		for (const auto &p : f) {
			auto &v = by_id[p.id];
			if (v.empty())
				order.push_back(p.id);
			v.push_back(&p);
		}
	std::map<std::string, SurveyPoint> out;
	for (const auto &id : order) {
		const auto &all = by_id[id];
		std::vector<const SurveyPoint *> good;
		for (const auto *p : all)
			if (p->unusable.empty())
				good.push_back(p);
		if (good.empty()) {
			out[id] = *all.front();
			continue;
		}
		SurveyPoint m = *good.front();
		if (good.size() == 1) {
			out[id] = m;
			continue;
		}
		// The widest pair decides: within the tolerance, one point.
		double dmax = 0;
		const SurveyPoint *a = good[0], *b = good[0];
		for (size_t i = 0; i < good.size(); ++i)
			for (size_t j = i + 1; j < good.size(); ++j) {
				const double d = (good[i]->xyz_m - good[j]->xyz_m).norm();
				if (d > dmax) {
					dmax = d;
					a = good[i];
					b = good[j];
				}
			}
		if (dmax > same_tol_m) {
			m.unusable = input_where(b->file, b->line, "id", "point " + text_quote(id) +
						 " measured at " + place(*a) + " and " + place(*b) + ", " + mm(dmax) +
						 " apart (more than the " + mm(same_tol_m) +
						 " two measurements of one point may differ by)");
			out[id] = m;
			continue;
		}
		Eigen::Vector3d sum = Eigen::Vector3d::Zero();
		std::string places;
		for (const auto *p : good) {
			sum += p->xyz_m;
			places += (places.empty() ? "" : ", ") + place(*p);
		}
		m.xyz_m = sum / (double)good.size();
		if (dmax > kIdenticalTol_m && notes)
			notes->push_back("survey: point " + text_quote(id) + " measured " + std::to_string(good.size()) +
					 " times (" + places + "), at most " + mm(dmax) + " apart; their mean is used");
		out[id] = m;
	}
	return out;
}

}  // namespace lmscal
