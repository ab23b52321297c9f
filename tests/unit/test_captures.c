/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_captures.c — golden tests of the whole proto/ stack on the real
 * device recordings in tests/data/captures (figures from its README.md):
 * deframing fed whole, byte by byte and in random chunks, answers matching
 * requests, every LMS511 and TiM scan decoded against the recorded counts,
 * angles, counters, ticks and value ranges, re-encoding byte-identical,
 * and resynchronisation on corrupted copies.
 *
 * The captures are found at tests/data/captures relative to the
 * repository root (tests run from there); LMSCAL_CAPTURES overrides.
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
#include "lmd.h"

#define MAX_FILE   (1u << 20)
#define MAX_FRAMES 300

struct capture {
	const char *name;
	size_t size;            /* expected file size (README) */
	int n_frames;           /* expected frames (README) */
	uint8_t *data;
	size_t len;
	/* frame i: payload at data + off[i], LEN plen[i] (from whole feed) */
	size_t off[MAX_FRAMES];
	size_t plen[MAX_FRAMES];
	int frames;
};

static uint8_t dev_bytes[MAX_FILE], host_bytes[4096], tim_bytes[MAX_FILE];
static struct capture dev = { "lms511-20210302-device.bin", 620641, 228, dev_bytes, 0, {0}, {0}, 0 };
static struct capture host = { "lms511-20210302-host.bin", 1138, 49, host_bytes, 0, {0}, {0}, 0 };
static struct capture tim = { "tim7xx-device.bin", 53984, 16, tim_bytes, 0, {0}, {0}, 0 };

static struct cola_deframer dfr;
static struct lmd_scan scan;

static const char *captures_dir(void)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	return d && *d ? d : "tests/data/captures";
}

static void load(struct capture *c, size_t cap)
{
	char path[1024];
	snprintf(path, sizeof path, "%s/%s", captures_dir(), c->name);
	FILE *fp = fopen(path, "rb");
	if (!fp)
		fail_msg("cannot open %s (run from the repository root or set LMSCAL_CAPTURES)", path);
	c->len = fread(c->data, 1, cap, fp);
	fclose(fp);
	assert_int_equal(c->len, c->size);
}

static int setup(void **state)
{
	(void)state;
	load(&dev, sizeof dev_bytes);
	load(&host, sizeof host_bytes);
	load(&tim, sizeof tim_bytes);
	return 0;
}

/* Feeds data in chunks of chunk() bytes, draining after each; records
 * payload offsets and lengths when `record`, else checks every payload
 * against those recorded. */
static int deframe(struct capture *c, size_t (*chunk)(void), int record)
{
	cola_deframer_init(&dfr);
	size_t fed = 0;
	int n = 0;
	while (fed < c->len) {
		size_t want = chunk();
		if (want > c->len - fed)
			want = c->len - fed;
		fed += cola_deframer_feed(&dfr, c->data + fed, want);
		const uint8_t *p;
		size_t len;
		while (cola_deframer_next(&dfr, &p, &len) == 1) {
			assert_true(n < MAX_FRAMES);
			if (record) {
				/* Payloads are consecutive: frame n starts 8 bytes
				 * after the end of frame n-1. */
				size_t off = n == 0 ? COLA_HEADER_LEN
				                    : c->off[n - 1] + c->plen[n - 1] + 1 + COLA_HEADER_LEN;
				c->off[n] = off;
				c->plen[n] = len;
				assert_memory_equal(p, c->data + off, len);
			} else {
				assert_int_equal(len, c->plen[n]);
				assert_memory_equal(p, c->data + c->off[n], len);
			}
			n++;
		}
	}
	assert_int_equal(dfr.frames, (uint64_t)n);
	assert_int_equal(dfr.skipped_bytes, 0);
	assert_int_equal(dfr.bad_checksum, 0);
	assert_int_equal(dfr.bad_length, 0);
	assert_int_equal(dfr.bad_payload, 0);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
	return n;
}

