/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * lmd.h — the LMDscandata scan telegram (docs/cola-b.md §3): decoder into a
 * fixed-capacity struct and an encoder for the same struct, so that
 * decode(encode(x)) == x.  No I/O, no malloc.
 */
#ifndef LMSCAL_LMD_H
#define LMSCAL_LMD_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>
#include "lms5xx.h"

/* Beams per channel: the longest scan line of the LMS5xx. */
#define LMD_MAX_POINTS   LMS5XX_MAX_POINTS
/* 16-bit channels: DIST1..5 and RSSI1..5 (16-bit RSSI on TiM) = 10. */
#define LMD_MAX_CH16     10
/* 8-bit channels: RSSI1..5 (LMS5xx forces 8-bit RSSI). */
#define LMD_MAX_CH8      5
/* LMS500-OI: 0..3 encoders; sick_scan_xd parses up to 4. */
#define LMD_MAX_ENCODERS 4
#define LMD_NAME_MAX     16
#define LMD_COMMENT_MAX  128

struct lmd_channel {
	char     content[6];         /* "DIST1", "RSSI1", … NUL-terminated */
	float    scale;              /* value * scale + offset */
	float    offset;
	int32_t  start_1e4deg;       /* signed (docs/cola-b.md §7) */
	uint16_t step_1e4deg;
	uint16_t count;
	uint16_t data[LMD_MAX_POINTS]; /* 8-bit channels are widened */
};

struct lmd_encoder {
	uint32_t position_ticks;
	uint16_t speed_ticks_per_mm;
};

struct lmd_position {
	float x, y, z, rot_x, rot_y, rot_z;
	uint8_t rot_type;
};

struct lmd_time {
	uint16_t year;
	uint8_t  month, day, hour, minute, second;
	uint32_t usec;
};

struct lmd_event {
	char     type[5];           /* e.g. "FDIN", NUL-terminated */
	uint32_t encoder_position;
	uint32_t time_us;
	int32_t  angle_1e4deg;
};

struct lmd_scan {
	uint8_t  is_poll_answer;     /* 1: "sRA LMDscandata", 0: "sSN LMDscandata" */
	uint16_t version;            /* 0 on LMS511 V1.80, 1 elsewhere: not validated */
	uint16_t device_number;
	uint32_t serial_number;
	uint8_t  device_status[2];   /* any non-zero byte = not OK */
	uint16_t telegram_counter;
	uint16_t scan_counter;
	uint32_t gen_tick_us;        /* time since start-up, wraps at 2^32 */
	uint32_t tx_tick_us;         /* time of transmission */
	uint8_t  inputs[2];
	uint8_t  outputs[2];
	uint16_t reserved;
	uint32_t scan_freq_hz100;
	uint32_t meas_freq_100hz;

	uint16_t n_encoders;
	struct lmd_encoder encoder[LMD_MAX_ENCODERS];

	uint16_t n_ch16;
	struct lmd_channel ch16[LMD_MAX_CH16];
	uint16_t n_ch8;
	struct lmd_channel ch8[LMD_MAX_CH8];

	uint8_t has_position;
	struct lmd_position position;
	uint8_t has_name;
	uint8_t name_len_bytes;      /* 1 or 2: width of the length prefix found */
	char    name[LMD_NAME_MAX + 1];
	uint8_t has_comment;
	uint8_t comment_len_bytes;
	char    comment[LMD_COMMENT_MAX + 1];
	uint8_t has_time;
	struct lmd_time time;
	uint8_t has_event;
	struct lmd_event event;
};

/* Decodes a whole LMDscandata payload (starting at "sSN "/"sRA ").
 * Returns 0, or -1 with *why set to a static reason (short frame, too
 * many channels or points, trailing bytes, …).  why may be NULL. */
int lmd_decode(const uint8_t *payload, size_t len, struct lmd_scan *s, const char **why);

/* Encodes s as a payload (not framed).  Returns the payload length or -1
 * when cap is too small or s exceeds the fixed capacities. */
ssize_t lmd_encode(const struct lmd_scan *s, uint8_t *payload, size_t cap);

/* The channel with that content ("DIST1", "RSSI1"), 16-bit first, or NULL. */
const struct lmd_channel *lmd_channel(const struct lmd_scan *s, const char *content);

/* Angle of point i of a channel, in degrees (telegram convention). */
double lmd_angle_deg(const struct lmd_channel *c, unsigned i);

#endif
