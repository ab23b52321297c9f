/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_lmd.c — unit tests of proto/lmd.c: decode(encode(x)) == x over
 * thousands of random scans (encoders, multi-echo, 8/16-bit channels,
 * every optional block, both name/comment prefix widths), the capacity
 * and layout errors (too many points/channels/encoders, bad flags,
 * truncation at every byte, trailing bytes), the uint8/uint16 prefix rule
 * of docs/cola-b.md §7, lmd_channel and lmd_angle_deg.  The real recordings
 * are checked in test_captures.c.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cola.h"
#include "lmd.h"

/* xorshift64*: deterministic, independent of libc's rand(). */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint32_t rnd(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return (uint32_t)((rng_state * 2685821657736338717ull) >> 32);
}
static uint32_t rnd_below(uint32_t n)
{
	return rnd() % n;
}
static float rnd_float(void)
{
	/* Any bit pattern, NaNs included: the codec must carry bits. */
	uint32_t u = rnd();
	float f;
	memcpy(&f, &u, sizeof f);
	return f;
}
static void rnd_ascii(char *dst, size_t n)
{
	for (size_t i = 0; i < n; i++)
		dst[i] = (char)(0x20 + rnd_below(0x5f));
	dst[n] = '\0';
}

static const char *const contents[] = {
	"DIST1", "DIST2", "DIST3", "DIST4", "DIST5",
	"RSSI1", "RSSI2", "RSSI3", "RSSI4", "RSSI5",
};

static void rnd_channel(struct lmd_channel *c, unsigned count, int width, const char *content)
{
	memcpy(c->content, content, 6);
	c->scale = rnd_below(4) ? 1.0f : rnd_float();
	c->offset = rnd_below(4) ? 0.0f : rnd_float();
	c->start_1e4deg = (int32_t)rnd();
	c->step_1e4deg = (uint16_t)rnd();
	c->count = (uint16_t)count;
	for (unsigned i = 0; i < count; i++)
		c->data[i] = (uint16_t)(width == 2 ? rnd() : rnd_below(256));
}

static void rnd_scan(struct lmd_scan *s)
{
	memset(s, 0, sizeof *s);
	s->is_poll_answer = (uint8_t)rnd_below(2);
	s->version = (uint16_t)rnd();
	s->device_number = (uint16_t)rnd();
	s->serial_number = rnd();
	s->device_status[0] = (uint8_t)rnd();
	s->device_status[1] = (uint8_t)rnd();
	s->telegram_counter = (uint16_t)rnd();
	s->scan_counter = (uint16_t)rnd();
	s->gen_tick_us = rnd();
	s->tx_tick_us = rnd();
	s->inputs[0] = (uint8_t)rnd();
	s->inputs[1] = (uint8_t)rnd();
	s->outputs[0] = (uint8_t)rnd();
	s->outputs[1] = (uint8_t)rnd();
	s->reserved = (uint16_t)rnd();
	s->scan_freq_hz100 = rnd();
	s->meas_freq_100hz = rnd();
	s->n_encoders = (uint16_t)rnd_below(LMD_MAX_ENCODERS + 1);
	for (unsigned i = 0; i < s->n_encoders; i++) {
		s->encoder[i].position_ticks = rnd();
		s->encoder[i].speed_ticks_per_mm = (uint16_t)rnd();
	}
	/* All channels of a scan share N in practice; a quarter of the
	 * scans use independent N per channel to exercise the layout. */
	unsigned n_pts = rnd_below(4) == 0 ? LMD_MAX_POINTS : rnd_below(LMD_MAX_POINTS + 1);
	int same_n = rnd_below(4) != 0;
	s->n_ch16 = (uint16_t)rnd_below(LMD_MAX_CH16 + 1);
	for (unsigned i = 0; i < s->n_ch16; i++)
		rnd_channel(&s->ch16[i], same_n ? n_pts : rnd_below(LMD_MAX_POINTS + 1), 2,
		            contents[rnd_below(10)]);
	s->n_ch8 = (uint16_t)rnd_below(LMD_MAX_CH8 + 1);
	for (unsigned i = 0; i < s->n_ch8; i++)
		rnd_channel(&s->ch8[i], same_n ? n_pts : rnd_below(LMD_MAX_POINTS + 1), 1,
		            contents[5 + rnd_below(5)]);
	if ((s->has_position = (uint8_t)rnd_below(2))) {
		s->position.x = rnd_float();
		s->position.y = rnd_float();
		s->position.z = rnd_float();
		s->position.rot_x = rnd_float();
		s->position.rot_y = rnd_float();
		s->position.rot_z = rnd_float();
		s->position.rot_type = (uint8_t)rnd();
	}
	if ((s->has_name = (uint8_t)rnd_below(2))) {
		s->name_len_bytes = (uint8_t)(1 + rnd_below(2));
		rnd_ascii(s->name, rnd_below(LMD_NAME_MAX + 1));
	}
	if ((s->has_comment = (uint8_t)rnd_below(2))) {
		s->comment_len_bytes = (uint8_t)(1 + rnd_below(2));
		rnd_ascii(s->comment, rnd_below(LMD_COMMENT_MAX + 1));
	}
	if ((s->has_time = (uint8_t)rnd_below(2))) {
		s->time.year = (uint16_t)rnd();
		s->time.month = (uint8_t)rnd();
		s->time.day = (uint8_t)rnd();
		s->time.hour = (uint8_t)rnd();
		s->time.minute = (uint8_t)rnd();
		s->time.second = (uint8_t)rnd();
		s->time.usec = rnd();
	}
	if ((s->has_event = (uint8_t)rnd_below(2))) {
		rnd_ascii(s->event.type, 4);
		s->event.encoder_position = rnd();
		s->event.time_us = rnd();
		s->event.angle_1e4deg = (int32_t)rnd();
	}
}

