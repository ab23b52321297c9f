/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cola.h — CoLa-B (binary SOPAS) framing, big-endian reading/writing,
 * request builders and answer parsing for SICK LMS5xx scanners.
 *
 * Pure functions: no I/O, no malloc.  Every function is total over its
 * input: malformed bytes give an error return, never a crash.
 * The wire format is docs docs/cola-b.md §1 (framing) and §2 (commands).
 */
#ifndef LMSCAL_COLA_H
#define LMSCAL_COLA_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#define COLA_STX_BYTE     0x02
#define COLA_HEADER_LEN   8u    /* 02 02 02 02 + uint32 LEN */
#define COLA_OVERHEAD     9u    /* header + XOR byte */
/* Largest payload accepted.  The biggest plausible LMS5xx scan (5 echoes
 * + 5 RSSI channels) is about 17.5 kB (docs/cola-b.md §1.2); 64 KiB leaves
 * room and bounds the deframer's buffer. */
#define COLA_MAX_PAYLOAD  65536u
#define COLA_MAX_FRAME    (COLA_MAX_PAYLOAD + COLA_OVERHEAD)
#define COLA_NAME_MAX     32    /* longest SOPAS name we keep, without NUL */

/* XOR of the payload bytes (the header is not included). */
uint8_t cola_checksum(const uint8_t *payload, size_t len);

/* Wraps payload into a frame in out; returns the frame length or -1 when
 * out_cap is too small or len is 0 or above COLA_MAX_PAYLOAD. */
ssize_t cola_frame_encode(uint8_t *out, size_t out_cap,
                          const uint8_t *payload, size_t len);

/* ---- streaming deframer ------------------------------------------------ */

struct cola_deframer {
	uint8_t  buf[2 * COLA_MAX_FRAME]; /* room for one frame plus a tail */
	size_t   len;           /* bytes buffered */
	size_t   consumed;      /* bytes of buf already handed out / skipped */
	uint64_t frames;        /* good frames yielded */
	uint64_t skipped_bytes; /* bytes skipped while resynchronising */
	uint64_t bad_checksum;  /* candidates rejected for the XOR */
	uint64_t bad_length;    /* candidates rejected for LEN 0 or > cap */
	uint64_t bad_payload;   /* candidates whose payload is not "sXX " / "sFA" */
};

void cola_deframer_init(struct cola_deframer *d);
/* Appends up to n bytes; returns how many were taken (fewer when the
 * buffer is full: drain with cola_deframer_next, then feed the rest). */
size_t cola_deframer_feed(struct cola_deframer *d, const uint8_t *p, size_t n);
/* Yields the next complete, verified frame's payload.  Returns 1 and sets
 * *payload and *len (valid until the next feed or next call), 0 when more
 * bytes are needed.  Rejected candidates are skipped one byte at a time. */
int cola_deframer_next(struct cola_deframer *d, const uint8_t **payload, size_t *len);
/* Bytes buffered but not yet yielded or skipped (an incomplete tail). */
size_t cola_deframer_pending(const struct cola_deframer *d);

/* ---- bounds-checked big-endian reader / writer ------------------------- */

/* Sticky error: once a read runs past the end, err is set, every further
 * read returns 0 and the position no longer moves. */
struct cola_reader {
	const uint8_t *p;
	size_t len, pos;
	int err;
};
void     cola_reader_init(struct cola_reader *r, const uint8_t *p, size_t len);
uint8_t  cola_get_u8(struct cola_reader *r);
uint16_t cola_get_u16(struct cola_reader *r);
uint32_t cola_get_u32(struct cola_reader *r);
int16_t  cola_get_i16(struct cola_reader *r);
int32_t  cola_get_i32(struct cola_reader *r);
float    cola_get_f32(struct cola_reader *r);
/* Copies n bytes (or zeros them and sets err when fewer remain). */
void     cola_get_bytes(struct cola_reader *r, void *dst, size_t n);
void     cola_skip(struct cola_reader *r, size_t n);
size_t   cola_remaining(const struct cola_reader *r);

struct cola_writer {
	uint8_t *p;
	size_t cap, pos;
	int err;                 /* set when a put did not fit */
};
void cola_writer_init(struct cola_writer *w, uint8_t *p, size_t cap);
void cola_put_u8(struct cola_writer *w, uint8_t v);
void cola_put_u16(struct cola_writer *w, uint16_t v);
void cola_put_u32(struct cola_writer *w, uint32_t v);
void cola_put_i16(struct cola_writer *w, int16_t v);
void cola_put_i32(struct cola_writer *w, int32_t v);
void cola_put_f32(struct cola_writer *w, float v);
void cola_put_bytes(struct cola_writer *w, const void *src, size_t n);
void cola_put_str(struct cola_writer *w, const char *s);   /* raw ASCII, no length */

/* ---- messages ---------------------------------------------------------- */

enum cola_kind {
	COLA_UNKNOWN = 0,
	/* host -> device */
	COLA_SRN, COLA_SWN, COLA_SMN, COLA_SEN,
	/* device -> host */
	COLA_SRA, COLA_SWA, COLA_SAN, COLA_SMA, COLA_SEA, COLA_SSN, COLA_SFA,
};

struct cola_msg {
	enum cola_kind kind;
	char name[COLA_NAME_MAX + 1];   /* "" for sFA */
	const uint8_t *args;            /* points into the payload */
	size_t args_len;
	uint16_t error_code;            /* sFA only */
};

