/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cola.c — CoLa-B framing, the streaming deframer, the bounds-checked
 * big-endian reader/writer, SOPAS request builders and answer parsing.
 *
 * Everything here is a pure function over caller-owned memory: no I/O,
 * no malloc, no global state.  Wire format: docs/cola-b.md §1 and §2.
 * The scan telegram itself lives in lmd.c.
 */
#include "cola.h"

#include <string.h>

/* ---- framing ------------------------------------------------------------ */

uint8_t cola_checksum(const uint8_t *payload, size_t len)
{
	/* XOR eight bytes at a time, then fold: every frame is checked, and
	 * a 3.5 kB scan is most of what the daemon reads. */
	uint64_t w = 0;
	size_t i = 0;
	for (; i + 8 <= len; i += 8) {
		uint64_t v;
		memcpy(&v, payload + i, sizeof v);
		w ^= v;
	}
	w ^= w >> 32;
	w ^= w >> 16;
	w ^= w >> 8;
	uint8_t x = (uint8_t)w;
	for (; i < len; i++)
		x ^= payload[i];
	return x;
}

static void be32_store(uint8_t *p, uint32_t v)
{
	p[0] = (uint8_t)(v >> 24);
	p[1] = (uint8_t)(v >> 16);
	p[2] = (uint8_t)(v >> 8);
	p[3] = (uint8_t)v;
}

static uint32_t be32_load(const uint8_t *p)
{
	return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) |
	       ((uint32_t)p[2] << 8) | (uint32_t)p[3];
}

ssize_t cola_frame_encode(uint8_t *out, size_t out_cap,
                          const uint8_t *payload, size_t len)
{
	if (len == 0 || len > COLA_MAX_PAYLOAD || out_cap < len + COLA_OVERHEAD)
		return -1;
	/* Payload first, with memmove: a caller may build it in place at
	 * out + 8 (the request builders do) or anywhere else inside out. */
	uint8_t x = cola_checksum(payload, len);
	memmove(out + COLA_HEADER_LEN, payload, len);
	memset(out, COLA_STX_BYTE, 4);
	be32_store(out + 4, (uint32_t)len);
	out[COLA_HEADER_LEN + len] = x;
	return (ssize_t)(len + COLA_OVERHEAD);
}

/* ---- streaming deframer ------------------------------------------------
 *
 * Every 02 02 02 02 is only a candidate.  It is accepted when LEN is in
 * 1..COLA_MAX_PAYLOAD, the payload looks like a SOPAS telegram ("s" + two
 * capitals + space, or "sFA") and the XOR matches.  Any rejection skips
 * exactly one byte, so a false STX can never swallow the good frame that
 * follows it.  The payload prefix is checked as soon as its bytes arrive,
 * before the whole frame is buffered, so most false candidates are thrown
 * out at once instead of stalling the stream.
 *
 * Trade-off: a false STX followed by a plausible LEN and a plausible
 * payload prefix makes the deframer wait until LEN + 9 bytes are buffered
 * before the XOR can reject it; good frames behind it are delayed (never
 * lost) by at most COLA_MAX_FRAME bytes of stream.  The length cap is what
 * bounds that wait; the buffer holds two maximal frames so the wait can
 * always complete.
 */

void cola_deframer_init(struct cola_deframer *d)
{
	d->len = 0;
	d->consumed = 0;
	d->frames = 0;
	d->skipped_bytes = 0;
	d->bad_checksum = 0;
	d->bad_length = 0;
	d->bad_payload = 0;
}

size_t cola_deframer_feed(struct cola_deframer *d, const uint8_t *p, size_t n)
{
	size_t cap = sizeof d->buf;

	if (d->consumed == d->len) {
		d->consumed = 0;
		d->len = 0;
	} else if (cap - d->len < n && d->consumed > 0) {
		memmove(d->buf, d->buf + d->consumed, d->len - d->consumed);
		d->len -= d->consumed;
		d->consumed = 0;
	}
	size_t room = cap - d->len;
	size_t take = n < room ? n : room;
	if (take > 0)
		memcpy(d->buf + d->len, p, take);
	d->len += take;
	return take;
}