static int same_float(float a, float b)
{
	return memcmp(&a, &b, sizeof a) == 0;
}

static void assert_channel_equal(const struct lmd_channel *a, const struct lmd_channel *b)
{
	assert_string_equal(a->content, b->content);
	assert_true(same_float(a->scale, b->scale));
	assert_true(same_float(a->offset, b->offset));
	assert_int_equal(a->start_1e4deg, b->start_1e4deg);
	assert_int_equal(a->step_1e4deg, b->step_1e4deg);
	assert_int_equal(a->count, b->count);
	assert_memory_equal(a->data, b->data, a->count * sizeof a->data[0]);
}

/* Field-by-field: data beyond count and channels beyond n are undefined
 * after a decode, and struct padding is never compared. */
static void assert_scan_equal(const struct lmd_scan *a, const struct lmd_scan *b)
{
	assert_int_equal(a->is_poll_answer, b->is_poll_answer);
	assert_int_equal(a->version, b->version);
	assert_int_equal(a->device_number, b->device_number);
	assert_int_equal(a->serial_number, b->serial_number);
	assert_memory_equal(a->device_status, b->device_status, 2);
	assert_int_equal(a->telegram_counter, b->telegram_counter);
	assert_int_equal(a->scan_counter, b->scan_counter);
	assert_int_equal(a->gen_tick_us, b->gen_tick_us);
	assert_int_equal(a->tx_tick_us, b->tx_tick_us);
	assert_memory_equal(a->inputs, b->inputs, 2);
	assert_memory_equal(a->outputs, b->outputs, 2);
	assert_int_equal(a->reserved, b->reserved);
	assert_int_equal(a->scan_freq_hz100, b->scan_freq_hz100);
	assert_int_equal(a->meas_freq_100hz, b->meas_freq_100hz);
	assert_int_equal(a->n_encoders, b->n_encoders);
	for (unsigned i = 0; i < a->n_encoders; i++) {
		assert_int_equal(a->encoder[i].position_ticks, b->encoder[i].position_ticks);
		assert_int_equal(a->encoder[i].speed_ticks_per_mm, b->encoder[i].speed_ticks_per_mm);
	}
	assert_int_equal(a->n_ch16, b->n_ch16);
	for (unsigned i = 0; i < a->n_ch16; i++)
		assert_channel_equal(&a->ch16[i], &b->ch16[i]);
	assert_int_equal(a->n_ch8, b->n_ch8);
	for (unsigned i = 0; i < a->n_ch8; i++)
		assert_channel_equal(&a->ch8[i], &b->ch8[i]);
	assert_int_equal(a->has_position, b->has_position);
	assert_true(same_float(a->position.x, b->position.x));
	assert_true(same_float(a->position.y, b->position.y));
	assert_true(same_float(a->position.z, b->position.z));
	assert_true(same_float(a->position.rot_x, b->position.rot_x));
	assert_true(same_float(a->position.rot_y, b->position.rot_y));
	assert_true(same_float(a->position.rot_z, b->position.rot_z));
	assert_int_equal(a->position.rot_type, b->position.rot_type);
	assert_int_equal(a->has_name, b->has_name);
	assert_int_equal(a->name_len_bytes, b->name_len_bytes);
	assert_string_equal(a->name, b->name);
	assert_int_equal(a->has_comment, b->has_comment);
	assert_int_equal(a->comment_len_bytes, b->comment_len_bytes);
	assert_string_equal(a->comment, b->comment);
	assert_int_equal(a->has_time, b->has_time);
	assert_int_equal(a->time.year, b->time.year);
	assert_int_equal(a->time.month, b->time.month);
	assert_int_equal(a->time.day, b->time.day);
	assert_int_equal(a->time.hour, b->time.hour);
	assert_int_equal(a->time.minute, b->time.minute);
	assert_int_equal(a->time.second, b->time.second);
	assert_int_equal(a->time.usec, b->time.usec);
	assert_int_equal(a->has_event, b->has_event);
	assert_string_equal(a->event.type, b->event.type);
	assert_int_equal(a->event.encoder_position, b->event.encoder_position);
	assert_int_equal(a->event.time_us, b->event.time_us);
	assert_int_equal(a->event.angle_1e4deg, b->event.angle_1e4deg);
}

