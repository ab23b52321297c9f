/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * lmd.c — LMDscandata telegram (docs/cola-b.md §3) decoder and encoder.
 *
 * The decoder fills a fixed-capacity struct from one unframed payload and
 * insists that parsing ends exactly at the payload length; the encoder is
 * its inverse, used by the simulator and by round-trip tests.  Conflict
 * rules from docs/cola-b.md §7: the version is not validated, start angles are
 * signed, name/comment length prefixes may be uint8 or uint16.
 * No I/O, no malloc, no per-call zeroing of the big data arrays.
 */
#include "lmd.h"
#include "cola.h"

#include <stddef.h>
#include <string.h>

_Static_assert(LMD_MAX_POINTS <= UINT16_MAX, "a channel's count is a uint16 on the wire");

#define LMD_PREFIX_LEN 16   /* "sSN LMDscandata " / "sRA LMDscandata " */

static const char PREFIX_SSN[] = "sSN LMDscandata ";
static const char PREFIX_SRA[] = "sRA LMDscandata ";

/* Fixed ASCII fields ("DIST1", "FDIN") must be printable: a NUL or a
 * control byte there means a misparse, and would not round-trip. */
static int printable(const char *p, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if ((unsigned char)p[i] < 0x20 || (unsigned char)p[i] > 0x7e)
			return 0;
	return 1;
}

static int fail(const char **why, const char *reason)
{
	if (why)
		*why = reason;
	return -1;
}

/* Reads one channel: 21-byte header, then N values of `width` bytes. */
static int get_channel(struct cola_reader *r, struct lmd_channel *c, int width,
                       const char **why)
{
	cola_get_bytes(r, c->content, 5);
	c->content[5] = '\0';
	c->scale = cola_get_f32(r);
	c->offset = cola_get_f32(r);
	c->start_1e4deg = cola_get_i32(r);
	c->step_1e4deg = cola_get_u16(r);
	c->count = cola_get_u16(r);
	if (r->err)
		return fail(why, "short channel header");
	if (!printable(c->content, 5))
		return fail(why, "channel content is not ASCII");
	if (c->count > LMD_MAX_POINTS)
		return fail(why, "too many points in a channel");
	size_t bytes = (size_t)c->count * (size_t)width;
	if (cola_remaining(r) < bytes) {
		r->err = 1;
		return fail(why, "short channel data");
	}
	/* Direct loops once the bounds are known: this is the hot path. */
	const uint8_t *q = r->p + r->pos;
	if (width == 2) {
		for (unsigned i = 0; i < c->count; i++)
			c->data[i] = (uint16_t)((q[2 * i] << 8) | q[2 * i + 1]);
	} else {
		for (unsigned i = 0; i < c->count; i++)
			c->data[i] = q[i];
	}
	r->pos += bytes;
	return 0;
}

/* A block flag is a uint16 that must be 0 or 1; anything else means the
 * telegram is not laid out the way we think. */
static int get_flag(struct cola_reader *r, uint8_t *flag)
{
	uint16_t v = cola_get_u16(r);
	if (r->err || v > 1)
		return -1;
	*flag = (uint8_t)v;
	return 0;
}

/* Length-prefixed string of width 1 or 2 bytes, at most max chars. */
static int get_lstr(struct cola_reader *r, int width, char *dst, size_t max)
{
	size_t n = width == 1 ? cola_get_u8(r) : cola_get_u16(r);
	if (r->err || n > max || cola_remaining(r) < n)
		return -1;
	cola_get_bytes(r, dst, n);
	dst[n] = '\0';
	/* An embedded NUL would not survive a round trip through char[]. */
	if (strlen(dst) != n)
		return -1;
	return 0;
}

/* Parses name/comment/time/event from the current position with the
 * given prefix widths; 0 only when it ends exactly at the end. */