static int is_upper(uint8_t c)
{
	return c >= 'A' && c <= 'Z';
}

/* Checks the first `have` bytes (of len) of a candidate payload.  Returns
 * 1 if they can still start a SOPAS telegram ("s" + two capitals + space,
 * or "sFA" + code), 0 if not.  Every telegram has at least 4 bytes. */
static int payload_prefix_ok(const uint8_t *p, size_t have, uint32_t len)
{
	if (len < 4)
		return 0;
	if (have > 0 && p[0] != 's')
		return 0;
	if (have > 1 && !is_upper(p[1]))
		return 0;
	if (have > 2 && !is_upper(p[2]))
		return 0;
	if (have > 3 && p[3] != ' ' && !(p[1] == 'F' && p[2] == 'A'))
		return 0;
	return 1;
}

int cola_deframer_next(struct cola_deframer *d, const uint8_t **payload, size_t *len)
{
	for (;;) {
		size_t avail = d->len - d->consumed;
		uint8_t *c = d->buf + d->consumed;

		if (avail == 0)
			return 0;
		if (c[0] != COLA_STX_BYTE) {
			/* Garbage: jump to the next possible STX in one go. */
			uint8_t *stx = memchr(c, COLA_STX_BYTE, avail);
			size_t skip = stx ? (size_t)(stx - c) : avail;
			d->consumed += skip;
			d->skipped_bytes += skip;
			continue;
		}
		/* Every byte of the 4-byte start that we have must be 0x02;
		 * a trailing partial 02 02 02 is kept for the next feed. */
		size_t chk = avail < 4 ? avail : 4;
		size_t k = 1;
		while (k < chk && c[k] == COLA_STX_BYTE)
			k++;
		if (k < chk) {
			d->consumed++;
			d->skipped_bytes++;
			continue;
		}
		if (avail < COLA_HEADER_LEN)
			return 0;

		uint32_t plen = be32_load(c + 4);
		if (plen == 0 || plen > COLA_MAX_PAYLOAD) {
			d->bad_length++;
			d->consumed++;
			d->skipped_bytes++;
			continue;
		}
		size_t have = avail - COLA_HEADER_LEN;
		if (have > plen)
			have = plen;
		if (!payload_prefix_ok(c + COLA_HEADER_LEN, have, plen)) {
			d->bad_payload++;
			d->consumed++;
			d->skipped_bytes++;
			continue;
		}
		size_t flen = (size_t)plen + COLA_OVERHEAD;
		if (avail < flen)
			return 0;
		if (cola_checksum(c + COLA_HEADER_LEN, plen) != c[COLA_HEADER_LEN + plen]) {
			d->bad_checksum++;
			d->consumed++;
			d->skipped_bytes++;
			continue;
		}
		*payload = c + COLA_HEADER_LEN;
		*len = plen;
		d->consumed += flen;
		d->frames++;
		return 1;
	}
}

size_t cola_deframer_pending(const struct cola_deframer *d)
{
	return d->len - d->consumed;
}

/* ---- reader ------------------------------------------------------------- */

void cola_reader_init(struct cola_reader *r, const uint8_t *p, size_t len)
{
	r->p = p;
	r->len = len;
	r->pos = 0;
	r->err = 0;
}

/* Returns a pointer to n readable bytes and advances, or NULL (sticky). */
static const uint8_t *take(struct cola_reader *r, size_t n)
{
	if (r->err || r->len - r->pos < n) {
		r->err = 1;
		return NULL;
	}
	const uint8_t *q = r->p + r->pos;
	r->pos += n;
	return q;
}

uint8_t cola_get_u8(struct cola_reader *r)
{
	const uint8_t *q = take(r, 1);
	return q ? q[0] : 0;
}

uint16_t cola_get_u16(struct cola_reader *r)
{
	const uint8_t *q = take(r, 2);
	return q ? (uint16_t)((q[0] << 8) | q[1]) : 0;
}

