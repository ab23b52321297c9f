/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_device.c — the simulated LMS511's answers (docs/cola-b.md §2.2),
 * built with the proto request builders and parsed with the proto answer
 * parsers, and the frame faults measured with the proto deframer.
 * No sockets: sim_device and sim_fault are driven directly.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "cola.h"
#include "lmd.h"
#include "lms5xx.h"
#include "sim_device.h"
#include "sim_fault.h"
#include "sim_scene.h"

static struct sim_scene sc;
static struct sim_device dev;
static struct lmd_scan dec;
static uint8_t reqbuf[256], ansbuf[COLA_MAX_FRAME], frame[COLA_MAX_FRAME];
static uint8_t ans_payload[COLA_MAX_PAYLOAD];
static struct cola_msg ans;
static size_t ans_len;

static void setup_scene(const char *path, int refuse_login)
{
	char err[512];
	int rc = sim_scene_load(path, &sc, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
	sim_dev_init(&dev, &sc, 1, refuse_login);
	sim_dev_connect(&dev);
}

/* Sends one request frame (as built by a cola_req_* builder), checks the
 * answer is one well-formed frame and parses it into ans. */
static void request(ssize_t n)
{
	assert_true(n > (ssize_t)COLA_OVERHEAD);
	/* the request frame's payload */
	const uint8_t *p = reqbuf + COLA_HEADER_LEN;
	size_t len = (size_t)n - COLA_OVERHEAD;
	ssize_t a = sim_dev_request(&dev, p, len, ansbuf, sizeof ansbuf);
	assert_true(a > (ssize_t)COLA_OVERHEAD);
	uint32_t alen = (uint32_t)ansbuf[4] << 24 | (uint32_t)ansbuf[5] << 16 |
	                (uint32_t)ansbuf[6] << 8 | ansbuf[7];
	assert_int_equal(alen + COLA_OVERHEAD, (size_t)a);
	assert_int_equal(cola_checksum(ansbuf + COLA_HEADER_LEN, alen), ansbuf[a - 1]);
	memcpy(ans_payload, ansbuf + COLA_HEADER_LEN, alen);
	ans_len = alen;
	assert_int_equal(cola_parse(ans_payload, ans_len, &ans), 0);
}

static void expect(enum cola_kind k, const char *name, const uint8_t *args, size_t n)
{
	if (ans.kind != k || strcmp(ans.name, name) != 0)
		print_error("got %s %s, want %s %s\n", cola_kind_str(ans.kind), ans.name,
		            cola_kind_str(k), name);
	assert_int_equal(ans.kind, k);
	assert_string_equal(ans.name, name);
	assert_int_equal(ans.args_len, n);
	if (n)
		assert_memory_equal(ans.args, args, n);
}

static void expect_sfa(uint16_t code)
{
	assert_int_equal(ans.kind, COLA_SFA);
	assert_int_equal(ans.error_code, code);
	assert_int_equal(ans_len, 5);
}

static void login(void)
{
	request(cola_req_set_access_mode(reqbuf, sizeof reqbuf, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT));
	expect(COLA_SAN, "SetAccessMode", (const uint8_t *)"\x01", 1);
}

static void run(void)
{
	request(cola_req_method(reqbuf, sizeof reqbuf, "Run"));
	expect(COLA_SAN, "Run", (const uint8_t *)"\x01", 1);
}

static void test_access_mode(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	request(cola_req_set_access_mode(reqbuf, sizeof reqbuf, COLA_LEVEL_CLIENT, 0x12345678));
	expect(COLA_SAN, "SetAccessMode", (const uint8_t *)"\x00", 1);
	assert_int_equal(dev.access_level, 0);
	request(cola_req_set_access_mode(reqbuf, sizeof reqbuf, COLA_LEVEL_SERVICE, COLA_HASH_SERVICE));
	expect(COLA_SAN, "SetAccessMode", (const uint8_t *)"\x01", 1);
	request(cola_req_set_access_mode(reqbuf, sizeof reqbuf, COLA_LEVEL_MAINTENANCE,
	                                 COLA_HASH_MAINTENANCE));
	expect(COLA_SAN, "SetAccessMode", (const uint8_t *)"\x01", 1);
	login();
	/* SCdevicestate: busy while logged in, ready after Run */
	request(cola_req_read(reqbuf, sizeof reqbuf, "SCdevicestate"));
	expect(COLA_SRA, "SCdevicestate", (const uint8_t *)"\x00", 1);
	run();
	request(cola_req_read(reqbuf, sizeof reqbuf, "SCdevicestate"));
	expect(COLA_SRA, "SCdevicestate", (const uint8_t *)"\x01", 1);

	setup_scene("tests/data/scenes/one_sphere.yaml", 1);   /* refuse-login */
	request(cola_req_set_access_mode(reqbuf, sizeof reqbuf, COLA_LEVEL_CLIENT, COLA_HASH_CLIENT));
	expect(COLA_SAN, "SetAccessMode", (const uint8_t *)"\x00", 1);
	request(cola_req_method(reqbuf, sizeof reqbuf, "LMCstartmeas"));
	expect_sfa(0x0001);   /* not logged in */
}

static void test_identity_answers(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "FirmwareVersion"));
	expect(COLA_SRA, "FirmwareVersion", (const uint8_t *)"\x00\x09V1.80    ", 11);
	request(cola_req_read(reqbuf, sizeof reqbuf, "SerialNumber"));
	expect(COLA_SRA, "SerialNumber", (const uint8_t *)"\x00\x08" "18110550", 10);
	request(cola_req_read(reqbuf, sizeof reqbuf, "DeviceIdent"));
	assert_int_equal(ans.kind, COLA_SRA);
	struct cola_reader r;
	char name[32], ver[32];
	cola_reader_init(&r, ans.args, ans.args_len);
	assert_true(cola_get_flexstr(&r, name, sizeof name) > 0);
	assert_true(cola_get_flexstr(&r, ver, sizeof ver) > 0);
	assert_int_equal(cola_remaining(&r), 0);
	assert_memory_equal(name, "LMS511", 6);
	/* answers without arguments still end in a space (docs/cola-b.md §2.1) */
	login();
	request(cola_req_set_host_cola(reqbuf, sizeof reqbuf, 1));
	expect(COLA_SWA, "EIHstCola", NULL, 0);
	assert_int_equal(ans_len, 14);
	assert_memory_equal(ans_payload, "sWA EIHstCola ", 14);
}

