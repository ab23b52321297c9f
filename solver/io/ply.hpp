// SPDX-License-Identifier: BSD-2-Clause
// ply.hpp — streaming writer of binary little-endian PLY point clouds with
// the lmscal vertex layout: float x, y, z (vehicle frame, metres), float
// intensity, uchar scanner, uint scan, uchar echo — 22 bytes per vertex.
//
// The number of vertices is not known when the header is written, so the
// header carries a fixed-width, zero-padded count that finish() patches in
// place with pwrite(2).  The output must therefore be a regular file (not a
// pipe).  Records are staged in one fixed buffer and written in big chunks;
// memory use does not depend on the number of points.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace lmscal {

constexpr std::size_t kPlyRecordBytes = 22;
// Digits reserved for the vertex count: 10 holds any uint32 count.
constexpr int kPlyCountDigits = 10;
constexpr std::uint64_t kPlyMaxCount = 4294967295ull;

// One record into dst (kPlyRecordBytes bytes), little-endian.
inline void ply_encode_record(std::uint8_t *dst, float x, float y, float z, float intensity,
                              std::uint8_t scanner, std::uint32_t scan, std::uint8_t echo)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
	auto put32 = [](std::uint8_t *p, std::uint32_t v) {
		p[0] = std::uint8_t(v); p[1] = std::uint8_t(v >> 8);
		p[2] = std::uint8_t(v >> 16); p[3] = std::uint8_t(v >> 24);
	};
	std::uint32_t u;
	std::memcpy(&u, &x, 4); put32(dst + 0, u);
	std::memcpy(&u, &y, 4); put32(dst + 4, u);
	std::memcpy(&u, &z, 4); put32(dst + 8, u);
	std::memcpy(&u, &intensity, 4); put32(dst + 12, u);
	dst[16] = scanner;
	put32(dst + 17, scan);
	dst[21] = echo;
#else
	std::memcpy(dst + 0, &x, 4);
	std::memcpy(dst + 4, &y, 4);
	std::memcpy(dst + 8, &z, 4);
	std::memcpy(dst + 12, &intensity, 4);
	dst[16] = scanner;
	std::memcpy(dst + 17, &scan, 4);
	dst[21] = echo;
#endif
}

class PlyWriter {
public:
	// Records staged before a write(2): 2^16 records = 1.4 MB.
	static constexpr std::size_t kBufferRecords = 65536;

	PlyWriter() = default;
	~PlyWriter();                       // closes without patching if finish() was not called
	PlyWriter(const PlyWriter &) = delete;
	PlyWriter &operator=(const PlyWriter &) = delete;

	// Creates path (truncating) and writes the header; each entry of
	// comments becomes one "comment" line (no newlines allowed).  0 / -1.
	int open(const std::string &path, const std::vector<std::string> &comments, std::string *err);

	// Room for up to n records (n <= kBufferRecords), flushing first when
	// needed; nullptr with *err on a write error.  Fill, then commit(k).
	std::uint8_t *reserve(std::size_t n, std::string *err);
	void commit(std::size_t n) { used_ += n; count_ += n; }

	// Flushes, patches the vertex count, closes.  0 / -1 (also -1 when the
	// count exceeds kPlyMaxCount).
	int finish(std::string *err);

	std::uint64_t count() const { return count_; }
	std::size_t header_bytes() const { return header_bytes_; }

private:
	int flush(std::string *err);

	int fd_ = -1;
	std::string path_;
	std::vector<std::uint8_t> buf_;
	std::size_t used_ = 0;          // records in buf_
	std::uint64_t count_ = 0;       // records committed in all
	std::size_t count_offset_ = 0;  // byte offset of the count digits
	std::size_t header_bytes_ = 0;
};

// ---- reading back (tests, tools) ------------------------------------------

struct PlyHeader {
	std::string format;                 // "binary_little_endian 1.0"
	std::uint64_t vertex_count = 0;
	std::vector<std::string> properties; // "float x", "uchar scanner", …
	std::vector<std::string> comments;
	std::size_t header_bytes = 0;       // up to and including "end_header\n"
};

// Parses the header at the start of data.  0 / -1 with *err.
int ply_parse_header(const std::uint8_t *data, std::size_t len, PlyHeader *h, std::string *err);

}  // namespace lmscal