uint32_t cola_get_u32(struct cola_reader *r)
{
	const uint8_t *q = take(r, 4);
	return q ? be32_load(q) : 0;
}

int16_t cola_get_i16(struct cola_reader *r)
{
	return (int16_t)cola_get_u16(r);
}

int32_t cola_get_i32(struct cola_reader *r)
{
	return (int32_t)cola_get_u32(r);
}

float cola_get_f32(struct cola_reader *r)
{
	uint32_t u = cola_get_u32(r);
	float f;
	memcpy(&f, &u, sizeof f);
	return f;
}

void cola_get_bytes(struct cola_reader *r, void *dst, size_t n)
{
	const uint8_t *q = take(r, n);
	if (q)
		memcpy(dst, q, n);
	else if (n > 0)
		memset(dst, 0, n);
}

void cola_skip(struct cola_reader *r, size_t n)
{
	(void)take(r, n);
}

size_t cola_remaining(const struct cola_reader *r)
{
	return r->err ? 0 : r->len - r->pos;
}

/* ---- writer ------------------------------------------------------------- */

void cola_writer_init(struct cola_writer *w, uint8_t *p, size_t cap)
{
	w->p = p;
	w->cap = cap;
	w->pos = 0;
	w->err = 0;
}

/* Returns room for n bytes and advances, or NULL (sticky: nothing is
 * written once a put has failed, so the output never holds a torn field). */
static uint8_t *put(struct cola_writer *w, size_t n)
{
	if (w->err || w->cap - w->pos < n) {
		w->err = 1;
		return NULL;
	}
	uint8_t *q = w->p + w->pos;
	w->pos += n;
	return q;
}

void cola_put_u8(struct cola_writer *w, uint8_t v)
{
	uint8_t *q = put(w, 1);
	if (q)
		q[0] = v;
}

void cola_put_u16(struct cola_writer *w, uint16_t v)
{
	uint8_t *q = put(w, 2);
	if (q) {
		q[0] = (uint8_t)(v >> 8);
		q[1] = (uint8_t)v;
	}
}

void cola_put_u32(struct cola_writer *w, uint32_t v)
{
	uint8_t *q = put(w, 4);
	if (q)
		be32_store(q, v);
}

void cola_put_i16(struct cola_writer *w, int16_t v)
{
	cola_put_u16(w, (uint16_t)v);
}

void cola_put_i32(struct cola_writer *w, int32_t v)
{
	cola_put_u32(w, (uint32_t)v);
}

void cola_put_f32(struct cola_writer *w, float v)
{
	uint32_t u;
	memcpy(&u, &v, sizeof u);
	cola_put_u32(w, u);
}

void cola_put_bytes(struct cola_writer *w, const void *src, size_t n)
{
	uint8_t *q = put(w, n);
	if (q && n > 0)
		memcpy(q, src, n);
}

void cola_put_str(struct cola_writer *w, const char *s)
{
	cola_put_bytes(w, s, strlen(s));
}

int cola_get_flexstr(struct cola_reader *r, char *dst, size_t dst_cap)
{
	uint16_t n = cola_get_u16(r);
	if (r->err || cola_remaining(r) < n) {
		r->err = 1;
		if (dst_cap > 0)
			dst[0] = '\0';
		return -1;
	}
	const uint8_t *q = take(r, n);
	if (dst_cap > 0) {
		size_t keep = n < dst_cap - 1 ? n : dst_cap - 1;
		memcpy(dst, q, keep);
		dst[keep] = '\0';
	}
	return 2 + n;
}

void cola_put_flexstr(struct cola_writer *w, const char *s)
{
	size_t n = strlen(s);
	if (n > UINT16_MAX) {
		w->err = 1;
		return;
	}
	cola_put_u16(w, (uint16_t)n);
	cola_put_bytes(w, s, n);
}

/* ---- messages ----------------------------------------------------------- */