static void test_unknown_and_malformed(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "field030"));
	expect_sfa(0x0003);
	request(cola_req_method(reqbuf, sizeof reqbuf, "mSCreboot"));
	expect_sfa(0x0002);
	request(cola_req_subscribe(reqbuf, sizeof reqbuf, "LMDfoo", 1));
	expect_sfa(0x0003);
	/* the recording's other subscriptions are accepted, nothing is pushed */
	request(cola_req_subscribe(reqbuf, sizeof reqbuf, "LFErec", 1));
	expect(COLA_SEA, "LFErec", (const uint8_t *)"\x01", 1);
	assert_int_equal(dev.subscribed, 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "ODpwrc"));
	expect(COLA_SRA, "ODpwrc", (const uint8_t *)"\x00\x00\x00\x63", 4);
	/* a device-side telegram sent to the device */
	uint8_t bogus[] = "sRA LMPscancfg ";
	ssize_t n = cola_frame_encode(reqbuf, sizeof reqbuf, bogus, sizeof bogus - 1);
	request(n);
	expect_sfa(0x000C);
	/* SetAccessMode with a short argument block */
	uint8_t shortp[] = "sMN SetAccessMode \x03\xf4";
	request(cola_frame_encode(reqbuf, sizeof reqbuf, shortp, sizeof shortp - 1));
	expect_sfa(0x0008);
	/* writes need a login */
	struct cola_sector s = { 2500, -50000, 1850000 };
	request(cola_req_set_output_range(reqbuf, sizeof reqbuf, &s));
	expect_sfa(0x000A);
}