/* Exact encoded size from the layout of docs/cola-b.md §3. */
static size_t expected_len(const struct lmd_scan *s)
{
	size_t n = 16 + 36 + 2 + 6u * s->n_encoders + 2;
	for (unsigned i = 0; i < s->n_ch16; i++)
		n += 21 + 2u * s->ch16[i].count;
	n += 2;
	for (unsigned i = 0; i < s->n_ch8; i++)
		n += 21 + s->ch8[i].count;
	n += 2 + (s->has_position ? 25 : 0);
	n += 2 + (s->has_name ? s->name_len_bytes + strlen(s->name) : 0);
	n += 2 + (s->has_comment ? s->comment_len_bytes + strlen(s->comment) : 0);
	n += 2 + (s->has_time ? 11 : 0);
	n += 2 + (s->has_event ? 16 : 0);
	return n;
}

static struct lmd_scan a, b;
static uint8_t buf[COLA_MAX_PAYLOAD];
static uint8_t buf2[COLA_MAX_PAYLOAD];

static void test_round_trip_random(void **state)
{
	(void)state;
	enum { N = 3000 };
	int saw[8] = { 0 };
	for (int it = 0; it < N; it++) {
		rnd_scan(&a);
		ssize_t n = lmd_encode(&a, buf, sizeof buf);
		assert_int_equal(n, (ssize_t)expected_len(&a));
		const char *why = NULL;
		memset(&b, 0xa5, sizeof b);   /* catch fields the decoder forgets */
		if (lmd_decode(buf, (size_t)n, &b, &why) != 0)
			fail_msg("iteration %d: decode failed: %s", it, why);
		assert_scan_equal(&a, &b);
		/* And the bytes are stable: encode(decode(bytes)) == bytes. */
		ssize_t n2 = lmd_encode(&b, buf2, sizeof buf2);
		assert_int_equal(n2, n);
		assert_memory_equal(buf, buf2, (size_t)n);
		saw[0] += a.n_encoders > 0;
		saw[1] += a.n_ch16 > 1;
		saw[2] += a.n_ch8 > 0;
		saw[3] += a.has_position;
		saw[4] += a.has_name && a.name_len_bytes == 2;
		saw[5] += a.has_comment && a.comment_len_bytes == 1;
		saw[6] += a.has_time;
		saw[7] += a.has_event;
	}
	/* Coverage of the generator itself: every feature seen many times. */
	for (int i = 0; i < 8; i++)
		assert_true(saw[i] > N / 8);
}

