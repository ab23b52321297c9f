// SPDX-License-Identifier: BSD-2-Clause
// test_solver_store.cpp — the result JSON (contract fields, round trip,
// errors naming the field) and the version store: numbering, `current` only
// for accepted results, `supersedes`, immutability, concurrent savers,
// damaged files, and the history/show/diff subcommands' outputs.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.hpp"
#include "frames.hpp"
#include "result_json.hpp"
#include "run_command.hpp"
#include "solver_fixture.hpp"
#include "store.hpp"

// cmocka last: its fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;
using nlohmann::json;

// ---- helpers -------------------------------------------------------------

static std::string make_temp_dir(void)
{
	char tmpl[] = "/tmp/test_solver_store_XXXXXX";
	char *d = mkdtemp(tmpl);
	assert_non_null(d);
	return d;
}

static void remove_tree(const std::string &dir)
{
	const std::string cmd = "rm -rf '" + dir + "'";
	if (std::system(cmd.c_str()) != 0)
		std::fprintf(stderr, "could not remove %s\n", dir.c_str());
}

static std::string slurp(const std::string &path)
{
	std::ifstream f(path, std::ios::binary);
	std::ostringstream ss;
	ss << f.rdbuf();
	return ss.str();
}

static void spit(const std::string &path, const std::string &text)
{
	std::ofstream f(path, std::ios::binary | std::ios::trunc);
	f << text;
}

// Runs a subcommand with its stdout captured into *out; returns its exit code.
static int run_cmd(int (*fn)(int, char **), std::vector<std::string> args, std::string *out)
{
	return run_command(fn, std::move(args), out);
}

static void assert_near(double a, double b, double tol)
{
	if (!(std::fabs(a - b) <= tol)) {
		std::fprintf(stderr, "%.17g != %.17g (tol %g)\n", a, b, tol);
		fail();
	}
}

static void assert_pose_equal(const Pose &a, const Pose &b, bool angles_wrapped)
{
	assert_near(a.x_m, b.x_m, 0);
	assert_near(a.y_m, b.y_m, 0);
	assert_near(a.z_m, b.z_m, 0);
	if (angles_wrapped) {
		// Stored angles are in [0, 360): equal up to the wrap's rounding.
		assert_near(wrap180(a.alpha_deg - b.alpha_deg), 0, 1e-12);
		assert_near(wrap180(a.beta_deg - b.beta_deg), 0, 1e-12);
		assert_near(wrap180(a.gamma_deg - b.gamma_deg), 0, 1e-12);
	} else {
		assert_near(a.alpha_deg, b.alpha_deg, 0);
		assert_near(a.beta_deg, b.beta_deg, 0);
		assert_near(a.gamma_deg, b.gamma_deg, 0);
	}
}