static size_t chunk_whole(void) { return MAX_FILE; }
static size_t chunk_one(void) { return 1; }
static uint32_t chunk_seed = 1;
static size_t chunk_random(void)
{
	chunk_seed = chunk_seed * 1103515245u + 12345u;
	/* 1 … 70 000 bytes, skewed towards small reads. */
	uint32_t r = (chunk_seed >> 8) % 1000;
	return 1 + (r < 700 ? r : (size_t)r * 70);
}

static void check_deframe(struct capture *c)
{
	assert_int_equal(deframe(c, chunk_whole, 1), c->n_frames);
	c->frames = c->n_frames;
	/* The last frame ends exactly at the end of the file. */
	assert_int_equal(c->off[c->frames - 1] + c->plen[c->frames - 1] + 1, c->len);
	assert_int_equal(deframe(c, chunk_one, 0), c->n_frames);
	for (uint32_t seed = 1; seed <= 5; seed++) {
		chunk_seed = seed;
		assert_int_equal(deframe(c, chunk_random, 0), c->n_frames);
	}
}

static void test_deframe_lms511_device(void **state) { (void)state; check_deframe(&dev); }
static void test_deframe_lms511_host(void **state) { (void)state; check_deframe(&host); }
static void test_deframe_tim(void **state) { (void)state; check_deframe(&tim); }

static void parse_frame(const struct capture *c, int i, struct cola_msg *m)
{
	if (cola_parse(c->data + c->off[i], c->plen[i], m) != 0)
		fail_msg("%s frame %d does not parse", c->name, i);
}

