// SPDX-License-Identifier: BSD-2-Clause
// store.cpp — writing and reading the version store (docs/store.md) and the
// `history`, `show` and `diff` subcommands.
//
// Durability: a version is written to a temporary file in the scanner's
// directory, fsynced, then given its final name with link(2) (or renameat2
// RENAME_NOREPLACE where hard links are unavailable), which fails rather than
// replaces — so a version file, once visible, is complete and never changes.
// Two solvers saving at once serialise on an flock and, should that be
// unavailable (NFS without locks), still cannot take the same number: the
// loser of the link gets EEXIST and tries the next one.
#include "commands.hpp"
#include "store.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "frames.hpp"
#include "report_text.hpp"

namespace lmscal {

namespace {

// More attempts than concurrent solvers could ever race for one number.
constexpr int kMaxSaveAttempts = 1000;

[[noreturn]] void sys_fail(const std::string &what)
{
	throw std::runtime_error(what + ": " + std::strerror(errno));
}

void fsync_dir(const std::string &dir)
{
	const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		sys_fail(dir);
	if (fsync(fd) != 0) {
		const int e = errno;
		close(fd);
		errno = e;
		sys_fail(dir + ": fsync");
	}
	close(fd);
}

// mkdir that accepts an existing directory (and only a directory).
void ensure_dir(const std::string &path)
{
	if (mkdir(path.c_str(), 0755) == 0)
		return;
	if (errno != EEXIST)
		sys_fail("cannot create " + path);
	struct stat st;
	if (stat(path.c_str(), &st) != 0)
		sys_fail(path);
	if (!S_ISDIR(st.st_mode))
		throw std::runtime_error(path + ": exists and is not a directory");
}

// The store directory itself may be nested (a/b/store): create each level.
void ensure_dirs(const std::string &path)
{
	for (size_t i = 1; i < path.size(); i++)
		if (path[i] == '/' && path[i - 1] != '/')
			ensure_dir(path.substr(0, i));
	ensure_dir(path);
}

// Writes bytes to a fresh temporary file in dir, fsynced and closed.
std::string write_temp(const std::string &dir, const std::string &bytes)
{
	std::string tmpl = dir + "/.tmp-XXXXXX";
	std::vector<char> name(tmpl.begin(), tmpl.end());
	name.push_back('\0');
	const int fd = mkostemp(name.data(), O_CLOEXEC);
	if (fd < 0)
		sys_fail("cannot create a temporary file in " + dir);
	const std::string path(name.data());
	size_t off = 0;
	while (off < bytes.size()) {
		const ssize_t n = write(fd, bytes.data() + off, bytes.size() - off);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0) {
			const int e = n < 0 ? errno : EIO;
			close(fd);
			unlink(path.c_str());
			errno = e;
			sys_fail(path + ": write");
		}
		off += (size_t)n;
	}
	// The mode of a version file: readable by all, like the rest of the store.
	if (fchmod(fd, 0644) != 0 || fsync(fd) != 0) {
		const int e = errno;
		close(fd);
		unlink(path.c_str());
		errno = e;
		sys_fail(path + ": fsync");
	}
	if (close(fd) != 0) {
		const int e = errno;
		unlink(path.c_str());
		errno = e;
		sys_fail(path + ": close");
	}
	return path;
}

// Gives tmp the name dst unless dst exists: 0 on success, -1 with errno
// EEXIST when it does, throws on any other failure.  tmp is gone afterwards
// in every case.
int publish_noreplace(const std::string &tmp, const std::string &dst)
{
	if (link(tmp.c_str(), dst.c_str()) == 0) {
		unlink(tmp.c_str());
		return 0;
	}
	int e = errno;
	if (e == EPERM || e == EOPNOTSUPP || e == ENOSYS || e == EMLINK) {
		// No hard links here (some FUSE and SMB mounts): same guarantee.
		if (renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dst.c_str(), RENAME_NOREPLACE) == 0)
			return 0;
		e = errno;
	}
	unlink(tmp.c_str());
	errno = e;
	if (e == EEXIST)
		return -1;
	sys_fail("cannot create " + dst);
}