static void assert_results_equal(const SolveResult &a, const SolveResult &b)
{
	assert_string_equal(a.scanner.c_str(), b.scanner.c_str());
	assert_string_equal(a.software_version.c_str(), b.software_version.c_str());
	assert_string_equal(a.time_utc.c_str(), b.time_utc.c_str());
	assert_pose_equal(a.vehicle_to_ts.value, b.vehicle_to_ts.value, true);
	assert_pose_equal(a.vehicle_to_ts.sigma, b.vehicle_to_ts.sigma, false);
	assert_pose_equal(a.scanner_to_ts.value, b.scanner_to_ts.value, true);
	assert_pose_equal(a.scanner_to_ts.sigma, b.scanner_to_ts.sigma, false);
	assert_pose_equal(a.extrinsics.value, b.extrinsics.value, true);
	assert_pose_equal(a.extrinsics.sigma, b.extrinsics.sigma, false);
	assert_near(a.scale, b.scale, 0);
	assert_int_equal(a.scale_estimated, b.scale_estimated);
	assert_int_equal(a.residuals.size(), b.residuals.size());
	for (size_t i = 0; i < a.residuals.size(); i++) {
		assert_string_equal(a.residuals[i].id.c_str(), b.residuals[i].id.c_str());
		assert_near(a.residuals[i].dx_mm, b.residuals[i].dx_mm, 0);
		assert_near(a.residuals[i].dy_mm, b.residuals[i].dy_mm, 0);
		assert_near(a.residuals[i].dz_mm, b.residuals[i].dz_mm, 0);
		assert_near(a.residuals[i].norm_mm, b.residuals[i].norm_mm, 0);
		assert_near(a.residuals[i].standardised, b.residuals[i].standardised, 0);
	}
	assert_near(a.rms_mm, b.rms_mm, 0);
	assert_near(a.sigma0, b.sigma0, 0);
	assert_int_equal(a.redundancy, b.redundancy);
	assert_int_equal(a.checks.size(), b.checks.size());
	for (size_t i = 0; i < a.checks.size(); i++) {
		assert_string_equal(a.checks[i].name.c_str(), b.checks[i].name.c_str());
		assert_int_equal(a.checks[i].ok, b.checks[i].ok);
		assert_string_equal(a.checks[i].message.c_str(), b.checks[i].message.c_str());
		assert_string_equal(a.checks[i].basis.c_str(), b.checks[i].basis.c_str());
		assert_int_equal(a.checks[i].items.size(), b.checks[i].items.size());
		for (size_t k = 0; k < a.checks[i].items.size(); k++) {
			const CheckItem &x = a.checks[i].items[k], &y = b.checks[i].items[k];
			assert_string_equal(x.name.c_str(), y.name.c_str());
			assert_string_equal(x.unit.c_str(), y.unit.c_str());
			assert_true(x.value == y.value && x.lo == y.lo && x.hi == y.hi && x.ok == y.ok);
		}
	}
	assert_int_equal(a.flagged, b.flagged);
	assert_int_equal(a.inputs.size(), b.inputs.size());
	for (size_t i = 0; i < a.inputs.size(); i++) {
		assert_string_equal(a.inputs[i].role.c_str(), b.inputs[i].role.c_str());
		assert_string_equal(a.inputs[i].path.c_str(), b.inputs[i].path.c_str());
		assert_string_equal(a.inputs[i].sha256.c_str(), b.inputs[i].sha256.c_str());
	}
	assert_int_equal(a.points.size(), b.points.size());
	for (size_t i = 0; i < a.points.size(); i++) {
		assert_string_equal(a.points[i].id.c_str(), b.points[i].id.c_str());
		for (int k = 0; k < 3; k++) {
			assert_near(a.points[i].scanner[k], b.points[i].scanner[k], 0);
			assert_near(a.points[i].ts[k], b.points[i].ts[k], 0);
		}
		const PointEvidence &ea = a.points[i].evidence, &eb = b.points[i].evidence;
		assert_string_equal(ea.kind.c_str(), eb.kind.c_str());
		assert_string_equal(ea.source.c_str(), eb.source.c_str());
		assert_string_equal(ea.fix_id.c_str(), eb.fix_id.c_str());
		assert_true(ea.merged_ids == eb.merged_ids);
		assert_string_equal(ea.scanner.c_str(), eb.scanner.c_str());
		assert_string_equal(ea.state.c_str(), eb.state.c_str());
		assert_string_equal(ea.quality.c_str(), eb.quality.c_str());
		assert_string_equal(ea.time.c_str(), eb.time.c_str());
		assert_string_equal(ea.first_time.c_str(), eb.first_time.c_str());
		assert_int_equal(ea.scans, eb.scans);
		assert_int_equal(ea.first_scan, eb.first_scan);
		assert_int_equal(ea.last_scan, eb.last_scan);
		assert_near(ea.points_per_scan, eb.points_per_scan, 0);
		assert_near(ea.rms_m, eb.rms_m, 0);
		for (int k = 0; k < 3; k++) {
			assert_near(ea.sigma_m[k], eb.sigma_m[k], 0);
			assert_near(ea.sigma_used_m[k], eb.sigma_used_m[k], 0);
		}
	}
	assert_true(a.roof_ts == b.roof_ts);
	assert_true(a.settings == b.settings);
	assert_int_equal(a.version, b.version);
	assert_int_equal(a.supersedes, b.supersedes);
}

// The message of the runtime_error fn throws ("" when it does not throw).
template <typename F> static std::string error_of(F fn)
{
	try {
		fn();
	} catch (const std::exception &e) {
		return e.what();
	}
	return "";
}

static bool contains(const std::string &hay, const std::string &needle)
{
	return hay.find(needle) != std::string::npos;
}

