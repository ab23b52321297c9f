// SPDX-License-Identifier: BSD-2-Clause
// cmd_plan.cpp — `lmscal plan`: reads the vehicle file, the approximate
// pose (--pose, a stored version, or the empirical range's centre) and the
// planned spheres, runs the pre-analysis of plan.hpp and prints it as text
// or JSON (docs/design.md contract; options beyond it documented in lmscal(1)).
#include "cmd_plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "error.hpp"
#include "html.hpp"
#include "plan.hpp"
#include "plan_van.hpp"
#include "result_json.hpp"
#include "resultslog.hpp"
#include "store.hpp"
#include "survey.hpp"
#include "survey_read.hpp"
#include "vehicle.hpp"
#include "vehicle_read.hpp"

namespace lmscal {

namespace {

using json = nlohmann::json;

// The TS frame of the default roof: levelled, axes along the vehicle's, its
// origin at the station (vehicle frame), 6 m to the side of the van.
const double kDefaultStation[3] = {0.0, -6.0, 0.0};

const char kPlanHelp[] =
	"usage: lmscal plan --vehicle FILE [--scanner NAME]\n"
	"                   [--pose x,y,z,alpha,beta,gamma | --store DIR] [--spheres FILE.csv]\n"
	"                   [--ts-sigma-mm N] [--station x,y,z] [--seconds S] [--range-noise-mm N]\n"
	"                   [--frequency-hz F] [--resolution-deg D] [--side positive|negative]\n"
	"                   [--count N] [--site FILE | --ground-z-m Z] [--lever-m L]\n"
	"                   [--setups N|x,y,z;...] [--faces 1|2] [--rounds K]\n"
	"                   [--sigma-hz-arcsec S] [--sigma-v-arcsec S] [--sigma-d-mm A]\n"
	"                   [--sigma-d-ppm B] [--centring-mm C]\n"
	"                   [--target-deg D] [--target-mm M] [--json]\n"
	"\n"
	"Pre-analysis: the standard deviations `lmscal solve` would report for the\n"
	"planned sphere centres (--spheres, CSV id,x,y,z in the scanner frame), the\n"
	"fix sigma and lock time the daemon would give each sphere, and the weakest\n"
	"parameter with the reason.  Without --spheres it recommends --count (3)\n"
	"positions on stands the site's stand_height_m above its ground (site:\n"
	"in the vehicle file or --site; a recommendation without a ground is\n"
	"refused), 1-4 m away, S 20-35 mm, inside the scan fan, that minimise the\n"
	"worst predicted sigma (angles weighed as the shift they make at\n"
	"--lever-m, 10 m).  --setups, --faces, --rounds and the instrument\n"
	"options plan the survey as raw readings adjusted as one network; without\n"
	"them the TS points are coordinates at ts_sigma_m.  --target-deg and\n"
	"--target-mm ask for the cheapest procedure that reaches them.  The pose\n"
	"defaults to the centre of the scanner's empirical range; --store takes\n"
	"the accepted version's extrinsics and its surveyed roof points.  Without\n"
	"--scanner every scanner of the vehicle file is planned at once (--count\n"
	"spheres each), under one survey whose set-ups read every scanner's points;\n"
	"a target is then met by every scanner.  See lmscal(1).\n";

std::vector<double> parse_list(const std::string &opt, const std::string &v, size_t n)
{
	std::vector<double> out;
	std::stringstream ss(v);
	std::string item;
	while (std::getline(ss, item, ',')) {
		char *end = nullptr;
		errno = 0;
		const double d = std::strtod(item.c_str(), &end);
		if (item.empty() || *end || errno || !std::isfinite(d))
			throw InputError(opt + ": '" + item + "' is not a number");
		out.push_back(d);
	}
	if (out.size() != n)
		throw InputError(opt + ": " + std::to_string(n) + " comma-separated numbers expected, got '" + v + "'");
	return out;
}

double parse_num(const std::string &opt, const std::string &v, double lo, double hi)
{
	const double d = parse_list(opt, v, 1)[0];
	if (!(d >= lo && d <= hi)) {
		char buf[160];
		std::snprintf(buf, sizeof buf, "%s: %s outside [%g, %g]", opt.c_str(), v.c_str(), lo, hi);
		throw InputError(buf);
	}
	return d;
}

// The --spheres file: the cartesian CSV of the --points file (id,x,y,z in
// the scanner frame), or, when the header names range_m, the polar form
// id,range_m,angle_deg,s_m: the centre's distance from the scanner in the
// scan plane, its telegram angle (as in the daemon's beams: x = −d·cos θ,
// z = −d·sin θ) and its offset S from the plane, on the --side.
std::vector<PlannedSphere> read_planned(const std::string &path, int side)
{
	const std::string text = read_text_file(path);
	std::vector<std::string> lines;
	{
		std::stringstream ss(text);
		std::string l;
		while (std::getline(ss, l)) {
			if (!l.empty() && l.back() == '\r')
				l.pop_back();
			lines.push_back(l);
		}
	}
	size_t h = 0;
	while (h < lines.size() && (lines[h].empty() || lines[h][0] == '#'))
		++h;
	if (h == lines.size() || lines[h].find("range_m") == std::string::npos) {
		std::vector<PlannedSphere> out;
		for (const auto &p : xyz_csv_parse(path, text))
			out.push_back({p.id, p.xyz_m, p.line});
		return out;
	}
	auto split = [](const std::string &l) {
		std::vector<std::string> f;
		std::stringstream ss(l);
		std::string item;
		while (std::getline(ss, item, ','))
			f.push_back(item);
		if (!l.empty() && l.back() == ',')
			f.push_back("");
		return f;
	};
	const auto head = split(lines[h]);
	const char *const need[4] = {"id", "range_m", "angle_deg", "s_m"};
	int col[4];
	for (int k = 0; k < 4; ++k) {
		col[k] = -1;
		for (size_t c = 0; c < head.size(); ++c)
			if (head[c] == need[k])
				col[k] = (int)c;
		if (col[k] < 0)
			throw InputError(path + ":" + std::to_string(h + 1) + ": header: no column '" + need[k] +
					 "' (polar form: id,range_m,angle_deg,s_m)");
	}
	std::vector<PlannedSphere> out;
	for (size_t i = h + 1; i < lines.size(); ++i) {
		if (lines[i].empty() || lines[i][0] == '#')
			continue;
		const std::string where = path + ":" + std::to_string(i + 1) + ": ";
		const auto f = split(lines[i]);
		if (f.size() != head.size())
			throw InputError(where + std::to_string(f.size()) + " fields, the header has " +
					 std::to_string(head.size()));
		double v[3];
		for (int k = 1; k < 4; ++k) {
			const std::string &t = f[(size_t)col[k]];
			char *end = nullptr;
			errno = 0;
			v[k - 1] = std::strtod(t.c_str(), &end);
			if (t.empty() || *end || errno || !std::isfinite(v[k - 1]))
				throw InputError(where + need[k] + ": '" + t + "' is not a finite number");
		}
		if (f[(size_t)col[0]].empty())
			throw InputError(where + "id: empty");
		if (!(v[0] > 0))
			throw InputError(where + "range_m: must be positive");
		if (!(v[2] >= 0))
			throw InputError(where + "s_m: must not be negative (the side is --side)");
		const double th = v[1] * 3.14159265358979323846 / 180.0;
		out.push_back({f[(size_t)col[0]],
			       Eigen::Vector3d(-v[0] * std::cos(th), side * v[2], -v[0] * std::sin(th)), (long)(i + 1)});
	}
	for (size_t i = 0; i < out.size(); ++i)
		for (size_t j = 0; j < i; ++j)
			if (out[i].id == out[j].id)
				throw InputError(path + ":" + std::to_string(out[i].line) + ": id: '" + out[i].id +
						 "' repeated");
	return out;
}

// --setups: a count of automatic set-ups, or instrument centres x,y,z in
// the vehicle frame separated by ';'.
void parse_setups(const std::string &v, PlanSurvey *sv)
{
	if (v.find(',') == std::string::npos) {
		sv->setups = (int)parse_num("--setups", v, 1, 20);
		if (sv->setups != parse_num("--setups", v, 1, 20))
			throw InputError("--setups: '" + v + "' is not a whole number");
		return;
	}
	std::stringstream ss(v);
	std::string item;
	while (std::getline(ss, item, ';')) {
		if (item.empty())
			continue;
		const auto xyz = parse_list("--setups", item, 3);
		sv->stations_V.emplace_back(xyz[0], xyz[1], xyz[2]);
	}
	if (sv->stations_V.empty() || sv->stations_V.size() > 20)
		throw InputError("--setups: 1 to 20 positions x,y,z;... expected, got '" + v + "'");
	sv->setups = (int)sv->stations_V.size();
}

json survey_json(const PlanSetup &setup)
{
	const PlanSurvey &sv = setup.survey;
	if (!sv.raw)
		return {{"survey", "coordinates"}, {"ts_sigma_m", setup.veh.ts_sigma_m}};
	json st = json::array();
	const VehicleFrame vf = vehicle_frame_from_roof(setup.roof_T, setup.veh.antenna_height_m, setup.veh.heading);
	for (const auto &p : plan_stations(setup)) {
		const Eigen::Vector3d v = vf.R_TC.transpose() * (p - vf.O);
		st.push_back({{"x", v(0)}, {"y", v(1)}, {"z", v(2)}});
	}
	const double arcsec = 180.0 * 3600.0 / 3.14159265358979323846;
	json inst;
	if (sv.inst.from_instrument)
		inst = {{"sigma_hz_arcsec", sv.inst.sigma_hz_rad * arcsec}, {"sigma_v_arcsec", sv.inst.sigma_v_rad * arcsec},
			{"sigma_d_mm", sv.inst.sigma_d_m * 1e3}, {"sigma_d_ppm", sv.inst.sigma_d_ppm},
			{"centring_mm", sv.inst.centring_m * 1e3}};
	else
		inst = {{"from_ts_sigma_m", setup.veh.ts_sigma_m}};
	return {{"survey", "raw"}, {"setups", st}, {"faces", sv.faces}, {"rounds", sv.rounds}, {"instrument", inst}};
}

json sphere_json(const PlanSetup &setup, const PlannedSphere &s, const FixPrediction &f, bool used)
{
	json j{{"id", s.id}, {"x", s.p_S(0)}, {"y", s.p_S(1)}, {"z", s.p_S(2)}};
	const Eigen::Vector3d p_V = plan_scanner_to_vehicle(setup, s.p_S);
	j["vehicle_m"] = {p_V(0), p_V(1), p_V(2)};
	const double h = plan_height_above_ground(setup, s.p_S);
	j["height_m"] = std::isfinite(h) ? json(h) : json(nullptr);
	j["lock_s"] = f.locks ? json(f.lock_s) : json(nullptr);
	j["sigma"] = f.detected ? json{{"x", f.sigma_m(0)}, {"y", f.sigma_m(1)}, {"z", f.sigma_m(2)}}
				: json(nullptr);
	j["range_m"] = f.range_m;
	j["angle_deg"] = f.angle_deg;
	j["s_m"] = f.s_m;
	j["beams"] = f.beams;
	j["scans"] = f.scans;
	j["quality"] = f.quality;
	j["used"] = used;
	return j;
}

// One scanner's prediction: its sigmas, spheres, weakest parameter, floor.
json prediction_json(const PlanSetup &setup, const std::vector<PlannedSphere> &spheres, const PlanPrediction &pr,
		     bool recommended)
{
	json j;
	j["predicted_sigma"] = sigma_json(pr.sigma);
	json arr = json::array();
	for (size_t i = 0; i < spheres.size(); ++i)
		arr.push_back(sphere_json(setup, spheres[i], pr.fixes[i], pr.used[i]));
	j["spheres"] = arr;
	j["weakest"] = kPlanParamNames[pr.weakest];
	j["weakest_reason"] = pr.why;
	j["floor"] = sigma_json(pr.floor);
	j["vehicle_sigma"] = sigma_json(pr.vehicle_sigma);
	if (recommended) {
		json rec = json::array();
		for (const auto &s : spheres)
			rec.push_back({{"id", s.id}, {"x", s.p_S(0)}, {"y", s.p_S(1)}, {"z", s.p_S(2)}});
		j["recommended"] = rec;
	} else {
		j["recommended"] = nullptr;
	}
	return j;
}

json heading_bias_json(const HeadingBias &hb)
{
	return {{"measured_deg", hb.measured_deg}, {"roll_deg", hb.roll_deg}, {"pitch_deg", hb.pitch_deg},
		{"tilt_deg", hb.tilt_deg}, {"rms_deg", hb.rms_deg}, {"max_deg", hb.max_deg}};
}

json settings_json(const PlanSetup &setup, const PlanReach &reach, const std::string &ground_from)
{
	return {{"ts_sigma_m", setup.veh.ts_sigma_m},
		{"sphere_sigma_floor_m", setup.veh.sphere_sigma_floor_m},
		{"feature_sigma_m", setup.veh.feature_sigma_m},
		{"range_noise_m", setup.sensor.sigma_r_m},
		{"seconds", setup.sensor.dwell_s},
		{"frequency_hz", setup.sensor.frequency_hz},
		{"resolution_deg", setup.sensor.resolution_deg},
		{"lever_m", setup.lever_m},
		{"ground_z_m", std::isfinite(setup.ground_z_m) ? json(setup.ground_z_m) : json(nullptr)},
		{"ground_from", ground_from.empty() ? json(nullptr) : json(ground_from)},
		{"stand_height_m", {reach.stand_min_m, reach.stand_max_m}}};
}

// The plan's header: the scanner (or the van), the ground, the survey.
void print_header(const PlanSetup &setup, const std::string &who, const std::string &ground_from)
{
	std::printf("lmscal plan: %s, %.0f s per sphere, range noise %.1f mm\n", who.c_str(),
		    setup.sensor.dwell_s, setup.sensor.sigma_r_m * 1e3);
	if (std::isfinite(setup.ground_z_m))
		std::printf("ground: vehicle z %.3f m (%s)\n", setup.ground_z_m, ground_from.c_str());
	else
		std::printf("ground: not known (no site: block, --site or --ground-z-m); heights above it not shown\n");
	const PlanSurvey &sv = setup.survey;
	if (!sv.raw) {
		std::printf("survey: coordinates, %.1f mm per TS axis (ts_sigma_m)\n\n", setup.veh.ts_sigma_m * 1e3);
	} else {
		std::printf("survey: raw readings, %d face%s, %d round%s; ", sv.faces, sv.faces == 1 ? "" : "s",
			    sv.rounds, sv.rounds == 1 ? "" : "s");
		if (sv.inst.from_instrument)
			std::printf("instrument %.1f\" / %.1f\", %.2f mm + %.1f ppm, centring %.2f mm\n",
				    sv.inst.sigma_hz_rad * 206264.806, sv.inst.sigma_v_rad * 206264.806,
				    sv.inst.sigma_d_m * 1e3, sv.inst.sigma_d_ppm, sv.inst.centring_m * 1e3);
		else
			std::printf("weights from ts_sigma_m %.1f mm\n", setup.veh.ts_sigma_m * 1e3);
		const VehicleFrame vf =
			vehicle_frame_from_roof(setup.roof_T, setup.veh.antenna_height_m, setup.veh.heading);
		int k = 0;
		for (const auto &p : plan_stations(setup)) {
			const Eigen::Vector3d v = vf.R_TC.transpose() * (p - vf.O);
			std::printf("  set-up %d: instrument at vehicle (%.2f, %.2f, %.2f) m%s\n", ++k, v(0), v(1), v(2),
				    sv.stations_V.empty() && !std::isfinite(setup.ground_z_m)
					    ? " (at the scanner's height: the ground is not known)" : "");
		}
		std::printf("\n");
	}
}

// One scanner's spheres and predicted sigmas.
void print_prediction(const PlanSetup &setup, const std::vector<PlannedSphere> &sp, const PlanPrediction &pr,
		      bool recommended)
{
	std::printf("%s spheres (scanner frame)\n", recommended ? "recommended" : "planned");
	std::printf("  id        x (m)    y (m)    z (m)  range   angle  height  beams  lock (s)  "
		    "fix sigma x/y/z (mm)  quality\n");
	for (size_t i = 0; i < sp.size(); ++i) {
		const FixPrediction &f = pr.fixes[i];
		char lock[16] = "-";
		if (f.locks)
			std::snprintf(lock, sizeof lock, "%.1f", f.lock_s);
		char sig[40] = "-";
		if (f.detected)
			std::snprintf(sig, sizeof sig, "%.2f/%.2f/%.2f", f.sigma_m(0) * 1e3, f.sigma_m(1) * 1e3,
				      f.sigma_m(2) * 1e3);
		std::printf("  %-6s %8.3f %8.3f %8.3f %6.2f %7.1f %7.2f %6d %9s  %-20s  %s%s\n", sp[i].id.c_str(),
			    sp[i].p_S(0), sp[i].p_S(1), sp[i].p_S(2), f.range_m, f.angle_deg,
			    plan_height_above_ground(setup, sp[i].p_S), f.beams, lock, sig,
			    f.quality.c_str(), pr.used[i] ? "" : " (not used)");
	}
	std::printf("\npredicted sigma of the extrinsics (scanner -> vehicle)\n");
	std::printf("  x %.2f mm   y %.2f mm   z %.2f mm   alpha %.3f deg   beta %.3f deg   gamma %.3f deg\n",
		    pr.sigma.x_m * 1e3, pr.sigma.y_m * 1e3, pr.sigma.z_m * 1e3, pr.sigma.alpha_deg,
		    pr.sigma.beta_deg, pr.sigma.gamma_deg);
	std::printf("floor (the vehicle frame alone, no placement lowers it)\n");
	std::printf("  x %.2f mm   y %.2f mm   z %.2f mm   alpha %.3f deg   beta %.3f deg   gamma %.3f deg\n",
		    pr.floor.x_m * 1e3, pr.floor.y_m * 1e3, pr.floor.z_m * 1e3, pr.floor.alpha_deg,
		    pr.floor.beta_deg, pr.floor.gamma_deg);
	std::printf("\nweakest: %s\n", pr.why.c_str());
}

void print_text(const PlanSetup &setup, const std::vector<PlannedSphere> &sp, const PlanPrediction &pr,
		bool recommended, const std::string &ground_from)
{
	print_header(setup, "scanner " + setup.sc.name, ground_from);
	print_prediction(setup, sp, pr, recommended);
}

// The tilt of the heading bias statement: a van parked on a depot floor or
// a yard stands within about 2° of level.
constexpr double kHeadingBiasTiltDeg = 2.0;

void print_heading_bias(const HeadingBias &hb)
{
	std::printf("\nheading: horizontal: the heading is the antenna line's bearing, biased once the van stands "
		    "out of level: %+.3f deg at the roof's tilt (roll %.2f, pitch %.2f deg); at %.0f deg out of level "
		    "%.3f deg RMS over the tilt's directions, up to %.3f deg, which no sigma shows\n",
		    hb.measured_deg, hb.roll_deg, hb.pitch_deg, hb.tilt_deg, hb.rms_deg, hb.max_deg);
}

// The van: every scanner of the vehicle file under one survey whose set-ups
// they share (plan_van.hpp).  A recommendation, or with a target the
// cheapest procedure with which every scanner reaches it.
int plan_van_run(const std::vector<PlanSetup> &setups_in, const PlanReach &reach, int count,
		 const PlanTarget *target, bool want_json, const std::string &ground_from)
{
	std::vector<PlanVanScanner> van;
	PlanVanSearch search;
	std::vector<PlanSetup> setups = setups_in;
	if (target) {
		search = plan_van_cheapest(setups, reach, *target);
		van = search.scanners;
	} else {
		if (setups[0].survey.raw)
			setups = plan_van_share_stations(setups);
		van = plan_van_recommend(setups, count, reach);
	}
	for (const auto &v : van)
		if (!v.pred.ok)
			throw InputError("scanner " + v.setup.sc.name + ": planned geometry refused by the solver: " +
					 v.pred.error);
	const PlanSetup &s0 = van[0].setup;
	std::vector<int> per;
	int total = 0;
	for (const auto &v : van) {
		int n = 0;
		for (bool u : v.pred.used)
			n += u;
		per.push_back(n);
		total += n;
	}
	const PlanSurvey &sv = s0.survey;
	const int n_setups = sv.raw ? (int)plan_stations(s0).size() : 1;
	const double cost = plan_van_cost_min(n_setups, sv.faces, sv.rounds, per);
	// The worst angle and translation over the scanners, and whose.
	double worst_deg = 0, worst_m = 0;
	std::string worst_deg_of, worst_m_of;
	for (const auto &v : van)
		for (int k = 0; k < 3; ++k) {
			if (pose_param(v.pred.sigma, k) > worst_m) {
				worst_m = pose_param(v.pred.sigma, k);
				worst_m_of = v.setup.sc.name;
			}
			if (pose_param(v.pred.sigma, k + 3) > worst_deg) {
				worst_deg = pose_param(v.pred.sigma, k + 3);
				worst_deg_of = v.setup.sc.name;
			}
		}
	const bool horizontal = s0.veh.heading == Heading::Horizontal;
	HeadingBias hb;
	if (horizontal)
		hb = plan_heading_bias(s0.veh, s0.roof_T, kHeadingBiasTiltDeg);
	if (want_json) {
		json j;
		json arr = json::array();
		for (const auto &v : van) {
			json one = prediction_json(v.setup, v.spheres, v.pred, true);
			one["scanner"] = v.setup.sc.name;
			arr.push_back(one);
		}
		j["scanners"] = arr;
		j["worst"] = {{"deg", worst_deg}, {"deg_scanner", worst_deg_of}, {"m", worst_m}, {"m_scanner", worst_m_of}};
		json pj = survey_json(s0);
		pj["spheres"] = total;
		pj["spheres_per_scanner"] = per;
		pj["cost_min"] = sv.raw ? json(cost) : json(nullptr);
		j["procedure"] = pj;
		if (target) {
			json tj{{"deg", std::isfinite(target->deg) ? json(target->deg) : json(nullptr)},
				{"mm", std::isfinite(target->mm) ? json(target->mm) : json(nullptr)},
				{"met", search.met}};
			json tried = json::array();
			for (const auto &t : search.tried) {
				json sig = json::array();
				for (const auto &p : t.sigma)
					sig.push_back(sigma_json(p));
				tried.push_back({{"spheres_per_scanner", t.proc.spheres}, {"setups", t.proc.setups},
						 {"faces", t.proc.faces}, {"rounds", t.proc.rounds},
						 {"cost_min", t.cost_min}, {"met", t.met},
						 {"sigma", t.ok ? sig : json(nullptr)}});
			}
			tj["tried"] = tried;
			j["target"] = tj;
		}
		if (horizontal)
			j["heading_bias"] = heading_bias_json(hb);
		j["settings"] = settings_json(s0, reach, ground_from);
		std::cout << j.dump(2) << "\n";
	} else {
		std::string names;
		for (const auto &v : van)
			names += (names.empty() ? "" : ", ") + v.setup.sc.name;
		print_header(s0, "the van, " + std::to_string(van.size()) + " scanner" + (van.size() == 1 ? "" : "s") +
					 " (" + names + ")" + (sv.raw ? ", every set-up reading every scanner's points" : ""),
			     ground_from);
		for (const auto &v : van) {
			std::printf("== scanner %s\n", v.setup.sc.name.c_str());
			print_prediction(v.setup, v.spheres, v.pred, true);
			std::printf("\n");
		}
		std::printf("the van: worst angle %.3f deg (%s), worst translation %.2f mm (%s); %d spheres in all",
			    worst_deg, worst_deg_of.c_str(), worst_m * 1e3, worst_m_of.c_str(), total);
		if (sv.raw)
			std::printf(", %d set-up%s, %d face%s, %d round%s: %.0f field minutes", n_setups,
				    n_setups == 1 ? "" : "s", sv.faces, sv.faces == 1 ? "" : "s", sv.rounds,
				    sv.rounds == 1 ? "" : "s", cost);
		std::printf("\n");
		if (target) {
			std::printf("target:%s%s -> %s with %d spheres per scanner, %d set-up%s, %d face%s, %d round%s "
				    "(%zu procedures tried in cost order)\n",
				    std::isfinite(target->deg) ? (" " + std::to_string(target->deg) + " deg").c_str() : "",
				    std::isfinite(target->mm) ? (" " + std::to_string(target->mm) + " mm").c_str() : "",
				    search.met ? "met by every scanner" : "NOT met by every scanner with any procedure tried; the best",
				    search.proc.spheres, search.proc.setups, search.proc.setups == 1 ? "" : "s",
				    search.proc.faces, search.proc.faces == 1 ? "" : "s", search.proc.rounds,
				    search.proc.rounds == 1 ? "" : "s", search.tried.size());
		}
		if (horizontal)
			print_heading_bias(hb);
	}
	return target && !search.met ? kExitFlagged : kExitOk;
}

}  // namespace

int cmd_plan(int argc, char **argv)
{
	CliArgs args;
	try {
		args = cli_parse(argc, argv,
				 {"--vehicle", "--scanner", "--pose", "--store", "--spheres", "--ts-sigma-mm",
				  "--station", "--seconds", "--range-noise-mm", "--frequency-hz",
				  "--resolution-deg", "--side", "--count", "--ground-z-m", "--lever-m", "--site",
				  "--setups", "--faces", "--rounds", "--sigma-hz-arcsec", "--sigma-v-arcsec",
				  "--sigma-d-mm", "--sigma-d-ppm", "--centring-mm", "--target-deg", "--target-mm"},
				 {"--json", "--help"});
	} catch (const CliError &e) {
		if (e.kind == CliError::Unknown)
			std::fprintf(stderr, "lmscal plan: unknown argument '%s' (see lmscal plan --help)\n",
				     e.word.c_str());
		else
			std::fprintf(stderr, "lmscal plan: %s\n", e.what());
		return kExitUsage;
	}
	for (const std::string &w : args.positional) {
		if (w != "-h") {
			std::fprintf(stderr, "lmscal plan: unknown argument '%s' (see lmscal plan --help)\n", w.c_str());
			return kExitUsage;
		}
		args.flags.insert("--help");
	}
	if (args.has("--help")) {
		std::fputs(kPlanHelp, stdout);
		return kExitOk;
	}
	std::map<std::string, std::string> opt = args.opts;
	const bool want_json = args.has("--json");
	if (!opt.count("--vehicle")) {
		std::fprintf(stderr, "lmscal plan: --vehicle is required (see lmscal plan --help)\n");
		return kExitUsage;
	}
	// Without --scanner every scanner of the vehicle file is planned, under
	// one survey: a pose or a sphere file is one scanner's.
	const bool van = !opt.count("--scanner");
	if (van && (opt.count("--pose") || opt.count("--spheres"))) {
		std::fprintf(stderr, "lmscal plan: %s is one scanner's: give --scanner, or leave it out to plan "
				     "every scanner from the empirical ranges or --store\n",
			     opt.count("--pose") ? "--pose" : "--spheres");
		return kExitUsage;
	}
	if (opt.count("--pose") && opt.count("--store")) {
		std::fprintf(stderr, "lmscal plan: give one of --pose and --store\n");
		return kExitUsage;
	}
	if (opt.count("--station") && opt.count("--store")) {
		std::fprintf(stderr, "lmscal plan: --station places the default roof; with --store the stored "
				     "survey's roof points are used\n");
		return kExitUsage;
	}
	try {
		const std::string vpath = opt["--vehicle"];
		PlanSetup setup;
		setup.veh = vehicle_load(vpath);
		if (setup.veh.scanners.empty())
			throw InputError(vpath + ":0: scanners: none");
		const std::string scanner = van ? setup.veh.scanners[0].name : opt["--scanner"];
		const ScannerConfig *sc = setup.veh.scanner(scanner);
		if (!sc) {
			std::string known;
			for (const auto &s : setup.veh.scanners)
				known += (known.empty() ? "" : ", ") + s.name;
			throw InputError(vpath + ":0: scanners: no scanner '" + scanner + "' (known: " + known + ")");
		}
		setup.sc = *sc;
		setup.sensor.radius_m = setup.veh.sphere_radius_m;
		if (opt.count("--ts-sigma-mm"))
			setup.veh.ts_sigma_m = parse_num("--ts-sigma-mm", opt["--ts-sigma-mm"], 0.01, 1000) * 1e-3;
		if (opt.count("--seconds"))
			setup.sensor.dwell_s = parse_num("--seconds", opt["--seconds"], 0.1, 3600);
		if (opt.count("--range-noise-mm"))
			setup.sensor.sigma_r_m = parse_num("--range-noise-mm", opt["--range-noise-mm"], 0.01, 1000) * 1e-3;
		if (opt.count("--frequency-hz"))
			setup.sensor.frequency_hz = parse_num("--frequency-hz", opt["--frequency-hz"], 1, 1000);
		if (opt.count("--resolution-deg"))
			setup.sensor.resolution_deg = parse_num("--resolution-deg", opt["--resolution-deg"], 0.01, 5);
		// The ground and the stands: --ground-z-m, else a --site file, else
		// the vehicle file's site: block; never a default.
		SiteConfig site = setup.veh.site;
		std::string ground_from;
		if (opt.count("--site")) {
			if (opt.count("--ground-z-m"))
				throw InputError("give one of --site and --ground-z-m");
			site = site_load(opt["--site"]);
		}
		if (site.ground_set) {
			setup.ground_z_m = site.ground_z_m;
			ground_from = site.file + ":" + std::to_string(site.line) +
				      (opt.count("--site") ? " (--site)" : " (the vehicle file's site: block)");
		}
		if (opt.count("--ground-z-m")) {
			setup.ground_z_m = parse_num("--ground-z-m", opt["--ground-z-m"], -100, 100);
			ground_from = "--ground-z-m";
		}
		PlanReach reach;
		reach.stand_min_m = site.stand_lo_m;
		reach.stand_max_m = site.stand_hi_m;
		// The survey: raw readings as one network once any of its options is given.
		PlanSurvey &sv = setup.survey;
		sv.inst = setup.veh.instrument;
		const char *const survey_opts[] = {"--setups", "--faces", "--rounds", "--sigma-hz-arcsec",
						   "--sigma-v-arcsec", "--sigma-d-mm", "--sigma-d-ppm", "--centring-mm",
						   "--target-deg", "--target-mm"};
		for (const char *o : survey_opts)
			sv.raw = sv.raw || opt.count(o);
		if (opt.count("--setups"))
			parse_setups(opt["--setups"], &sv);
		if (opt.count("--faces"))
			sv.faces = (int)parse_num("--faces", opt["--faces"], 1, 2);
		if (opt.count("--faces") && sv.faces != parse_num("--faces", opt["--faces"], 1, 2))
			throw InputError("--faces: 1 or 2");
		if (opt.count("--rounds")) {
			const double r = parse_num("--rounds", opt["--rounds"], 1, 20);
			sv.rounds = (int)r;
			if (sv.rounds != r)
				throw InputError("--rounds: '" + opt["--rounds"] + "' is not a whole number");
		}
		const bool inst_opts = opt.count("--sigma-hz-arcsec") || opt.count("--sigma-v-arcsec") ||
				       opt.count("--sigma-d-mm") || opt.count("--sigma-d-ppm") ||
				       opt.count("--centring-mm");
		if (inst_opts) {
			const double arcsec = 3.14159265358979323846 / (180.0 * 3600.0);
			if (!sv.inst.from_instrument &&
			    (!opt.count("--sigma-hz-arcsec") || !opt.count("--sigma-d-mm")))
				throw InputError("the vehicle file has no instrument: block: give at least "
						 "--sigma-hz-arcsec and --sigma-d-mm");
			if (!sv.inst.from_instrument) {
				sv.inst.sigma_d_ppm = 0;
				sv.inst.centring_m = 0;
			}
			sv.inst.from_instrument = true;
			if (opt.count("--sigma-hz-arcsec")) {
				sv.inst.sigma_hz_rad = parse_num("--sigma-hz-arcsec", opt["--sigma-hz-arcsec"], 0.01, 600) * arcsec;
				if (!opt.count("--sigma-v-arcsec"))
					sv.inst.sigma_v_rad = sv.inst.sigma_hz_rad;
			}
			if (opt.count("--sigma-v-arcsec"))
				sv.inst.sigma_v_rad = parse_num("--sigma-v-arcsec", opt["--sigma-v-arcsec"], 0.01, 600) * arcsec;
			if (opt.count("--sigma-d-mm"))
				sv.inst.sigma_d_m = parse_num("--sigma-d-mm", opt["--sigma-d-mm"], 0.01, 1000) * 1e-3;
			if (opt.count("--sigma-d-ppm"))
				sv.inst.sigma_d_ppm = parse_num("--sigma-d-ppm", opt["--sigma-d-ppm"], 0, 1000);
			if (opt.count("--centring-mm"))
				sv.inst.centring_m = parse_num("--centring-mm", opt["--centring-mm"], 0, 1000) * 1e-3;
		}
		sv.inst.ts_sigma_m = setup.veh.ts_sigma_m;
		PlanTarget target;
		if (opt.count("--target-deg"))
			target.deg = parse_num("--target-deg", opt["--target-deg"], 1e-6, 90);
		if (opt.count("--target-mm"))
			target.mm = parse_num("--target-mm", opt["--target-mm"], 1e-6, 1e4);
		const bool want_target = opt.count("--target-deg") || opt.count("--target-mm");
		if (opt.count("--lever-m"))
			setup.lever_m = parse_num("--lever-m", opt["--lever-m"], 0, 1e4);
		if (opt.count("--side")) {
			const std::string s = opt["--side"];
			if (s != "positive" && s != "negative")
				throw InputError("--side: '" + s + "' must be positive or negative");
			setup.side = s == "positive" ? 1 : -1;
		}
		int count = 3;
		if (opt.count("--count"))
			count = (int)parse_num("--count", opt["--count"], 2, 12);

		Eigen::Vector3d roof_V[6];
		plan_default_roof_vehicle(roof_V);
		Eigen::Vector3d station(kDefaultStation[0], kDefaultStation[1], kDefaultStation[2]);
		if (opt.count("--station")) {
			const auto v = parse_list("--station", opt["--station"], 3);
			station = Eigen::Vector3d(v[0], v[1], v[2]);
		}
		for (int i = 0; i < 6; ++i)
			setup.roof_T[i] = roof_V[i] - station;
		// The approximate pose of a scanner: --pose, its accepted version in
		// --store (whose surveyed roof points replace the default roof), or
		// the centre of its empirical range.
		bool roof_from_store = false;
		auto pose_of = [&](const ScannerConfig &c) {
			if (opt.count("--pose")) {
				const auto v = parse_list("--pose", opt["--pose"], 6);
				return Pose{v[0], v[1], v[2], v[3], v[4], v[5]};
			}
			if (opt.count("--store")) {
				const std::string dir = opt["--store"];
				const int ver = store_current(dir, c.name);
				if (ver == 0)
					throw InputError("--store " + dir + ": scanner '" + c.name + "' has no accepted version");
				const SolveResult r = store_load(dir, c.name, ver);
				if (!roof_from_store) {
					const auto ids = setup.veh.roof_ids();
					for (int i = 0; i < 6; ++i) {
						auto it = r.roof_ts.find(ids[i]);
						if (it == r.roof_ts.end() || it->second.size() != 3)
							throw InputError("--store " + dir + ": version " + std::to_string(ver) +
									 " of " + c.name + " has no roof point '" + ids[i] + "'");
						setup.roof_T[i] = Eigen::Vector3d(it->second[0], it->second[1], it->second[2]);
					}
					roof_from_store = true;
				}
				return r.extrinsics.value;
			}
			double m[6];
			for (int k = 0; k < 6; ++k) {
				if (!c.range[k].set)
					throw InputError(vpath + ":" + std::to_string(c.line) + ": empirical_range: " +
							 kPoseParamNames[k] + " not set for scanner " + c.name +
							 ": give the pose with --pose or --store");
				m[k] = c.range[k].centre;
			}
			return Pose{m[0], m[1], m[2], m[3], m[4], m[5]};
		};
		setup.extrinsics = pose_of(*sc);
		if (van) {
			std::vector<PlanSetup> setups;
			for (const auto &c : setup.veh.scanners) {
				PlanSetup s1 = setup;
				s1.sc = c;
				s1.extrinsics = pose_of(c);
				setups.push_back(s1);
			}
			return plan_van_run(setups, reach, count, want_target ? &target : nullptr, want_json, ground_from);
		}

		std::vector<PlannedSphere> spheres;
		const bool recommend = !opt.count("--spheres");
		if (want_target && !recommend)
			throw InputError("--target-deg/--target-mm search the placement too: leave out --spheres");
		PlanSearch search;
		if (want_target) {
			search = plan_cheapest(setup, reach, target);
			sv.setups = search.proc.setups;
			sv.faces = search.proc.faces;
			sv.rounds = search.proc.rounds;
			spheres = search.spheres;
		} else if (!recommend) {
			spheres = read_planned(opt["--spheres"], setup.side);
			for (const auto &p : spheres)
				if (p.id == sc->feature_id)
					throw InputError(opt["--spheres"] + ":" + std::to_string(p.line) +
							 ": id: '" + p.id + "' is the feature point, not a sphere");
		} else {
			spheres = plan_recommend(setup, count, reach);
		}
		const PlanPrediction pr = want_target ? search.pred : plan_predict(setup, spheres);
		if (!pr.ok)
			throw InputError("planned geometry refused by the solver: " + pr.error);
		const bool horizontal = setup.veh.heading == Heading::Horizontal;
		HeadingBias hb;
		if (horizontal)
			hb = plan_heading_bias(setup.veh, setup.roof_T, kHeadingBiasTiltDeg);
		PlanProcedure proc;
		proc.spheres = 0;
		for (bool u : pr.used)
			proc.spheres += u;
		proc.setups = sv.raw ? (int)plan_stations(setup).size() : 1;
		proc.faces = sv.faces;
		proc.rounds = sv.rounds;
		if (want_json) {
			json j = prediction_json(setup, spheres, pr, recommend);
			json pj = survey_json(setup);
			pj["spheres"] = proc.spheres;
			if (sv.raw)
				pj["cost_min"] = plan_cost_min(proc);
			j["procedure"] = pj;
			if (want_target) {
				json tj{{"deg", std::isfinite(target.deg) ? json(target.deg) : json(nullptr)},
					{"mm", std::isfinite(target.mm) ? json(target.mm) : json(nullptr)},
					{"met", search.met}};
				json tried = json::array();
				for (const auto &t : search.tried)
					tried.push_back({{"spheres", t.proc.spheres}, {"setups", t.proc.setups},
							 {"faces", t.proc.faces}, {"rounds", t.proc.rounds},
							 {"cost_min", t.cost_min}, {"met", t.met},
							 {"sigma", t.ok ? sigma_json(t.sigma) : json(nullptr)}});
				tj["tried"] = tried;
				j["target"] = tj;
			}
			if (horizontal)
				j["heading_bias"] = heading_bias_json(hb);
			j["settings"] = settings_json(setup, reach, ground_from);
			std::cout << j.dump(2) << "\n";
		} else {
			print_text(setup, spheres, pr, recommend, ground_from);
			if (want_target) {
				// As given (0.03 deg, not std::to_string's 0.030000).
				auto as_given = [](double v, const char *unit) {
					char b[48];
					std::snprintf(b, sizeof b, " %g %s", v, unit);
					return std::string(std::isfinite(v) ? b : "");
				};
				std::printf("\ntarget:%s%s -> %s with %d spheres, %d set-up%s, %d face%s, %d round%s "
					    "(%.0f field minutes; %zu procedure%s tried in cost order)\n",
					    as_given(target.deg, "deg").c_str(), as_given(target.mm, "mm").c_str(),
					    search.met ? "met" : "NOT met by any procedure tried; the best",
					    search.proc.spheres, search.proc.setups, search.proc.setups == 1 ? "" : "s",
					    search.proc.faces, search.proc.faces == 1 ? "" : "s", search.proc.rounds,
					    search.proc.rounds == 1 ? "" : "s", plan_cost_min(search.proc), search.tried.size(),
					    search.tried.size() == 1 ? "" : "s");
			}
			if (horizontal)
				print_heading_bias(hb);
		}
		if (want_target && !search.met)
			return kExitFlagged;
	} catch (const InputError &e) {
		std::fprintf(stderr, "lmscal plan: %s\n", e.what());
		return kExitError;
	} catch (const std::runtime_error &e) {
		std::fprintf(stderr, "lmscal plan: %s\n", e.what());
		return kExitError;
	}
	return kExitOk;
}

std::string plan_report_section(const std::string &vehicle_path, const std::string &spheres_log,
				const SolveResult &r)
{
	std::string h = "<h2>Pre-analysis beside the result</h2>\n";
	try {
		PlanSetup setup;
		setup.veh = vehicle_load(vehicle_path);
		const ScannerConfig *sc = setup.veh.scanner(r.scanner);
		if (!sc)
			throw InputError("no scanner '" + r.scanner + "' in " + vehicle_path);
		setup.sc = *sc;
		setup.sensor.radius_m = setup.veh.sphere_radius_m;
		setup.extrinsics = r.extrinsics.value;
		// the ground behind the spheres, where the vehicle file's site:
		// block gives it (the silhouettes' mixed pixels)
		if (setup.veh.site.ground_set)
			setup.ground_z_m = setup.veh.site.ground_z_m;
		const auto ids = setup.veh.roof_ids();
		for (int i = 0; i < 6; ++i) {
			auto it = r.roof_ts.find(ids[i]);
			if (it == r.roof_ts.end() || it->second.size() != 3)
				throw InputError("roof point '" + ids[i] + "' missing from the result");
			setup.roof_T[i] = Eigen::Vector3d(it->second[0], it->second[1], it->second[2]);
		}
		// The dwell: the median scan count of the logged fixes.
		std::vector<std::string> warnings;
		std::vector<long> scans;
		for (const auto &f : spheres_merge(spheres_read(spheres_log, r.scanner, &warnings), &warnings))
			scans.push_back(f.scans);
		if (!scans.empty()) {
			std::sort(scans.begin(), scans.end());
			setup.sensor.dwell_s = (double)scans[scans.size() / 2] / setup.sensor.frequency_hz;
		}
		std::vector<PlannedSphere> sp;
		for (const auto &p : r.points)
			if (p.id != sc->feature_id)
				sp.push_back({p.id, Eigen::Vector3d(p.scanner[0], p.scanner[1], p.scanner[2]), 0});
		const PlanPrediction pr = plan_predict(setup, sp);
		if (!pr.ok)
			throw InputError(pr.error);
		static const char *const label[6] = {"x (mm)", "y (mm)", "z (mm)", "α (°)", "β (°)", "γ (°)"};
		const double pred[6] = {pr.sigma.x_m * 1e3, pr.sigma.y_m * 1e3, pr.sigma.z_m * 1e3,
					pr.sigma.alpha_deg, pr.sigma.beta_deg, pr.sigma.gamma_deg};
		const Pose &a = r.extrinsics.sigma;
		const double got[6] = {a.x_m * 1e3, a.y_m * 1e3, a.z_m * 1e3, a.alpha_deg, a.beta_deg, a.gamma_deg};
		h += "<table>\n<tr><th class=\"l\">σ of the extrinsics</th><th>predicted (lmscal plan)</th>"
		     "<th>achieved</th><th>achieved / predicted</th></tr>\n";
		for (int k = 0; k < 6; ++k)
			h += "<tr><td class=\"l\">" + std::string(label[k]) + "</td><td>" +
			     html::fx(pred[k], k < 3 ? 2 : 4) + "</td><td>" + html::fx(got[k], k < 3 ? 2 : 4) +
			     "</td><td>" + html::fx(pred[k] > 0 ? got[k] / pred[k] : NAN, 2) + "</td></tr>\n";
		h += "</table>\n<p>Predicted for these sphere positions before any data: fix sigmas from the "
		     "detector's model at " + html::fx(setup.sensor.dwell_s, 1) + " s per sphere and " +
		     html::fx(setup.sensor.sigma_r_m * 1e3, 1) + " mm range noise, the total station at " +
		     html::fx(setup.veh.ts_sigma_m * 1e3, 2) + " mm per axis, through the same adjustment. "
		     "Weakest: " + html_escape(pr.why) + ".</p>\n";
		if (setup.veh.heading == Heading::Horizontal) {
			// What no sigma above shows: the bias of the antenna line's bearing.
			const HeadingBias hb = plan_heading_bias(setup.veh, setup.roof_T, kHeadingBiasTiltDeg);
			const bool flagged = std::fabs(hb.measured_deg) > setup.veh.heading_bias_limit_deg;
			h += std::string("<p") + (flagged ? " class=\"fail\"" : "") +
			     ">Heading bias (<code>heading: horizontal</code>, not in any sigma): " +
			     html::fx(hb.measured_deg, 3) + "° at the roof's tilt as surveyed (roll " +
			     html::fx(hb.roll_deg, 2) + "°, pitch " + html::fx(hb.pitch_deg, 2) + "°), " +
			     (flagged ? "beyond" : "within") + " the limit of " +
			     html::fx(setup.veh.heading_bias_limit_deg, 2) + "° (precision.heading_bias_limit_deg); a van " +
			     html::fx(hb.tilt_deg, 0) + "° out of level would see " + html::fx(hb.rms_deg, 3) +
			     "° RMS over the tilt's directions, up to " + html::fx(hb.max_deg, 3) + "°.</p>\n";
		}
	} catch (const std::exception &e) {
		h += "<p>No prediction: " + html_escape(e.what()) + ".</p>\n";
	}
	return h;
}

}  // namespace lmscal
