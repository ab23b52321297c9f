// SPDX-License-Identifier: BSD-2-Clause
// test_solver_sha256.cpp — SHA-256 against the FIPS 180-2 example vectors
// (appendix B: one block, two blocks, one million 'a'), the empty message,
// incremental hashing split at every offset, and hashing a file.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "sha256.hpp"

using lmscal::Sha256;
using lmscal::sha256_file_hex;
using lmscal::sha256_hex;

static const char kTwoBlock[] = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";

static void test_fips_vectors(void **state)
{
	(void)state;
	assert_string_equal(sha256_hex("abc").c_str(),
		"ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
	assert_string_equal(sha256_hex(kTwoBlock).c_str(),
		"248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
	assert_string_equal(sha256_hex(std::string(1000000, 'a')).c_str(),
		"cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
	assert_string_equal(sha256_hex("").c_str(),
		"e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

// Lengths 55, 56 and 64 straddle the padding boundary (one or two final blocks).
static void test_padding_boundaries(void **state)
{
	(void)state;
	// Digests of 'a' repeated n times, as printed by coreutils sha256sum.
	assert_string_equal(sha256_hex(std::string(55, 'a')).c_str(),
		"9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
	assert_string_equal(sha256_hex(std::string(56, 'a')).c_str(),
		"b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
	assert_string_equal(sha256_hex(std::string(64, 'a')).c_str(),
		"ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

static void test_incremental_split(void **state)
{
	(void)state;
	std::string msg;
	for (int i = 0; i < 300; i++)
		msg.push_back((char)(i * 7 + 3));
	const std::string whole = sha256_hex(msg);
	for (size_t cut = 0; cut <= msg.size(); cut++) {
		Sha256 h;
		h.update(msg.data(), cut);
		h.update(msg.data() + cut, msg.size() - cut);
		uint8_t d[32];
		h.final(d);
		char hex[65];
		for (int i = 0; i < 32; i++)
			std::snprintf(hex + 2 * i, 3, "%02x", d[i]);
		assert_string_equal(hex, whole.c_str());
	}
}

static void test_file(void **state)
{
	(void)state;
	char path[] = "/tmp/test_sha256_XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	const std::string a(1000000, 'a');
	assert_int_equal(write(fd, a.data(), a.size()), (ssize_t)a.size());
	close(fd);
	assert_string_equal(sha256_file_hex(path).c_str(),
		"cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
	unlink(path);
	bool threw = false;
	try {
		sha256_file_hex(path);
	} catch (const std::runtime_error &e) {
		threw = std::string(e.what()).find(path) != std::string::npos;
	}
	assert_true(threw);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fips_vectors),
		cmocka_unit_test(test_padding_boundaries),
		cmocka_unit_test(test_incremental_split),
		cmocka_unit_test(test_file),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
