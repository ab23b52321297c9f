/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_deframe.c — table-driven tests of the streaming CoLa-B deframer
 * (proto/cola.c), in the style of gpsd's packet tests: each case is a byte
 * stream built from segments (good frames, frames with a bad XOR, cut
 * frames, raw hex) plus the payloads and counters it must produce.  Every
 * case is fed whole, byte by byte and split at every offset.  The real
 * recordings are deframed in test_captures.c.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cola.h"

enum seg_kind { END = 0, FRAME, BADCRC, CUT, HEX };

struct seg {
	enum seg_kind kind;
	const char *data;    /* FRAME/BADCRC/CUT: payload; HEX: hex text */
	size_t len;          /* payload length (FRAME/BADCRC/CUT) */
	size_t cut;          /* CUT: bytes removed from the frame's end */
};

#define F(s)      { FRAME, s, sizeof(s) - 1, 0 }
#define BAD(s)    { BADCRC, s, sizeof(s) - 1, 0 }
#define CUTF(s, n) { CUT, s, sizeof(s) - 1, n }
#define H(h)      { HEX, h, 0, 0 }

#define MAX_OUT 4
struct dcase {
	const char *name;
	struct seg in[6];
	const char *out[MAX_OUT];   /* expected payloads, in order */
	size_t out_len[MAX_OUT];
	uint64_t skipped, bad_checksum, bad_length, bad_payload;
	size_t pending;             /* bytes left over at the end */
};

#define P(s) s
#define L(s) (sizeof(s) - 1)

