// SPDX-License-Identifier: BSD-2-Clause
// ply.cpp — binary PLY writer with a patched vertex count, and a header
// parser used to read our own files back.  No knowledge of scanners here.
#include "ply.hpp"

#include <cerrno>
#include <cstdio>
#include <fcntl.h>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace lmscal {

namespace {

std::string errno_text(const std::string &what, const std::string &path)
{
	return path + ": " + what + ": " + std::strerror(errno);
}

int write_all(int fd, const std::uint8_t *p, std::size_t n)
{
	while (n > 0) {
		ssize_t k = ::write(fd, p, n);
		if (k < 0) {
			if (errno == EINTR)
				continue;
			return -1;
		}
		p += k;
		n -= std::size_t(k);
	}
	return 0;
}

std::string count_digits(std::uint64_t n)
{
	char tmp[32];
	std::snprintf(tmp, sizeof tmp, "%0*llu", kPlyCountDigits, (unsigned long long)n);
	return tmp;
}

}  // namespace

PlyWriter::~PlyWriter()
{
	if (fd_ >= 0)
		::close(fd_);
}

int PlyWriter::open(const std::string &path, const std::vector<std::string> &comments,
                    std::string *err)
{
	for (const auto &c : comments) {
		if (c.find('\n') != std::string::npos || c.find('\r') != std::string::npos) {
			*err = "PLY comment contains a line break";
			return -1;
		}
	}
	int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
	if (fd < 0) {
		*err = errno_text("cannot create", path);
		return -1;
	}
	struct stat st;
	if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		// The count is patched at the end: a pipe or device cannot be rewound.
		*err = path + ": not a regular file (the PLY vertex count is written last)";
		::close(fd);
		return -1;
	}
	std::string h = "ply\nformat binary_little_endian 1.0\n";
	for (const auto &c : comments)
		h += "comment " + c + "\n";
	h += "element vertex ";
	count_offset_ = h.size();
	h += count_digits(0) + "\n";
	h += "property float x\nproperty float y\nproperty float z\n"
	     "property float intensity\nproperty uchar scanner\n"
	     "property uint scan\nproperty uchar echo\nend_header\n";
	if (write_all(fd, reinterpret_cast<const std::uint8_t *>(h.data()), h.size()) != 0) {
		*err = errno_text("write", path);
		::close(fd);
		return -1;
	}
	fd_ = fd;
	path_ = path;
	header_bytes_ = h.size();
	buf_.assign(kBufferRecords * kPlyRecordBytes, 0);
	used_ = 0;
	count_ = 0;
	return 0;
}

int PlyWriter::flush(std::string *err)
{
	if (used_ == 0)
		return 0;
	if (write_all(fd_, buf_.data(), used_ * kPlyRecordBytes) != 0) {
		*err = errno_text("write", path_);
		return -1;
	}
	used_ = 0;
	return 0;
}

std::uint8_t *PlyWriter::reserve(std::size_t n, std::string *err)
{
	if (fd_ < 0 || n > kBufferRecords) {
		*err = "PLY writer: reserve out of range or file not open";
		return nullptr;
	}
	if (used_ + n > kBufferRecords && flush(err) != 0)
		return nullptr;
	return buf_.data() + used_ * kPlyRecordBytes;
}

int PlyWriter::finish(std::string *err)
{
	if (fd_ < 0) {
		*err = "PLY writer: file not open";
		return -1;
	}
	int rc = flush(err);
	if (rc == 0 && count_ > kPlyMaxCount) {
		*err = path_ + ": " + std::to_string(count_) + " points exceed the PLY count field";
		rc = -1;
	}
	if (rc == 0) {
		std::string d = count_digits(count_);
		ssize_t k = ::pwrite(fd_, d.data(), d.size(), off_t(count_offset_));
		if (k != ssize_t(d.size())) {
			*err = errno_text("pwrite of the vertex count", path_);
			rc = -1;
		}
	}
	if (::close(fd_) != 0 && rc == 0) {
		*err = errno_text("close", path_);
		rc = -1;
	}
	fd_ = -1;
	buf_.clear();
	buf_.shrink_to_fit();
	return rc;
}

int ply_parse_header(const std::uint8_t *data, std::size_t len, PlyHeader *h, std::string *err)
{
	*h = PlyHeader{};
	static const char kEnd[] = "end_header\n";
	std::string text(reinterpret_cast<const char *>(data), len < 65536 ? len : 65536);
	std::size_t end = text.find(kEnd);
	if (text.compare(0, 4, "ply\n") != 0 || end == std::string::npos) {
		*err = "not a PLY file (no 'ply' magic or no end_header)";
		return -1;
	}
	h->header_bytes = end + sizeof kEnd - 1;
	std::istringstream in(text.substr(0, end));
	std::string line;
	bool in_vertex = false;
	int lineno = 0;
	while (std::getline(in, line)) {
		++lineno;
		std::istringstream ls(line);
		std::string word;
		ls >> word;
		if (word == "format") {
			std::string a, b;
			ls >> a >> b;
			h->format = a + " " + b;
		} else if (word == "comment") {
			h->comments.push_back(line.size() > 8 ? line.substr(8) : "");
		} else if (word == "element") {
			std::string name;
			unsigned long long n = 0;
			ls >> name >> n;
			if (!ls) {
				*err = "PLY header line " + std::to_string(lineno) + ": bad element line";
				return -1;
			}
			in_vertex = name == "vertex";
			if (in_vertex)
				h->vertex_count = n;
		} else if (word == "property") {
			std::string t, name;
			ls >> t >> name;
			if (in_vertex)
				h->properties.push_back(t + " " + name);
		} else if (word != "ply" && !word.empty()) {
			*err = "PLY header line " + std::to_string(lineno) + ": unknown keyword '" + word + "'";
			return -1;
		}
	}
	return 0;
}

}  // namespace lmscal