static const char *const kind_names[] = {
	[COLA_UNKNOWN] = "???",
	[COLA_SRN] = "sRN", [COLA_SWN] = "sWN", [COLA_SMN] = "sMN", [COLA_SEN] = "sEN",
	[COLA_SRA] = "sRA", [COLA_SWA] = "sWA", [COLA_SAN] = "sAN", [COLA_SMA] = "sMA",
	[COLA_SEA] = "sEA", [COLA_SSN] = "sSN", [COLA_SFA] = "sFA",
};
#define N_KINDS (sizeof kind_names / sizeof kind_names[0])

const char *cola_kind_str(enum cola_kind k)
{
	if ((unsigned)k >= N_KINDS || !kind_names[k])
		return "???";
	return kind_names[k];
}

static enum cola_kind kind_of(const uint8_t *p)
{
	for (unsigned k = 1; k < N_KINDS; k++)
		if (memcmp(p, kind_names[k], 3) == 0)
			return (enum cola_kind)k;
	return COLA_UNKNOWN;
}

int cola_parse(const uint8_t *payload, size_t len, struct cola_msg *m)
{
	m->kind = COLA_UNKNOWN;
	m->name[0] = '\0';
	m->args = payload;
	m->args_len = 0;
	m->error_code = 0;
	if (len < 3)
		return -1;
	enum cola_kind k = kind_of(payload);
	if (k == COLA_UNKNOWN)
		return -1;
	if (k == COLA_SFA) {
		/* "sFA" + uint16, no space, no name (docs/cola-b.md §2.1).
		 * args points at the code so a logger can dump it raw. */
		if (len < 5)
			return -1;
		m->kind = k;
		m->error_code = (uint16_t)((payload[3] << 8) | payload[4]);
		m->args = payload + 3;
		m->args_len = len - 3;
		return 0;
	}
	if (len < 5 || payload[3] != ' ')
		return -1;
	size_t i = 4;
	while (i < len && payload[i] != ' ') {
		/* A SOPAS name is printable ASCII; anything else means the
		 * telegram is not what it claims to be. */
		if (payload[i] < 0x21 || payload[i] > 0x7e)
			return -1;
		i++;
	}
	size_t nlen = i - 4;
	if (nlen == 0 || nlen > COLA_NAME_MAX)
		return -1;
	m->kind = k;
	memcpy(m->name, payload + 4, nlen);
	m->name[nlen] = '\0';
	if (i < len) {
		m->args = payload + i + 1;
		m->args_len = len - i - 1;
	} else {
		m->args = payload + len;
		m->args_len = 0;
	}
	return 0;
}

const char *cola_error_name(uint16_t code)
{
	static const char *const names[] = {
		"Sopas_Ok",
		"METHODIN_ACCESSDENIED",
		"METHODIN_UNKNOWNINDEX",
		"VARIABLE_UNKNOWNINDEX",
		"LOCALCONDITIONFAILED",
		"INVALID_DATA",
		"UNKNOWN_ERROR",
		"BUFFER_OVERFLOW",
		"BUFFER_UNDERFLOW",
		"ERROR_UNKNOWN_TYPE",
		"VARIABLE_WRITE_ACCESSDENIED",
		"UNKNOWN_CMD_FOR_NAMESERVER",
		"UNKNOWN_COLA_COMMAND",
		"METHODIN_SERVER_BUSY",
		"FLEX_OUT_OF_BOUNDS",
		"EVENTREG_UNKNOWNINDEX",
		"COLA_A_VALUE_OVERFLOW",
		"COLA_A_INVALID_CHARACTER",
		"OSAI_NO_MESSAGE",
		"OSAI_NO_ANSWER_MESSAGE",
		"INTERNAL",
		"HubAddressCorrupted",
		"HubAddressDecoding",
		"HubAddressAddressExceeded",
		"HubAddressBlankExpected",
		"AsyncMethodsAreSuppressed",
	};
	if (code < sizeof names / sizeof names[0])
		return names[code];
	if (code == 32)
		return "ComplexArraysNotSupported";
	return "unknown";
}

const char *cola_scancfg_status_name(uint8_t status)
{
	static const char *const names[] = {
		"ok",
		"invalid frequency",
		"invalid angular resolution",
		"invalid frequency and angular resolution",
		"invalid scan area",
		"other error",
	};
	if (status < sizeof names / sizeof names[0])
		return names[status];
	return "unknown";
}

