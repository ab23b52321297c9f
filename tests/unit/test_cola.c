/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_cola.c — unit tests of proto/cola.c: checksum and frame encoding,
 * the big-endian reader/writer (bounds, sticky errors), every request
 * builder against the full frames of docs/cola-b.md §2.2 (golden vectors) and
 * against the 49 requests of the real LMS511 recording, answer parsing
 * and the answer-argument parsers.  The deframer has its own test file.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cola.h"

/* Hex string (spaces ignored) to bytes; returns the byte count. */
static size_t unhex(const char *hex, uint8_t *out, size_t cap)
{
	size_t n = 0;
	int hi = -1;
	for (const char *p = hex; *p; p++) {
		int v;
		if (*p >= '0' && *p <= '9')
			v = *p - '0';
		else if (*p >= 'a' && *p <= 'f')
			v = *p - 'a' + 10;
		else if (*p >= 'A' && *p <= 'F')
			v = *p - 'A' + 10;
		else
			continue;
		if (hi < 0) {
			hi = v;
		} else {
			assert_true(n < cap);
			out[n++] = (uint8_t)(hi << 4 | v);
			hi = -1;
		}
	}
	assert_int_equal(hi, -1);
	return n;
}

static void assert_frame(ssize_t got_len, const uint8_t *got, const char *want_hex)
{
	uint8_t want[256];
	size_t n = unhex(want_hex, want, sizeof want);
	assert_int_equal(got_len, (ssize_t)n);
	assert_memory_equal(got, want, n);
}

/* ---- checksum, frame encode -------------------------------------------- */

static void test_checksum(void **state)
{
	(void)state;
	/* docs/cola-b.md §1.1: first request of the LMS511 recording, CRC 0xB3. */
	uint8_t p[64];
	size_t n = unhex("734d4e205365744163636573734d6f646520 03f4724744", p, sizeof p);
	assert_int_equal(n, 0x17);
	assert_int_equal(cola_checksum(p, n), 0xb3);
	assert_int_equal(cola_checksum(p, 0), 0);
	uint8_t two[2] = { 0xa5, 0xa5 };
	assert_int_equal(cola_checksum(two, 2), 0);

	/* The word-at-a-time XOR against the byte definition, for every
	 * length and alignment around the 8-byte steps. */
	uint8_t r[80];
	for (size_t i = 0; i < sizeof r; i++)
		r[i] = (uint8_t)(i * 37u + 11u);
	for (size_t off = 0; off < 8; off++)
		for (size_t len = 0; len + off <= sizeof r; len++) {
			uint8_t x = 0;
			for (size_t i = 0; i < len; i++)
				x ^= r[off + i];
			assert_int_equal(cola_checksum(r + off, len), x);
		}
}

static void test_frame_encode(void **state)
{
	(void)state;
	uint8_t out[32];
	const uint8_t run[] = "sMN Run";
	ssize_t n = cola_frame_encode(out, sizeof out, run, 7);
	assert_frame(n, out, "02020202 00000007 734d4e2052756e 19");
	/* Exactly enough room, one byte short, empty and oversize payloads. */
	assert_int_equal(cola_frame_encode(out, 16, run, 7), 16);
	assert_int_equal(cola_frame_encode(out, 15, run, 7), -1);
	assert_int_equal(cola_frame_encode(out, sizeof out, run, 0), -1);
	/* In place, payload at the very start of the output buffer. */
	memcpy(out, run, 7);
	n = cola_frame_encode(out, sizeof out, out, 7);
	assert_frame(n, out, "02020202 00000007 734d4e2052756e 19");
	static uint8_t big[COLA_MAX_FRAME + 1], src[COLA_MAX_PAYLOAD + 1];
	assert_int_equal(cola_frame_encode(big, sizeof big, src, COLA_MAX_PAYLOAD + 1), -1);
	assert_int_equal(cola_frame_encode(big, sizeof big, src, COLA_MAX_PAYLOAD),
	                 (ssize_t)COLA_MAX_FRAME);
}

/* ---- reader / writer ---------------------------------------------------- */