/* Answers 0–48 match requests 0–48 in type and name; then the events. */
static void test_answers_match_requests(void **state)
{
	(void)state;
	assert_int_equal(dev.frames, 228);
	assert_int_equal(host.frames, 49);
	for (int i = 0; i < 49; i++) {
		struct cola_msg q, a;
		parse_frame(&host, i, &q);
		parse_frame(&dev, i, &a);
		enum cola_kind want;
		switch (q.kind) {
		case COLA_SRN: want = COLA_SRA; break;
		case COLA_SWN: want = COLA_SWA; break;
		case COLA_SMN: want = COLA_SAN; break;
		case COLA_SEN: want = COLA_SEA; break;
		default: fail_msg("request %d is %s", i, cola_kind_str(q.kind)); return;
		}
		if (a.kind != want || strcmp(a.name, q.name) != 0)
			fail_msg("answer %d is %s %s for %s %s", i, cola_kind_str(a.kind), a.name,
			         cola_kind_str(q.kind), q.name);
	}
	/* A few answers by content (README). */
	struct cola_msg m;
	parse_frame(&dev, 0, &m);
	assert_string_equal(m.name, "SetAccessMode");
	assert_int_equal(m.args_len, 1);
	assert_int_equal(m.args[0], 1);
	parse_frame(&dev, 1, &m);
	assert_string_equal(m.name, "EIHstCola");
	assert_int_equal(m.args_len, 0);      /* "sWA EIHstCola " */
	assert_int_equal(dev.plen[1], 14);
	parse_frame(&dev, 2, &m);
	assert_string_equal(m.name, "FirmwareVersion");
	struct cola_reader r;
	char fw[16];
	cola_reader_init(&r, m.args, m.args_len);
	assert_int_equal(cola_get_flexstr(&r, fw, sizeof fw), 11);
	assert_string_equal(fw, "V1.80    ");
	assert_int_equal(cola_remaining(&r), 0);
	parse_frame(&dev, 3, &m);             /* SCdevicestate 0 = busy */
	assert_int_equal(m.args_len, 1);
	assert_int_equal(m.args[0], 0);
	parse_frame(&dev, 4, &m);             /* ODoprh 1195 */
	cola_reader_init(&r, m.args, m.args_len);
	assert_int_equal(cola_get_u32(&r), 1195);
	parse_frame(&dev, 5, &m);             /* ODpwrc 99 */
	cola_reader_init(&r, m.args, m.args_len);
	assert_int_equal(cola_get_u32(&r), 99);
	parse_frame(&dev, 6, &m);
	char loc[32];
	cola_reader_init(&r, m.args, m.args_len);
	assert_int_equal(cola_get_flexstr(&r, loc, sizeof loc), 13);
	assert_string_equal(loc, "SN 18110550");
	parse_frame(&dev, 7, &m);             /* sRA LMPoutputRange */
	struct cola_sector sec;
	assert_int_equal(cola_parse_output_range(m.args, m.args_len, &sec), 0);
	assert_int_equal(sec.resolution_1e4deg, 1667);
	assert_int_equal(sec.start_1e4deg, -50000);
	assert_int_equal(sec.stop_1e4deg, 1850000);
	parse_frame(&dev, 8, &m);             /* sWA LMPoutputRange, 19 bytes */
	assert_int_equal(dev.plen[8], 19);
	assert_int_equal(m.args_len, 0);
	parse_frame(&dev, 42, &m);            /* sRA LMDscandatacfg */
	assert_string_equal(m.name, "LMDscandatacfg");
	struct cola_scandatacfg dc;
	assert_int_equal(cola_parse_scandatacfg(m.args, m.args_len, &dc), 0);
	assert_int_equal(dc.channel_mask, 1);
	assert_int_equal(dc.remission, 1);
	assert_int_equal(dc.resolution, 0);
	assert_int_equal(dc.time, 1);
	assert_int_equal(dc.output_interval, 1);
	parse_frame(&dev, 43, &m);            /* sAN LMCstartmeas 00 */
	assert_int_equal(m.kind, COLA_SAN);
	assert_int_equal(m.args[0], 0);
	parse_frame(&dev, 44, &m);            /* sAN Run 01 */
	assert_string_equal(m.name, "Run");
	assert_int_equal(m.args[0], 1);
	for (int i = 45; i < 49; i++) {
		parse_frame(&dev, i, &m);
		assert_int_equal(m.kind, COLA_SEA);
		assert_int_equal(m.args_len, 1);
		assert_int_equal(m.args[0], 1);
	}

	/* Events 49–227: kinds and positions from the README. */
	int scans = 0, outstate = 0, lferec = 0;
	for (int i = 49; i < 228; i++) {
		parse_frame(&dev, i, &m);
		assert_int_equal(m.kind, COLA_SSN);
		if (strcmp(m.name, "LMDscandata") == 0) {
			scans++;
		} else if (strcmp(m.name, "LIDoutputstate") == 0) {
			outstate++;
			assert_int_equal(m.args_len, 89);
			assert_true(i == 49 || i == 50 || i == 52 || i == 76);
			/* Not a scan: the decoder refuses it cleanly. */
			assert_int_equal(lmd_decode(dev.data + dev.off[i], dev.plen[i], &scan, NULL), -1);
		} else if (strcmp(m.name, "LFErec") == 0) {
			lferec++;
			assert_int_equal(i, 75);
			assert_int_equal(m.args_len, 204);
		} else {
			fail_msg("unexpected event %s at %d", m.name, i);
		}
	}
	assert_int_equal(scans, 174);
	assert_int_equal(outstate, 4);
	assert_int_equal(lferec, 1);
	/* The first scan is frame 51 at byte offset 1961. */
	assert_int_equal(dev.off[51] - COLA_HEADER_LEN, 1961);
}

static int cmp_u32(const void *a, const void *b)
{
	uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
	return x < y ? -1 : x > y;
}

static uint8_t reenc[COLA_MAX_PAYLOAD];

/* Decodes, checks the layout common to all scans of a file, and that
 * re-encoding reproduces the device's bytes exactly. */
static void decode_checked(const struct capture *c, int i)
{
	const char *why = NULL;
	if (lmd_decode(c->data + c->off[i], c->plen[i], &scan, &why) != 0)
		fail_msg("%s frame %d: %s", c->name, i, why);
	ssize_t n = lmd_encode(&scan, reenc, sizeof reenc);
	assert_int_equal(n, (ssize_t)c->plen[i]);
	assert_memory_equal(reenc, c->data + c->off[i], c->plen[i]);
	assert_int_equal(scan.is_poll_answer, 0);
	assert_int_equal(scan.device_number, 1);
	assert_int_equal(scan.n_encoders, 0);
	assert_int_equal(scan.has_position, 0);
	assert_int_equal(scan.has_name, 0);
	assert_int_equal(scan.has_comment, 0);
	assert_int_equal(scan.has_time, 1);
	assert_int_equal(scan.has_event, 0);
	assert_int_equal(scan.time.year, 1970);
	assert_int_equal(scan.time.month, 1);
	assert_int_equal(scan.time.day, 1);
}

