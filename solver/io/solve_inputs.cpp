// SPDX-License-Identifier: BSD-2-Clause
// solve_inputs.cpp — `lmscal solve` from its input files: each file read
// once into a buffer that is both hashed (the version's `inputs`) and
// parsed, the common points assembled from the --points file or the results
// log (with matching), the store's history for the empirical range, and the
// computation of solve.cpp.
#include "solve_inputs.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <ctime>
#include <map>
#include <set>
#include <utility>

#include "error.hpp"
#include "match.hpp"
#include "network.hpp"
#include "resultslog.hpp"
#include "sha256.hpp"
#include "store.hpp"
#include "survey_read.hpp"
#include "textio.hpp"
#include "vehicle_read.hpp"

namespace lmscal {

namespace {

std::string now_rfc3339()
{
	std::time_t t = std::time(nullptr);
	std::tm tm;
	gmtime_r(&t, &tm);
	char buf[32];
	std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
	return buf;
}

// The network of the raw readings: points given as coordinates that the
// readings observe are its known points; its adjusted points replace
// or join the survey's (a point's place is its first reading).
NetworkResult survey_network(const RawSurvey &raw, const VehicleConfig &veh,
			     std::map<std::string, SurveyPoint> *survey, std::vector<std::string> *warnings)
{
	if (warnings)
		warnings->insert(warnings->end(), raw.notes.begin(), raw.notes.end());
	std::set<std::string> observed;
	for (const RawObs &o : raw.obs)
		observed.insert(o.point);
	for (const RawSetup &su : raw.setups)
		observed.insert(su.station_id);
	std::vector<KnownPoint> known;
	for (const auto &kv : *survey)
		if (observed.count(kv.first) && kv.second.unusable.empty())
			known.push_back({kv.first, kv.second.xyz_m});
	NetworkOptions no;
	no.a_posteriori = veh.a_posteriori;
	NetworkResult net = network_adjust(raw, veh.instrument, known, no);
	// Not tied to the points given as coordinates: the network's frame is
	// its first set-up's, theirs their own.  Only the same frame when those
	// coordinates were computed from that set-up (station 0, orientation 0).
	bool tied = !known.empty();
	for (const RawSetup &su : raw.setups)
		tied = tied || su.station_known;
	if (!tied && warnings) {
		size_t loose = 0;
		for (const auto &kv : *survey)
			loose += kv.second.unusable.empty() && !observed.count(kv.first);
		if (loose)
			warnings->push_back("survey network: no point given as coordinates is read by the raw readings, so "
					    "the network's frame is its first set-up's (station at 0, orientation 0); the " +
					    std::to_string(loose) + " point(s) given as coordinates are taken in that frame as "
					    "they are: read at least two of them from the set-ups, or give the station");
	}
	if (warnings)
		for (const std::string &n : net.notes)
			warnings->push_back("survey network: " + n);
	std::map<std::string, const RawObs *> first;
	for (const RawObs &o : raw.obs)
		first.emplace(o.point, &o);
	for (const RawSetup &su : raw.setups)
		if (!su.station_id.empty() && !first.count(su.station_id) && !su.station_known)
			first.emplace(su.station_id, nullptr);
	for (const NetPoint &p : net.points) {
		if (p.fixed || p.id.empty() || p.id[0] == '(')
			continue;   // known already, or a set-up's unnamed station
		SurveyPoint sp;
		sp.id = p.id;
		sp.xyz_m = p.xyz_m;
		auto it = first.find(p.id);
		if (it != first.end() && it->second) {
			sp.file = it->second->file;
			sp.line = it->second->line;
		}
		(*survey)[p.id] = sp;
	}
	return net;
}

// The network's σ0 against its 99 % interval: outside, the instrument
// block does not describe the survey (or a blunder is left).
Check network_check(const NetworkResult &net, bool from_instrument)
{
	Check c;
	c.name = "survey_sigma0";
	c.basis = "two-sided 99% chi-square interval of the network's sigma0";
	CheckItem it;
	it.name = "survey sigma0";
	it.value = net.sigma0;
	if (net.redundancy <= 0) {
		c.ok = true;
		c.message = "survey network without redundancy: its sigma0 cannot be checked";
		it.value = std::numeric_limits<double>::quiet_NaN();
		it.ok = true;
		c.items.push_back(it);
		return c;
	}
	double lo, hi;
	sigma0_bounds(net.redundancy, &lo, &hi);
	// Weights derived from ts_sigma_m are an upper bound of a real
	// instrument's scatter: only a σ0 above the interval says something.
	c.ok = net.sigma0 <= hi && (net.sigma0 >= lo || !from_instrument);
	char buf[400];
	std::snprintf(buf, sizeof buf, "survey network sigma0 %.3f %s the 99%% interval [%.3f, %.3f] for redundancy %d%s",
		      net.sigma0, net.sigma0 >= lo && net.sigma0 <= hi ? "inside" : "outside", lo, hi, net.redundancy,
		      net.sigma0 > hi ? (from_instrument ? ": readings scatter more than the instrument block says"
							 : ": readings scatter more than ts_sigma_m allows")
		      : net.sigma0 >= lo ? ""
		      : from_instrument ? ": readings scatter less than the instrument block says"
					: " (weights from ts_sigma_m: give the vehicle file an instrument: block for the "
					  "readings' own precision)");
	c.message = buf;
	it.lo = lo;
	it.hi = hi;
	it.ok = c.ok;
	c.items.push_back(it);
	return c;
}

// The joint covariance of the named points (m², 3n square): the network's
// for its points (zero for the known ones, which are its datum), ts_sigma
// per axis and independent for a point given only as coordinates.
Eigen::MatrixXd survey_joint_covariance(const NetworkResult &net, const std::vector<std::string> &ids,
					double ts_sigma_m)
{
	const Eigen::Index n = (Eigen::Index)ids.size();
	std::vector<std::string> in_net;
	std::vector<Eigen::Index> at;
	Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * n, 3 * n);
	for (Eigen::Index i = 0; i < n; ++i) {
		if (net.point_index(ids[(size_t)i]) >= 0) {
			in_net.push_back(ids[(size_t)i]);
			at.push_back(i);
		} else {
			c.block<3, 3>(3 * i, 3 * i) = ts_sigma_m * ts_sigma_m * Eigen::Matrix3d::Identity();
		}
	}
	if (!in_net.empty()) {
		const Eigen::MatrixXd q = net.covariance(in_net);
		for (size_t a = 0; a < at.size(); ++a)
			for (size_t b = 0; b < at.size(); ++b)
				c.block<3, 3>(3 * at[a], 3 * at[b]) = q.block<3, 3>(3 * (Eigen::Index)a, 3 * (Eigen::Index)b);
	}
	return c;
}

}  // namespace