static void test_reader_values(void **state)
{
	(void)state;
	uint8_t b[64];
	size_t n = unhex("ab 1234 89abcdef ffff 3cb0 ffff3cb0 3f800000 c0490fdb", b, sizeof b);
	struct cola_reader r;
	cola_reader_init(&r, b, n);
	assert_int_equal(cola_get_u8(&r), 0xab);
	assert_int_equal(cola_get_u16(&r), 0x1234);
	assert_int_equal(cola_get_u32(&r), 0x89abcdefu);
	assert_int_equal(cola_get_i16(&r), -1);
	assert_int_equal(cola_get_i16(&r), 0x3cb0);
	assert_int_equal(cola_get_i32(&r), -50000);
	assert_true(cola_get_f32(&r) == 1.0f);
	assert_true(fabsf(cola_get_f32(&r) + 3.14159265f) < 1e-6f);
	assert_int_equal(r.err, 0);
	assert_int_equal(cola_remaining(&r), 0);
}

static void test_reader_sticky(void **state)
{
	(void)state;
	const uint8_t b[5] = { 1, 2, 3, 4, 5 };
	struct cola_reader r;
	cola_reader_init(&r, b, sizeof b);
	assert_int_equal(cola_get_u16(&r), 0x0102);
	/* 3 bytes left: a u32 fails, sets err, does not move. */
	assert_int_equal(cola_get_u32(&r), 0);
	assert_int_equal(r.err, 1);
	assert_int_equal(r.pos, 2);
	/* Sticky: even a read that would fit now returns 0. */
	assert_int_equal(cola_get_u8(&r), 0);
	assert_int_equal(r.pos, 2);
	assert_int_equal(cola_remaining(&r), 0);

	uint8_t dst[4] = { 9, 9, 9, 9 };
	cola_reader_init(&r, b, sizeof b);
	cola_skip(&r, 3);
	cola_get_bytes(&r, dst, 4);    /* only 2 left */
	assert_int_equal(r.err, 1);
	for (int i = 0; i < 4; i++)
		assert_int_equal(dst[i], 0);
	cola_reader_init(&r, b, sizeof b);
	cola_skip(&r, 6);
	assert_int_equal(r.err, 1);
	cola_reader_init(&r, NULL, 0);
	assert_int_equal(cola_get_u8(&r), 0);
	assert_int_equal(r.err, 1);
}

static void test_writer(void **state)
{
	(void)state;
	uint8_t b[32];
	struct cola_writer w;
	cola_writer_init(&w, b, sizeof b);
	cola_put_u8(&w, 0xab);
	cola_put_u16(&w, 0x1234);
	cola_put_u32(&w, 0x89abcdefu);
	cola_put_i16(&w, -2);
	cola_put_i32(&w, -50000);
	cola_put_f32(&w, 1.0f);
	cola_put_str(&w, "DIST1");
	cola_put_bytes(&w, "\x00\x01", 2);
	assert_int_equal(w.err, 0);
	assert_frame((ssize_t)w.pos, b, "ab 1234 89abcdef fffe ffff3cb0 3f800000 4449535431 0001");

	/* Overflow: err set, nothing torn written, position unchanged. */
	uint8_t s[5];
	memset(s, 0xee, sizeof s);
	cola_writer_init(&w, s, 3);
	cola_put_u16(&w, 0x0102);
	cola_put_u16(&w, 0x0304);
	assert_int_equal(w.err, 1);
	assert_int_equal(w.pos, 2);
	assert_int_equal(s[2], 0xee);
	cola_put_u8(&w, 7);          /* sticky */
	assert_int_equal(w.pos, 2);
	assert_int_equal(s[2], 0xee);
}