/* ---- request builders --------------------------------------------------
 * Each builder writes the payload at out + 8 and then frames it in place;
 * cola_frame_encode copies with memmove, so the overlap is harmless. */

static void req_begin(struct cola_writer *w, uint8_t *out, size_t cap)
{
	if (cap < COLA_OVERHEAD) {
		cola_writer_init(w, out, 0);
		w->err = 1;
		return;
	}
	/* Reserve the header in front and the XOR byte behind. */
	cola_writer_init(w, out + COLA_HEADER_LEN, cap - COLA_OVERHEAD);
}

static ssize_t req_end(struct cola_writer *w, uint8_t *out, size_t cap)
{
	if (w->err || w->pos == 0)
		return -1;
	return cola_frame_encode(out, cap, out + COLA_HEADER_LEN, w->pos);
}

ssize_t cola_req_set_access_mode(uint8_t *out, size_t cap, int8_t level, uint32_t hash)
{
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sMN SetAccessMode ");
	cola_put_u8(&w, (uint8_t)level);
	cola_put_u32(&w, hash);
	return req_end(&w, out, cap);
}

ssize_t cola_req_set_host_cola(uint8_t *out, size_t cap, uint8_t cola_b)
{
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sWN EIHstCola ");
	cola_put_u8(&w, cola_b);
	return req_end(&w, out, cap);
}

/* A name is sent verbatim; reject what could not be a SOPAS name so a
 * caller's bug cannot put a malformed telegram on the wire. */
static int name_ok(const char *name)
{
	size_t n = strlen(name);
	if (n == 0 || n > COLA_NAME_MAX)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((unsigned char)name[i] < 0x21 || (unsigned char)name[i] > 0x7e)
			return 0;
	return 1;
}

static ssize_t req_noarg(uint8_t *out, size_t cap, const char *type, const char *name)
{
	if (!name_ok(name))
		return -1;
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, type);
	cola_put_u8(&w, ' ');
	cola_put_str(&w, name);
	return req_end(&w, out, cap);
}

ssize_t cola_req_read(uint8_t *out, size_t cap, const char *name)
{
	return req_noarg(out, cap, "sRN", name);
}

ssize_t cola_req_method(uint8_t *out, size_t cap, const char *name)
{
	return req_noarg(out, cap, "sMN", name);
}

void cola_put_scancfg(struct cola_writer *w, const struct cola_scancfg *c)
{
	if (c->n_sectors > COLA_MAX_SECTORS) {
		w->err = 1;
		return;
	}
	cola_put_u32(w, c->freq_hz100);
	cola_put_u16(w, c->n_sectors);
	for (unsigned i = 0; i < c->n_sectors; i++) {
		cola_put_u32(w, c->sector[i].resolution_1e4deg);
		cola_put_i32(w, c->sector[i].start_1e4deg);
		cola_put_i32(w, c->sector[i].stop_1e4deg);
	}
}

ssize_t cola_req_set_scancfg(uint8_t *out, size_t cap, const struct cola_scancfg *c)
{
	if (c->n_sectors == 0 || c->n_sectors > COLA_MAX_SECTORS)
		return -1;
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sMN mLMPsetscancfg ");
	cola_put_scancfg(&w, c);
	return req_end(&w, out, cap);
}

ssize_t cola_req_set_output_range(uint8_t *out, size_t cap, const struct cola_sector *s)
{
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sWN LMPoutputRange ");
	cola_put_u16(&w, 1);
	cola_put_u32(&w, s->resolution_1e4deg);
	cola_put_i32(&w, s->start_1e4deg);
	cola_put_i32(&w, s->stop_1e4deg);
	return req_end(&w, out, cap);
}