/* Parses "<type> <name>[ <args>]" (or "sFA"+uint16).  Returns 0, or -1 for
 * an unknown type, a name longer than COLA_NAME_MAX, or a short sFA. */
int cola_parse(const uint8_t *payload, size_t len, struct cola_msg *m);
/* Three-letter type ("sAN"), "???" for COLA_UNKNOWN. */
const char *cola_kind_str(enum cola_kind k);
/* SOPAS error name for an sFA code (docs/cola-b.md §2.4), "unknown" otherwise. */
const char *cola_error_name(uint16_t code);

/* ---- request builders (docs/cola-b.md §2.2) ---------------------------------
 * Each writes one complete frame into out and returns its length, or -1
 * when out_cap is too small. */

#define COLA_LEVEL_MAINTENANCE 2
#define COLA_LEVEL_CLIENT      3
#define COLA_LEVEL_SERVICE     4
#define COLA_HASH_MAINTENANCE  0xB21ACE26u
#define COLA_HASH_CLIENT       0xF4724744u
#define COLA_HASH_SERVICE      0x81BE23AAu

/* One scan sector: angles in 1/10000 degree, as on the wire. */
struct cola_sector {
	uint32_t resolution_1e4deg;
	int32_t  start_1e4deg;
	int32_t  stop_1e4deg;
};
#define COLA_MAX_SECTORS 4   /* NAV310/LRS36xx always send 4 (docs/cola-b.md §2.2) */
struct cola_scancfg {
	uint32_t freq_hz100;     /* 1/100 Hz: 2500 = 25 Hz */
	uint16_t n_sectors;
	struct cola_sector sector[COLA_MAX_SECTORS];
};

/* LMDscandatacfg, 13 bytes (docs/cola-b.md §2.2). */
struct cola_scandatacfg {
	uint8_t  channel_mask;   /* echo bit mask, sent as two bytes mask,00 */
	uint8_t  remission;      /* bool */
	uint8_t  resolution;     /* 0 = 8 bit RSSI, 1 = 16 bit */
	uint8_t  unit;           /* 0 = digits */
	uint16_t encoder;        /* sent as two single bytes */
	uint8_t  position, name, comment, time; /* bools */
	uint16_t output_interval;
};

ssize_t cola_req_set_access_mode(uint8_t *out, size_t cap, int8_t level, uint32_t hash);
ssize_t cola_req_set_host_cola(uint8_t *out, size_t cap, uint8_t cola_b);     /* sWN EIHstCola */
/* sRN <name> without arguments: DeviceIdent, SerialNumber, FirmwareVersion,
 * SCdevicestate, LMPscancfg, LMPoutputRange, LMDscandatacfg, LMDscandata, STlms … */
ssize_t cola_req_read(uint8_t *out, size_t cap, const char *name);
/* sMN <name> without arguments: LMCstartmeas, LMCstopmeas, Run, mEEwriteall. */
ssize_t cola_req_method(uint8_t *out, size_t cap, const char *name);
ssize_t cola_req_set_scancfg(uint8_t *out, size_t cap, const struct cola_scancfg *c);
ssize_t cola_req_set_output_range(uint8_t *out, size_t cap, const struct cola_sector *s);
ssize_t cola_req_set_scandatacfg(uint8_t *out, size_t cap, const struct cola_scandatacfg *c);
ssize_t cola_req_set_echo_filter(uint8_t *out, size_t cap, uint8_t mode); /* 0 first,1 all,2 last */
ssize_t cola_req_scandata_events(uint8_t *out, size_t cap, int on);         /* sEN LMDscandata */
/* sEN <name> + uint8 0/1 for any event (LFErec, LIDoutputstate, …). */
ssize_t cola_req_subscribe(uint8_t *out, size_t cap, const char *name, int on);

/* ---- answer argument parsers ------------------------------------------ */

/* sRA LMPscancfg args, or sAN mLMPsetscancfg args (status byte first:
 * *status receives it; pass NULL for sRA).  0 on success, -1 if short. */
int cola_parse_scancfg(const uint8_t *args, size_t len, uint8_t *status,
                       struct cola_scancfg *c);
/* sRA LMPoutputRange args (uint16 1 + one sector).  0 / -1. */
int cola_parse_output_range(const uint8_t *args, size_t len, struct cola_sector *s);
/* sRA/sWN LMDscandatacfg 13 bytes.  0 / -1. */
int cola_parse_scandatacfg(const uint8_t *args, size_t len, struct cola_scandatacfg *c);
/* Writes the 13-byte argument block of LMDscandatacfg; used by both the
 * request builder and a device answering a read. */
void cola_put_scandatacfg(struct cola_writer *w, const struct cola_scandatacfg *c);
void cola_put_scancfg(struct cola_writer *w, const struct cola_scancfg *c);
/* Flex string: uint16 length + chars, into dst (NUL-terminated, truncated
 * to dst_cap-1).  Returns the wire length or -1 if short. */
int cola_get_flexstr(struct cola_reader *r, char *dst, size_t dst_cap);
void cola_put_flexstr(struct cola_writer *w, const char *s);

/* SOPAS method status names for the daemon's log. */
const char *cola_scancfg_status_name(uint8_t status); /* mLMPsetscancfg 0..5 */

#endif