static void test_flexstr(void **state)
{
	(void)state;
	uint8_t b[32];
	struct cola_writer w;
	cola_writer_init(&w, b, sizeof b);
	cola_put_flexstr(&w, "V1.80    ");
	assert_int_equal(w.err, 0);
	assert_frame((ssize_t)w.pos, b, "0009 56312e3830 20202020");

	struct cola_reader r;
	char s[16];
	cola_reader_init(&r, b, w.pos);
	assert_int_equal(cola_get_flexstr(&r, s, sizeof s), 11);
	assert_string_equal(s, "V1.80    ");
	assert_int_equal(cola_remaining(&r), 0);
	/* Truncation to the destination, full wire length still consumed. */
	char t[4];
	cola_reader_init(&r, b, w.pos);
	assert_int_equal(cola_get_flexstr(&r, t, sizeof t), 11);
	assert_string_equal(t, "V1.");
	assert_int_equal(cola_remaining(&r), 0);
	/* Length beyond the data. */
	cola_reader_init(&r, b, w.pos - 1);
	assert_int_equal(cola_get_flexstr(&r, s, sizeof s), -1);
	assert_string_equal(s, "");
	assert_int_equal(r.err, 1);
}

/* ---- request builders: every row of docs/cola-b.md §2.2 ---------------------- */

static void test_req_golden(void **state)
{
	(void)state;
	uint8_t f[128];
	assert_frame(cola_req_set_access_mode(f, sizeof f, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT), f,
	             "02020202 00000017 734d4e205365744163636573734d6f646520 03f4724744 b3");
	assert_frame(cola_req_set_access_mode(f, sizeof f, COLA_LEVEL_MAINTENANCE, COLA_HASH_MAINTENANCE), f,
	             "02020202 00000017 734d4e205365744163636573734d6f646520 02b21ace26 77");
	assert_frame(cola_req_set_access_mode(f, sizeof f, COLA_LEVEL_SERVICE, COLA_HASH_SERVICE), f,
	             "02020202 00000017 734d4e205365744163636573734d6f646520 0481be23aa 87");
	assert_frame(cola_req_set_host_cola(f, sizeof f, 1), f,
	             "02020202 0000000f 73574e204549487374436f6c6120 01 09");
	assert_frame(cola_req_set_host_cola(f, sizeof f, 0), f,
	             "02020202 0000000f 73574e204549487374436f6c6120 00 08");
	assert_frame(cola_req_read(f, sizeof f, "DeviceIdent"), f,
	             "02020202 0000000f 73524e204465766963654964656e74 25");
	assert_frame(cola_req_read(f, sizeof f, "SerialNumber"), f,
	             "02020202 00000010 73524e2053657269616c4e756d626572 4c");
	assert_frame(cola_req_read(f, sizeof f, "FirmwareVersion"), f,
	             "02020202 00000013 73524e204669726d7761726556657273696f6e 24");
	assert_frame(cola_req_read(f, sizeof f, "SCdevicestate"), f,
	             "02020202 00000011 73524e2053436465766963657374617465 30");
	assert_frame(cola_req_read(f, sizeof f, "LMPscancfg"), f,
	             "02020202 0000000e 73524e204c4d507363616e636667 63");

	struct cola_scancfg sc = { .freq_hz100 = 2500, .n_sectors = 1,
		.sector = { { .resolution_1e4deg = 1667, .start_1e4deg = -50000, .stop_1e4deg = 1850000 } } };
	assert_frame(cola_req_set_scancfg(f, sizeof f, &sc), f,
	             "02020202 00000025 734d4e206d4c4d507365747363616e63666720 "
	             "000009c4000100000683ffff3cb0001c3a90 20");
	assert_frame(cola_req_read(f, sizeof f, "LMPoutputRange"), f,
	             "02020202 00000012 73524e204c4d506f757470757452616e6765 5e");
	assert_frame(cola_req_set_output_range(f, sizeof f, &sc.sector[0]), f,
	             "02020202 00000021 73574e204c4d506f757470757452616e676520 "
	             "000100000683ffff3cb0001c3a90 c5");

	struct cola_scandatacfg dc = { .channel_mask = 1, .remission = 1, .resolution = 0,
		.unit = 0, .encoder = 0, .position = 0, .name = 0, .comment = 0, .time = 1,
		.output_interval = 1 };
	assert_frame(cola_req_set_scandatacfg(f, sizeof f, &dc), f,
	             "02020202 00000020 73574e204c4d447363616e6461746163666720 "
	             "01000100000000000000010001 42");
	assert_frame(cola_req_set_echo_filter(f, sizeof f, 2), f,
	             "02020202 00000012 73574e2046524563686f46696c74657220 02 7d");
	assert_frame(cola_req_method(f, sizeof f, "LMCstartmeas"), f,
	             "02020202 00000010 734d4e204c4d4373746172746d656173 68");
	assert_frame(cola_req_method(f, sizeof f, "LMCstopmeas"), f,
	             "02020202 0000000f 734d4e204c4d4373746f706d656173 10");
	assert_frame(cola_req_method(f, sizeof f, "Run"), f,
	             "02020202 00000007 734d4e2052756e 19");
	assert_frame(cola_req_scandata_events(f, sizeof f, 1), f,
	             "02020202 00000011 73454e204c4d447363616e6461746120 01 33");
	assert_frame(cola_req_scandata_events(f, sizeof f, 0), f,
	             "02020202 00000011 73454e204c4d447363616e6461746120 00 32");
	assert_frame(cola_req_read(f, sizeof f, "LMDscandata"), f,
	             "02020202 0000000f 73524e204c4d447363616e64617461 05");
	assert_frame(cola_req_method(f, sizeof f, "mEEwriteall"), f,
	             "02020202 0000000f 734d4e206d45457772697465616c6c 21");
	assert_frame(cola_req_read(f, sizeof f, "STlms"), f,
	             "02020202 00000009 73524e2053546c6d73 3a");
}