static const struct dcase cases[] = {
	{ "good", { F("sMN Run") }, { P("sMN Run") }, { L("sMN Run") }, 0, 0, 0, 0, 0 },
	{ "two good", { F("sMN Run"), F("sAN Run \x01") },
	  { P("sMN Run"), P("sAN Run \x01") }, { 7, 9 }, 0, 0, 0, 0, 0 },
	{ "sFA", { F("sFA\x00\x03") }, { P("sFA\x00\x03") }, { 5 }, 0, 0, 0, 0, 0 },
	{ "garbage before", { H("00 11 22 ff"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 4, 0, 0, 0, 0 },
	{ "garbage between", { F("sMN Run"), H("de ad be ef"), F("sWA EIHstCola ") },
	  { P("sMN Run"), P("sWA EIHstCola ") }, { 7, 14 }, 4, 0, 0, 0, 0 },
	{ "garbage with stray STX bytes", { H("02 41 02 02 99 02 02 02 41"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 9, 0, 0, 0, 0 },
	/* 02 02 02 02 | 02 02 02 02 00 00 00 07 …: the four candidates
	 * starting in the false STX read LEN 0x02020202, 0x02020200,
	 * 0x02020000 and 0x02000000, all above the cap. */
	{ "false start", { H("02 02 02 02"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 4, 0, 4, 0, 0 },
	{ "false start, plausible LEN, non-SOPAS payload",
	  { H("02 02 02 02 00 00 00 05 41"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 9, 0, 0, 1, 0 },
	/* A false header whose LEN spans the good frame: it waits for its
	 * 21 bytes, fails the XOR, and the good frame inside it survives. */
	{ "false start spanning a good frame",
	  { H("02 02 02 02 00 00 00 0c 73 52 4e 20"), F("sMN Run"), F("sMN Run") },
	  { P("sMN Run"), P("sMN Run") }, { 7, 7 }, 12, 1, 0, 0, 0 },
	{ "bad checksum", { BAD("sMN Run"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 16, 1, 0, 0, 0 },
	{ "bad checksum between good", { F("sAN Run \x01"), BAD("sMN Run"), F("sMN Run") },
	  { P("sAN Run \x01"), P("sMN Run") }, { 9, 7 }, 16, 1, 0, 0, 0 },
	{ "truncated", { CUTF("sMN LMCstartmeas", 3) }, { NULL }, { 0 }, 0, 0, 0, 0, 22 },
	{ "truncated header", { H("02 02 02 02 00 00") }, { NULL }, { 0 }, 0, 0, 0, 0, 6 },
	/* Interrupted frame followed by a complete one: the cut frame's LEN
	 * reaches into the next frame, the XOR fails, the next comes out. */
	{ "interrupted then good", { CUTF("sMN LMCstartmeas", 6), F("sMN LMCstartmeas") },
	  { P("sMN LMCstartmeas") }, { 16 }, 19, 1, 0, 0, 0 },
	{ "run-on with partial STX tail", { F("sMN Run"), H("02 02 02") },
	  { P("sMN Run") }, { 7 }, 0, 0, 0, 0, 3 },
	{ "run-on with partial header tail", { F("sMN Run"), H("02 02 02 02 00 00 00 07 73") },
	  { P("sMN Run") }, { 7 }, 0, 0, 0, 0, 9 },
	{ "oversize LEN", { H("02 02 02 02 00 01 00 01 73 53 4e 20"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 12, 0, 1, 0, 0 },
	{ "huge LEN", { H("02 02 02 02 ff ff ff ff"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 8, 0, 1, 0, 0 },
	{ "zero LEN", { H("02 02 02 02 00 00 00 00 00"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 9, 0, 1, 0, 0 },
	{ "payload too short for SOPAS", { F("sRN"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 12, 0, 0, 1, 0 },
	{ "lower-case type", { F("srn x"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 14, 0, 0, 1, 0 },
	{ "no space after type", { F("sRNxName"), F("sMN Run") },
	  { P("sMN Run") }, { 7 }, 17, 0, 0, 1, 0 },
};

/* Builds a case's stream into buf; returns its length. */
static size_t build(const struct dcase *c, uint8_t *buf, size_t cap)
{
	size_t n = 0;
	for (const struct seg *s = c->in; s->kind != END; s++) {
		if (s->kind == HEX) {
			int hi = -1;
			for (const char *p = s->data; *p; p++) {
				if (*p == ' ')
					continue;
				int v = (*p >= 'a') ? *p - 'a' + 10 : *p - '0';
				if (hi < 0) {
					hi = v;
				} else {
					assert_true(n < cap);
					buf[n++] = (uint8_t)(hi << 4 | v);
					hi = -1;
				}
			}
			continue;
		}
		ssize_t k = cola_frame_encode(buf + n, cap - n, (const uint8_t *)s->data, s->len);
		assert_true(k > 0);
		if (s->kind == BADCRC)
			buf[n + (size_t)k - 1] ^= 0x5a;
		if (s->kind == CUT)
			k -= (ssize_t)s->cut;
		n += (size_t)k;
	}
	return n;
}

struct got {
	int n;
	uint8_t payload[MAX_OUT + 1][64];
	size_t len[MAX_OUT + 1];
};

static void drain(struct cola_deframer *d, struct got *g)
{
	const uint8_t *p;
	size_t len;
	while (cola_deframer_next(d, &p, &len) == 1) {
		assert_true(g->n <= MAX_OUT);
		assert_true(len <= sizeof g->payload[0]);
		memcpy(g->payload[g->n], p, len);
		g->len[g->n] = len;
		g->n++;
	}
}

static void check(const struct dcase *c, const struct cola_deframer *d, const struct got *g,
                  const char *how)
{
	int want = 0;
	while (want < MAX_OUT && c->out[want])
		want++;
	if (g->n != want)
		fail_msg("%s (%s): %d frames, want %d", c->name, how, g->n, want);
	for (int i = 0; i < want; i++) {
		assert_int_equal(g->len[i], c->out_len[i]);
		assert_memory_equal(g->payload[i], c->out[i], c->out_len[i]);
	}
	if (d->skipped_bytes != c->skipped || d->bad_checksum != c->bad_checksum ||
	    d->bad_length != c->bad_length || d->bad_payload != c->bad_payload ||
	    cola_deframer_pending(d) != c->pending)
		fail_msg("%s (%s): skipped %llu crc %llu len %llu payload %llu pending %zu, "
		         "want %llu %llu %llu %llu %zu", c->name, how,
		         (unsigned long long)d->skipped_bytes, (unsigned long long)d->bad_checksum,
		         (unsigned long long)d->bad_length, (unsigned long long)d->bad_payload,
		         cola_deframer_pending(d), (unsigned long long)c->skipped,
		         (unsigned long long)c->bad_checksum, (unsigned long long)c->bad_length,
		         (unsigned long long)c->bad_payload, c->pending);
	assert_int_equal(d->frames, (uint64_t)want);
}

static struct cola_deframer dfr;

static void test_table_whole(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		uint8_t buf[256];
		size_t n = build(&cases[i], buf, sizeof buf);
		struct got g = { 0 };
		cola_deframer_init(&dfr);
		assert_int_equal(cola_deframer_feed(&dfr, buf, n), n);
		drain(&dfr, &g);
		check(&cases[i], &dfr, &g, "whole");
	}
}

static void test_table_bytewise(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		uint8_t buf[256];
		size_t n = build(&cases[i], buf, sizeof buf);
		struct got g = { 0 };
		cola_deframer_init(&dfr);
		for (size_t k = 0; k < n; k++) {
			assert_int_equal(cola_deframer_feed(&dfr, buf + k, 1), 1);
			drain(&dfr, &g);
		}
		check(&cases[i], &dfr, &g, "byte by byte");
	}
}

/* Each stream split in two at every offset, drained after each part. */
static void test_table_every_split(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		uint8_t buf[256];
		size_t n = build(&cases[i], buf, sizeof buf);
		for (size_t k = 0; k <= n; k++) {
			struct got g = { 0 };
			cola_deframer_init(&dfr);
			cola_deframer_feed(&dfr, buf, k);
			drain(&dfr, &g);
			cola_deframer_feed(&dfr, buf + k, n - k);
			drain(&dfr, &g);
			char how[32];
			snprintf(how, sizeof how, "split at %zu", k);
			check(&cases[i], &dfr, &g, how);
		}
	}
}

/* A partial frame yields nothing until its last byte (the XOR) arrives. */
static void test_nothing_before_last_byte(void **state)
{
	(void)state;
	uint8_t f[64];
	ssize_t n = cola_req_method(f, sizeof f, "LMCstartmeas");
	assert_true(n > 0);
	const uint8_t *p;
	size_t len;
	cola_deframer_init(&dfr);
	for (ssize_t k = 0; k < n - 1; k++) {
		cola_deframer_feed(&dfr, f + k, 1);
		assert_int_equal(cola_deframer_next(&dfr, &p, &len), 0);
		assert_int_equal(cola_deframer_pending(&dfr), (size_t)k + 1);
	}
	cola_deframer_feed(&dfr, f + n - 1, 1);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 1);
	assert_int_equal(len, 16);
	assert_memory_equal(p, "sMN LMCstartmeas", 16);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 0);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
}

/* Frames of the largest accepted payload pass; one byte more is rejected
 * as a length error and skipped without waiting for its bytes. */
static void test_max_payload(void **state)
{
	(void)state;
	static uint8_t payload[COLA_MAX_PAYLOAD + 1];
	static uint8_t stream[2 * COLA_MAX_FRAME + 64];
	memset(payload, 0x55, sizeof payload);
	memcpy(payload, "sSN Big ", 8);
	ssize_t a = cola_frame_encode(stream, sizeof stream, payload, COLA_MAX_PAYLOAD);
	assert_int_equal(a, (ssize_t)COLA_MAX_FRAME);
	/* Hand-made oversize header in front of a small good frame. */
	uint8_t over[] = { 2, 2, 2, 2, 0x00, 0x01, 0x00, 0x01 };
	memcpy(stream + a, over, sizeof over);
	ssize_t b = cola_req_method(stream + a + sizeof over, 64, "Run");
	size_t total = (size_t)a + sizeof over + (size_t)b;

	const uint8_t *p;
	size_t len;
	cola_deframer_init(&dfr);
	assert_int_equal(cola_deframer_feed(&dfr, stream, total), total);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 1);
	assert_int_equal(len, COLA_MAX_PAYLOAD);
	assert_memory_equal(p, payload, COLA_MAX_PAYLOAD);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 1);
	assert_int_equal(len, 7);
	assert_memory_equal(p, "sMN Run", 7);
	assert_int_equal(dfr.bad_length, 1);
	assert_int_equal(dfr.skipped_bytes, sizeof over);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
}

/* The documented trade-off: a false STX with a plausible LEN and a SOPAS
 * looking prefix holds back the good frame behind it until LEN + 9 bytes
 * have arrived; then the XOR rejects it and the good frame comes out. */
static void test_false_candidate_wait_is_bounded(void **state)
{
	(void)state;
	static uint8_t filler[70000];
	uint8_t head[] = { 2, 2, 2, 2, 0x00, 0x00, 0xff, 0xf0, 's', 'S', 'N', ' ' };
	uint8_t good[32];
	ssize_t g = cola_req_method(good, sizeof good, "Run");
	const uint8_t *p;
	size_t len;

	cola_deframer_init(&dfr);
	cola_deframer_feed(&dfr, head, sizeof head);
	cola_deframer_feed(&dfr, good, (size_t)g);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 0);   /* waiting */
	/* The false frame needs 0xfff0 + 9 bytes in all. */
	size_t need = 0xfff0 + COLA_OVERHEAD - sizeof head - (size_t)g;
	memset(filler, 0x11, sizeof filler);
	cola_deframer_feed(&dfr, filler, need - 1);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 0);   /* one short */
	cola_deframer_feed(&dfr, filler, 1);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 1);
	assert_int_equal(len, 7);
	assert_memory_equal(p, "sMN Run", 7);
	assert_int_equal(dfr.bad_checksum, 1);
	assert_int_equal(dfr.skipped_bytes, sizeof head);
	assert_int_equal(cola_deframer_next(&dfr, &p, &len), 0);
	assert_int_equal(dfr.skipped_bytes, need + sizeof head);
}

/* Feeding more than the buffer holds: feed takes what fits, the caller
 * drains and feeds the rest; no frame is lost. */
static void test_buffer_full(void **state)
{
	(void)state;
	enum { NFRAMES = 12 };
	static uint8_t stream[NFRAMES * (30000 + COLA_OVERHEAD)];
	static uint8_t payload[30000];
	size_t n = 0;
	for (int i = 0; i < NFRAMES; i++) {
		memset(payload, i, sizeof payload);
		memcpy(payload, "sSN X ", 6);
		ssize_t k = cola_frame_encode(stream + n, sizeof stream - n, payload, sizeof payload);
		assert_true(k > 0);
		n += (size_t)k;
	}
	cola_deframer_init(&dfr);
	size_t off = 0;
	int got = 0, short_feeds = 0;
	while (off < n) {
		size_t t = cola_deframer_feed(&dfr, stream + off, n - off);
		if (t < n - off)
			short_feeds++;
		off += t;
		const uint8_t *p;
		size_t len;
		while (cola_deframer_next(&dfr, &p, &len) == 1) {
			assert_int_equal(len, sizeof payload);
			assert_int_equal(p[100], got);
			got++;
		}
	}
	assert_int_equal(got, NFRAMES);
	assert_true(short_feeds > 0);
	assert_int_equal(dfr.skipped_bytes, 0);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
}

/* Random garbage (without 0x02) around random good frames, in random
 * chunk sizes: every good frame comes out, in order, and every garbage
 * byte is counted as skipped. */
static void test_random_garbage(void **state)
{
	(void)state;
	static uint8_t stream[1 << 20];
	static size_t starts[4096];
	srand(12345);
	size_t n = 0, garbage = 0;
	int frames = 0;
	while (n + 1200 < sizeof stream && frames < 4096) {
		int g = rand() % 20;
		for (int i = 0; i < g; i++) {
			uint8_t b = (uint8_t)(rand() & 0xff);
			stream[n++] = b == COLA_STX_BYTE ? 0x03 : b;
		}
		garbage += (size_t)g;
		uint8_t payload[1000];
		size_t plen = 8 + (size_t)(rand() % 900);
		memcpy(payload, "sSN Rnd ", 8);
		for (size_t i = 8; i < plen; i++)
			payload[i] = (uint8_t)rand();
		starts[frames++] = n + COLA_HEADER_LEN;
		n += (size_t)cola_frame_encode(stream + n, sizeof stream - n, payload, plen);
	}
	cola_deframer_init(&dfr);
	size_t off = 0;
	int got = 0;
	while (off < n) {
		size_t chunk = 1 + (size_t)(rand() % 5000);
		if (chunk > n - off)
			chunk = n - off;
		off += cola_deframer_feed(&dfr, stream + off, chunk);
		const uint8_t *p;
		size_t len;
		while (cola_deframer_next(&dfr, &p, &len) == 1) {
			assert_true(got < frames);
			size_t want_len = ((size_t)stream[starts[got] - 2] << 8) | stream[starts[got] - 1];
			assert_int_equal(len, want_len);
			assert_memory_equal(p, stream + starts[got], len);
			got++;
		}
	}
	/* Payload bytes may contain 02 02 02 02 by chance, but no candidate
	 * inside a frame is ever examined: frames are consumed whole. */
	assert_int_equal(got, frames);
	assert_int_equal(dfr.skipped_bytes, garbage);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table_whole),
		cmocka_unit_test(test_table_bytewise),
		cmocka_unit_test(test_table_every_split),
		cmocka_unit_test(test_nothing_before_last_byte),
		cmocka_unit_test(test_max_payload),
		cmocka_unit_test(test_false_candidate_wait_is_bounded),
		cmocka_unit_test(test_buffer_full),
		cmocka_unit_test(test_random_garbage),
	};
	return cmocka_run_group_tests_name("deframe", tests, NULL, NULL);
}
