// SPDX-License-Identifier: BSD-2-Clause
// sha256.cpp — SHA-256 as specified in FIPS 180-4 §6.2: 64-byte blocks,
// big-endian words, message padded with 0x80, zeros and the bit length.
#include "sha256.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace lmscal {

namespace {

// First 32 bits of the fractional parts of the cube roots of the first 64
// primes (FIPS 180-4 §4.2.2).
const uint32_t kRound[64] = {
	0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
	0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
	0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
	0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
	0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
	0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
	0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
	0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
};

inline uint32_t rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

}  // namespace

Sha256::Sha256()
{
	// First 32 bits of the fractional parts of the square roots of the
	// first 8 primes (FIPS 180-4 §5.3.3).
	static const uint32_t init[8] = {
		0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
		0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19,
	};
	std::memcpy(h_, init, sizeof h_);
}

void Sha256::block(const uint8_t *p)
{
	uint32_t w[64];
	for (int t = 0; t < 16; t++)
		w[t] = (uint32_t)p[4 * t] << 24 | (uint32_t)p[4 * t + 1] << 16 |
		       (uint32_t)p[4 * t + 2] << 8 | (uint32_t)p[4 * t + 3];
	for (int t = 16; t < 64; t++) {
		const uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
		const uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
		w[t] = w[t - 16] + s0 + w[t - 7] + s1;
	}
	uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3];
	uint32_t e = h_[4], f = h_[5], g = h_[6], h = h_[7];
	for (int t = 0; t < 64; t++) {
		const uint32_t S1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
		const uint32_t ch = (e & f) ^ (~e & g);
		const uint32_t t1 = h + S1 + ch + kRound[t] + w[t];
		const uint32_t S0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
		const uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
		const uint32_t t2 = S0 + maj;
		h = g;
		g = f;
		f = e;
		e = d + t1;
		d = c;
		c = b;
		b = a;
		a = t1 + t2;
	}
	h_[0] += a; h_[1] += b; h_[2] += c; h_[3] += d;
	h_[4] += e; h_[5] += f; h_[6] += g; h_[7] += h;
}

void Sha256::update(const void *data, std::size_t len)
{
	const uint8_t *p = static_cast<const uint8_t *>(data);
	total_bytes_ += len;
	if (buf_len_ > 0) {
		const std::size_t take = len < 64 - buf_len_ ? len : 64 - buf_len_;
		std::memcpy(buf_ + buf_len_, p, take);
		buf_len_ += take;
		p += take;
		len -= take;
		if (buf_len_ < 64)
			return;
		block(buf_);
		buf_len_ = 0;
	}
	while (len >= 64) {
		block(p);
		p += 64;
		len -= 64;
	}
	if (len > 0) {
		std::memcpy(buf_, p, len);
		buf_len_ = len;
	}
}

void Sha256::final(uint8_t digest[32])
{
	const uint64_t bits = total_bytes_ * 8;
	// 0x80, then zeros up to 56 mod 64, then the 64-bit big-endian length.
	uint8_t pad[72] = {0x80};
	const std::size_t pad_len = buf_len_ < 56 ? 56 - buf_len_ : 120 - buf_len_;
	uint8_t len_be[8];
	for (int i = 0; i < 8; i++)
		len_be[i] = (uint8_t)(bits >> (56 - 8 * i));
	update(pad, pad_len);
	update(len_be, 8);
	for (int i = 0; i < 8; i++) {
		digest[4 * i] = (uint8_t)(h_[i] >> 24);
		digest[4 * i + 1] = (uint8_t)(h_[i] >> 16);
		digest[4 * i + 2] = (uint8_t)(h_[i] >> 8);
		digest[4 * i + 3] = (uint8_t)h_[i];
	}
}

static std::string to_hex(const uint8_t digest[32])
{
	static const char hex[] = "0123456789abcdef";
	std::string s(64, '0');
	for (int i = 0; i < 32; i++) {
		s[2 * i] = hex[digest[i] >> 4];
		s[2 * i + 1] = hex[digest[i] & 15];
	}
	return s;
}

std::string sha256_hex(const std::string &bytes)
{
	Sha256 h;
	h.update(bytes.data(), bytes.size());
	uint8_t d[32];
	h.final(d);
	return to_hex(d);
}

std::string sha256_file_hex(const std::string &path)
{
	std::FILE *f = std::fopen(path.c_str(), "rb");
	if (!f)
		throw std::runtime_error(path + ": " + std::strerror(errno));
	Sha256 h;
	uint8_t buf[65536];
	std::size_t n;
	while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
		h.update(buf, n);
	const bool bad = std::ferror(f) != 0;
	const int err = errno;
	std::fclose(f);
	if (bad)
		throw std::runtime_error(path + ": read error: " + std::strerror(err));
	uint8_t d[32];
	h.final(d);
	return to_hex(d);
}

}  // namespace lmscal