bool read_file(const std::string &path, std::string &out)
{
	errno = 0;
	std::ifstream f(path, std::ios::binary);
	if (!f)
		return false;
	std::ostringstream ss;
	ss << f.rdbuf();
	if (f.bad())
		return false;
	out = ss.str();
	return true;
}

// Parses "v<digits>.json"; 0 when the name is something else.
int version_of_name(const char *name)
{
	if (name[0] != 'v' || !std::isdigit((unsigned char)name[1]))
		return 0;
	char *end = nullptr;
	errno = 0;
	const long v = std::strtol(name + 1, &end, 10);
	if (errno || std::strcmp(end, ".json") != 0 || v <= 0 || v > 99999999)
		return 0;
	return (int)v;
}

// "1.2345"-style fixed formatting.
std::string fmt(double v, int decimals)
{
	if (!std::isfinite(v))
		return "-";
	char b[64];
	std::snprintf(b, sizeof b, "%.*f", decimals, v);
	return b;
}

std::string fmt_signed(double v, int decimals)
{
	if (!std::isfinite(v))
		return "-";
	char b[64];
	std::snprintf(b, sizeof b, "%+.*f", decimals, v);
	return b;
}

}  // namespace

bool store_scanner_name_ok(const std::string &name)
{
	if (name.empty() || name.size() > 64)
		return false;
	for (char c : name)
		if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
			return false;
	return true;
}

std::string store_scanner_dir(const std::string &dir, const std::string &scanner)
{
	if (!store_scanner_name_ok(scanner))
		throw std::runtime_error("scanner name '" + scanner + "': not of [a-z0-9_-]+");
	if (dir.empty())
		throw std::runtime_error("empty store directory");
	return dir + "/" + scanner;
}

std::string store_version_file(int version)
{
	char b[32];
	std::snprintf(b, sizeof b, "v%04d.json", version);
	return b;
}

std::string store_version_label(int version)
{
	if (version <= 0)
		return "-";
	char b[32];
	std::snprintf(b, sizeof b, "v%04d", version);
	return b;
}

std::vector<int> store_versions(const std::string &dir, const std::string &scanner)
{
	const std::string sdir = store_scanner_dir(dir, scanner);
	std::vector<int> out;
	DIR *d = opendir(sdir.c_str());
	if (!d) {
		if (errno == ENOENT)
			return out;
		sys_fail(sdir);
	}
	while (struct dirent *e = readdir(d)) {
		const int v = version_of_name(e->d_name);
		if (v > 0 && std::strcmp(e->d_name, store_version_file(v).c_str()) == 0)
			out.push_back(v);
	}
	closedir(d);
	std::sort(out.begin(), out.end());
	return out;
}

int store_current(const std::string &dir, const std::string &scanner)
{
	const std::string path = store_scanner_dir(dir, scanner) + "/current";
	struct stat st;
	if (stat(path.c_str(), &st) != 0) {
		if (errno == ENOENT)
			return 0;
		sys_fail(path);
	}
	std::string text;
	if (!read_file(path, text))
		throw std::runtime_error(path + ": cannot be read");
	// Exactly a positive decimal number and one newline.
	size_t i = 0;
	while (i < text.size() && std::isdigit((unsigned char)text[i]))
		i++;
	if (i == 0 || i > 8 || text.substr(i) != "\n")
		throw std::runtime_error(path + ":1: not a version number");
	const int v = std::atoi(text.c_str());
	if (v <= 0)
		throw std::runtime_error(path + ":1: not a version number");
	return v;
}

std::string store_read_text(const std::string &dir, const std::string &scanner, int version)
{
	const std::string path = store_scanner_dir(dir, scanner) + "/" + store_version_file(version);
	std::string text;
	if (!read_file(path, text)) {
		if (errno == 0)
			errno = EIO;
		sys_fail(path);
	}
	return text;
}