void cola_put_scandatacfg(struct cola_writer *w, const struct cola_scandatacfg *c)
{
	/* The two 16-bit selectors go low byte first ("01 00" = DIST1,
	 * encoder "01 00" = channel 1; docs/cola-b.md §2.2); the interval is a
	 * normal big-endian uint16. */
	cola_put_u8(w, c->channel_mask);
	cola_put_u8(w, 0);
	cola_put_u8(w, c->remission);
	cola_put_u8(w, c->resolution);
	cola_put_u8(w, c->unit);
	cola_put_u8(w, (uint8_t)(c->encoder & 0xff));
	cola_put_u8(w, (uint8_t)(c->encoder >> 8));
	cola_put_u8(w, c->position);
	cola_put_u8(w, c->name);
	cola_put_u8(w, c->comment);
	cola_put_u8(w, c->time);
	cola_put_u16(w, c->output_interval);
}

ssize_t cola_req_set_scandatacfg(uint8_t *out, size_t cap, const struct cola_scandatacfg *c)
{
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sWN LMDscandatacfg ");
	cola_put_scandatacfg(&w, c);
	return req_end(&w, out, cap);
}

ssize_t cola_req_set_echo_filter(uint8_t *out, size_t cap, uint8_t mode)
{
	if (mode > 2)
		return -1;
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sWN FREchoFilter ");
	cola_put_u8(&w, mode);
	return req_end(&w, out, cap);
}

ssize_t cola_req_subscribe(uint8_t *out, size_t cap, const char *name, int on)
{
	if (!name_ok(name))
		return -1;
	struct cola_writer w;
	req_begin(&w, out, cap);
	cola_put_str(&w, "sEN ");
	cola_put_str(&w, name);
	cola_put_u8(&w, ' ');
	cola_put_u8(&w, on ? 1 : 0);
	return req_end(&w, out, cap);
}

ssize_t cola_req_scandata_events(uint8_t *out, size_t cap, int on)
{
	return cola_req_subscribe(out, cap, "LMDscandata", on);
}

/* ---- answer argument parsers ------------------------------------------
 * Each requires the arguments to be consumed exactly: a length that does
 * not match the layout means we misread the telegram. */

int cola_parse_scancfg(const uint8_t *args, size_t len, uint8_t *status,
                       struct cola_scancfg *c)
{
	struct cola_reader r;
	cola_reader_init(&r, args, len);
	if (status)
		*status = cola_get_u8(&r);
	c->freq_hz100 = cola_get_u32(&r);
	c->n_sectors = cola_get_u16(&r);
	if (r.err || c->n_sectors > COLA_MAX_SECTORS) {
		c->n_sectors = 0;
		return -1;
	}
	for (unsigned i = 0; i < c->n_sectors; i++) {
		c->sector[i].resolution_1e4deg = cola_get_u32(&r);
		c->sector[i].start_1e4deg = cola_get_i32(&r);
		c->sector[i].stop_1e4deg = cola_get_i32(&r);
	}
	if (r.err || cola_remaining(&r) != 0)
		return -1;
	return 0;
}

int cola_parse_output_range(const uint8_t *args, size_t len, struct cola_sector *s)
{
	struct cola_reader r;
	cola_reader_init(&r, args, len);
	uint16_t n = cola_get_u16(&r);
	s->resolution_1e4deg = cola_get_u32(&r);
	s->start_1e4deg = cola_get_i32(&r);
	s->stop_1e4deg = cola_get_i32(&r);
	if (r.err || n != 1 || cola_remaining(&r) != 0)
		return -1;
	return 0;
}

int cola_parse_scandatacfg(const uint8_t *args, size_t len, struct cola_scandatacfg *c)
{
	if (len != 13)
		return -1;
	c->channel_mask = args[0];
	/* args[1] is the high byte of the channel selector, always 0 on
	 * LMS5xx (at most 5 echoes). */
	c->remission = args[2];
	c->resolution = args[3];
	c->unit = args[4];
	c->encoder = (uint16_t)(args[5] | (args[6] << 8));
	c->position = args[7];
	c->name = args[8];
	c->comment = args[9];
	c->time = args[10];
	c->output_interval = (uint16_t)((args[11] << 8) | args[12]);
	return 0;
}