static void check_channel(const struct lmd_channel *ch, const char *content, int32_t start,
                          uint16_t step, uint16_t count)
{
	assert_non_null(ch);
	assert_string_equal(ch->content, content);
	assert_true(ch->scale == 1.0f);
	assert_true(ch->offset == 0.0f);
	assert_int_equal(ch->start_1e4deg, start);
	assert_int_equal(ch->step_1e4deg, step);
	assert_int_equal(ch->count, count);
}

/* Time-of-day of the time block in µs. */
static uint64_t tod_us(const struct lmd_time *t)
{
	return (((uint64_t)t->hour * 60 + t->minute) * 60 + t->second) * 1000000u + t->usec;
}

static void test_lms511_scans(void **state)
{
	(void)state;
	static uint32_t steps[200];
	int n = 0, n_out3c = 0, n_out38 = 0, n_out00 = 0;
	uint16_t tc0 = 0, sc0 = 0;
	uint32_t gen_first = 0, gen_prev = 0, gen_last = 0;
	uint32_t dtx_min = UINT32_MAX, dtx_max = 0;
	uint64_t tod_first = 0, tod_last = 0;
	unsigned dist_min = 65535, dist_max = 0, rssi_max = 0, rssi_min = 255;
	unsigned dist_zero = 0, dist_values = 0, low_nonzero = 0, rssi_zero = 0, mismatch = 0;

	for (int i = 51; i < 228; i++) {
		struct cola_msg m;
		parse_frame(&dev, i, &m);
		if (strcmp(m.name, "LMDscandata") != 0)
			continue;
		assert_int_equal(dev.plen[i], 3544);
		decode_checked(&dev, i);
		assert_int_equal(scan.version, 0);
		assert_int_equal(scan.serial_number, 18110550);
		assert_int_equal(scan.scan_freq_hz100, 2500);
		assert_int_equal(scan.meas_freq_100hz, 540);
		assert_int_equal(scan.reserved, 0);
		assert_int_equal(scan.inputs[0], 0);
		assert_int_equal(scan.inputs[1], 0);
		assert_int_equal(scan.outputs[1], 0);
		if (n == 0) {
			assert_int_equal(scan.device_status[0], 1);
			assert_int_equal(scan.device_status[1], 0);
			assert_int_equal(scan.outputs[0], 0);
		} else {
			assert_int_equal(scan.device_status[0], 0);
			assert_int_equal(scan.device_status[1], 0);
		}
		n_out3c += scan.outputs[0] == 0x3c;
		n_out38 += scan.outputs[0] == 0x38;
		n_out00 += scan.outputs[0] == 0x00;

		assert_int_equal(scan.n_ch16, 1);
		assert_int_equal(scan.n_ch8, 1);
		const struct lmd_channel *d = lmd_channel(&scan, "DIST1");
		const struct lmd_channel *r = lmd_channel(&scan, "RSSI1");
		assert_ptr_equal(d, &scan.ch16[0]);
		assert_ptr_equal(r, &scan.ch8[0]);
		check_channel(d, "DIST1", -50000, 1667, 1141);
		check_channel(r, "RSSI1", -50000, 1667, 1141);
		assert_true(fabs(lmd_angle_deg(d, 0) + 5.0) < 1e-9);
		assert_true(fabs(lmd_angle_deg(d, 1140) - 185.038) < 1e-9);

		if (n == 0) {
			tc0 = scan.telegram_counter;
			sc0 = scan.scan_counter;
			gen_first = scan.gen_tick_us;
			tod_first = tod_us(&scan.time);
			assert_int_equal(tc0, 54098);
			assert_int_equal(sc0, 54484);
			unsigned lo = 65535, hi = 0;
			for (unsigned k = 0; k < d->count; k++) {
				lo = d->data[k] < lo ? d->data[k] : lo;
				hi = d->data[k] > hi ? d->data[k] : hi;
			}
			assert_int_equal(lo, 427);
			assert_int_equal(hi, 2912);
			/* First scan's time block: 03:31:30.928000. */
			assert_int_equal(scan.time.hour, 3);
			assert_int_equal(scan.time.minute, 31);
			assert_int_equal(scan.time.second, 30);
			assert_int_equal(scan.time.usec, 928000);
		} else {
			/* Step 1 throughout: no gaps, no duplicates. */
			assert_int_equal(scan.telegram_counter, (uint16_t)(tc0 + n));
			assert_int_equal(scan.scan_counter, (uint16_t)(sc0 + n));
			steps[n - 1] = scan.gen_tick_us - gen_prev;   /* mod 2^32 */
		}
		gen_prev = gen_last = scan.gen_tick_us;
		tod_last = tod_us(&scan.time);
		uint32_t dtx = scan.tx_tick_us - scan.gen_tick_us;
		dtx_min = dtx < dtx_min ? dtx : dtx_min;
		dtx_max = dtx > dtx_max ? dtx : dtx_max;

		for (unsigned k = 0; k < d->count; k++) {
			unsigned v = d->data[k], s = r->data[k];
			dist_values++;
			dist_min = v < dist_min ? v : dist_min;
			dist_max = v > dist_max ? v : dist_max;
			rssi_min = s < rssi_min ? s : rssi_min;
			rssi_max = s > rssi_max ? s : rssi_max;
			dist_zero += v == 0;
			low_nonzero += v > 0 && v < 16;
			rssi_zero += s == 0;
			mismatch += (v == 0) != (s == 0);
		}
		n++;
	}
	assert_int_equal(n, 174);
	assert_int_equal((uint16_t)(tc0 + n - 1), 54271);
	assert_int_equal((uint16_t)(sc0 + n - 1), 54657);
	assert_int_equal(n_out3c, 151);
	assert_int_equal(n_out38, 22);
	assert_int_equal(n_out00, 1);
	assert_int_equal(gen_first, 4101310801u);
	assert_int_equal(gen_last, 4108230912u);
	/* No 2^32 wrap: the last tick is above the first. */
	assert_true(gen_last > gen_first);
	qsort(steps, (size_t)n - 1, sizeof steps[0], cmp_u32);
	assert_int_equal(steps[0], 39722);
	assert_int_equal(steps[n - 2], 40355);
	assert_int_equal(steps[(n - 1) / 2], 40027);   /* median of 173 */
	assert_int_equal(dtx_min, 40234);
	assert_int_equal(dtx_max, 40989);
	/* 03:31:30.928000 … 03:31:37.848000 */
	assert_int_equal(tod_first, ((3ull * 60 + 31) * 60 + 30) * 1000000u + 928000u);
	assert_int_equal(tod_last, ((3ull * 60 + 31) * 60 + 37) * 1000000u + 848000u);
	assert_int_equal(dist_values, 198534);
	assert_int_equal(dist_min, 0);
	assert_int_equal(dist_max, 2919);
	assert_int_equal(dist_zero, 15);
	assert_int_equal(low_nonzero, 0);
	assert_int_equal(rssi_min, 0);
	assert_int_equal(rssi_max, 254);
	assert_int_equal(rssi_zero, 15);
	assert_int_equal(mismatch, 0);
}