std::vector<Pose> store_history(const std::string &dir, const ScannerConfig &sc,
				std::vector<std::string> *warnings)
{
	std::vector<Pose> out;
	std::vector<int> versions;
	try {
		versions = store_versions(dir, sc.name);
	} catch (const std::exception &e) {
		if (warnings)
			warnings->push_back(std::string("store history not used: ") + e.what());
		return out;
	}
	for (int v : versions) {
		SolveResult h;
		try {
			h = store_load(dir, sc.name, v);
		} catch (const std::exception &e) {
			if (warnings)
				warnings->push_back(std::string("store history: ") + e.what() + "; skipped");
			continue;
		}
		if (h.flagged)
			continue;
		bool same = true;
		for (int k = 0; k < 6 && same; ++k) {
			const std::string key = std::string("empirical_range.") + kPoseParamNames[k];
			auto c = h.settings.find(key + ".centre"), t = h.settings.find(key + ".tolerance");
			same = sc.range[k].set ? c != h.settings.end() && t != h.settings.end() &&
						 c->second == sc.range[k].centre && t->second == sc.range[k].tolerance
					       : c == h.settings.end();
		}
		if (same)
			out.push_back(h.extrinsics.value);
	}
	return out;
}

namespace {

// What every scanner of one solve shares: the inputs read once (the bytes
// parsed are the bytes hashed, even while the daemon appends to the day's
// results log), the vehicle file, the survey and its network, the roof.
struct Prepared {
	std::vector<InputFile> inputs;
	VehicleConfig veh;
	std::map<std::string, SurveyPoint> survey;
	RawSurvey raw;
	bool networked = false;
	NetworkResult net;
	std::string survey_names;
	Eigen::Vector3d roof[6];
	std::set<std::string> used_ids;   // points the calibration used
	std::string log_bytes;            // the results log, read once
	bool log_read = false;