static void test_scancfg_status(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	login();
	/* Every frequency of the table at every step the family knows, as
	 * the table judges them (test_lms5xx holds the table to cola-b.md §4),
	 * then a frequency, a step and a sector count the family does not have. */
	struct { uint32_t f; uint32_t res; uint16_t n; uint8_t status; } t[64];
	size_t nt = 0;
	for (size_t i = 0; i < lms5xx.n_modes; i++) {
		uint32_t f = lms5xx.modes[i].freq_hz100;
		if (i > 0 && lms5xx.modes[i - 1].freq_hz100 == f)
			continue;
		for (size_t j = 0; j < lms5xx.n_known_steps; j++) {
			assert_true(nt < sizeof t / sizeof t[0]);
			uint32_t res = lms5xx.known_steps[j];
			t[nt].f = f;
			t[nt].res = res;
			t[nt].n = 1;
			t[nt].status = lms5xx_mode_accepted(f, res) ? 0 : 2;
			nt++;
		}
	}
	const struct { uint32_t f; uint32_t res; uint16_t n; uint8_t status; } odd[] = {
		{ 2600, 1667, 1, 1 },  { 2600, 1234, 1, 3 }, { 2500, 1667, 2, 4 },
	};
	for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++) {
		assert_true(nt < sizeof t / sizeof t[0]);
		t[nt].f = odd[i].f;
		t[nt].res = odd[i].res;
		t[nt].n = odd[i].n;
		t[nt].status = odd[i].status;
		nt++;
	}
	uint32_t last_f = 0, last_res = 0;
	unsigned n_accepted = 0;
	for (size_t i = 0; i < nt; i++) {
		struct cola_scancfg c = { t[i].f, t[i].n, { { t[i].res, -50000, 1850000 },
		                                            { t[i].res, -50000, 1850000 } } };
		request(cola_req_set_scancfg(reqbuf, sizeof reqbuf, &c));
		assert_int_equal(ans.kind, COLA_SAN);
		assert_string_equal(ans.name, "mLMPsetscancfg");
		uint8_t status;
		struct cola_scancfg back;
		assert_int_equal(cola_parse_scancfg(ans.args, ans.args_len, &status, &back), 0);
		if (status != t[i].status)
			print_error("%u Hz/100, %u: status %u, want %u\n", t[i].f, t[i].res, status,
			            t[i].status);
		assert_int_equal(status, t[i].status);
		if (status == 0) {
			assert_int_equal(back.freq_hz100, t[i].f);
			assert_int_equal(back.sector[0].resolution_1e4deg, t[i].res);
			last_f = t[i].f;
			last_res = t[i].res;
			n_accepted++;
		}
	}
	assert_int_equal(n_accepted, lms5xx.n_modes);
	/* the last good request applies at Run, not before */
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMPscancfg"));
	struct cola_scancfg cur;
	assert_int_equal(cola_parse_scancfg(ans.args, ans.args_len, NULL, &cur), 0);
	assert_int_equal(cur.freq_hz100, 2500);
	assert_true(last_f != 2500);
	run();
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMPscancfg"));
	assert_int_equal(cola_parse_scancfg(ans.args, ans.args_len, NULL, &cur), 0);
	assert_int_equal(cur.freq_hz100, last_f);
	assert_int_equal(cur.n_sectors, 1);
	assert_int_equal(cur.sector[0].resolution_1e4deg, last_res);
	assert_int_equal(cur.sector[0].start_1e4deg, -50000);
	assert_int_equal(cur.sector[0].stop_1e4deg, 1850000);
	/* the period in whole microseconds */
	assert_true(fabs(sim_dev_period_us(&dev) - 1e8 / last_f) <= 1.0);
	dev.subscribed = 1;
	ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
	assert_true(n > 0);
	assert_int_equal(lmd_decode(frame + 8, (size_t)n - 9, &dec, NULL), 0);
	assert_int_equal(dec.scan_freq_hz100, last_f);
	assert_int_equal(dec.meas_freq_100hz, lms5xx_shot_rate_100hz(last_f, last_res));
	assert_int_equal(lmd_channel(&dec, "DIST1")->count, lms5xx_points(last_res));
	assert_int_equal(lmd_channel(&dec, "DIST1")->step_1e4deg, last_res);
}