static void test_tim_scans(void **state)
{
	(void)state;
	static uint32_t steps[32];
	uint16_t tc0 = 0, sc0 = 0;
	uint32_t gen_first = 0, gen_prev = 0, gen_last = 0;
	uint32_t dtx_min = UINT32_MAX, dtx_max = 0;
	uint64_t tod_first = 0, tod_last = 0;
	unsigned dist_min = 65535, dist_max = 0, rssi_min = 65535, rssi_max = 0;
	unsigned values = 0, invalid = 0, rssi_zero = 0, mismatch = 0;

	for (int n = 0; n < 16; n++) {
		assert_int_equal(tim.plen[n], 3365);
		decode_checked(&tim, n);
		assert_int_equal(scan.version, 1);
		assert_int_equal(scan.serial_number, 18480390);
		assert_int_equal(scan.device_status[0], 0);
		assert_int_equal(scan.device_status[1], 0);
		assert_int_equal(scan.inputs[0], 0);
		assert_int_equal(scan.inputs[1], 0);
		assert_int_equal(scan.outputs[0], 8);
		assert_int_equal(scan.outputs[1], 0);
		assert_int_equal(scan.scan_freq_hz100, 1500);
		assert_int_equal(scan.meas_freq_100hz, 162);
		assert_int_equal(scan.n_ch16, 2);
		assert_int_equal(scan.n_ch8, 0);
		const struct lmd_channel *d = lmd_channel(&scan, "DIST1");
		const struct lmd_channel *r = lmd_channel(&scan, "RSSI1");
		assert_ptr_equal(d, &scan.ch16[0]);
		assert_ptr_equal(r, &scan.ch16[1]);
		check_channel(d, "DIST1", -450000, 3333, 811);
		check_channel(r, "RSSI1", -450000, 3333, 811);
		assert_true(fabs(lmd_angle_deg(d, 0) + 45.0) < 1e-9);
		assert_true(fabs(lmd_angle_deg(d, 810) - 224.973) < 1e-9);

		if (n == 0) {
			tc0 = scan.telegram_counter;
			sc0 = scan.scan_counter;
			gen_first = scan.gen_tick_us;
			tod_first = tod_us(&scan.time);
			assert_int_equal(tc0, 44977);
			assert_int_equal(sc0, 44981);
			unsigned lo = 65535, hi = 0, valid = 0;
			for (unsigned k = 0; k < d->count; k++) {
				lo = d->data[k] < lo ? d->data[k] : lo;
				hi = d->data[k] > hi ? d->data[k] : hi;
				valid += d->data[k] >= 16;
			}
			assert_int_equal(lo, 2);
			assert_int_equal(hi, 2880);
			assert_int_equal(valid, 797);
		} else {
			assert_int_equal(scan.telegram_counter, (uint16_t)(tc0 + n));
			assert_int_equal(scan.scan_counter, (uint16_t)(sc0 + n));
			steps[n - 1] = scan.gen_tick_us - gen_prev;
		}
		gen_prev = gen_last = scan.gen_tick_us;
		tod_last = tod_us(&scan.time);
		uint32_t dtx = scan.tx_tick_us - scan.gen_tick_us;
		dtx_min = dtx < dtx_min ? dtx : dtx_min;
		dtx_max = dtx > dtx_max ? dtx : dtx_max;
		for (unsigned k = 0; k < d->count; k++) {
			unsigned v = d->data[k], s = r->data[k];
			values++;
			dist_min = v < dist_min ? v : dist_min;
			dist_max = v > dist_max ? v : dist_max;
			rssi_min = s < rssi_min ? s : rssi_min;
			rssi_max = s > rssi_max ? s : rssi_max;
			invalid += v < 16;
			rssi_zero += s == 0;
			mismatch += (v < 16) != (s == 0);
		}
	}
	assert_int_equal((uint16_t)(tc0 + 15), 44992);
	assert_int_equal((uint16_t)(sc0 + 15), 44996);
	assert_int_equal(gen_first, 3014133219u);
	assert_int_equal(gen_last, 3015133295u);
	qsort(steps, 15, sizeof steps[0], cmp_u32);
	assert_int_equal(steps[0], 66618);
	assert_int_equal(steps[14], 66701);
	assert_int_equal(steps[7], 66680);
	assert_int_equal(dtx_min, 6214);
	assert_int_equal(dtx_max, 7037);
	assert_int_equal(tod_first, (50ull * 60 + 14) * 1000000u + 136000u);
	assert_int_equal(tod_last, (50ull * 60 + 15) * 1000000u + 136000u);
	assert_int_equal(values, 12976);
	assert_int_equal(dist_min, 2);
	assert_int_equal(dist_max, 2909);
	assert_int_equal(invalid, 178);
	assert_int_equal(rssi_min, 0);
	assert_int_equal(rssi_max, 39169);
	assert_int_equal(rssi_zero, 178);
	assert_int_equal(mismatch, 0);
}