// The fixture with evidence: 201 the vehicle file's feature point, 202 a
// fix merged from two ids, 203 a plain fix, 204 a --points row.
static SolveResult fixture_with_evidence(void)
{
	SolveResult r = fixture_result();
	PointEvidence f;
	f.kind = "feature";
	f.source = "etc/vehicle.yaml:25 (scanner rear, feature_xyz_m)";
	f.sigma_used_m[0] = f.sigma_used_m[1] = f.sigma_used_m[2] = 0.001;
	r.points[0].evidence = f;
	for (int i = 1; i <= 2; i++) {
		PointEvidence e;
		e.kind = "sphere";
		e.source = "results.jsonl:" + std::to_string(10 * i);
		e.fix_id = std::to_string(i + 2);
		e.merged_ids = i == 1 ? std::vector<std::string>{"3", "7"} : std::vector<std::string>{"4"};
		e.scanner = "rear";
		e.state = "final";
		e.quality = i == 1 ? "good" : "poor";
		e.time = "2026-12-14T20:07:55.123456Z";
		// empty: a version written before first_time was kept
		e.first_time = i == 1 ? "2026-12-14T20:07:45.000001Z" : "";
		e.scans = 250 + i;
		e.first_scan = 54098;
		e.last_scan = 54347 + i;
		e.points_per_scan = 17.25;
		e.rms_m = 0.0068;
		e.sigma_m[0] = 0.0004;
		e.sigma_m[1] = 0.0011;
		e.sigma_m[2] = 0.0005;
		e.sigma_used_m[0] = 0.001;
		e.sigma_used_m[1] = 0.0011;
		e.sigma_used_m[2] = 0.001;
		r.points[i].evidence = e;
	}
	PointEvidence pt;
	pt.kind = "points";
	pt.source = "tests/data/solver/paper_points.csv:5";
	pt.sigma_used_m[0] = pt.sigma_used_m[1] = pt.sigma_used_m[2] = 0.005;
	r.points[3].evidence = pt;
	// A check whose quantity has open limits (stored as null).
	Check roof;
	roof.name = "roof_geometry";
	roof.basis = "none (no roof_geometry in the vehicle file)";
	roof.message = "roof measured";
	CheckItem e;
	e.name = "edge C2-C1";
	e.unit = "m";
	e.value = 0.9845;
	roof.items.push_back(e);
	e.name = "angle at C2";
	e.unit = "deg";
	e.value = 89.84;
	e.hi = 91;
	roof.items.push_back(e);
	r.checks.push_back(roof);
	return r;
}

// ---- JSON ----------------------------------------------------------------

static void test_json_contract_fields(void **state)
{
	(void)state;
	const SolveResult r = fixture_result();
	const json j = to_json(r);
	for (const char *k : {"vehicle_to_ts", "scanner_to_ts", "extrinsics", "residuals", "rms_mm",
			      "sigma0", "checks", "scanner", "software_version", "time", "scale",
			      "redundancy", "flagged", "inputs", "points", "roof_ts", "settings",
			      "version", "supersedes"})
		assert_true(j.contains(k));
	for (const char *k : {"x", "y", "z", "alpha", "beta", "gamma"}) {
		assert_true(j["extrinsics"].contains(k));
		assert_true(j["extrinsics"]["sigma"].contains(k));
	}
	// Angles in [0, 360): −0.4158° is stored as 359.5842°.
	assert_near(j["vehicle_to_ts"]["alpha"].get<double>(), 359.5842, 1e-9);
	assert_near(j["extrinsics"]["gamma"].get<double>(), 268.7934, 1e-12);
	assert_near(j["extrinsics"]["x"].get<double>(), 2.4884, 0);
	// Residuals keyed by point id, in mm.
	assert_near(j["residuals"]["204"]["norm"].get<double>(), 11.5, 0);
	assert_near(j["residuals"]["201"]["dx"].get<double>(), 5.5 * 2 / 3, 1e-12);
	assert_true(j["residuals"]["203"].contains("w"));
	assert_string_equal(j["checks"][1]["name"].get<std::string>().c_str(), "outlier");
	assert_true(j["checks"][0]["ok"].get<bool>());
}