static int get_tail(struct cola_reader r, struct lmd_scan *s, int name_w, int comment_w)
{
	if (get_flag(&r, &s->has_name))
		return -1;
	s->name_len_bytes = 0;
	s->name[0] = '\0';
	if (s->has_name) {
		if (get_lstr(&r, name_w, s->name, LMD_NAME_MAX))
			return -1;
		s->name_len_bytes = (uint8_t)name_w;
	}
	if (get_flag(&r, &s->has_comment))
		return -1;
	s->comment_len_bytes = 0;
	s->comment[0] = '\0';
	if (s->has_comment) {
		if (get_lstr(&r, comment_w, s->comment, LMD_COMMENT_MAX))
			return -1;
		s->comment_len_bytes = (uint8_t)comment_w;
	}
	if (get_flag(&r, &s->has_time))
		return -1;
	memset(&s->time, 0, sizeof s->time);
	if (s->has_time) {
		s->time.year = cola_get_u16(&r);
		s->time.month = cola_get_u8(&r);
		s->time.day = cola_get_u8(&r);
		s->time.hour = cola_get_u8(&r);
		s->time.minute = cola_get_u8(&r);
		s->time.second = cola_get_u8(&r);
		s->time.usec = cola_get_u32(&r);
	}
	if (get_flag(&r, &s->has_event))
		return -1;
	memset(&s->event, 0, sizeof s->event);
	if (s->has_event) {
		cola_get_bytes(&r, s->event.type, 4);
		s->event.type[4] = '\0';
		s->event.encoder_position = cola_get_u32(&r);
		s->event.time_us = cola_get_u32(&r);
		s->event.angle_1e4deg = cola_get_i32(&r);
		if (!printable(s->event.type, 4))
			return -1;
	}
	if (r.err || cola_remaining(&r) != 0)
		return -1;
	return 0;
}

int lmd_decode(const uint8_t *payload, size_t len, struct lmd_scan *s, const char **why)
{
	struct cola_reader r;

	/* Header and optional blocks are cleared; channel data arrays are
	 * not (only data[0..count-1] is defined). */
	memset(s, 0, offsetof(struct lmd_scan, ch16));
	s->n_ch16 = 0;
	s->n_ch8 = 0;
	memset(&s->has_position, 0, sizeof *s - offsetof(struct lmd_scan, has_position));

	if (len < LMD_PREFIX_LEN)
		return fail(why, "short telegram");
	if (memcmp(payload, PREFIX_SSN, LMD_PREFIX_LEN) == 0)
		s->is_poll_answer = 0;
	else if (memcmp(payload, PREFIX_SRA, LMD_PREFIX_LEN) == 0)
		s->is_poll_answer = 1;
	else
		return fail(why, "not an LMDscandata telegram");

	cola_reader_init(&r, payload + LMD_PREFIX_LEN, len - LMD_PREFIX_LEN);
	s->version = cola_get_u16(&r);
	s->device_number = cola_get_u16(&r);
	s->serial_number = cola_get_u32(&r);
	cola_get_bytes(&r, s->device_status, 2);
	s->telegram_counter = cola_get_u16(&r);
	s->scan_counter = cola_get_u16(&r);
	s->gen_tick_us = cola_get_u32(&r);
	s->tx_tick_us = cola_get_u32(&r);
	cola_get_bytes(&r, s->inputs, 2);
	cola_get_bytes(&r, s->outputs, 2);
	s->reserved = cola_get_u16(&r);
	s->scan_freq_hz100 = cola_get_u32(&r);
	s->meas_freq_100hz = cola_get_u32(&r);
	uint16_t n_enc = cola_get_u16(&r);
	if (r.err)
		return fail(why, "short header");
	if (n_enc > LMD_MAX_ENCODERS)
		return fail(why, "too many encoders");
	s->n_encoders = n_enc;
	for (unsigned i = 0; i < n_enc; i++) {
		s->encoder[i].position_ticks = cola_get_u32(&r);
		s->encoder[i].speed_ticks_per_mm = cola_get_u16(&r);
	}
	if (r.err)
		return fail(why, "short encoder block");

	uint16_t n16 = cola_get_u16(&r);
	if (r.err)
		return fail(why, "short 16-bit channel count");
	if (n16 > LMD_MAX_CH16)
		return fail(why, "too many 16-bit channels");
	for (unsigned i = 0; i < n16; i++) {
		if (get_channel(&r, &s->ch16[i], 2, why))
			return -1;
		s->n_ch16 = (uint16_t)(i + 1);
	}
	uint16_t n8 = cola_get_u16(&r);
	if (r.err)
		return fail(why, "short 8-bit channel count");
	if (n8 > LMD_MAX_CH8)
		return fail(why, "too many 8-bit channels");
	for (unsigned i = 0; i < n8; i++) {
		if (get_channel(&r, &s->ch8[i], 1, why))
			return -1;
		s->n_ch8 = (uint16_t)(i + 1);
	}

	if (get_flag(&r, &s->has_position))
		return fail(why, "bad or missing position flag");
	if (s->has_position) {
		s->position.x = cola_get_f32(&r);
		s->position.y = cola_get_f32(&r);
		s->position.z = cola_get_f32(&r);
		s->position.rot_x = cola_get_f32(&r);
		s->position.rot_y = cola_get_f32(&r);
		s->position.rot_z = cola_get_f32(&r);
		s->position.rot_type = cola_get_u8(&r);
		if (r.err)
			return fail(why, "short position block");
	}

	/* Name and comment prefixes are uint8 or uint16 (docs/cola-b.md §7):
	 * keep the first reading that ends exactly at LEN, uint8 first. */
	static const int widths[4][2] = { { 1, 1 }, { 1, 2 }, { 2, 1 }, { 2, 2 } };
	for (unsigned k = 0; k < 4; k++)
		if (get_tail(r, s, widths[k][0], widths[k][1]) == 0)
			return 0;
	/* Leave no half-parsed optional block behind. */
	memset(&s->has_name, 0, sizeof *s - offsetof(struct lmd_scan, has_name));
	return fail(why, "optional blocks do not end at the telegram length");
}