/* A scan shaped like the real LMS511 one: 3 544-byte payload. */
static void make_lms511(struct lmd_scan *s)
{
	memset(s, 0, sizeof *s);
	s->device_number = 1;
	s->serial_number = 18110550;
	s->telegram_counter = 54098;
	s->scan_counter = 54484;
	s->gen_tick_us = 4101310801u;
	s->tx_tick_us = 4101310801u + 40500;
	s->scan_freq_hz100 = 2500;
	s->meas_freq_100hz = 540;
	s->n_ch16 = 1;
	s->n_ch8 = 1;
	struct lmd_channel *d = &s->ch16[0], *r = &s->ch8[0];
	memcpy(d->content, "DIST1", 6);
	memcpy(r->content, "RSSI1", 6);
	d->scale = r->scale = 1.0f;
	d->start_1e4deg = r->start_1e4deg = -50000;
	d->step_1e4deg = r->step_1e4deg = 1667;
	d->count = r->count = 1141;
	for (unsigned i = 0; i < 1141; i++) {
		d->data[i] = (uint16_t)(1000 + i);
		r->data[i] = (uint16_t)(i & 0xff);
	}
	s->has_time = 1;
	s->time = (struct lmd_time){ 1970, 1, 1, 3, 31, 30, 928000 };
}

static void test_lms511_shape(void **state)
{
	(void)state;
	make_lms511(&a);
	ssize_t n = lmd_encode(&a, buf, sizeof buf);
	assert_int_equal(n, 3544);
	assert_memory_equal(buf, "sSN LMDscandata ", 16);
	/* Start angle at payload 16+36+2+2+5+8 = 69, signed -50000. */
	assert_memory_equal(buf + 69, "\xff\xff\x3c\xb0", 4);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, NULL), 0);
	assert_scan_equal(&a, &b);

	const struct lmd_channel *c = lmd_channel(&b, "DIST1");
	assert_non_null(c);
	assert_ptr_equal(c, &b.ch16[0]);
	assert_ptr_equal(lmd_channel(&b, "RSSI1"), &b.ch8[0]);
	assert_null(lmd_channel(&b, "DIST2"));
	assert_null(lmd_channel(&b, "DIST"));
	/* Angles: −5°, −5 + 0.1667, and the last at 185.038° (1140 steps). */
	assert_true(fabs(lmd_angle_deg(c, 0) - (-5.0)) < 1e-12);
	assert_true(fabs(lmd_angle_deg(c, 1) - (-4.8333)) < 1e-12);
	assert_true(fabs(lmd_angle_deg(c, 1140) - 185.038) < 1e-9);

	/* A 16-bit RSSI1 is found before an 8-bit one of the same name. */
	b.n_ch16 = 2;
	b.ch16[1] = b.ch8[0];
	assert_ptr_equal(lmd_channel(&b, "RSSI1"), &b.ch16[1]);
}