static void test_json_round_trip(void **state)
{
	(void)state;
	SolveResult r = fixture_with_evidence();
	r.version = 12;
	r.supersedes = 9;
	r.flagged = true;
	r.scale = 0.99792;
	r.scale_estimated = true;
	// Through text, as the store does.
	const SolveResult back = result_from_json(json::parse(to_json(r).dump(1, '\t')));
	assert_results_equal(r, back);
	// Residual order follows the common points, not the JSON key order.
	SolveResult z = fixture_result();
	std::swap(z.points[0], z.points[3]);
	std::swap(z.residuals[0], z.residuals[3]);
	const SolveResult zb = result_from_json(to_json(z));
	assert_string_equal(zb.residuals[0].id.c_str(), "204");
	assert_string_equal(zb.residuals[3].id.c_str(), "201");
}

// Versions written before the evidence and the checks' limits were kept
// have neither: still readable, and the report says the evidence was not
// recorded instead of inventing it.
static void test_json_old_version_without_evidence(void **state)
{
	(void)state;
	json j = to_json(fixture_with_evidence());
	for (auto &p : j["points"])
		p.erase("evidence");
	for (auto &c : j["checks"]) {
		c.erase("basis");
		c.erase("items");
	}
	const SolveResult back = result_from_json(j);
	for (const auto &c : back.checks)
		assert_true(c.basis.empty() && c.items.empty());
	assert_int_equal(back.points.size(), 4);
	for (const auto &p : back.points)
		assert_true(p.evidence.kind.empty());
	// And a version written now carries it for every point.
	const json k = to_json(fixture_with_evidence());
	for (const auto &p : k["points"])
		assert_true(p.contains("evidence"));
	assert_string_equal(k["points"][1]["evidence"]["fix_id"].get<std::string>().c_str(), "3");
	assert_int_equal(k["points"][1]["evidence"]["scans"].get<long>(), 251);
	assert_false(k["points"][3]["evidence"].contains("fix_id"));
}

static void test_json_undefined_sigmas(void **state)
{
	(void)state;
	// No redundancy: σ0 and sigmas are undefined, stored as null, read as NaN.
	SolveResult r = fixture_result();
	r.redundancy = 0;
	r.sigma0 = std::numeric_limits<double>::quiet_NaN();
	r.extrinsics.sigma.gamma_deg = std::numeric_limits<double>::quiet_NaN();
	const json j = to_json(r);
	assert_true(j["sigma0"].is_null());
	assert_true(j["extrinsics"]["sigma"]["gamma"].is_null());
	const SolveResult back = result_from_json(json::parse(j.dump()));
	assert_true(std::isnan(back.sigma0));
	assert_true(std::isnan(back.extrinsics.sigma.gamma_deg));
	// A value (not a sigma) may never be null.
	json k = j;
	k["extrinsics"]["x"] = nullptr;
	assert_true(contains(error_of([&] { result_from_json(k); }), "extrinsics.x"));
}

static void test_json_errors_name_the_field(void **state)
{
	(void)state;
	const json good = to_json(fixture_with_evidence());
	struct Case {
		const char *expect;
		void (*damage)(json &);
	} cases[] = {
		{"'extrinsics.sigma.gamma': missing", [](json &j) { j["extrinsics"]["sigma"].erase("gamma"); }},
		{"'scanner_to_ts': missing", [](json &j) { j.erase("scanner_to_ts"); }},
		{"'version': not an integer", [](json &j) { j["version"] = "3"; }},
		{"'residuals.202.dz': not a number", [](json &j) { j["residuals"]["202"]["dz"] = "x"; }},
		{"'checks[1].ok': not true/false", [](json &j) { j["checks"][1]["ok"] = 1; }},
		{"'points[2].ts'", [](json &j) { j["points"][2]["ts"] = json::array({1, 2}); }},
		{"'roof_ts.C4'", [](json &j) { j["roof_ts"]["C4"] = "north"; }},
		{"'inputs[0].sha256': missing", [](json &j) { j["inputs"][0].erase("sha256"); }},
		{"'supersedes': negative", [](json &j) { j["supersedes"] = -1; }},
		{"'flagged': missing", [](json &j) { j.erase("flagged"); }},
		{"'points[1].evidence.scans': not an integer", [](json &j) { j["points"][1]["evidence"]["scans"] = 2.5; }},
		{"'points[0].evidence.kind': not sphere", [](json &j) { j["points"][0]["evidence"]["kind"] = "guess"; }},
		{"'points[2].evidence.sigma_used'", [](json &j) { j["points"][2]["evidence"].erase("sigma_used"); }},
	};
	for (const Case &c : cases) {
		json j = good;
		c.damage(j);
		const std::string msg = error_of([&] { result_from_json(j); });
		if (!contains(msg, c.expect)) {
			std::fprintf(stderr, "expected '%s', got '%s'\n", c.expect, msg.c_str());
			fail();
		}
	}
	assert_true(contains(error_of([] { result_from_json(json::array()); }), "not a JSON object"));
}