static int put_channel(struct cola_writer *w, const struct lmd_channel *c, int width)
{
	if (c->count > LMD_MAX_POINTS)
		return -1;
	char content[5] = { 0 };
	memcpy(content, c->content, strnlen(c->content, 5));
	cola_put_bytes(w, content, 5);
	cola_put_f32(w, c->scale);
	cola_put_f32(w, c->offset);
	cola_put_i32(w, c->start_1e4deg);
	cola_put_u16(w, c->step_1e4deg);
	cola_put_u16(w, c->count);
	size_t bytes = (size_t)c->count * (size_t)width;
	if (w->err || w->cap - w->pos < bytes) {
		w->err = 1;
		return -1;
	}
	uint8_t *q = w->p + w->pos;
	if (width == 2) {
		for (unsigned i = 0; i < c->count; i++) {
			q[2 * i] = (uint8_t)(c->data[i] >> 8);
			q[2 * i + 1] = (uint8_t)c->data[i];
		}
	} else {
		for (unsigned i = 0; i < c->count; i++) {
			if (c->data[i] > 0xff)
				return -1;   /* would be silently truncated */
			q[i] = (uint8_t)c->data[i];
		}
	}
	w->pos += bytes;
	return 0;
}

static int put_lstr(struct cola_writer *w, int width, const char *str, size_t max)
{
	size_t n = strnlen(str, max + 1);
	if (n > max)
		return -1;
	if (width == 2)
		cola_put_u16(w, (uint16_t)n);
	else
		cola_put_u8(w, (uint8_t)n);
	cola_put_bytes(w, str, n);
	return 0;
}

