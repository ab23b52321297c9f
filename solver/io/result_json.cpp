// SPDX-License-Identifier: BSD-2-Clause
// result_json.cpp — the JSON form of a SolveResult: the contract of
// `lmscal solve --json` (docs/design.md) plus the fields the version store keeps
// (inputs with their SHA-256, points, roof points, settings, version chain).
// result_from_json is the strict inverse: every missing or mistyped field is
// an error naming its path, so a damaged store file is never half-read.
#include "result_json.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "frames.hpp"

namespace lmscal {

using nlohmann::json;

namespace {

// Sigmas and σ0 are undefined without redundancy; they are stored as null
// (which is what nlohmann writes for NaN) and read back as NaN.
json num_or_null(double v)
{
	if (std::isfinite(v))
		return json(v);
	return json(nullptr);
}

[[noreturn]] void bad(const std::string &path, const std::string &why)
{
	throw std::runtime_error("field '" + path + "': " + why);
}

std::string join(const std::string &path, const std::string &key)
{
	return path.empty() ? key : path + "." + key;
}

const json &member(const json &j, const std::string &path, const std::string &key)
{
	if (!j.is_object())
		bad(path.empty() ? "(top level)" : path, "not an object");
	auto it = j.find(key);
	if (it == j.end())
		bad(join(path, key), "missing");
	return *it;
}

double get_num(const json &j, const std::string &path, const std::string &key,
	       bool null_is_nan = false)
{
	const json &v = member(j, path, key);
	if (v.is_null() && null_is_nan)
		return std::numeric_limits<double>::quiet_NaN();
	if (!v.is_number())
		bad(join(path, key), "not a number");
	const double d = v.get<double>();
	if (!std::isfinite(d))
		bad(join(path, key), "not finite");
	return d;
}

int get_int(const json &j, const std::string &path, const std::string &key)
{
	const json &v = member(j, path, key);
	if (!v.is_number_integer())
		bad(join(path, key), "not an integer");
	const long long n = v.get<long long>();
	if (n < std::numeric_limits<int>::min() || n > std::numeric_limits<int>::max())
		bad(join(path, key), "out of range");
	return (int)n;
}

bool get_bool(const json &j, const std::string &path, const std::string &key)
{
	const json &v = member(j, path, key);
	if (!v.is_boolean())
		bad(join(path, key), "not true/false");
	return v.get<bool>();
}

std::string get_str(const json &j, const std::string &path, const std::string &key)
{
	const json &v = member(j, path, key);
	if (!v.is_string())
		bad(join(path, key), "not a string");
	return v.get<std::string>();
}

void get_xyz(const json &v, const std::string &path, double out[3])
{
	if (!v.is_array() || v.size() != 3)
		bad(path, "not an array of 3 numbers");
	for (int i = 0; i < 3; i++) {
		if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
			bad(path + "[" + std::to_string(i) + "]", "not a finite number");
		out[i] = v[i].get<double>();
	}
}

json xyz_json(const double p[3])
{
	return json::array({p[0], p[1], p[2]});
}

json evidence_json(const PointEvidence &e)
{
	json j;
	j["kind"] = e.kind;
	j["source"] = e.source;
	j["sigma_used"] = xyz_json(e.sigma_used_m);
	if (e.kind == "sphere") {
		j["fix_id"] = e.fix_id;
		j["merged_ids"] = e.merged_ids;
		j["scanner"] = e.scanner;
		j["state"] = e.state;
		j["quality"] = e.quality;
		j["time"] = e.time;
		if (!e.first_time.empty())
			j["first_time"] = e.first_time;
		j["scans"] = e.scans;
		j["first_scan"] = e.first_scan;
		j["last_scan"] = e.last_scan;
		j["points"] = e.points_per_scan;
		j["rms"] = e.rms_m;
		j["sigma"] = xyz_json(e.sigma_m);
	}
	return j;
}

long get_long(const json &j, const std::string &path, const std::string &key)
{
	const json &v = member(j, path, key);
	if (!v.is_number_integer())
		bad(join(path, key), "not an integer");
	return v.get<long>();
}

PointEvidence evidence_from_json(const json &j, const std::string &path)
{
	PointEvidence e;
	e.kind = get_str(j, path, "kind");
	if (e.kind != "sphere" && e.kind != "points" && e.kind != "feature")
		bad(join(path, "kind"), "not sphere, points or feature");
	e.source = get_str(j, path, "source");
	get_xyz(member(j, path, "sigma_used"), join(path, "sigma_used"), e.sigma_used_m);
	if (e.kind != "sphere")
		return e;
	e.fix_id = get_str(j, path, "fix_id");
	const json &ids = member(j, path, "merged_ids");
	if (!ids.is_array())
		bad(join(path, "merged_ids"), "not an array");
	for (size_t i = 0; i < ids.size(); i++) {
		if (!ids[i].is_string())
			bad(join(path, "merged_ids") + "[" + std::to_string(i) + "]", "not a string");
		e.merged_ids.push_back(ids[i].get<std::string>());
	}
	e.scanner = get_str(j, path, "scanner");
	e.state = get_str(j, path, "state");
	e.quality = get_str(j, path, "quality");
	e.time = get_str(j, path, "time");
	// Added later: versions written before it have none.
	if (j.contains("first_time"))
		e.first_time = get_str(j, path, "first_time");
	e.scans = get_long(j, path, "scans");
	e.first_scan = get_long(j, path, "first_scan");
	e.last_scan = get_long(j, path, "last_scan");
	e.points_per_scan = get_num(j, path, "points");
	e.rms_m = get_num(j, path, "rms");
	get_xyz(member(j, path, "sigma"), join(path, "sigma"), e.sigma_m);
	return e;
}

}  // namespace

json van_covariance_json(const std::vector<std::pair<std::string, std::string>> &order,
			 const std::vector<std::vector<double>> &matrix)
{
	json o = json::array();
	for (const auto &e : order)
		o.push_back(json::array({e.first, e.second}));
	json m = json::array();
	for (const auto &row : matrix)
		m.push_back(row);
	return {{"order", o}, {"matrix", m}};
}

namespace {

// The network section (docs/design.md, "The van as one network").
json network_json(const NetworkSummary &n)
{
	json setups = json::array();
	for (const NetSetupSummary &s : n.setups)
		setups.push_back({{"id", s.id}, {"file", s.file}, {"line", s.line}, {"x", s.xyz[0]}, {"y", s.xyz[1]},
				  {"z", s.xyz[2]}, {"orientation_deg", s.orientation_deg},
				  {"sigma", {{"x", s.sigma_xyz[0]}, {"y", s.sigma_xyz[1]}, {"z", s.sigma_xyz[2]},
					     {"orientation_deg", s.sigma_orientation_deg}}},
				  {"station_fixed", s.station_fixed}, {"orientation_fixed", s.orientation_fixed}});
	json points = json::array();
	for (const NetPointSummary &p : n.points) {
		json cov = json::array();
		for (int a = 0; a < 3; ++a)
			cov.push_back(json::array({p.cov[a][0], p.cov[a][1], p.cov[a][2]}));
		points.push_back({{"id", p.id}, {"x", p.xyz[0]}, {"y", p.xyz[1]}, {"z", p.xyz[2]}, {"cov", cov},
				  {"fixed", p.fixed}, {"observations", p.observations}});
	}
	json obs = json::array();
	for (const NetObsSummary &o : n.observations)
		obs.push_back({{"file", o.file}, {"line", o.line}, {"setup", o.setup}, {"point", o.point},
			       {"kind", o.kind}, {"residual", o.residual}, {"redundancy", o.redundancy},
			       {"w", o.w}, {"mdb", num_or_null(o.mdb)}, {"sigma", o.sigma},
			       {"rejected", o.rejected}, {"face", o.face2 ? 2 : 1}});
	static const char *const inst_keys[3] = {"collimation_deg", "tilting_axis_deg", "vertical_index_deg"};
	json inst = json::object();
	for (int k = 0; k < 3; ++k)
		inst[inst_keys[k]] = n.instrument_estimated[k]
					     ? json({{"value", n.instrument_deg[k]}, {"sigma", n.instrument_sigma_deg[k]}})
					     : json(nullptr);
	return {{"sigma0", num_or_null(n.sigma0)}, {"redundancy", n.redundancy}, {"iterations", n.iterations},
		{"instrument_errors", inst},
		{"variance_components", {{"hz", num_or_null(n.variance_component[0])},
					 {"v", num_or_null(n.variance_component[1])},
					 {"sd", num_or_null(n.variance_component[2])}}},
		{"datum", n.datum}, {"setups", setups}, {"points", points}, {"observations", obs},
		{"rejections", n.notes}};
}

const json &array_member(const json &j, const std::string &path, const std::string &key)
{
	const json &a = member(j, path, key);
	if (!a.is_array())
		bad(join(path, key), "not an array");
	return a;
}

NetworkSummary network_from_json(const json &j)
{
	const std::string path = "network";
	NetworkSummary n;
	n.present = true;
	n.sigma0 = get_num(j, path, "sigma0", true);
	n.redundancy = get_int(j, path, "redundancy");
	n.iterations = get_int(j, path, "iterations");
	const json &vc = member(j, path, "variance_components");
	n.variance_component[0] = get_num(vc, path + ".variance_components", "hz", true);
	n.variance_component[1] = get_num(vc, path + ".variance_components", "v", true);
	n.variance_component[2] = get_num(vc, path + ".variance_components", "sd", true);
	n.datum = get_str(j, path, "datum");
	{
		static const char *const inst_keys[3] = {"collimation_deg", "tilting_axis_deg", "vertical_index_deg"};
		const json &inst = member(j, path, "instrument_errors");
		for (int k = 0; k < 3; ++k) {
			const json &e = member(inst, path + ".instrument_errors", inst_keys[k]);
			if (e.is_null())
				continue;
			const std::string p = path + ".instrument_errors." + inst_keys[k];
			n.instrument_estimated[k] = true;
			n.instrument_deg[k] = get_num(e, p, "value");
			n.instrument_sigma_deg[k] = get_num(e, p, "sigma");
		}
	}
	const json &setups = array_member(j, path, "setups");
	for (size_t i = 0; i < setups.size(); ++i) {
		const std::string p = path + ".setups[" + std::to_string(i) + "]";
		const json &e = setups[i];
		NetSetupSummary s;
		s.id = get_str(e, p, "id");
		s.file = get_str(e, p, "file");
		s.line = get_long(e, p, "line");
		s.xyz[0] = get_num(e, p, "x");
		s.xyz[1] = get_num(e, p, "y");
		s.xyz[2] = get_num(e, p, "z");
		s.orientation_deg = get_num(e, p, "orientation_deg");
		const json &sg = member(e, p, "sigma");
		s.sigma_xyz[0] = get_num(sg, p + ".sigma", "x", true);
		s.sigma_xyz[1] = get_num(sg, p + ".sigma", "y", true);
		s.sigma_xyz[2] = get_num(sg, p + ".sigma", "z", true);
		s.sigma_orientation_deg = get_num(sg, p + ".sigma", "orientation_deg", true);
		s.station_fixed = get_bool(e, p, "station_fixed");
		s.orientation_fixed = get_bool(e, p, "orientation_fixed");
		n.setups.push_back(s);
	}
	const json &points = array_member(j, path, "points");
	for (size_t i = 0; i < points.size(); ++i) {
		const std::string p = path + ".points[" + std::to_string(i) + "]";
		const json &e = points[i];
		NetPointSummary q;
		q.id = get_str(e, p, "id");
		q.xyz[0] = get_num(e, p, "x");
		q.xyz[1] = get_num(e, p, "y");
		q.xyz[2] = get_num(e, p, "z");
		const json &cov = array_member(e, p, "cov");
		if (cov.size() != 3)
			bad(p + ".cov", "not a 3 x 3 matrix");
		for (int a = 0; a < 3; ++a)
			get_xyz(cov[(size_t)a], p + ".cov[" + std::to_string(a) + "]", q.cov[a]);
		q.fixed = get_bool(e, p, "fixed");
		q.observations = get_int(e, p, "observations");
		n.points.push_back(q);
	}
	const json &obs = array_member(j, path, "observations");
	for (size_t i = 0; i < obs.size(); ++i) {
		const std::string p = path + ".observations[" + std::to_string(i) + "]";
		const json &e = obs[i];
		NetObsSummary o;
		o.file = get_str(e, p, "file");
		o.line = get_long(e, p, "line");
		o.setup = get_int(e, p, "setup");
		o.point = get_str(e, p, "point");
		o.kind = get_str(e, p, "kind");
		if (o.kind != "hz" && o.kind != "v" && o.kind != "sd")
			bad(p + ".kind", "not hz, v or sd");
		o.residual = get_num(e, p, "residual");
		o.redundancy = get_num(e, p, "redundancy");
		o.w = get_num(e, p, "w");
		o.mdb = get_num(e, p, "mdb", true);
		o.sigma = get_num(e, p, "sigma");
		o.rejected = get_bool(e, p, "rejected");
		o.face2 = get_int(e, p, "face") == 2;
		n.observations.push_back(o);
	}
	const json &rej = array_member(j, path, "rejections");
	for (size_t i = 0; i < rej.size(); ++i) {
		if (!rej[i].is_string())
			bad(path + ".rejections[" + std::to_string(i) + "]", "not a string");
		n.notes.push_back(rej[i].get<std::string>());
	}
	return n;
}

PoseEstimate pose_from_json(const json &j, const std::string &path)
{
	PoseEstimate p;
	member(j, "", path);
	const json &o = j[path];
	p.value.x_m = get_num(o, path, "x");
	p.value.y_m = get_num(o, path, "y");
	p.value.z_m = get_num(o, path, "z");
	p.value.alpha_deg = get_num(o, path, "alpha");
	p.value.beta_deg = get_num(o, path, "beta");
	p.value.gamma_deg = get_num(o, path, "gamma");
	const std::string sp = path + ".sigma";
	const json &s = member(o, path, "sigma");
	p.sigma.x_m = get_num(s, sp, "x", true);
	p.sigma.y_m = get_num(s, sp, "y", true);
	p.sigma.z_m = get_num(s, sp, "z", true);
	p.sigma.alpha_deg = get_num(s, sp, "alpha", true);
	p.sigma.beta_deg = get_num(s, sp, "beta", true);
	p.sigma.gamma_deg = get_num(s, sp, "gamma", true);
	return p;
}

}  // namespace

json sigma_json(const Pose &sigma)
{
	json s;
	s["x"] = num_or_null(sigma.x_m);
	s["y"] = num_or_null(sigma.y_m);
	s["z"] = num_or_null(sigma.z_m);
	s["alpha"] = num_or_null(sigma.alpha_deg);
	s["beta"] = num_or_null(sigma.beta_deg);
	s["gamma"] = num_or_null(sigma.gamma_deg);
	return s;
}

json pose_json(const PoseEstimate &p)
{
	json j;
	j["x"] = p.value.x_m;
	j["y"] = p.value.y_m;
	j["z"] = p.value.z_m;
	j["alpha"] = wrap360(p.value.alpha_deg);
	j["beta"] = wrap360(p.value.beta_deg);
	j["gamma"] = wrap360(p.value.gamma_deg);
	j["sigma"] = sigma_json(p.sigma);
	return j;
}

json to_json(const SolveResult &r)
{
	json j;
	j["scanner"] = r.scanner;
	j["software_version"] = r.software_version;
	j["time"] = r.time_utc;
	j["vehicle_to_ts"] = pose_json(r.vehicle_to_ts);
	j["scanner_to_ts"] = pose_json(r.scanner_to_ts);
	j["extrinsics"] = pose_json(r.extrinsics);
	j["scale"] = r.scale;
	j["scale_estimated"] = r.scale_estimated;

	json res = json::object();
	for (const Residual &e : r.residuals) {
		json o;
		o["dx"] = e.dx_mm;
		o["dy"] = e.dy_mm;
		o["dz"] = e.dz_mm;
		o["norm"] = e.norm_mm;
		o["w"] = num_or_null(e.standardised);
		res[e.id] = o;
	}
	j["residuals"] = res;
	j["rms_mm"] = num_or_null(r.rms_mm);
	j["sigma0"] = num_or_null(r.sigma0);
	j["redundancy"] = r.redundancy;

	json checks = json::array();
	for (const Check &c : r.checks) {
		json o = {{"name", c.name}, {"ok", c.ok}, {"message", c.message}};
		if (!c.basis.empty())
			o["basis"] = c.basis;
		if (!c.items.empty()) {
			json items = json::array();
			for (const CheckItem &it : c.items)
				items.push_back({{"name", it.name}, {"unit", it.unit}, {"value", num_or_null(it.value)},
						 {"lo", num_or_null(it.lo)}, {"hi", num_or_null(it.hi)}, {"ok", it.ok}});
			o["items"] = items;
		}
		checks.push_back(o);
	}
	j["checks"] = checks;
	j["flagged"] = r.flagged;

	json inputs = json::array();
	for (const InputFile &f : r.inputs)
		inputs.push_back({{"role", f.role}, {"path", f.path}, {"sha256", f.sha256}});
	j["inputs"] = inputs;
	if (!r.input_notes.empty())
		j["input_notes"] = r.input_notes;

	json points = json::array();
	for (const CommonPoint &p : r.points) {
		json o = {{"id", p.id}, {"scanner", xyz_json(p.scanner)}, {"ts", xyz_json(p.ts)}};
		if (!p.evidence.kind.empty())
			o["evidence"] = evidence_json(p.evidence);
		points.push_back(o);
	}
	j["points"] = points;

	json roof = json::object();
	for (const auto &kv : r.roof_ts)
		roof[kv.first] = kv.second;
	j["roof_ts"] = roof;

	json settings = json::object();
	for (const auto &kv : r.settings)
		settings[kv.first] = num_or_null(kv.second);
	j["settings"] = settings;
	if (r.network.present)
		j["network"] = network_json(r.network);
	if (!r.solve_id.empty())
		j["solve"] = {{"id", r.solve_id}, {"covariance", van_covariance_json(r.solve_order, r.solve_covariance)}};
	j["version"] = r.version;
	j["supersedes"] = r.supersedes;
	return j;
}

SolveResult result_from_json(const json &j)
{
	if (!j.is_object())
		throw std::runtime_error("not a JSON object");
	SolveResult r;
	r.scanner = get_str(j, "", "scanner");
	r.software_version = get_str(j, "", "software_version");
	r.time_utc = get_str(j, "", "time");
	r.vehicle_to_ts = pose_from_json(j, "vehicle_to_ts");
	r.scanner_to_ts = pose_from_json(j, "scanner_to_ts");
	r.extrinsics = pose_from_json(j, "extrinsics");
	r.scale = get_num(j, "", "scale");
	r.scale_estimated = get_bool(j, "", "scale_estimated");

	const json &res = member(j, "", "residuals");
	if (!res.is_object())
		bad("residuals", "not an object keyed by point id");
	std::vector<Residual> by_key;
	for (auto it = res.begin(); it != res.end(); ++it) {
		const std::string p = "residuals." + it.key();
		Residual e;
		e.id = it.key();
		e.dx_mm = get_num(it.value(), p, "dx");
		e.dy_mm = get_num(it.value(), p, "dy");
		e.dz_mm = get_num(it.value(), p, "dz");
		e.norm_mm = get_num(it.value(), p, "norm");
		e.standardised = get_num(it.value(), p, "w", true);
		by_key.push_back(e);
	}
	r.rms_mm = get_num(j, "", "rms_mm", true);
	r.sigma0 = get_num(j, "", "sigma0", true);
	r.redundancy = get_int(j, "", "redundancy");

	const json &checks = member(j, "", "checks");
	if (!checks.is_array())
		bad("checks", "not an array");
	for (size_t i = 0; i < checks.size(); i++) {
		const std::string p = "checks[" + std::to_string(i) + "]";
		Check c;
		c.name = get_str(checks[i], p, "name");
		c.ok = get_bool(checks[i], p, "ok");
		c.message = get_str(checks[i], p, "message");
		// basis and items were added later; null limits are the open ends.
		if (checks[i].contains("basis"))
			c.basis = get_str(checks[i], p, "basis");
		if (checks[i].contains("items")) {
			const json &items = checks[i]["items"];
			if (!items.is_array())
				bad(p + ".items", "not an array");
			for (size_t k = 0; k < items.size(); k++) {
				const std::string q = p + ".items[" + std::to_string(k) + "]";
				CheckItem it;
				it.name = get_str(items[k], q, "name");
				it.unit = get_str(items[k], q, "unit");
				it.value = get_num(items[k], q, "value", true);
				const double lo = get_num(items[k], q, "lo", true), hi = get_num(items[k], q, "hi", true);
				it.lo = std::isnan(lo) ? -INFINITY : lo;
				it.hi = std::isnan(hi) ? INFINITY : hi;
				it.ok = get_bool(items[k], q, "ok");
				c.items.push_back(it);
			}
		}
		r.checks.push_back(c);
	}
	r.flagged = get_bool(j, "", "flagged");

	const json &inputs = member(j, "", "inputs");
	if (!inputs.is_array())
		bad("inputs", "not an array");
	for (size_t i = 0; i < inputs.size(); i++) {
		const std::string p = "inputs[" + std::to_string(i) + "]";
		InputFile f;
		f.role = get_str(inputs[i], p, "role");
		f.path = get_str(inputs[i], p, "path");
		f.sha256 = get_str(inputs[i], p, "sha256");
		r.inputs.push_back(f);
	}
	// Added later: versions written before it have none.
	if (j.contains("input_notes")) {
		const json &notes = j["input_notes"];
		if (!notes.is_array())
			bad("input_notes", "not an array");
		for (size_t i = 0; i < notes.size(); i++) {
			if (!notes[i].is_string())
				bad("input_notes[" + std::to_string(i) + "]", "not a string");
			r.input_notes.push_back(notes[i].get<std::string>());
		}
	}

	const json &points = member(j, "", "points");
	if (!points.is_array())
		bad("points", "not an array");
	for (size_t i = 0; i < points.size(); i++) {
		const std::string p = "points[" + std::to_string(i) + "]";
		CommonPoint c;
		c.id = get_str(points[i], p, "id");
		get_xyz(member(points[i], p, "scanner"), p + ".scanner", c.scanner);
		get_xyz(member(points[i], p, "ts"), p + ".ts", c.ts);
		// Added later: versions written before it have none.
		if (points[i].is_object() && points[i].contains("evidence"))
			c.evidence = evidence_from_json(points[i]["evidence"], p + ".evidence");
		r.points.push_back(c);
	}

	const json &roof = member(j, "", "roof_ts");
	if (!roof.is_object())
		bad("roof_ts", "not an object keyed by point id");
	for (auto it = roof.begin(); it != roof.end(); ++it) {
		double p[3];
		get_xyz(it.value(), "roof_ts." + it.key(), p);
		r.roof_ts[it.key()] = {p[0], p[1], p[2]};
	}

	const json &settings = member(j, "", "settings");
	if (!settings.is_object())
		bad("settings", "not an object");
	for (auto it = settings.begin(); it != settings.end(); ++it)
		r.settings[it.key()] = get_num(settings, "settings", it.key(), true);

	// Added with the network adjustment and the van's joint solve: older
	// versions have neither.
	if (j.contains("network"))
		r.network = network_from_json(j["network"]);
	if (j.contains("solve")) {
		const json &sv = j["solve"];
		r.solve_id = get_str(sv, "solve", "id");
		const json &cov = member(sv, "solve", "covariance");
		const json &order = array_member(cov, "solve.covariance", "order");
		const json &matrix = array_member(cov, "solve.covariance", "matrix");
		if (matrix.size() != order.size())
			bad("solve.covariance.matrix", "not as many rows as the order has entries");
		for (size_t i = 0; i < order.size(); ++i) {
			const std::string p = "solve.covariance.order[" + std::to_string(i) + "]";
			if (!order[i].is_array() || order[i].size() != 2 || !order[i][0].is_string() || !order[i][1].is_string())
				bad(p, "not a [scanner, parameter] pair");
			r.solve_order.push_back({order[i][0].get<std::string>(), order[i][1].get<std::string>()});
			const json &row = matrix[i];
			if (!row.is_array() || row.size() != order.size())
				bad("solve.covariance.matrix[" + std::to_string(i) + "]", "not a row of the order's length");
			std::vector<double> vals;
			for (size_t k = 0; k < row.size(); ++k) {
				if (!row[k].is_number() || !std::isfinite(row[k].get<double>()))
					bad("solve.covariance.matrix[" + std::to_string(i) + "][" + std::to_string(k) + "]",
					    "not a finite number");
				vals.push_back(row[k].get<double>());
			}
			r.solve_covariance.push_back(vals);
		}
	}
	r.version = get_int(j, "", "version");
	r.supersedes = get_int(j, "", "supersedes");
	if (r.version < 0)
		bad("version", "negative");
	if (r.supersedes < 0)
		bad("supersedes", "negative");

	// JSON objects lose their order: put the residuals back in the order of
	// the common points (the solve's order), the rest after them by id.
	std::set<std::string> placed;
	for (const CommonPoint &c : r.points)
		for (const Residual &e : by_key)
			if (e.id == c.id && placed.insert(e.id).second)
				r.residuals.push_back(e);
	for (const Residual &e : by_key)
		if (!placed.count(e.id))
			r.residuals.push_back(e);
	return r;
}

}  // namespace lmscal