// ---- store ---------------------------------------------------------------

static void test_store_versions_and_current(void **state)
{
	(void)state;
	const std::string dir = make_temp_dir() + "/nested/store";
	const std::string sdir = dir + "/rear";
	assert_int_equal(store_current(dir, "rear"), 0);
	assert_int_equal(store_versions(dir, "rear").size(), 0);

	SolveResult a = fixture_result();
	store_save(dir, a);
	assert_int_equal(a.version, 1);
	assert_int_equal(a.supersedes, 0);
	assert_int_equal(store_current(dir, "rear"), 1);
	assert_string_equal(slurp(sdir + "/current").c_str(), "1\n");
	const std::string v1_text = slurp(sdir + "/v0001.json");
	struct stat st1;
	assert_int_equal(stat((sdir + "/v0001.json").c_str(), &st1), 0);

	// A flagged result is stored but does not become current.
	SolveResult f = fixture_result();
	f.flagged = true;
	f.checks[0].ok = false;
	f.extrinsics.value.x_m = 2.52;
	store_save(dir, f);
	assert_int_equal(f.version, 2);
	assert_int_equal(f.supersedes, 1);
	assert_int_equal(store_current(dir, "rear"), 1);

	SolveResult b = fixture_result();
	b.extrinsics.value.x_m = 2.4890;
	store_save(dir, b);
	assert_int_equal(b.version, 3);
	assert_int_equal(b.supersedes, 1);   // the previous current, not the flagged v2
	assert_int_equal(store_current(dir, "rear"), 3);

	const std::vector<int> vs = store_versions(dir, "rear");
	assert_int_equal(vs.size(), 3);
	assert_int_equal(vs[0], 1);
	assert_int_equal(vs[2], 3);
	// Each file reads back as saved; the first one never changed.
	assert_results_equal(store_load(dir, "rear", 1), a);
	assert_results_equal(store_load(dir, "rear", 2), f);
	assert_results_equal(store_load(dir, "rear", 3), b);
	assert_string_equal(slurp(sdir + "/v0001.json").c_str(), v1_text.c_str());
	struct stat st1b;
	assert_int_equal(stat((sdir + "/v0001.json").c_str(), &st1b), 0);
	assert_int_equal(st1.st_ino, st1b.st_ino);
	assert_int_equal(st1b.st_mode & 0777, 0644);
	// No temporary files left behind.
	std::string ls_out;
	const std::string cmd = "ls -A '" + sdir + "' | grep -c tmp";
	FILE *p = popen(cmd.c_str(), "r");
	char buf[32] = {0};
	assert_non_null(std::fgets(buf, sizeof buf, p));
	pclose(p);
	assert_int_equal(std::atoi(buf), 0);

	// Another scanner has its own numbering.
	SolveResult l = fixture_result();
	l.scanner = "left";
	store_save(dir, l);
	assert_int_equal(l.version, 1);
	remove_tree(dir.substr(0, dir.size() - std::strlen("/nested/store")));
}