ssize_t lmd_encode(const struct lmd_scan *s, uint8_t *payload, size_t cap)
{
	struct cola_writer w;

	if (s->n_encoders > LMD_MAX_ENCODERS || s->n_ch16 > LMD_MAX_CH16 ||
	    s->n_ch8 > LMD_MAX_CH8)
		return -1;
	cola_writer_init(&w, payload, cap);
	cola_put_str(&w, s->is_poll_answer ? PREFIX_SRA : PREFIX_SSN);
	cola_put_u16(&w, s->version);
	cola_put_u16(&w, s->device_number);
	cola_put_u32(&w, s->serial_number);
	cola_put_bytes(&w, s->device_status, 2);
	cola_put_u16(&w, s->telegram_counter);
	cola_put_u16(&w, s->scan_counter);
	cola_put_u32(&w, s->gen_tick_us);
	cola_put_u32(&w, s->tx_tick_us);
	cola_put_bytes(&w, s->inputs, 2);
	cola_put_bytes(&w, s->outputs, 2);
	cola_put_u16(&w, s->reserved);
	cola_put_u32(&w, s->scan_freq_hz100);
	cola_put_u32(&w, s->meas_freq_100hz);
	cola_put_u16(&w, s->n_encoders);
	for (unsigned i = 0; i < s->n_encoders; i++) {
		cola_put_u32(&w, s->encoder[i].position_ticks);
		cola_put_u16(&w, s->encoder[i].speed_ticks_per_mm);
	}
	cola_put_u16(&w, s->n_ch16);
	for (unsigned i = 0; i < s->n_ch16; i++)
		if (put_channel(&w, &s->ch16[i], 2))
			return -1;
	cola_put_u16(&w, s->n_ch8);
	for (unsigned i = 0; i < s->n_ch8; i++)
		if (put_channel(&w, &s->ch8[i], 1))
			return -1;

	cola_put_u16(&w, s->has_position ? 1 : 0);
	if (s->has_position) {
		cola_put_f32(&w, s->position.x);
		cola_put_f32(&w, s->position.y);
		cola_put_f32(&w, s->position.z);
		cola_put_f32(&w, s->position.rot_x);
		cola_put_f32(&w, s->position.rot_y);
		cola_put_f32(&w, s->position.rot_z);
		cola_put_u8(&w, s->position.rot_type);
	}
	/* Prefix width: 2 means uint16, anything else uint8 (what the
	 * decoder tries first). */
	cola_put_u16(&w, s->has_name ? 1 : 0);
	if (s->has_name && put_lstr(&w, s->name_len_bytes == 2 ? 2 : 1, s->name, LMD_NAME_MAX))
		return -1;
	cola_put_u16(&w, s->has_comment ? 1 : 0);
	if (s->has_comment &&
	    put_lstr(&w, s->comment_len_bytes == 2 ? 2 : 1, s->comment, LMD_COMMENT_MAX))
		return -1;
	cola_put_u16(&w, s->has_time ? 1 : 0);
	if (s->has_time) {
		cola_put_u16(&w, s->time.year);
		cola_put_u8(&w, s->time.month);
		cola_put_u8(&w, s->time.day);
		cola_put_u8(&w, s->time.hour);
		cola_put_u8(&w, s->time.minute);
		cola_put_u8(&w, s->time.second);
		cola_put_u32(&w, s->time.usec);
	}
	cola_put_u16(&w, s->has_event ? 1 : 0);
	if (s->has_event) {
		char type[4] = { 0 };
		memcpy(type, s->event.type, strnlen(s->event.type, 4));
		cola_put_bytes(&w, type, 4);
		cola_put_u32(&w, s->event.encoder_position);
		cola_put_u32(&w, s->event.time_us);
		cola_put_i32(&w, s->event.angle_1e4deg);
	}
	if (w.err)
		return -1;
	return (ssize_t)w.pos;
}

const struct lmd_channel *lmd_channel(const struct lmd_scan *s, const char *content)
{
	for (unsigned i = 0; i < s->n_ch16 && i < LMD_MAX_CH16; i++)
		if (strcmp(s->ch16[i].content, content) == 0)
			return &s->ch16[i];
	for (unsigned i = 0; i < s->n_ch8 && i < LMD_MAX_CH8; i++)
		if (strcmp(s->ch8[i].content, content) == 0)
			return &s->ch8[i];
	return NULL;
}

double lmd_angle_deg(const struct lmd_channel *c, unsigned i)
{
	return ((double)c->start_1e4deg + (double)i * (double)c->step_1e4deg) * 1e-4;
}