	std::string read_input(const std::string &role, const std::string &path, size_t max_bytes)
	{
		std::string bytes = read_text_file(path, max_bytes);
		inputs.push_back({role, path, sha256_hex(bytes)});
		return bytes;
	}
	Eigen::Matrix3d ts_cov(const std::string &id) const
	{
		const int k = networked ? net.point_index(id) : -1;
		if (k >= 0)
			return net.points[(size_t)k].cov;
		return veh.ts_sigma_m * veh.ts_sigma_m * Eigen::Matrix3d::Identity();
	}
	// A point the files hold but cannot give (a value not measured, repeats
	// that disagree) is an error only where the calibration needs it.
	const SurveyPoint &usable(std::map<std::string, SurveyPoint>::const_iterator it, const std::string &role)
	{
		if (!it->second.unusable.empty())
			throw InputError(it->second.unusable + " (needed as " + role + ")");
		used_ids.insert(it->first);
		return it->second;
	}
	const SurveyPoint &ts_point(const std::string &id, const std::string &where)
	{
		auto it = survey.find(id);
		if (it == survey.end())
			throw InputError(where + ": TS point '" + id + "' is not in the survey (" + survey_names + ")");
		return usable(it, "a common point (" + where + ")");
	}
};

void prepare(const SolveOptions &opt, Prepared &p, std::vector<std::string> *warnings)
{
	p.veh = vehicle_parse(opt.vehicle_path, p.read_input("vehicle", opt.vehicle_path, 0));
	const VehicleConfig &veh = p.veh;
	if (opt.survey_paths.empty())
		throw InputError("usage: at least one --survey FILE is needed");
	if (opt.spheres_path.empty() == opt.points_path.empty())
		throw InputError("usage: give exactly one of --spheres LOG and --points FILE");
	std::vector<std::vector<SurveyPoint>> files;
	for (const auto &path : opt.survey_paths) {
		RawSurvey one;
		files.push_back(survey_parse(path, p.read_input("survey", path, kMaxInputBytes), veh.sphere_radius_m,
					     nullptr, opt.csv, &one));
		p.raw.append(one);
	}
	p.survey = survey_merge(files, survey_repeat_tolerance_m(veh.ts_sigma_m), warnings);
	// Raw readings are adjusted as one network (docs/method.md §5.1); its
	// points join those given as coordinates, which hold its datum when
	// the readings observe them.
	p.networked = !p.raw.empty();
	if (p.networked)
		p.net = survey_network(p.raw, veh, &p.survey, warnings);
	for (const auto &path : opt.survey_paths)
		p.survey_names += (p.survey_names.empty() ? "" : ", ") + path;

	const auto roof_ids = veh.roof_ids();
	static const char *const roles[6] = {"edge_a[0]", "edge_a[1]", "edge_b[0]", "edge_b[1]",
					     "front_antenna", "rear_antenna"};
	for (int i = 0; i < 6; ++i) {
		auto it = p.survey.find(roof_ids[i]);
		if (it == p.survey.end())
			throw InputError(p.survey_names + ":0: " + roles[i] + ": roof point '" + roof_ids[i] +
					 "' is not in the survey");
		p.roof[i] = p.usable(it, std::string("the roof point ") + roles[i]).xyz_m;
	}
	try {
		vehicle_frame_from_roof(p.roof, veh.antenna_height_m, veh.heading);
	} catch (const InputError &e) {
		// Name where the roof points and their roles come from.
		throw InputError(p.survey_names + ":0: " + e.what() + " (roles from " + opt.vehicle_path + ")");
	}
}

const ScannerConfig &scanner_of(const Prepared &p, const SolveOptions &opt, const std::string &name)
{
	const ScannerConfig *sc = p.veh.scanner(name);
	if (!sc) {
		std::string known;
		for (const auto &s : p.veh.scanners)
			known += (known.empty() ? "" : ", ") + s.name;
		throw InputError(opt.vehicle_path + ":0: scanners: no scanner '" + name + "' (known: " + known + ")");
	}
	return *sc;
}

// The usable, merged fixes of scanner sc in the results log (read once).
std::vector<SphereFix> fixes_of(Prepared &p, const SolveOptions &opt, const ScannerConfig &sc,
				std::vector<std::string> *warnings)
{
	if (!p.log_read) {
		p.log_bytes = p.read_input("spheres", opt.spheres_path, 0);
		p.log_read = true;
	}
	return spheres_merge(spheres_parse(opt.spheres_path, p.log_bytes, sc.name, warnings), warnings);
}

// The common points of scanner sc: its feature point, then the points file's
// rows or its matched sphere fixes.
std::vector<CommonObs> common_points(Prepared &p, const SolveOptions &opt, const ScannerConfig &sc,
				     const std::vector<SphereFix> *fixes_in, std::vector<std::string> *warnings)
{
	const VehicleConfig &veh = p.veh;
	auto feat = p.survey.find(sc.feature_id);
	if (feat == p.survey.end())
		throw InputError(p.survey_names + ":0: feature_id: feature point '" + sc.feature_id +
				 "' of scanner " + sc.name + " is not in the survey");
	p.usable(feat, "the feature point of scanner " + sc.name);

	std::vector<std::pair<std::string, std::string>> explicit_match;
	if (!opt.match.empty())
		explicit_match = match_parse_option(opt.match);

	std::vector<CommonObs> obs;
	CommonObs fo;
	fo.id = sc.feature_id;
	fo.source = "feature point (" + opt.vehicle_path + ")";
	fo.p_S = sc.feature_xyz_m;
	fo.p_T = feat->second.xyz_m;
	fo.cov_S = veh.feature_sigma_m * veh.feature_sigma_m * Eigen::Matrix3d::Identity();
	fo.cov_T = p.ts_cov(fo.id);
	fo.evidence.kind = "feature";
	fo.evidence.source = opt.vehicle_path + ":" + std::to_string(sc.line) + " (scanner " + sc.name +
			     ", feature_xyz_m)";
	if (!opt.points_path.empty()) {
		const auto pts = xyz_csv_parse(opt.points_path,
					       p.read_input("points", opt.points_path, kMaxInputBytes));
		std::map<std::string, std::string> point_to_ts;   // points id -> TS id
		for (const auto &m : explicit_match)
			point_to_ts[m.second] = m.first;
		std::set<std::string> seen;
		for (const auto &q : pts) {
			const std::string where = opt.points_path + ":" + std::to_string(q.line);
			if (q.id == sc.feature_id) {
				// The file's own value and precision: its points are one table.
				fo.p_S = q.xyz_m;
				fo.source = where;
				fo.cov_S = veh.points_sigma_m * veh.points_sigma_m * Eigen::Matrix3d::Identity();
				fo.evidence.kind = "points";
				fo.evidence.source = where;
				continue;
			}
			std::string ts_id = q.id;
			if (!explicit_match.empty()) {
				auto it = point_to_ts.find(q.id);
				if (it == point_to_ts.end())
					continue;   // only the listed pairs are used
				ts_id = it->second;
			}
			if (!seen.insert(ts_id).second)
				throw InputError(where + ": id: TS point '" + ts_id + "' used twice");
			CommonObs o;
			o.id = ts_id;
			o.source = where;
			o.p_S = q.xyz_m;
			o.p_T = p.ts_point(ts_id, where + ": id").xyz_m;
			o.cov_S = veh.points_sigma_m * veh.points_sigma_m * Eigen::Matrix3d::Identity();
			o.cov_T = p.ts_cov(ts_id);
			o.evidence.kind = "points";
			o.evidence.source = where;
			obs.push_back(o);
		}
		for (const auto &m : explicit_match) {
			bool found = false;
			for (const auto &q : pts)
				found = found || q.id == m.second;
			if (!found)
				throw InputError("--match: point '" + m.second + "' is not in " + opt.points_path);
		}
	} else {
		const std::vector<SphereFix> fixes = fixes_in ? *fixes_in : fixes_of(p, opt, sc, warnings);
		if (fixes.empty())
			throw InputError(opt.spheres_path + ":0: scanner: no usable sphere fixes of scanner '" +
					 sc.name + "'");
		auto sphere_obs = [&](const SphereFix &f, const std::string &ts_id) {
			CommonObs o;
			o.id = ts_id;
			o.source = opt.spheres_path + ":" + std::to_string(f.line) + " sphere " + f.id;
			o.p_S = f.xyz_m;
			o.cov_S = Eigen::Matrix3d::Zero();
			for (int a = 0; a < 3; ++a) {
				const double sg = std::max(f.sigma_m(a), veh.sphere_sigma_floor_m);
				o.cov_S(a, a) = sg * sg;
			}
			o.p_T = p.ts_point(ts_id, "--spheres").xyz_m;
			o.cov_T = p.ts_cov(ts_id);
			PointEvidence &e = o.evidence;
			e.kind = "sphere";
			e.source = opt.spheres_path + ":" + std::to_string(f.line);
			e.fix_id = f.id;
			e.merged_ids = f.ids.empty() ? std::vector<std::string>{f.id} : f.ids;
			e.scanner = sc.name;
			e.state = f.state;
			e.quality = f.quality;
			e.time = f.time;
			e.first_time = f.first_time;
			e.scans = f.scans;
			e.first_scan = f.first_scan;
			e.last_scan = f.last_scan;
			e.points_per_scan = f.points;
			e.rms_m = f.rms_m;
			for (int a = 0; a < 3; ++a)
				e.sigma_m[a] = f.sigma_m(a);
			return o;
		};
		if (!explicit_match.empty()) {
			std::set<const SphereFix *> used;
			for (const auto &m : explicit_match) {
				const SphereFix *hit = nullptr;
				for (const auto &f : fixes)
					for (const auto &id : f.ids)
						if (id == m.second)
							hit = &f;
				if (!hit)
					throw InputError("--match: sphere '" + m.second + "' is not among the fixes of scanner '" +
							 sc.name + "' in " + opt.spheres_path);
				if (!used.insert(hit).second)
					throw InputError("--match: sphere '" + m.second +
							 "' is the same fix as another entry (merged ids)");
				obs.push_back(sphere_obs(*hit, m.first));
			}
		} else {
			const auto roof_ids = veh.roof_ids();
			std::set<std::string> excluded(roof_ids.begin(), roof_ids.end());
			for (const auto &o : veh.scanners)
				excluded.insert(o.feature_id);
			std::vector<std::string> cand_ids, sph_ids;
			std::vector<Eigen::Vector3d> cand_T, sph_S;
			for (const auto &kv : p.survey)
				if (!excluded.count(kv.first) && kv.second.unusable.empty() &&
				    !(kv.first.size() && kv.first[0] == '(')) {
					cand_ids.push_back(kv.first);
					cand_T.push_back(kv.second.xyz_m);
				}
			for (const auto &f : fixes) {
				sph_ids.push_back(f.id);
				sph_S.push_back(f.xyz_m);
			}
			MatchResult mr = match_spheres(fo.p_S, fo.p_T, sph_ids, sph_S, cand_ids, cand_T,
						       veh.match_tolerance_m);
			for (const auto &pr : mr.pairs)
				obs.push_back(sphere_obs(fixes[pr.first], cand_ids[pr.second]));
		}
	}
	obs.insert(obs.begin(), fo);
	return obs;
}

// One scanner's computation from the prepared inputs.
SolveResult solve_scanner(Prepared &p, const SolveOptions &opt, const ScannerConfig &sc,
			  const std::vector<CommonObs> &obs, std::vector<std::string> *warnings,
			  SolveSensitivity *sens)
{
	const VehicleConfig &veh = p.veh;
	std::vector<Pose> history;
	if (!opt.store_dir.empty())
		history = store_history(opt.store_dir, sc, warnings);
	const EmpiricalWindow window = empirical_window(sc, history);
	SolveResult r;
	if (p.networked) {
		const auto roof_ids = veh.roof_ids();
		std::vector<std::string> ids(roof_ids.begin(), roof_ids.end());
		for (const CommonObs &o : obs)
			ids.push_back(o.id);
		const Eigen::MatrixXd joint = survey_joint_covariance(p.net, ids, veh.ts_sigma_m);
		r = solve_compute(veh, sc, p.roof, obs, opt.estimate_scale, &window, &joint, sens);
		r.network = network_summary(p.raw, p.net);
		r.checks.push_back(network_check(p.net, veh.instrument.from_instrument));
		r.flagged = r.flagged || !r.checks.back().ok;
	} else {
		r = solve_compute(veh, sc, p.roof, obs, opt.estimate_scale, &window, nullptr, sens);
	}
	if (!opt.store_dir.empty() && window.source != "store history")
		for (Check &c : r.checks)
			if (c.name == "empirical_range")
				c.basis += " (the store has " + std::to_string(history.size()) + " of the " +
					   std::to_string(kWindowMinVersions) + " accepted versions its own window needs)";
	r.time_utc = now_rfc3339();
	return r;
}

void note_unused(const Prepared &p, std::vector<std::string> *warnings)
{
	for (const auto &kv : p.survey)
		if (!kv.second.unusable.empty() && !p.used_ids.count(kv.first) && warnings)
			warnings->push_back(kv.second.unusable + " (point not used)");
}

}  // namespace