static void test_truncation_and_trailing(void **state)
{
	(void)state;
	/* Small scan with every block so each truncation point is hit. */
	memset(&a, 0, sizeof a);
	a.n_encoders = 2;
	a.n_ch16 = 2;
	a.n_ch8 = 1;
	for (int i = 0; i < 2; i++) {
		memcpy(a.ch16[i].content, i ? "RSSI1" : "DIST1", 6);
		a.ch16[i].count = 5;
	}
	memcpy(a.ch8[0].content, "RSSI2", 6);
	a.ch8[0].count = 3;
	a.has_position = a.has_name = a.has_comment = a.has_time = a.has_event = 1;
	a.name_len_bytes = 1;
	a.comment_len_bytes = 2;
	strcpy(a.name, "LMS511");
	strcpy(a.comment, "roof left");
	memcpy(a.event.type, "FDIN", 5);
	ssize_t n = lmd_encode(&a, buf, sizeof buf);
	assert_true(n > 0);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, NULL), 0);
	assert_scan_equal(&a, &b);
	for (ssize_t k = 0; k < n; k++) {
		const char *why = NULL;
		if (lmd_decode(buf, (size_t)k, &b, &why) == 0)
			fail_msg("prefix of %zd of %zd bytes decoded", k, n);
		assert_non_null(why);
	}
	buf[n] = 0;
	const char *why = NULL;
	assert_int_equal(lmd_decode(buf, (size_t)n + 1, &b, &why), -1);
	assert_string_equal(why, "optional blocks do not end at the telegram length");
	/* A failed decode leaves no half-filled optional block. */
	assert_int_equal(b.has_name, 0);
	assert_int_equal(b.has_event, 0);
}

/* Offsets in an encoded scan with E encoders, no channels yet. */
static void test_capacity_errors(void **state)
{
	(void)state;
	const char *why;
	ssize_t n;

	/* Encoder count at payload 52. */
	memset(&a, 0, sizeof a);
	n = lmd_encode(&a, buf, sizeof buf);
	assert_int_equal(n, 16 + 36 + 2 + 2 + 2 + 10);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, NULL), 0);
	buf[53] = LMD_MAX_ENCODERS + 1;
	why = NULL;
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	assert_string_equal(why, "too many encoders");
	buf[53] = 0;
	buf[55] = LMD_MAX_CH16 + 1;   /* 16-bit channel count at 54 */
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	assert_string_equal(why, "too many 16-bit channels");
	buf[55] = 0;
	buf[57] = LMD_MAX_CH8 + 1;    /* 8-bit channel count at 56 */
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	assert_string_equal(why, "too many 8-bit channels");
	buf[57] = 0;
	buf[59] = 2;                  /* position flag 2: neither 0 nor 1 */
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	buf[59] = 0;
	buf[61] = 7;                  /* name flag */
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	buf[61] = 0;
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, NULL), 0);

	/* N = 1142 in a channel header: count at payload 56 + 19. */
	make_lms511(&a);
	n = lmd_encode(&a, buf, sizeof buf);
	assert_int_equal(buf[75] << 8 | buf[76], 1141);
	buf[75] = (uint8_t)(1142 >> 8);
	buf[76] = (uint8_t)(1142 & 0xff);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	assert_string_equal(why, "too many points in a channel");
	/* Content with a control byte. */
	make_lms511(&a);
	n = lmd_encode(&a, buf, sizeof buf);
	buf[56] = 0x01;
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);

	/* Not an LMDscandata telegram. */
	n = lmd_encode(&a, buf, sizeof buf);
	memcpy(buf, "sRN ", 4);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, &why), -1);
	assert_string_equal(why, "not an LMDscandata telegram");
	memcpy(buf, "sRA ", 4);
	assert_int_equal(lmd_decode(buf, (size_t)n, &b, NULL), 0);
	assert_int_equal(b.is_poll_answer, 1);
	assert_int_equal(lmd_decode(buf, 3, &b, &why), -1);

	/* Encoder side: over-capacity structs and small buffers. */
	make_lms511(&a);
	assert_int_equal(lmd_encode(&a, buf, 3543), -1);
	assert_int_equal(lmd_encode(&a, buf, 3544), 3544);
	a.ch8[0].data[7] = 256;       /* does not fit an 8-bit channel */
	assert_int_equal(lmd_encode(&a, buf, sizeof buf), -1);
	make_lms511(&a);
	a.ch16[0].count = LMD_MAX_POINTS + 1;
	assert_int_equal(lmd_encode(&a, buf, sizeof buf), -1);
	make_lms511(&a);
	a.n_encoders = LMD_MAX_ENCODERS + 1;
	assert_int_equal(lmd_encode(&a, buf, sizeof buf), -1);
	make_lms511(&a);
	a.n_ch16 = LMD_MAX_CH16 + 1;
	assert_int_equal(lmd_encode(&a, buf, sizeof buf), -1);
	make_lms511(&a);
	a.n_ch8 = LMD_MAX_CH8 + 1;
	assert_int_equal(lmd_encode(&a, buf, sizeof buf), -1);
	make_lms511(&a);
	a.has_name = 1;
	memset(a.name, 'x', LMD_NAME_MAX);
	a.name[LMD_NAME_MAX] = '\0';
	assert_true(lmd_encode(&a, buf, sizeof buf) > 0);
}

