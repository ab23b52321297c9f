// SPDX-License-Identifier: BSD-2-Clause
// store.cpp — writing and reading the version store (docs/store.md).
//
// Durability: a version is written to a temporary file in the scanner's
// directory, fsynced, then given its final name with link(2) (or renameat2
// RENAME_NOREPLACE where hard links are unavailable), which fails rather than
// replaces — so a version file, once visible, is complete and never changes.
// Two solvers saving at once serialise on an flock and, should that be
// unavailable (NFS without locks), still cannot take the same number: the
// loser of the link gets EEXIST and tries the next one.
#include "result_json.hpp"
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

}  // namespace lmscal