// Several processes saving at once never get the same version number.
static void test_store_concurrent_savers(void **state)
{
	(void)state;
	const std::string dir = make_temp_dir();
	const int kProcs = 6, kEach = 5;
	for (int p = 0; p < kProcs; p++) {
		const pid_t pid = fork();
		assert_true(pid >= 0);
		if (pid == 0) {
			int rc = 0;
			for (int i = 0; i < kEach; i++) {
				SolveResult r = fixture_result();
				// Tag each save so the files can be told apart.
				r.settings["writer"] = p * 100 + i;
				try {
					store_save(dir, r);
				} catch (const std::exception &e) {
					std::fprintf(stderr, "child %d: %s\n", p, e.what());
					rc = 1;
				}
			}
			_exit(rc);
		}
	}
	for (int p = 0; p < kProcs; p++) {
		int status = 0;
		assert_true(wait(&status) > 0);
		assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
	}
	const std::vector<int> vs = store_versions(dir, "rear");
	assert_int_equal(vs.size(), kProcs * kEach);
	std::set<int> writers;
	for (size_t i = 0; i < vs.size(); i++) {
		assert_int_equal(vs[i], (int)i + 1);
		const SolveResult r = store_load(dir, "rear", vs[i]);
		writers.insert((int)r.settings.at("writer"));
		// Saves are serialised: each supersedes the one before it.
		assert_int_equal(r.supersedes, (int)i);
	}
	assert_int_equal(writers.size(), kProcs * kEach);
	assert_int_equal(store_current(dir, "rear"), kProcs * kEach);
	remove_tree(dir);
}

static void test_store_damage_is_reported(void **state)
{
	(void)state;
	const std::string dir = make_temp_dir();
	const std::string sdir = dir + "/rear";
	SolveResult r = fixture_result();
	store_save(dir, r);
	store_save(dir, r);

	spit(sdir + "/current", "two\n");
	assert_true(contains(error_of([&] { store_current(dir, "rear"); }), sdir + "/current:1"));
	spit(sdir + "/current", "2\n");
	assert_int_equal(store_current(dir, "rear"), 2);

	// A torn file.
	std::string text = slurp(sdir + "/v0002.json");
	spit(sdir + "/v0002.json", text.substr(0, text.size() / 2));
	std::string msg = error_of([&] { store_load(dir, "rear", 2); });
	assert_true(contains(msg, sdir + "/v0002.json"));
	assert_true(contains(msg, "not JSON"));
	// A file whose content is another version.
	spit(sdir + "/v0002.json", slurp(sdir + "/v0001.json"));
	msg = error_of([&] { store_load(dir, "rear", 2); });
	assert_true(contains(msg, "field 'version'"));
	// A missing field.
	json j = json::parse(slurp(sdir + "/v0001.json"));
	j.erase("residuals");
	spit(sdir + "/v0001.json", j.dump());
	msg = error_of([&] { store_load(dir, "rear", 1); });
	assert_true(contains(msg, sdir + "/v0001.json: field 'residuals': missing"));
	// A missing version.
	assert_true(contains(error_of([&] { store_load(dir, "rear", 7); }), "v0007.json"));
	// Scanner names cannot leave the store.
	SolveResult evil = fixture_result();
	evil.scanner = "../etc";
	assert_true(contains(error_of([&] { store_save(dir, evil); }), "scanner name"));
	remove_tree(dir);
}

static void test_parse_version(void **state)
{
	(void)state;
	assert_int_equal(store_parse_version("7"), 7);
	assert_int_equal(store_parse_version("v7"), 7);
	assert_int_equal(store_parse_version("v0012"), 12);
	for (const char *bad : {"", "v", "0", "v0000", "-3", "7x", "current", "123456789"})
		assert_false(error_of([&] { store_parse_version(bad); }).empty());
	assert_string_equal(store_version_file(3).c_str(), "v0003.json");
	assert_string_equal(store_version_file(12345).c_str(), "v12345.json");
}

// ---- subcommands ---------------------------------------------------------