/* docs/cola-b.md §7: the name/comment length prefix may be uint8 or uint16;
 * the decoder keeps the reading that ends exactly at LEN.  Built by hand
 * so that the test does not depend on the encoder. */
static void test_name_prefix_widths(void **state)
{
	(void)state;
	memset(&a, 0, sizeof a);
	ssize_t base = lmd_encode(&a, buf, sizeof buf);
	/* The five trailing flags are the last 10 bytes; rebuild the tail. */
	size_t head = (size_t)base - 10;
	static const struct {
		int name_w, comment_w;
	} ways[] = { { 1, 1 }, { 2, 1 }, { 1, 2 }, { 2, 2 } };
	for (size_t k = 0; k < 4; k++) {
		struct cola_writer w;
		cola_writer_init(&w, buf, sizeof buf);
		w.pos = head;
		cola_put_u16(&w, 0);                 /* position */
		cola_put_u16(&w, 1);                 /* name */
		if (ways[k].name_w == 1)
			cola_put_u8(&w, 6);
		else
			cola_put_u16(&w, 6);
		cola_put_str(&w, "LMS511");
		cola_put_u16(&w, 1);                 /* comment */
		if (ways[k].comment_w == 1)
			cola_put_u8(&w, 0);
		else
			cola_put_u16(&w, 0);
		cola_put_u16(&w, 0);                 /* time */
		cola_put_u16(&w, 0);                 /* event */
		assert_int_equal(w.err, 0);
		const char *why = NULL;
		if (lmd_decode(buf, w.pos, &b, &why))
			fail_msg("widths %d/%d: %s", ways[k].name_w, ways[k].comment_w, why);
		assert_int_equal(b.has_name, 1);
		assert_string_equal(b.name, "LMS511");
		assert_int_equal(b.name_len_bytes, ways[k].name_w);
		assert_int_equal(b.has_comment, 1);
		assert_string_equal(b.comment, "");
		assert_int_equal(b.comment_len_bytes, ways[k].comment_w);
	}
	/* A name longer than LMD_NAME_MAX under either reading fails. */
	struct cola_writer w;
	cola_writer_init(&w, buf, sizeof buf);
	w.pos = head;
	cola_put_u16(&w, 0);
	cola_put_u16(&w, 1);
	cola_put_u8(&w, 17);
	cola_put_str(&w, "ABCDEFGHIJKLMNOPQ");
	for (int i = 0; i < 3; i++)
		cola_put_u16(&w, 0);
	assert_int_equal(lmd_decode(buf, w.pos, &b, NULL), -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_round_trip_random),
		cmocka_unit_test(test_lms511_shape),
		cmocka_unit_test(test_truncation_and_trailing),
		cmocka_unit_test(test_capacity_errors),
		cmocka_unit_test(test_name_prefix_widths),
	};
	return cmocka_run_group_tests_name("lmd", tests, NULL, NULL);
}
