// SPDX-License-Identifier: BSD-2-Clause
// sha256.hpp — SHA-256 (FIPS 180-4) of byte strings and files, so that every
// stored solver version records exactly which inputs it was computed from.
// Not for anything security-sensitive beyond that identification.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace lmscal {

// Incremental hasher: update() any number of times, then final() once.
class Sha256 {
public:
	Sha256();
	void update(const void *data, std::size_t len);
	// The 32-byte digest; the hasher must not be updated afterwards.
	void final(uint8_t digest[32]);

private:
	void block(const uint8_t *p);
	uint32_t h_[8];
	uint8_t buf_[64];
	std::size_t buf_len_ = 0;
	uint64_t total_bytes_ = 0;
};

// Lower-case hex digest of bytes.
std::string sha256_hex(const std::string &bytes);
// Lower-case hex digest of a file's contents; throws std::runtime_error naming
// the file when it cannot be read.
std::string sha256_file_hex(const std::string &path);

}  // namespace lmscal