/* ---- resynchronisation on corrupted copies of the LMS511 stream -------- */

static uint8_t work[MAX_FILE + 8192];

/* Deframes buf fed in random chunks; returns the payload count and checks
 * that each yielded payload equals one of the original frames, in order,
 * with none missing except the indices in `lost`. */
static int deframe_against(const uint8_t *buf, size_t len, const int *lost, int n_lost)
{
	cola_deframer_init(&dfr);
	chunk_seed = 77;
	size_t fed = 0;
	int want = 0, got = 0;
	while (fed < len) {
		size_t c = chunk_random();
		if (c > len - fed)
			c = len - fed;
		fed += cola_deframer_feed(&dfr, buf + fed, c);
		const uint8_t *p;
		size_t plen;
		while (cola_deframer_next(&dfr, &p, &plen) == 1) {
			for (int k = 0; k < n_lost; k++)
				if (lost[k] == want)
					want++;
			assert_true(want < dev.frames);
			assert_int_equal(plen, dev.plen[want]);
			assert_memory_equal(p, dev.data + dev.off[want], plen);
			want++;
			got++;
		}
	}
	return got;
}

static void test_resync_on_corruption(void **state)
{
	(void)state;
	/* (a) Flip the XOR byte of frames 0, 60 and 227. */
	memcpy(work, dev.data, dev.len);
	static const int flipped[] = { 0, 60, 227 };
	for (int k = 0; k < 3; k++)
		work[dev.off[flipped[k]] + dev.plen[flipped[k]]] ^= 0x01;
	assert_int_equal(deframe_against(work, dev.len, flipped, 3), 225);
	assert_int_equal(dfr.bad_checksum, 3);
	assert_int_equal(cola_deframer_pending(&dfr), 0);

	/* (b) A false STX (with a plausible header) and garbage before every
	 * tenth frame. */
	size_t n = 0;
	size_t garbage = 0;
	for (int i = 0; i < dev.frames; i++) {
		if (i % 10 == 0) {
			static const uint8_t junk[] = { 0x02, 0x02, 0x02, 0x02, 0x00, 0x00, 0x00, 0x10,
			                                0x73, 0x53, 0x4e, 0x20, 0xaa };
			memcpy(work + n, junk, sizeof junk);
			n += sizeof junk;
			garbage += sizeof junk;
		}
		size_t flen = dev.plen[i] + COLA_OVERHEAD;
		memcpy(work + n, dev.data + dev.off[i] - COLA_HEADER_LEN, flen);
		n += flen;
	}
	assert_int_equal(deframe_against(work, n, NULL, 0), 228);
	assert_int_equal(dfr.skipped_bytes, garbage);
	assert_int_equal(cola_deframer_pending(&dfr), 0);

	/* (c) Cut the tail 100 bytes into the last frame. */
	size_t cut = dev.off[227] - COLA_HEADER_LEN + 100;
	assert_int_equal(deframe_against(dev.data, cut, NULL, 0), 227);
	assert_int_equal(cola_deframer_pending(&dfr), 100);

	/* (d) One byte dropped from the middle of scan frame 100. */
	size_t hole = dev.off[100] + 1000;
	memcpy(work, dev.data, hole);
	memcpy(work + hole, dev.data + hole + 1, dev.len - hole - 1);
	static const int lost100[] = { 100 };
	assert_int_equal(deframe_against(work, dev.len - 1, lost100, 1), 227);
	assert_int_equal(cola_deframer_pending(&dfr), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_deframe_lms511_device),
		cmocka_unit_test(test_deframe_lms511_host),
		cmocka_unit_test(test_deframe_tim),
		cmocka_unit_test(test_answers_match_requests),
		cmocka_unit_test(test_lms511_scans),
		cmocka_unit_test(test_tim_scans),
		cmocka_unit_test(test_resync_on_corruption),
	};
	return cmocka_run_group_tests_name("captures", tests, setup, NULL);
}