static void test_history_show_diff(void **state)
{
	(void)state;
	const std::string dir = make_temp_dir();
	SolveResult a = fixture_result();
	a.extrinsics.value.gamma_deg = 359.9;
	store_save(dir, a);
	SolveResult f = fixture_result();
	f.flagged = true;
	store_save(dir, f);
	SolveResult b = fixture_result();
	b.extrinsics.value.x_m = 2.4884 + 0.0015;
	b.extrinsics.value.gamma_deg = 0.1;
	b.extrinsics.value.alpha_deg = 358.4226 - 0.01;
	store_save(dir, b);

	std::string out;
	assert_int_equal(run_cmd(cmd_history, {"--store", dir, "--scanner", "rear"}, &out), 0);
	std::istringstream lines(out);
	std::string header, l1, l2, l3, extra;
	std::getline(lines, header);
	std::getline(lines, l1);
	std::getline(lines, l2);
	std::getline(lines, l3);
	assert_false((bool)std::getline(lines, extra));
	assert_true(contains(header, "supersedes"));
	assert_true(contains(l1, "v0001") && contains(l1, "accepted") && contains(l1, "2.4884") &&
		    contains(l1, "359.9000") && !contains(l1, "current"));
	assert_true(contains(l2, "v0002") && contains(l2, "flagged") && contains(l2, "v0001"));
	assert_true(contains(l3, "v0003") && contains(l3, "accepted") && contains(l3, "2.4899") &&
		    contains(l3, "0.1000") && contains(l3, "current"));

	// show defaults to current; --json prints the stored bytes.
	assert_int_equal(run_cmd(cmd_show, {"--store", dir, "--scanner", "rear"}, &out), 0);
	assert_true(contains(out, "v0003 (current)"));
	assert_true(contains(out, "scanner -> vehicle"));
	for (const char *id : {"201", "202", "203", "204"})
		assert_true(contains(out, id));
	assert_true(contains(out, "11.5"));   // residual of 204, mm
	assert_int_equal(run_cmd(cmd_show, {"--store", dir, "--scanner", "rear", "v2", "--json"}, &out), 0);
	assert_string_equal(out.c_str(), slurp(dir + "/rear/v0002.json").c_str());

	// diff: translations in mm, angles the short way round, combined sigmas.
	assert_int_equal(run_cmd(cmd_diff, {"--store", dir, "--scanner", "rear", "1", "3", "--json"}, &out), 0);
	const json d = json::parse(out);
	assert_near(d["differences"]["x_mm"].get<double>(), 1.5, 1e-9);
	assert_near(d["differences"]["y_mm"].get<double>(), 0, 0);
	assert_near(d["differences"]["gamma_deg"].get<double>(), 0.2, 1e-9);
	assert_near(d["differences"]["alpha_deg"].get<double>(), -0.01, 1e-9);
	assert_near(d["sigma"]["x_mm"].get<double>(), std::sqrt(2.0) * 6.2, 1e-9);
	assert_near(d["sigma"]["gamma_deg"].get<double>(), std::sqrt(2.0) * 0.2, 1e-12);
	assert_int_equal(run_cmd(cmd_diff, {"--store", dir, "--scanner", "rear", "1", "3"}, &out), 0);
	assert_true(contains(out, "+1.50 mm"));
	assert_true(contains(out, "+0.2000 deg"));

	// Usage and input errors.
	assert_int_equal(run_cmd(cmd_diff, {"--store", dir, "--scanner", "rear", "1"}, &out), kExitUsage);
	assert_int_equal(run_cmd(cmd_show, {"--store", dir, "--scanner", "rear", "9"}, &out), kExitError);
	assert_int_equal(run_cmd(cmd_history, {"--store", dir}, &out), kExitUsage);
	assert_int_equal(run_cmd(cmd_history, {"--store", dir, "--scanner", "left"}, &out), kExitError);
	assert_int_equal(run_cmd(cmd_show, {"--store", dir, "--scanner", "rear", "--bogus"}, &out), kExitUsage);
	// A damaged version is reported, the others still listed.
	spit(dir + "/rear/v0002.json", "{");
	assert_int_equal(run_cmd(cmd_history, {"--store", dir, "--scanner", "rear"}, &out), kExitError);
	assert_true(contains(out, "v0001") && contains(out, "v0003") && !contains(out, "v0002 "));
	remove_tree(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_json_contract_fields),
		cmocka_unit_test(test_json_round_trip),
		cmocka_unit_test(test_json_undefined_sigmas),
		cmocka_unit_test(test_json_old_version_without_evidence),
		cmocka_unit_test(test_json_errors_name_the_field),
		cmocka_unit_test(test_store_versions_and_current),
		cmocka_unit_test(test_store_concurrent_savers),
		cmocka_unit_test(test_store_damage_is_reported),
		cmocka_unit_test(test_parse_version),
		cmocka_unit_test(test_history_show_diff),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