SolveResult store_load(const std::string &dir, const std::string &scanner, int version)
{
	const std::string path = store_scanner_dir(dir, scanner) + "/" + store_version_file(version);
	const std::string text = store_read_text(dir, scanner, version);
	nlohmann::json j;
	try {
		j = nlohmann::json::parse(text);
	} catch (const nlohmann::json::parse_error &e) {
		throw std::runtime_error(path + ": not JSON (" + e.what() + ")");
	}
	SolveResult r;
	try {
		r = result_from_json(j);
	} catch (const std::runtime_error &e) {
		throw std::runtime_error(path + ": " + e.what());
	}
	if (r.version != version)
		throw std::runtime_error(path + ": field 'version': " + std::to_string(r.version) +
					 ", not the file's " + std::to_string(version));
	if (r.scanner != scanner)
		throw std::runtime_error(path + ": field 'scanner': '" + r.scanner +
					 "', not the directory's '" + scanner + "'");
	return r;
}

int store_parse_version(const std::string &arg)
{
	size_t i = 0;
	if (!arg.empty() && (arg[0] == 'v' || arg[0] == 'V'))
		i = 1;
	const std::string digits = arg.substr(i);
	if (digits.empty() || digits.size() > 8 ||
	    !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
		throw std::invalid_argument("'" + arg + "' is not a version (7, v7 or v0007)");
	const int v = std::atoi(digits.c_str());
	if (v <= 0)
		throw std::invalid_argument("'" + arg + "' is not a version (they start at 1)");
	return v;
}

int store_resolve(const std::string &dir, const std::string &scanner, const std::string *arg)
{
	if (arg)
		return store_parse_version(*arg);
	const int cur = store_current(dir, scanner);
	if (cur == 0)
		throw std::runtime_error(store_scanner_dir(dir, scanner) +
					 ": no accepted version yet; name one explicitly");
	return cur;
}

CliArgs cli_parse(int argc, char **argv, const std::set<std::string> &value_opts,
		  const std::set<std::string> &flag_opts)
{
	CliArgs a;
	for (int i = 0; i < argc; i++) {
		const std::string w = argv[i];
		if (w.size() > 2 && w.compare(0, 2, "--") == 0) {
			std::string name = w, value;
			bool inline_value = false;
			const size_t eq = w.find('=');
			if (eq != std::string::npos) {
				name = w.substr(0, eq);
				value = w.substr(eq + 1);
				inline_value = true;
			}
			if (value_opts.count(name)) {
				if (!inline_value) {
					if (i + 1 >= argc)
						throw std::invalid_argument(name + " needs a value");
					value = argv[++i];
				}
				if (a.opts.count(name))
					throw std::invalid_argument(name + " given twice");
				a.opts[name] = value;
			} else if (flag_opts.count(name) && !inline_value) {
				a.flags.insert(name);
			} else {
				throw std::invalid_argument("unknown option " + w);
			}
		} else {
			a.positional.push_back(w);
		}
	}
	return a;
}

void store_save(const std::string &dir, SolveResult &r)
{
	const std::string sdir = store_scanner_dir(dir, r.scanner);
	ensure_dirs(dir);
	ensure_dir(sdir);

	// Serialise savers of one scanner so that `supersedes` and `current`
	// follow the order of the version numbers.
	const std::string lock_path = sdir + "/.lock";
	const int lock_fd = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
	if (lock_fd < 0)
		sys_fail(lock_path);
	struct LockGuard {
		int fd;
		~LockGuard() { close(fd); }   // closing releases the flock
	} guard{lock_fd};
	while (flock(lock_fd, LOCK_EX) != 0) {
		if (errno == EINTR)
			continue;
		if (errno == ENOLCK || errno == EOPNOTSUPP)
			break;   // the link below still keeps numbers unique
		sys_fail(lock_path + ": flock");
	}

	const int previous = store_current(dir, r.scanner);
	const std::vector<int> have = store_versions(dir, r.scanner);
	int next = have.empty() ? 1 : have.back() + 1;
	SolveResult out = r;
	out.supersedes = previous;
	bool saved = false;
	for (int attempt = 0; attempt < kMaxSaveAttempts && !saved; attempt++, next++) {
		out.version = next;
		const std::string text = to_json(out).dump(1, '\t') + "\n";
		const std::string tmp = write_temp(sdir, text);
		saved = publish_noreplace(tmp, sdir + "/" + store_version_file(next)) == 0;
		if (saved)
			break;
	}
	if (!saved)
		throw std::runtime_error(sdir + ": no free version number after " +
					 std::to_string(kMaxSaveAttempts) + " attempts");
	fsync_dir(sdir);

	if (!out.flagged) {
		const std::string tmp = write_temp(sdir, std::to_string(out.version) + "\n");
		if (rename(tmp.c_str(), (sdir + "/current").c_str()) != 0) {
			const int e = errno;
			unlink(tmp.c_str());
			errno = e;
			sys_fail(sdir + "/current");
		}
		fsync_dir(sdir);
	}
	r.version = out.version;
	r.supersedes = out.supersedes;
}

// ---- subcommands ---------------------------------------------------------

namespace {

struct StoreCmd {
	std::string dir, scanner;
	CliArgs args;
};

// Common options; throws std::invalid_argument on bad usage.
StoreCmd store_cmd_args(int argc, char **argv, std::set<std::string> value_opts,
			std::set<std::string> flag_opts)
{
	value_opts.insert("--store");
	value_opts.insert("--scanner");
	StoreCmd c;
	c.args = cli_parse(argc, argv, value_opts, flag_opts);
	c.dir = c.args.get("--store");
	c.scanner = c.args.get("--scanner");
	if (c.dir.empty())
		throw std::invalid_argument("--store DIR is required");
	if (c.scanner.empty())
		throw std::invalid_argument("--scanner NAME is required");
	if (!store_scanner_name_ok(c.scanner))
		throw std::invalid_argument("--scanner '" + c.scanner + "': not of [a-z0-9_-]+");
	return c;
}

const char *const kParamNames[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

void pose_values(const Pose &p, double v[6])
{
	v[0] = p.x_m;
	v[1] = p.y_m;
	v[2] = p.z_m;
	v[3] = p.alpha_deg;
	v[4] = p.beta_deg;
	v[5] = p.gamma_deg;
}

std::string pose_row(const Pose &p, bool sigma)
{
	double v[6];
	pose_values(p, v);
	std::string s;
	char b[64];
	for (int i = 0; i < 6; i++) {
		if (!sigma)
			std::snprintf(b, sizeof b, " %10s", fmt(i < 3 ? v[i] : wrap360(v[i]), 4).c_str());
		else if (i < 3)   // sigmas of translations in mm read better
			std::snprintf(b, sizeof b, " %10s", (fmt(v[i] * 1000.0, 2) + "mm").c_str());
		else
			std::snprintf(b, sizeof b, " %10s", fmt(v[i], 4).c_str());
		s += b;
	}
	return s;
}

void print_show(const StoreCmd &c, const SolveResult &r, int current)
{
	std::printf("scanner %s, version %s%s, %s\n", r.scanner.c_str(),
		    store_version_label(r.version).c_str(), r.version == current ? " (current)" : "",
		    r.flagged ? "FLAGGED" : "accepted");
	std::printf("time %s, software %s, supersedes %s\n", r.time_utc.c_str(),
		    r.software_version.c_str(), store_version_label(r.supersedes).c_str());
	std::printf("stored in %s/%s\n", store_scanner_dir(c.dir, c.scanner).c_str(),
		    store_version_file(r.version).c_str());
	if (!r.inputs.empty()) {
		std::printf("inputs:\n");
		for (const InputFile &f : r.inputs)
			std::printf("  %-8s %s  sha256 %s\n", f.role.c_str(), f.path.c_str(), f.sha256.c_str());
	}
	std::printf("\n%-20s %10s %10s %10s %10s %10s %10s\n", "transform", "x_m", "y_m", "z_m",
		    "alpha_deg", "beta_deg", "gamma_deg");
	const struct {
		const char *name;
		const PoseEstimate *p;
	} rows[] = {{"vehicle -> TS", &r.vehicle_to_ts},
		    {"scanner -> TS", &r.scanner_to_ts},
		    {"scanner -> vehicle", &r.extrinsics}};
	for (const auto &row : rows) {
		std::printf("%-20s%s\n", row.name, pose_row(row.p->value, false).c_str());
		std::printf("%-20s%s\n", "  sigma", pose_row(row.p->sigma, true).c_str());
	}
	std::printf("\nresiduals (observed - fitted, TS frame, mm):\n");
	std::printf("  %-10s %8s %8s %8s %8s %7s\n", "id", "dx", "dy", "dz", "norm", "w");
	for (const Residual &e : r.residuals)
		std::printf("  %-10s %8s %8s %8s %8s %7s\n", e.id.c_str(), fmt(e.dx_mm, 1).c_str(),
			    fmt(e.dy_mm, 1).c_str(), fmt(e.dz_mm, 1).c_str(), fmt(e.norm_mm, 1).c_str(),
			    fmt(e.standardised, 2).c_str());
	std::printf("rms %s mm, sigma0 %s, redundancy %d, scale %s (%s)\n", fmt(r.rms_mm, 2).c_str(),
		    fmt(r.sigma0, 3).c_str(), r.redundancy, fmt(r.scale, 6).c_str(),
		    r.scale_estimated ? "estimated" : "fixed");
	const std::string ev = report_text_evidence(r);
	if (!ev.empty())
		std::printf("\n%s", ev.c_str());
	if (!r.checks.empty())
		std::printf("\nchecks:\n%s", report_text_checks(r).c_str());
}

int report_error(const std::exception &e, bool usage, const char *cmd)
{
	std::fprintf(stderr, "lmscal %s: %s\n", cmd, e.what());
	if (usage)
		std::fprintf(stderr, "usage: lmscal %s --store DIR --scanner NAME %s\n", cmd,
			     std::strcmp(cmd, "history") == 0 ? "" :
			     std::strcmp(cmd, "show") == 0   ? "[V] [--json]" :
							       "V1 V2 [--json]");
	return usage ? kExitUsage : kExitError;
}

}  // namespace

int cmd_history(int argc, char **argv)
{
	StoreCmd c;
	try {
		c = store_cmd_args(argc, argv, {}, {});
		if (!c.args.positional.empty())
			throw std::invalid_argument("unexpected argument '" + c.args.positional[0] + "'");
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "history");
	}
	try {
		const std::vector<int> versions = store_versions(c.dir, c.scanner);
		const int current = store_current(c.dir, c.scanner);
		if (versions.empty())
			throw std::runtime_error(store_scanner_dir(c.dir, c.scanner) + ": no versions stored");
		std::printf("%-7s %-27s %-8s %10s %10s %10s %10s %10s %10s  %s\n", "version",
			    "time", "status", "x_m", "y_m", "z_m", "alpha_deg", "beta_deg", "gamma_deg",
			    "supersedes");
		int bad_files = 0;
		for (int v : versions) {
			SolveResult r;
			try {
				r = store_load(c.dir, c.scanner, v);
			} catch (const std::runtime_error &e) {
				std::fprintf(stderr, "lmscal history: %s\n", e.what());
				bad_files++;
				continue;
			}
			std::string sup = store_version_label(r.supersedes);
			if (v == current)
				sup += std::string(sup.size() < 10 ? 10 - sup.size() : 0, ' ') + " current";
			std::printf("%-7s %-27s %-8s%s  %s\n", store_version_label(v).c_str(),
				    r.time_utc.c_str(), r.flagged ? "flagged" : "accepted",
				    pose_row(r.extrinsics.value, false).c_str(), sup.c_str());
		}
		if (current != 0 && !std::binary_search(versions.begin(), versions.end(), current))
			throw std::runtime_error(store_scanner_dir(c.dir, c.scanner) + "/current: names " +
						 store_version_label(current) + ", which does not exist");
		if (bad_files)
			throw std::runtime_error(std::to_string(bad_files) + " unreadable version file(s)");
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "history");
	}
	return 0;
}