SolveResult solve_from_files(const SolveOptions &opt, std::vector<std::string> *warnings)
{
	Prepared p;
	prepare(opt, p, warnings);
	const ScannerConfig &sc = scanner_of(p, opt, opt.scanner);
	const std::vector<CommonObs> obs = common_points(p, opt, sc, nullptr, warnings);
	note_unused(p, warnings);
	SolveResult r = solve_scanner(p, opt, sc, obs, warnings, nullptr);
	r.inputs = p.inputs;
	if (warnings)
		r.input_notes = *warnings;
	return r;
}

VanSolve solve_van_from_files(const SolveOptions &opt, std::vector<std::string> *warnings)
{
	if (!opt.points_path.empty())
		throw InputError("usage: --points holds one scanner's points: give --scanner NAME, or --spheres LOG "
				 "to solve every scanner of the vehicle file");
	Prepared p;
	prepare(opt, p, warnings);
	VanSolve v;
	std::vector<SolveSensitivity> sens;
	std::vector<std::vector<std::string>> ids;
	for (const ScannerConfig &sc : p.veh.scanners) {
		const std::vector<SphereFix> fixes = fixes_of(p, opt, sc, warnings);
		if (fixes.empty()) {
			if (warnings)
				warnings->push_back(opt.spheres_path + ": scanner " + sc.name +
						    " has no usable sphere fixes: not solved");
			continue;
		}
		const std::vector<CommonObs> obs = common_points(p, opt, sc, &fixes, warnings);
		SolveSensitivity s;
		v.results.push_back(solve_scanner(p, opt, sc, obs, warnings, &s));
		sens.push_back(s);
		std::vector<std::string> one;
		for (const CommonObs &o : obs)
			one.push_back(o.id);
		ids.push_back(one);
	}
	if (v.results.empty())
		throw InputError(opt.spheres_path + ":0: scanner: no scanner of " + opt.vehicle_path +
				 " has usable sphere fixes");
	note_unused(p, warnings);
	// The joint covariance of every scanner's extrinsics through the roof
	// and the common points (solve.hpp).
	const auto roof_ids = p.veh.roof_ids();
	const std::vector<std::string> all = van_point_ids(std::vector<std::string>(roof_ids.begin(), roof_ids.end()), ids);
	// Without raw readings the network has no points: ts_sigma_m per axis.
	v.covariance = van_covariance(sens, ids, all, survey_joint_covariance(p.net, all, p.veh.ts_sigma_m));
	for (const SolveResult &r : v.results)
		for (int q = 0; q < 6; ++q)
			v.order.push_back({r.scanner, kPoseParamNames[q]});
	// One id for the solve: when, and the bytes it read.
	std::string all_hashes;
	for (const InputFile &f : p.inputs)
		all_hashes += f.sha256;
	v.solve_id = now_rfc3339() + "/" + sha256_hex(all_hashes).substr(0, 12);
	for (SolveResult &r : v.results) {
		r.inputs = p.inputs;
		if (warnings)
			r.input_notes = *warnings;
		r.solve_id = v.solve_id;
		r.solve_order = v.order;
		const Eigen::Index n = v.covariance.rows();
		r.solve_covariance.assign((size_t)n, std::vector<double>((size_t)n, 0.0));
		for (Eigen::Index i = 0; i < n; ++i)
			for (Eigen::Index j = 0; j < n; ++j)
				r.solve_covariance[(size_t)i][(size_t)j] = v.covariance(i, j);
	}
	return v;
}

}  // namespace lmscal
