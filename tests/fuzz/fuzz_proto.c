/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * fuzz_proto.c — libFuzzer target for the whole proto/ stack.
 *
 * The input is used twice: as a byte stream for the deframer (fed in
 * chunks whose sizes come from the input itself), every yielded frame
 * going through cola_parse, the argument parsers and lmd_decode; and as a
 * bare payload for cola_parse/lmd_decode directly, so the decoders are
 * reached without the fuzzer having to forge an XOR.  Whatever decodes
 * must re-encode to exactly the same bytes.  The input is also read as a
 * CoLa-A answer.  Invariant violations abort.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cola.h"
#include "cola_a.h"
#include "lmd.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct cola_deframer dfr;
static struct lmd_scan scan;
static uint8_t reenc[COLA_MAX_PAYLOAD];

static void check(int ok)
{
	if (!ok)
		abort();
}

static void payload(const uint8_t *p, size_t len)
{
	struct cola_msg m;
	if (cola_parse(p, len, &m) == 0) {
		check(m.args >= p && m.args + m.args_len <= p + len);
		check(strlen(m.name) <= COLA_NAME_MAX);
		struct cola_scancfg sc;
		struct cola_sector sec;
		struct cola_scandatacfg dc;
		uint8_t st;
		if (cola_parse_scancfg(m.args, m.args_len, NULL, &sc) == 0)
			check(sc.n_sectors <= COLA_MAX_SECTORS);
		if (cola_parse_scancfg(m.args, m.args_len, &st, &sc) == 0)
			check(sc.n_sectors <= COLA_MAX_SECTORS);
		(void)cola_parse_output_range(m.args, m.args_len, &sec);
		if (cola_parse_scandatacfg(m.args, m.args_len, &dc) == 0) {
			/* Read-back round trip (byte 1 is not kept). */
			uint8_t out[13];
			struct cola_writer w;
			cola_writer_init(&w, out, sizeof out);
			cola_put_scandatacfg(&w, &dc);
			check(!w.err && w.pos == 13);
			check(out[0] == m.args[0] && memcmp(out + 2, m.args + 2, 11) == 0);
		}
		struct cola_reader r;
		char s[40];
		cola_reader_init(&r, m.args, m.args_len);
		int n = cola_get_flexstr(&r, s, sizeof s);
		check(n == -1 || (size_t)n <= m.args_len);
		(void)cola_error_name(m.error_code);
		(void)cola_kind_str(m.kind);
	}

	const char *why = NULL;
	if (lmd_decode(p, len, &scan, &why) == 0) {
		ssize_t n = lmd_encode(&scan, reenc, sizeof reenc);
		check(n == (ssize_t)len);
		check(memcmp(reenc, p, len) == 0);
		for (unsigned i = 0; i < scan.n_ch16; i++) {
			check(scan.ch16[i].count <= LMD_MAX_POINTS);
			(void)lmd_angle_deg(&scan.ch16[i], scan.ch16[i].count);
		}
		(void)lmd_channel(&scan, "DIST1");
	} else {
		check(why != NULL);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	/* Stream: chunk sizes from a small LCG seeded by the first byte. */
	cola_deframer_init(&dfr);
	uint32_t seed = size ? data[0] : 0;
	size_t fed = 0;
	uint64_t yielded = 0, yielded_bytes = 0;
	while (fed < size) {
		seed = seed * 1103515245u + 12345u;
		size_t chunk = 1 + (seed >> 16) % 4096;
		if (chunk > size - fed)
			chunk = size - fed;
		size_t took = cola_deframer_feed(&dfr, data + fed, chunk);
		fed += took;
		const uint8_t *p;
		size_t len;
		while (cola_deframer_next(&dfr, &p, &len) == 1) {
			check(len > 0 && len <= COLA_MAX_PAYLOAD);
			check(p > dfr.buf && p + len < dfr.buf + sizeof dfr.buf);
			check(cola_checksum(p, len) == p[len]);
			check(p[0] == 's');
			yielded++;
			yielded_bytes += len + COLA_OVERHEAD;
			payload(p, len);
		}
		/* A full buffer always makes progress once drained. */
		check(took > 0 || chunk == 0);
	}
	check(dfr.frames == yielded);
	check(cola_deframer_pending(&dfr) <= sizeof dfr.buf);
	/* Every byte fed is yielded in a frame, skipped, or still pending. */
	check(yielded_bytes + dfr.skipped_bytes + cola_deframer_pending(&dfr) == size);

	/* Bare payload. */
	payload(data, size);

	/* The same bytes as the answer to the CoLa-A probe: a name, when
	 * read, is printable and terminated within its buffer. */
	char dev[16];
	int found = cola_a_find_answer(data, size, dev, sizeof dev);
	check(found == 0 || found == 1);
	check(strnlen(dev, sizeof dev) < sizeof dev);
	for (const char *c = dev; *c; c++)
		check(*c >= 0x20 && *c < 0x7f);
	return 0;
}