int cmd_show(int argc, char **argv)
{
	StoreCmd c;
	try {
		c = store_cmd_args(argc, argv, {}, {"--json"});
		if (c.args.positional.size() > 1)
			throw std::invalid_argument("at most one version");
		if (!c.args.positional.empty())
			store_parse_version(c.args.positional[0]);
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "show");
	}
	try {
		const int v = store_resolve(c.dir, c.scanner,
					    c.args.positional.empty() ? nullptr : &c.args.positional[0]);
		// Parse even for --json: a damaged file is reported, not echoed.
		const SolveResult r = store_load(c.dir, c.scanner, v);
		if (c.args.has("--json")) {
			const std::string text = store_read_text(c.dir, c.scanner, v);
			std::fwrite(text.data(), 1, text.size(), stdout);
		} else {
			print_show(c, r, store_current(c.dir, c.scanner));
		}
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "show");
	}
	return 0;
}

int cmd_diff(int argc, char **argv)
{
	StoreCmd c;
	int v1 = 0, v2 = 0;
	try {
		c = store_cmd_args(argc, argv, {}, {"--json"});
		if (c.args.positional.size() != 2)
			throw std::invalid_argument("needs two versions");
		v1 = store_parse_version(c.args.positional[0]);
		v2 = store_parse_version(c.args.positional[1]);
	} catch (const std::invalid_argument &e) {
		return report_error(e, true, "diff");
	}
	try {
		const SolveResult a = store_load(c.dir, c.scanner, v1);
		const SolveResult b = store_load(c.dir, c.scanner, v2);
		double va[6], vb[6], sa[6], sb[6];
		pose_values(a.extrinsics.value, va);
		pose_values(b.extrinsics.value, vb);
		pose_values(a.extrinsics.sigma, sa);
		pose_values(b.extrinsics.sigma, sb);
		double d[6], s[6];
		for (int i = 0; i < 6; i++) {
			// Translations in mm; angles as the shorter way round.
			d[i] = i < 3 ? (vb[i] - va[i]) * 1000.0 : wrap180(vb[i] - va[i]);
			s[i] = std::sqrt(sa[i] * sa[i] + sb[i] * sb[i]) * (i < 3 ? 1000.0 : 1.0);
		}
		if (c.args.has("--json")) {
			nlohmann::json j;
			j["scanner"] = c.scanner;
			j["from"] = v1;
			j["to"] = v2;
			nlohmann::json dj, sj;
			for (int i = 0; i < 6; i++) {
				const std::string k = std::string(kParamNames[i]) + (i < 3 ? "_mm" : "_deg");
				dj[k] = d[i];
				sj[k] = std::isfinite(s[i]) ? nlohmann::json(s[i]) : nlohmann::json(nullptr);
			}
			j["differences"] = dj;
			j["sigma"] = sj;
			std::printf("%s\n", j.dump().c_str());
			return 0;
		}
		std::printf("%s: scanner -> vehicle, %s (%s) -> %s (%s)\n", c.scanner.c_str(),
			    store_version_label(v1).c_str(), a.flagged ? "flagged" : "accepted",
			    store_version_label(v2).c_str(), b.flagged ? "flagged" : "accepted");
		std::printf("%-6s %12s %12s %12s %12s %8s\n", "param", store_version_label(v1).c_str(),
			    store_version_label(v2).c_str(), "difference", "sigma", "ratio");
		for (int i = 0; i < 6; i++) {
			const bool lin = i < 3;
			const std::string unit = lin ? " mm" : " deg";
			std::printf("%-6s %12s %12s %12s %12s %8s\n", kParamNames[i],
				    (fmt(lin ? va[i] : wrap360(va[i]), 4) + (lin ? " m" : "")).c_str(),
				    (fmt(lin ? vb[i] : wrap360(vb[i]), 4) + (lin ? " m" : "")).c_str(),
				    (fmt_signed(d[i], lin ? 2 : 4) + unit).c_str(),
				    (fmt(s[i], lin ? 2 : 4) + unit).c_str(),
				    s[i] > 0 ? fmt(std::fabs(d[i]) / s[i], 2).c_str() : "-");
		}
	} catch (const std::runtime_error &e) {
		return report_error(e, false, "diff");
	}
	return 0;
}

}  // namespace lmscal