static void test_req_errors(void **state)
{
	(void)state;
	uint8_t f[64];
	/* "sMN Run" frame is 16 bytes: 15 is too small, 16 fits. */
	assert_int_equal(cola_req_method(f, 15, "Run"), -1);
	assert_int_equal(cola_req_method(f, 16, "Run"), 16);
	assert_int_equal(cola_req_method(f, 0, "Run"), -1);
	assert_int_equal(cola_req_method(f, 8, "Run"), -1);
	assert_int_equal(cola_req_read(f, sizeof f, ""), -1);
	assert_int_equal(cola_req_read(f, sizeof f, "has space"), -1);
	assert_int_equal(cola_req_read(f, sizeof f, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefg"), -1);
	assert_int_equal(cola_req_set_echo_filter(f, sizeof f, 3), -1);
	struct cola_scancfg sc = { .freq_hz100 = 2500, .n_sectors = COLA_MAX_SECTORS + 1 };
	assert_int_equal(cola_req_set_scancfg(f, sizeof f, &sc), -1);
	sc.n_sectors = 0;
	assert_int_equal(cola_req_set_scancfg(f, sizeof f, &sc), -1);
	/* Four sectors: 19 + 6 + 48 = 73 bytes of payload, 82 framed. */
	uint8_t g[128];
	sc.n_sectors = 4;
	assert_int_equal(cola_req_set_scancfg(g, sizeof g, &sc), 82);
	assert_int_equal(cola_req_set_scancfg(g, 81, &sc), -1);
}

/* ---- the 49 requests of the real recording ------------------------------ */

static const char *captures_dir(void)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	return d && *d ? d : "tests/data/captures";
}

static size_t load(const char *name, uint8_t *buf, size_t cap)
{
	char path[1024];
	snprintf(path, sizeof path, "%s/%s", captures_dir(), name);
	FILE *fp = fopen(path, "rb");
	if (!fp)
		fail_msg("cannot open %s (set LMSCAL_CAPTURES)", path);
	size_t n = fread(buf, 1, cap, fp);
	fclose(fp);
	return n;
}

static void test_req_vs_recording(void **state)
{
	(void)state;
	static uint8_t host[4096];
	size_t n = load("lms511-20210302-host.bin", host, sizeof host);
	assert_int_equal(n, 1138);

	/* Build the same 49 requests, in the order of the recording. */
	static uint8_t mine[4096];
	size_t m = 0;
	ssize_t k;
#define ADD(expr) do { k = (expr); assert_true(k > 0); m += (size_t)k; } while (0)
	ADD(cola_req_set_access_mode(mine + m, sizeof mine - m, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT));
	ADD(cola_req_set_host_cola(mine + m, sizeof mine - m, 1));
	ADD(cola_req_read(mine + m, sizeof mine - m, "FirmwareVersion"));
	ADD(cola_req_read(mine + m, sizeof mine - m, "SCdevicestate"));
	ADD(cola_req_read(mine + m, sizeof mine - m, "ODoprh"));
	ADD(cola_req_read(mine + m, sizeof mine - m, "ODpwrc"));
	ADD(cola_req_read(mine + m, sizeof mine - m, "LocationName"));
	ADD(cola_req_read(mine + m, sizeof mine - m, "LMPoutputRange"));
	struct cola_sector sec = { 1667, -50000, 1850000 };
	ADD(cola_req_set_output_range(mine + m, sizeof mine - m, &sec));
	ADD(cola_req_read(mine + m, sizeof mine - m, "LMPoutputRange"));
	for (int i = 0; i < 30; i++) {
		char name[24];
		snprintf(name, sizeof name, "field%03d", i);
		ADD(cola_req_read(mine + m, sizeof mine - m, name));
	}
	ADD(cola_req_read(mine + m, sizeof mine - m, "LIDinputstate"));
	struct cola_scandatacfg dc = { .channel_mask = 1, .remission = 1, .time = 1, .output_interval = 1 };
	ADD(cola_req_set_scandatacfg(mine + m, sizeof mine - m, &dc));
	ADD(cola_req_read(mine + m, sizeof mine - m, "LMDscandatacfg"));
	ADD(cola_req_method(mine + m, sizeof mine - m, "LMCstartmeas"));
	ADD(cola_req_method(mine + m, sizeof mine - m, "Run"));
	ADD(cola_req_scandata_events(mine + m, sizeof mine - m, 1));
	ADD(cola_req_subscribe(mine + m, sizeof mine - m, "LFErec", 1));
	ADD(cola_req_subscribe(mine + m, sizeof mine - m, "LIDoutputstate", 1));
	ADD(cola_req_subscribe(mine + m, sizeof mine - m, "LIDinputstate", 1));
#undef ADD
	/* Byte-identical over the whole file, i.e. all 49 frames. */
	assert_int_equal(m, n);
	assert_memory_equal(mine, host, n);
}

/* ---- answer parsing ----------------------------------------------------- */

static void test_parse_answers(void **state)
{
	(void)state;
	struct cola_msg m;
	const char *p;

	p = "sWA EIHstCola ";   /* device answers keep the trailing space */
	assert_int_equal(cola_parse((const uint8_t *)p, strlen(p), &m), 0);
	assert_int_equal(m.kind, COLA_SWA);
	assert_string_equal(m.name, "EIHstCola");
	assert_int_equal(m.args_len, 0);

	p = "sRN LMPoutputRange"; /* requests without arguments have none */
	assert_int_equal(cola_parse((const uint8_t *)p, strlen(p), &m), 0);
	assert_int_equal(m.kind, COLA_SRN);
	assert_string_equal(m.name, "LMPoutputRange");
	assert_int_equal(m.args_len, 0);

	uint8_t b[64];
	size_t n = unhex("73414e20536574416363657373 4d6f646520 01", b, sizeof b); /* sAN SetAccessMode 01 */
	assert_int_equal(cola_parse(b, n, &m), 0);
	assert_int_equal(m.kind, COLA_SAN);
	assert_string_equal(m.name, "SetAccessMode");
	assert_int_equal(m.args_len, 1);
	assert_int_equal(m.args[0], 1);

	n = unhex("7346410003", b, sizeof b);   /* sFA 00 03 */
	assert_int_equal(cola_parse(b, n, &m), 0);
	assert_int_equal(m.kind, COLA_SFA);
	assert_string_equal(m.name, "");
	assert_int_equal(m.error_code, 3);
	assert_string_equal(cola_error_name(m.error_code), "VARIABLE_UNKNOWNINDEX");
	assert_int_equal(cola_parse(b, 4, &m), -1);   /* short sFA */

	static const struct { const char *s; enum cola_kind k; } kinds[] = {
		{ "sRN X", COLA_SRN }, { "sWN X", COLA_SWN }, { "sMN X", COLA_SMN },
		{ "sEN X", COLA_SEN }, { "sRA X", COLA_SRA }, { "sWA X", COLA_SWA },
		{ "sAN X", COLA_SAN }, { "sMA X", COLA_SMA }, { "sEA X", COLA_SEA },
		{ "sSN X", COLA_SSN },
	};
	for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
		assert_int_equal(cola_parse((const uint8_t *)kinds[i].s, 5, &m), 0);
		assert_int_equal(m.kind, kinds[i].k);
		assert_memory_equal(cola_kind_str(m.kind), kinds[i].s, 3);
	}
	assert_string_equal(cola_kind_str(COLA_SFA), "sFA");
	assert_string_equal(cola_kind_str(COLA_UNKNOWN), "???");
	assert_string_equal(cola_kind_str((enum cola_kind)99), "???");

	/* Malformed. */
	static const char *bad[] = {
		"sXX Name", "sRI 0", "sRA", "sRA ", "sRAXName", "sRA  x", "sRA Na\001me",
		"sRA ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefg",
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		assert_int_equal(cola_parse((const uint8_t *)bad[i], strlen(bad[i]), &m), -1);
	/* 32 characters is the longest name kept. */
	p = "sRA ABCDEFGHIJKLMNOPQRSTUVWXYZabcdef 01";
	assert_int_equal(cola_parse((const uint8_t *)p, strlen(p), &m), 0);
	assert_int_equal(strlen(m.name), COLA_NAME_MAX);
	assert_int_equal(m.args_len, 2);
	assert_int_equal(cola_parse((const uint8_t *)"", 0, &m), -1);
	assert_int_equal(cola_parse((const uint8_t *)"sR", 2, &m), -1);
}

static void test_error_names(void **state)
{
	(void)state;
	assert_string_equal(cola_error_name(0), "Sopas_Ok");
	assert_string_equal(cola_error_name(1), "METHODIN_ACCESSDENIED");
	assert_string_equal(cola_error_name(4), "LOCALCONDITIONFAILED");
	assert_string_equal(cola_error_name(8), "BUFFER_UNDERFLOW");
	assert_string_equal(cola_error_name(12), "UNKNOWN_COLA_COMMAND");
	assert_string_equal(cola_error_name(17), "COLA_A_INVALID_CHARACTER");
	assert_string_equal(cola_error_name(20), "INTERNAL");
	assert_string_equal(cola_error_name(21), "HubAddressCorrupted");
	assert_string_equal(cola_error_name(24), "HubAddressBlankExpected");
	assert_string_equal(cola_error_name(25), "AsyncMethodsAreSuppressed");
	assert_string_equal(cola_error_name(26), "unknown");
	assert_string_equal(cola_error_name(32), "ComplexArraysNotSupported");
	assert_string_equal(cola_error_name(0xffff), "unknown");
	assert_string_equal(cola_scancfg_status_name(0), "ok");
	assert_string_equal(cola_scancfg_status_name(4), "invalid scan area");
	assert_string_equal(cola_scancfg_status_name(6), "unknown");
}

static void test_parse_arguments(void **state)
{
	(void)state;
	uint8_t b[128];
	size_t n;

	/* sRA LMPscancfg, LMS511 25 Hz 0.25° (docs/cola-b.md §2.2). */
	struct cola_scancfg c;
	n = unhex("000009c4 0001 000009c4 ffff3cb0 001c3a90", b, sizeof b);
	assert_int_equal(cola_parse_scancfg(b, n, NULL, &c), 0);
	assert_int_equal(c.freq_hz100, 2500);
	assert_int_equal(c.n_sectors, 1);
	assert_int_equal(c.sector[0].resolution_1e4deg, 2500);
	assert_int_equal(c.sector[0].start_1e4deg, -50000);
	assert_int_equal(c.sector[0].stop_1e4deg, 1850000);
	assert_int_equal(cola_parse_scancfg(b, n - 1, NULL, &c), -1);
	assert_int_equal(cola_parse_scancfg(b, n + 1, NULL, &c), -1);

	/* sAN mLMPsetscancfg: status byte first. */
	uint8_t st = 0xff;
	n = unhex("02 000009c4 0001 00000683 ffff3cb0 001c3a90", b, sizeof b);
	assert_int_equal(cola_parse_scancfg(b, n, &st, &c), 0);
	assert_int_equal(st, 2);
	assert_int_equal(c.sector[0].resolution_1e4deg, 1667);
	/* Sector count beyond capacity. */
	n = unhex("000009c4 0005", b, sizeof b);
	assert_int_equal(cola_parse_scancfg(b, n, NULL, &c), -1);

	/* Round trip through cola_put_scancfg with 4 sectors. */
	struct cola_scancfg c4 = { .freq_hz100 = 1500, .n_sectors = 4 };
	for (int i = 0; i < 4; i++)
		c4.sector[i] = (struct cola_sector){ 3333u * (unsigned)(i + 1), -450000 + i, 2250000 - i };
	struct cola_writer w;
	cola_writer_init(&w, b, sizeof b);
	cola_put_scancfg(&w, &c4);
	assert_int_equal(w.err, 0);
	assert_int_equal(w.pos, 6 + 4 * 12);
	assert_int_equal(cola_parse_scancfg(b, w.pos, NULL, &c), 0);
	assert_int_equal(c.n_sectors, 4);
	for (int i = 0; i < 4; i++) {
		assert_int_equal(c.sector[i].resolution_1e4deg, c4.sector[i].resolution_1e4deg);
		assert_int_equal(c.sector[i].start_1e4deg, c4.sector[i].start_1e4deg);
		assert_int_equal(c.sector[i].stop_1e4deg, c4.sector[i].stop_1e4deg);
	}

	/* sRA LMPoutputRange (REC). */
	struct cola_sector s;
	n = unhex("0001 00000683 ffff3cb0 001c3a90", b, sizeof b);
	assert_int_equal(cola_parse_output_range(b, n, &s), 0);
	assert_int_equal(s.resolution_1e4deg, 1667);
	assert_int_equal(s.start_1e4deg, -50000);
	assert_int_equal(s.stop_1e4deg, 1850000);
	assert_int_equal(cola_parse_output_range(b, n - 1, &s), -1);
	b[1] = 2;
	assert_int_equal(cola_parse_output_range(b, n, &s), -1);

	/* LMDscandatacfg: REC bytes, and a read-back round trip with every
	 * field distinct. */
	struct cola_scandatacfg d;
	n = unhex("01000100000000000000010001", b, sizeof b);
	assert_int_equal(cola_parse_scandatacfg(b, n, &d), 0);
	assert_int_equal(d.channel_mask, 1);
	assert_int_equal(d.remission, 1);
	assert_int_equal(d.resolution, 0);
	assert_int_equal(d.encoder, 0);
	assert_int_equal(d.time, 1);
	assert_int_equal(d.output_interval, 1);
	assert_int_equal(cola_parse_scandatacfg(b, 12, &d), -1);
	assert_int_equal(cola_parse_scandatacfg(b, 14, &d), -1);

	struct cola_scandatacfg e = { .channel_mask = 0x1f, .remission = 1, .resolution = 1,
		.unit = 0, .encoder = 1, .position = 1, .name = 1, .comment = 1, .time = 0,
		.output_interval = 0x0102 };
	cola_writer_init(&w, b, sizeof b);
	cola_put_scandatacfg(&w, &e);
	assert_int_equal(w.pos, 13);
	/* Encoder 1 goes low byte first ("01 00"), like the channel mask. */
	assert_frame((ssize_t)w.pos, b, "1f00 01 01 00 0100 01 01 01 00 0102");
	assert_int_equal(cola_parse_scandatacfg(b, 13, &d), 0);
	assert_memory_equal(&d, &e, sizeof d);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_checksum),
		cmocka_unit_test(test_frame_encode),
		cmocka_unit_test(test_reader_values),
		cmocka_unit_test(test_reader_sticky),
		cmocka_unit_test(test_writer),
		cmocka_unit_test(test_flexstr),
		cmocka_unit_test(test_req_golden),
		cmocka_unit_test(test_req_errors),
		cmocka_unit_test(test_req_vs_recording),
		cmocka_unit_test(test_parse_answers),
		cmocka_unit_test(test_error_names),
		cmocka_unit_test(test_parse_arguments),
	};
	return cmocka_run_group_tests_name("cola", tests, NULL, NULL);
}