static void test_output_range_and_datacfg(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMPoutputRange"));
	expect(COLA_SRA, "LMPoutputRange",
	       (const uint8_t *)"\x00\x01\x00\x00\x06\x83\xff\xff\x3c\xb0\x00\x1c\x3a\x90", 14);
	login();
	struct cola_sector bad = { 1667, -50000, 1900000 };
	request(cola_req_set_output_range(reqbuf, sizeof reqbuf, &bad));
	expect_sfa(0x0004);
	struct cola_sector s = { 1667, 0, 900000 };
	request(cola_req_set_output_range(reqbuf, sizeof reqbuf, &s));
	expect(COLA_SWA, "LMPoutputRange", NULL, 0);
	struct cola_sector back;
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMPoutputRange"));
	assert_int_equal(cola_parse_output_range(ans.args, ans.args_len, &back), 0);
	assert_int_equal(back.start_1e4deg, 0);
	assert_int_equal(back.stop_1e4deg, 900000);

	/* DIST1 only, no RSSI, no time block, every second scan */
	struct cola_scandatacfg c = { .channel_mask = 1, .remission = 0, .resolution = 0,
	                              .time = 0, .output_interval = 2 };
	request(cola_req_set_scandatacfg(reqbuf, sizeof reqbuf, &c));
	expect(COLA_SWA, "LMDscandatacfg", NULL, 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMDscandatacfg"));
	struct cola_scandatacfg cb;
	assert_int_equal(cola_parse_scandatacfg(ans.args, ans.args_len, &cb), 0);
	assert_int_equal(cb.output_interval, 2);
	assert_int_equal(cb.remission, 0);
	request(cola_req_set_echo_filter(reqbuf, sizeof reqbuf, 0));   /* first echo */
	expect(COLA_SWA, "FREchoFilter", NULL, 0);
	request(cola_req_method(reqbuf, sizeof reqbuf, "LMCstartmeas"));
	expect(COLA_SAN, "LMCstartmeas", (const uint8_t *)"\x00", 1);
	run();
	request(cola_req_scandata_events(reqbuf, sizeof reqbuf, 1));
	expect(COLA_SEA, "LMDscandata", (const uint8_t *)"\x01", 1);

	int sent = 0;
	for (int i = 0; i < 6; i++) {
		ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
		if (n == 0)
			continue;
		sent++;
		assert_int_equal(lmd_decode(frame + 8, (size_t)n - 9, &dec, NULL), 0);
		assert_int_equal(dec.n_ch16, 1);
		assert_int_equal(dec.n_ch8, 0);
		assert_int_equal(dec.has_time, 0);
		const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
		assert_int_equal(d->start_1e4deg, 0);
		assert_int_equal(d->count, 541);   /* 90° / 0.1667° + 1 */
	}
	assert_int_equal(sent, 3);
	/* telegram counter counts telegrams, scan counter scans */
	assert_int_equal((uint16_t)(dev.telegram_counter - sc.scanner.first_telegram_counter), 3);
	assert_int_equal((uint16_t)(dev.scan_counter - sc.scanner.first_scan_counter), 6);
}

static void test_echo_filter(void **state)
{
	(void)state;
	/* one_sphere has two echoes: the sphere, then the ground behind it */
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	dev.subscribed = 1;
	login();
	request(cola_req_set_echo_filter(reqbuf, sizeof reqbuf, 2));   /* last echo */
	run();
	ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
	assert_int_equal(lmd_decode(frame + 8, (size_t)n - 9, &dec, NULL), 0);
	assert_int_equal(dec.n_ch16, 1);
	const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
	for (unsigned i = 0; i < d->count; i++)
		assert_true(d->data[i] == 0 || d->data[i] >= 5000);   /* never the sphere */
	login();
	uint8_t bad[] = "sWN FREchoFilter \x03";   /* the builder refuses 3 */
	request(cola_frame_encode(reqbuf, sizeof reqbuf, bad, sizeof bad - 1));
	expect_sfa(0x0005);
}

static void test_login_stops_stream(void **state)
{
	(void)state;
	setup_scene("tests/data/scenes/one_sphere.yaml", 0);
	request(cola_req_scandata_events(reqbuf, sizeof reqbuf, 1));
	expect(COLA_SEA, "LMDscandata", (const uint8_t *)"\x01", 1);
	assert_true(sim_dev_next_scan(&dev, 1, frame, sizeof frame) > 0);
	login();
	assert_int_equal(sim_dev_streaming(&dev), 0);
	uint16_t scans = dev.scan_counter;
	for (int i = 0; i < 3; i++)
		assert_int_equal(sim_dev_next_scan(&dev, 1, frame, sizeof frame), 0);
	assert_int_equal(dev.scan_counter, scans);    /* not measuring */
	/* a poll still gets the last completed scan (LMS4000-OI) */
	request(cola_req_read(reqbuf, sizeof reqbuf, "LMDscandata"));
	assert_int_equal(lmd_decode(ans_payload, ans_len, &dec, NULL), 0);
	assert_int_equal(dec.is_poll_answer, 1);
	assert_int_equal(dec.scan_counter, (uint16_t)(scans - 1));
	run();
	assert_true(sim_dev_next_scan(&dev, 1, frame, sizeof frame) > 0);
	request(cola_req_method(reqbuf, sizeof reqbuf, "LMCstopmeas"));
	expect_sfa(0x0001);
	request(cola_req_scandata_events(reqbuf, sizeof reqbuf, 0));
	expect(COLA_SEA, "LMDscandata", (const uint8_t *)"\x00", 1);
	assert_int_equal(sim_dev_next_scan(&dev, 1, frame, sizeof frame), 0);
	/* a new session starts unsubscribed */
	request(cola_req_scandata_events(reqbuf, sizeof reqbuf, 1));
	sim_dev_disconnect(&dev);
	sim_dev_connect(&dev);
	assert_int_equal(sim_dev_streaming(&dev), 0);
}

/* Reads a capture file whole (test helper; files are < 1 MiB). */
static uint8_t *read_file(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		fail_msg("cannot open %s", path);
	uint8_t *buf = test_malloc(1u << 20);
	*len = fread(buf, 1, 1u << 20, f);
	fclose(f);
	return buf;
}

/* Splits a clean capture into its frames' payloads (offsets into buf). */
static unsigned split_frames(const uint8_t *buf, size_t len, size_t *off, size_t *plen,
                             unsigned max)
{
	unsigned n = 0;
	size_t i = 0;
	while (i + COLA_OVERHEAD <= len && n < max) {
		uint32_t l = (uint32_t)buf[i + 4] << 24 | (uint32_t)buf[i + 5] << 16 |
		             (uint32_t)buf[i + 6] << 8 | buf[i + 7];
		off[n] = i + COLA_HEADER_LEN;
		plen[n] = l;
		n++;
		i += l + COLA_OVERHEAD;
	}
	return n;
}

/* The 49 requests of the real LMS511 start-up (REC-0302) get the real
 * device's answers byte for byte: identity, counters, output range and
 * data config read/write, the field set and the input state, the
 * measurement methods and the event subscriptions.  Then the stream
 * starts like the device's: the recording's scan layout and counters, the
 * first telegram after Run flagged with device status 01 00. */
static void test_recorded_startup(void **state)
{
	(void)state;
	const char *dir = getenv("LMSCAL_CAPTURES");
	char hp[512], dp[512];
	snprintf(hp, sizeof hp, "%s/lms511-20210302-host.bin", dir ? dir : "tests/data/captures");
	snprintf(dp, sizeof dp, "%s/lms511-20210302-device.bin", dir ? dir : "tests/data/captures");
	size_t hl, dl;
	uint8_t *h = read_file(hp, &hl), *d = read_file(dp, &dl);
	static size_t ho[64], hn[64], doff[300], dn[300];
	assert_int_equal(split_frames(h, hl, ho, hn, 64), 49);
	assert_true(split_frames(d, dl, doff, dn, 300) >= 49);
	setup_scene("etc/demo/scene.yaml", 0);
	unsigned exact = 0;
	for (unsigned i = 0; i < 49; i++) {
		ssize_t a = sim_dev_request(&dev, h + ho[i], hn[i], ansbuf, sizeof ansbuf);
		assert_true(a > 0);
		const uint8_t *got = ansbuf + COLA_HEADER_LEN;
		size_t got_len = (size_t)a - COLA_OVERHEAD;
		if (got_len != dn[i] || memcmp(got, d + doff[i], got_len) != 0) {
			size_t k = 0;
			while (k < got_len && k < dn[i] && got[k] == d[doff[i] + k])
				k++;
			fail_msg("answer %u to '%.*s' differs from the recording at byte %zu "
			         "(%zu vs %zu bytes)", i, (int)(hn[i] < 24 ? hn[i] : 24),
			         (const char *)h + ho[i], k, got_len, dn[i]);
		}
		exact++;
	}
	assert_int_equal(exact, 49);
	/* and the stream that follows has the recording's scan layout */
	ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
	assert_int_equal(n, 3553);
	assert_int_equal(lmd_decode(frame + COLA_HEADER_LEN, (size_t)n - COLA_OVERHEAD, &dec, NULL), 0);
	assert_int_equal(dec.serial_number, 18110550);
	assert_int_equal(dec.telegram_counter, 54098);
	assert_int_equal(dec.device_status[0], 1);
	assert_int_equal(dec.device_status[1], 0);
	n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
	assert_int_equal(lmd_decode(frame + COLA_HEADER_LEN, (size_t)n - COLA_OVERHEAD, &dec, NULL), 0);
	assert_int_equal(dec.telegram_counter, 54099);
	assert_int_equal(dec.device_status[0], 0);
	/* the fields past the last slot are unknown, like REC-0301's field030 */
	assert_true(cola_req_read(reqbuf, sizeof reqbuf, "field030") > 0);
	request(cola_req_read(reqbuf, sizeof reqbuf, "field030"));
	expect_sfa(3);
	test_free(h);
	test_free(d);
}

/* Generation ticks step by the period with the device's jitter: REC-0302
 * steps 39.7..40.4 ms at 25 Hz.  The spacing stays within ±0.2 ms of
 * the period, varies (not a constant), and does not drift. */
static void test_tick_jitter(void **state)
{
	(void)state;
	setup_scene("etc/demo/scene.yaml", 0);
	dev.subscribed = 1;
	uint32_t first = 0, prev = 0;
	int32_t lo = INT32_MAX, hi = INT32_MIN;
	const unsigned n_scans = 500;
	for (unsigned i = 0; i < n_scans; i++) {
		ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
		assert_true(n > 0);
		assert_int_equal(lmd_decode(frame + COLA_HEADER_LEN, (size_t)n - COLA_OVERHEAD, &dec, NULL), 0);
		if (i == 0) {
			first = dec.gen_tick_us;
		} else {
			int32_t step = (int32_t)(dec.gen_tick_us - prev) - 40000;
			lo = step < lo ? step : lo;
			hi = step > hi ? step : hi;
		}
		prev = dec.gen_tick_us;
	}
	assert_true(lo >= -200 && hi <= 200);
	assert_true(hi - lo >= 200);   /* it does wander */
	int32_t drift = (int32_t)(prev - first) - (int32_t)((n_scans - 1) * 40000u);
	assert_true(drift >= -200 && drift <= 200);
}

/* ---- faults -------------------------------------------------------------- */

static void test_fault_parse(void **state)
{
	(void)state;
	struct sim_faults f;
	char err[256];
	assert_int_equal(sim_fault_parse("garbage=0.1,badcrc=0.2,truncate=0.3,dup=0.4,skip=0.5,"
	                                 "sfa=0.6,split,drop=2,stall=3.5,slowstart=4,refuse-login",
	                                 &f, err, sizeof err), 0);
	assert_true(f.garbage_p == 0.1 && f.badcrc_p == 0.2 && f.truncate_p == 0.3 &&
	            f.dup_p == 0.4 && f.skip_p == 0.5 && f.sfa_p == 0.6);
	assert_true(f.split == 1 && f.drop_s == 2 && f.stall_s == 3.5 && f.slowstart_s == 4 &&
	            f.refuse_login == 1);
	assert_int_equal(sim_fault_parse("", &f, err, sizeof err), 0);
	assert_true(f.garbage_p == 0 && f.split == 0);
	assert_int_equal(sim_fault_parse("cola-a,tim", &f, err, sizeof err), 0);
	assert_true(f.cola_a == 1 && f.tim == 1 && f.refuse_login == 0);
	assert_int_equal(sim_fault_parse("gremlins=1", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: unknown fault 'gremlins'");
	assert_int_equal(sim_fault_parse("garbage", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: 'garbage' needs a value (garbage=P)");
	assert_int_equal(sim_fault_parse("badcrc=1.5", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: badcrc: probability 1.5 outside 0..1");
	assert_int_equal(sim_fault_parse("drop=0", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: drop: time 0 s must be > 0");
	assert_int_equal(sim_fault_parse("split=1", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: 'split' takes no value");
	assert_int_equal(sim_fault_parse("stall=x", &f, err, sizeof err), -1);
	assert_string_equal(err, "--faults: stall: 'x' is not a number");
}

#define STREAM_CAP (4u << 20)
static uint8_t *stream;
static size_t stream_len;

static int mem_sink(void *ctx, const uint8_t *p, size_t n)
{
	(void)ctx;
	if (stream_len + n > STREAM_CAP)
		return -1;
	memcpy(stream + stream_len, p, n);
	stream_len += n;
	return 0;
}

struct decoded_stream {
	unsigned frames, scans;
	unsigned dup_steps;          /* telegram counter steps of 0 */
	unsigned lost;               /* sum of (step - 1), plus those missing at the end */
	uint64_t skipped_bytes, bad_checksum, bad_length, bad_payload;
};

/* Emits n scans of the demo scene through the faults f, then deframes and
 * decodes the byte stream like a client would. */
static void run_faults(const char *spec, unsigned n, struct sim_fault_counts *fc,
                       struct decoded_stream *ds, int flush)
{
	struct sim_faults f;
	char err[256];
	assert_int_equal(sim_fault_parse(spec, &f, err, sizeof err), 0);
	setup_scene("etc/demo/scene.yaml", 0);
	dev.subscribed = 1;
	struct sim_rng rng;
	sim_rng_seed(&rng, 99, 2);
	memset(fc, 0, sizeof *fc);
	stream = test_malloc(STREAM_CAP);
	stream_len = 0;
	for (unsigned i = 0; i < n; i++) {
		ssize_t k = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
		assert_true(k > 0);
		assert_int_equal(sim_fault_emit_scan(&f, &rng, frame, (size_t)k, mem_sink, NULL, fc), 0);
	}
	if (flush) {
		/* A truncated frame near the end leaves a candidate whose LEN
		 * reaches past the end of the stream: on a live link more bytes
		 * follow and resolve it.  Zeros stand in for them here. */
		memset(stream + stream_len, 0, COLA_MAX_FRAME);
		stream_len += COLA_MAX_FRAME;
	}
	struct cola_deframer *d = test_malloc(sizeof *d);
	cola_deframer_init(d);
	memset(ds, 0, sizeof *ds);
	/* as if the telegram before the first one had been seen, so that
	 * losing the first scans counts too */
	int have_prev = 1;
	uint16_t prev = (uint16_t)(sc.scanner.first_telegram_counter - 1u);
	size_t off = 0;
	const uint8_t *p;
	size_t len;
	while (off < stream_len) {
		/* feed in odd pieces, as TCP would deliver them */
		size_t piece = stream_len - off < 1000 ? stream_len - off : 1000;
		off += cola_deframer_feed(d, stream + off, piece);
		while (cola_deframer_next(d, &p, &len) == 1) {
			ds->frames++;
			if (lmd_decode(p, len, &dec, NULL) != 0)
				continue;
			ds->scans++;
			if (have_prev) {
				uint16_t step = (uint16_t)(dec.telegram_counter - prev);
				if (step == 0)
					ds->dup_steps++;
				else
					ds->lost += step - 1u;
			}
			prev = dec.telegram_counter;
			have_prev = 1;
		}
	}
	/* scans lost at the very end leave no gap behind them: count them */
	uint16_t last_sent = (uint16_t)(dev.telegram_counter - 1u);
	if (have_prev)
		ds->lost += (uint16_t)(last_sent - prev);
	ds->skipped_bytes = d->skipped_bytes;
	ds->bad_checksum = d->bad_checksum;
	ds->bad_length = d->bad_length;
	ds->bad_payload = d->bad_payload;
	test_free(d);
	test_free(stream);
}

static void test_fault_none(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("", 100, &fc, &ds, 0);
	assert_int_equal(ds.frames, 100);
	assert_int_equal(ds.scans, 100);
	assert_int_equal(ds.lost + ds.dup_steps, 0);
	assert_int_equal(ds.skipped_bytes + ds.bad_checksum, 0);
}

static void test_fault_garbage(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("garbage=0.5", 200, &fc, &ds, 0);
	assert_true(fc.garbage_frames > 70 && fc.garbage_frames < 130);
	/* every good frame survives; every garbage byte is skipped */
	assert_int_equal(ds.scans, 200);
	assert_int_equal(ds.skipped_bytes, fc.garbage_bytes);
	assert_int_equal(ds.lost, 0);
}

static void test_fault_badcrc(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("badcrc=0.3", 200, &fc, &ds, 0);
	assert_true(fc.badcrc > 30 && fc.badcrc < 90);
	assert_int_equal(ds.scans, 200 - fc.badcrc);
	assert_true(ds.bad_checksum >= fc.badcrc);
	assert_int_equal(ds.lost, fc.badcrc);   /* a dropped frame is a counter gap */
}

static void test_fault_truncate(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("truncate=0.3", 200, &fc, &ds, 1);
	assert_true(fc.truncated > 30 && fc.truncated < 90);
	/* The frame behind a truncated one survives, except when the 8-bit
	 * XOR of the cut frame plus the start of the next happens to match
	 * (1 in 256 per cut, docs/cola-b.md §1.2): that false frame fails to
	 * decode and takes the next one with it (unless nothing follows). */
	unsigned false_frames = ds.frames - ds.scans;
	assert_true(false_frames <= 3);
	assert_true(ds.scans <= 200 - fc.truncated);
	assert_true(ds.scans + false_frames >= 200 - fc.truncated);
	assert_int_equal(ds.lost, 200 - ds.scans);
}

static void test_fault_skip_and_dup(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("skip=0.2,dup=0.2", 300, &fc, &ds, 0);
	assert_true(fc.skipped > 30 && fc.duplicated > 30);
	assert_int_equal(ds.scans, 300 - fc.skipped + fc.duplicated);
	assert_int_equal(ds.dup_steps, fc.duplicated);
	/* skipped scans show as telegram counter jumps */
	assert_int_equal(ds.lost, fc.skipped);
	assert_int_equal(ds.skipped_bytes + ds.bad_checksum, 0);
}

static void test_fault_all_frame_faults(void **state)
{
	(void)state;
	struct sim_fault_counts fc;
	struct decoded_stream ds;
	run_faults("garbage=0.3,badcrc=0.1,truncate=0.1,dup=0.1,skip=0.1", 400, &fc, &ds, 1);
	unsigned want = 400 - fc.skipped - fc.badcrc - fc.truncated + fc.duplicated;
	assert_true(ds.scans <= want && ds.scans + (ds.frames - ds.scans) >= want);
	/* deterministic: the same seed gives the same faults */
	struct sim_fault_counts fc2;
	struct decoded_stream ds2;
	run_faults("garbage=0.3,badcrc=0.1,truncate=0.1,dup=0.1,skip=0.1", 400, &fc2, &ds2, 1);
	assert_memory_equal(&fc, &fc2, sizeof fc);
	assert_int_equal(ds.scans, ds2.scans);
}

static void test_fault_split_sizes(void **state)
{
	(void)state;
	struct sim_faults f;
	char err[64];
	struct sim_rng rng;
	sim_rng_seed(&rng, 4, 2);
	assert_int_equal(sim_fault_parse("", &f, err, sizeof err), 0);
	assert_int_equal(sim_fault_write_size(&f, &rng, 3553, 65536), 3553);
	assert_int_equal(sim_fault_write_size(&f, &rng, 100000, 65536), 65536);
	assert_int_equal(sim_fault_parse("split", &f, err, sizeof err), 0);
	size_t lo = 1000, hi = 0;
	for (int i = 0; i < 20000; i++) {
		size_t n = sim_fault_write_size(&f, &rng, 3553, 65536);
		lo = n < lo ? n : lo;
		hi = n > hi ? n : hi;
	}
	assert_int_equal(lo, 1);
	assert_int_equal(hi, SIM_SPLIT_MAX);
	assert_int_equal(sim_fault_write_size(&f, &rng, 1, 65536), 1);
	assert_int_equal(sim_fault_write_size(&f, &rng, 0, 65536), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_access_mode),
		cmocka_unit_test(test_identity_answers),
		cmocka_unit_test(test_unknown_and_malformed),
		cmocka_unit_test(test_scancfg_status),
		cmocka_unit_test(test_output_range_and_datacfg),
		cmocka_unit_test(test_echo_filter),
		cmocka_unit_test(test_login_stops_stream),
		cmocka_unit_test(test_recorded_startup),
		cmocka_unit_test(test_tick_jitter),
		cmocka_unit_test(test_fault_parse),
		cmocka_unit_test(test_fault_none),
		cmocka_unit_test(test_fault_garbage),
		cmocka_unit_test(test_fault_badcrc),
		cmocka_unit_test(test_fault_truncate),
		cmocka_unit_test(test_fault_skip_and_dup),
		cmocka_unit_test(test_fault_all_frame_faults),
		cmocka_unit_test(test_fault_split_sizes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
