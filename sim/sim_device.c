/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_device.c — request dispatch of the simulated LMS511.  Answer layouts
 * follow docs/cola-b.md §2.2 byte for byte (answers always carry the space after
 * the name, sFA has neither).  Unknown variables get sFA 00 03, unknown
 * methods sFA 00 02, as the recordings show for the real device.
 */
#include "sim_device.h"
#include "lms5xx.h"

#include <stdio.h>
#include <string.h>

/* SOPAS error codes used here (docs/cola-b.md §2.4). */
#define SFA_ACCESS_DENIED      0x0001
#define SFA_UNKNOWN_METHOD     0x0002
#define SFA_UNKNOWN_VARIABLE   0x0003
#define SFA_LOCAL_CONDITION    0x0004
#define SFA_INVALID_DATA       0x0005
#define SFA_BUFFER_UNDERFLOW   0x0008
#define SFA_WRITE_DENIED       0x000A
#define SFA_UNKNOWN_COMMAND    0x000C

static const char FIRMWARE[] = "V1.80    ";    /* padded like REC-0302 */
static const char DEVICE_NAME[] = "LMS511-10100 PRO";
static const char DEVICE_VERSION[] = "V1.80";

void sim_dev_init(struct sim_device *d, const struct sim_scene *sc, uint64_t seed,
                  int refuse_login)
{
	memset(d, 0, sizeof *d);
	d->scene = sc;
	sim_output_default(sc, &d->out);
	d->meas_on = 1;
	d->refuse_login = refuse_login;
	d->device_name = DEVICE_NAME;
	d->telegram_counter = sc->scanner.first_telegram_counter;
	d->scan_counter = sc->scanner.first_scan_counter;
	d->uptime_us = sc->scanner.first_tick_us;
	sim_rng_seed(&d->noise, seed, 1);
	sim_rng_seed(&d->jitter, seed, 4);
	sim_rng_seed(&d->tick_jitter, seed, 7);
}

/* The scan core's revolution start wanders around the nominal period:
 * REC-0302's generation ticks step 39.7..40.4 ms at 25 Hz.  A uniform
 * offset of up to TICK_JITTER_US on each tick (not accumulated) gives
 * spacings within ±2·TICK_JITTER_US of the period. */
#define TICK_JITTER_US 100u

static uint64_t gen_tick(struct sim_device *d)
{
	uint32_t j = sim_rng_range(&d->tick_jitter, 0, 2 * TICK_JITTER_US);
	if (d->uptime_us < TICK_JITTER_US)
		return d->uptime_us + j;   /* no tick before power-up */
	return d->uptime_us + j - TICK_JITTER_US;
}

/* Transmission - generation tick of the next telegram. */
static uint32_t tx_delay(struct sim_device *d)
{
	const struct sim_scanner *s = &d->scene->scanner;
	if (s->tx_jitter_us == 0)
		return s->tx_delay_us;
	return s->tx_delay_us - s->tx_jitter_us + sim_rng_range(&d->jitter, 0, 2 * s->tx_jitter_us);
}

void sim_dev_connect(struct sim_device *d)
{
	d->subscribed = 0;
	d->access_level = 0;
	d->has_pending = 0;
}

void sim_dev_disconnect(struct sim_device *d)
{
	d->subscribed = 0;
	d->access_level = 0;
	d->has_pending = 0;
}

int sim_dev_streaming(const struct sim_device *d)
{
	return d->subscribed && d->access_level == 0 && d->meas_on;
}

uint32_t sim_dev_period_us(const struct sim_device *d)
{
	return sim_output_period_us(&d->out);
}

/* ---- answer framing ---------------------------------------------------- */

struct ans {
	struct cola_writer w;
	uint8_t *out;
	size_t cap;
};

static void ans_begin(struct ans *a, struct sim_device *d, uint8_t *out, size_t cap,
                      const char *head)
{
	cola_writer_init(&a->w, d->payload, sizeof d->payload);
	cola_put_str(&a->w, head);
	a->out = out;
	a->cap = cap;
}

static ssize_t ans_end(struct ans *a)
{
	if (a->w.err)
		return -1;
	return cola_frame_encode(a->out, a->cap, a->w.p, a->w.pos);
}

ssize_t sim_dev_sfa(uint8_t *out, size_t cap, uint16_t code)
{
	uint8_t p[5] = { 's', 'F', 'A', (uint8_t)(code >> 8), (uint8_t)code };
	return cola_frame_encode(out, cap, p, sizeof p);
}

static ssize_t ans_u8(struct sim_device *d, uint8_t *out, size_t cap, const char *head, uint8_t v)
{
	struct ans a;
	ans_begin(&a, d, out, cap, head);
	cola_put_u8(&a.w, v);
	return ans_end(&a);
}

static ssize_t ans_u32(struct sim_device *d, uint8_t *out, size_t cap, const char *head,
                       uint32_t v)
{
	struct ans a;
	ans_begin(&a, d, out, cap, head);
	cola_put_u32(&a.w, v);
	return ans_end(&a);
}

static ssize_t ans_empty(struct sim_device *d, uint8_t *out, size_t cap, const char *head)
{
	struct ans a;
	ans_begin(&a, d, out, cap, head);
	return ans_end(&a);
}

static ssize_t ans_flex(struct sim_device *d, uint8_t *out, size_t cap, const char *head,
                        const char *s1, const char *s2)
{
	struct ans a;
	ans_begin(&a, d, out, cap, head);
	cola_put_flexstr(&a.w, s1);
	if (s2)
		cola_put_flexstr(&a.w, s2);
	return ans_end(&a);
}

/* ---- individual requests ----------------------------------------------- */

static void scancfg_of(const struct sim_device *d, uint32_t freq, uint32_t step,
                       struct cola_scancfg *c)
{
	(void)d;
	memset(c, 0, sizeof *c);
	c->freq_hz100 = freq;
	c->n_sectors = 1;
	c->sector[0].resolution_1e4deg = step;
	c->sector[0].start_1e4deg = lms5xx.fov_start_1e4deg;
	c->sector[0].stop_1e4deg = lms5xx.fov_stop_1e4deg;
}

static ssize_t set_access_mode(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                               size_t cap)
{
	if (m->args_len < 5)
		return sim_dev_sfa(out, cap, SFA_BUFFER_UNDERFLOW);
	if (m->args_len > 5)
		return sim_dev_sfa(out, cap, SFA_INVALID_DATA);
	struct cola_reader r;
	cola_reader_init(&r, m->args, m->args_len);
	int level = (int8_t)cola_get_u8(&r);
	uint32_t hash = cola_get_u32(&r);
	int ok = (level == COLA_LEVEL_MAINTENANCE && hash == COLA_HASH_MAINTENANCE) ||
	         (level == COLA_LEVEL_CLIENT && hash == COLA_HASH_CLIENT) ||
	         (level == COLA_LEVEL_SERVICE && hash == COLA_HASH_SERVICE);
	if (!ok || d->refuse_login)
		return ans_u8(d, out, cap, "sAN SetAccessMode ", 0);
	/* A successful login switches the measurement off until "sMN Run"
	 * (LMS500-OI §10.2.7). */
	d->access_level = level;
	return ans_u8(d, out, cap, "sAN SetAccessMode ", 1);
}

static ssize_t set_scancfg(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                           size_t cap)
{
	struct cola_scancfg req, cur;
	if (cola_parse_scancfg(m->args, m->args_len, NULL, &req) < 0)
		return sim_dev_sfa(out, cap, SFA_BUFFER_UNDERFLOW);
	/* One sector, as lmscald asks; more is "sector invalid" here. */
	uint8_t status = req.n_sectors != 1 ? 4 :
	                 lms5xx_scancfg_status(req.freq_hz100, req.sector[0].resolution_1e4deg,
	                                       req.sector[0].start_1e4deg, req.sector[0].stop_1e4deg);
	if (status == 0) {
		d->pending_freq_hz100 = req.freq_hz100;
		d->pending_step_1e4deg = req.sector[0].resolution_1e4deg;
		d->has_pending = 1;
		cur = req;
	} else if (d->has_pending) {
		scancfg_of(d, d->pending_freq_hz100, d->pending_step_1e4deg, &cur);
	} else {
		scancfg_of(d, d->out.freq_hz100, d->out.step_1e4deg, &cur);
	}
	struct ans a;
	ans_begin(&a, d, out, cap, "sAN mLMPsetscancfg ");
	cola_put_u8(&a.w, status);
	cola_put_scancfg(&a.w, &cur);
	return ans_end(&a);
}

static ssize_t read_scancfg(struct sim_device *d, uint8_t *out, size_t cap)
{
	struct cola_scancfg c;
	scancfg_of(d, d->out.freq_hz100, d->out.step_1e4deg, &c);
	struct ans a;
	ans_begin(&a, d, out, cap, "sRA LMPscancfg ");
	cola_put_scancfg(&a.w, &c);
	return ans_end(&a);
}

static ssize_t read_output_range(struct sim_device *d, uint8_t *out, size_t cap)
{
	struct ans a;
	ans_begin(&a, d, out, cap, "sRA LMPoutputRange ");
	cola_put_u16(&a.w, 1);
	cola_put_u32(&a.w, d->out.step_1e4deg);
	cola_put_i32(&a.w, d->out.start_1e4deg);
	cola_put_i32(&a.w, d->out.stop_1e4deg);
	return ans_end(&a);
}

static ssize_t write_output_range(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                                  size_t cap)
{
	struct cola_sector s;
	if (cola_parse_output_range(m->args, m->args_len, &s) < 0)
		return sim_dev_sfa(out, cap, SFA_BUFFER_UNDERFLOW);
	if (s.start_1e4deg < lms5xx.fov_start_1e4deg || s.stop_1e4deg > lms5xx.fov_stop_1e4deg ||
	    s.start_1e4deg >= s.stop_1e4deg)
		return sim_dev_sfa(out, cap, SFA_LOCAL_CONDITION);
	/* The resolution field is informative: the scan core's resolution
	 * comes from mLMPsetscancfg. */
	d->out.start_1e4deg = s.start_1e4deg;
	d->out.stop_1e4deg = s.stop_1e4deg;
	return ans_empty(d, out, cap, "sWA LMPoutputRange ");
}

static ssize_t read_scandatacfg(struct sim_device *d, uint8_t *out, size_t cap)
{
	struct ans a;
	ans_begin(&a, d, out, cap, "sRA LMDscandatacfg ");
	cola_put_scandatacfg(&a.w, &d->out.data);
	return ans_end(&a);
}

static ssize_t write_scandatacfg(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                                 size_t cap)
{
	struct cola_scandatacfg c;
	if (cola_parse_scandatacfg(m->args, m->args_len, &c) < 0)
		return sim_dev_sfa(out, cap, SFA_BUFFER_UNDERFLOW);
	if (c.channel_mask == 0 || c.resolution > 1 || c.output_interval == 0)
		return sim_dev_sfa(out, cap, SFA_INVALID_DATA);
	/* LMS5xx firmware ignores single-echo selection in the mask
	 * (docs/cola-b.md §2.2): echoes follow FREchoFilter. */
	d->out.data = c;
	d->interval_phase = 0;
	return ans_empty(d, out, cap, "sWA LMDscandatacfg ");
}

static ssize_t write_echo_filter(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                                 size_t cap)
{
	if (m->args_len != 1)
		return sim_dev_sfa(out, cap, m->args_len < 1 ? SFA_BUFFER_UNDERFLOW : SFA_INVALID_DATA);
	if (m->args[0] > 2)
		return sim_dev_sfa(out, cap, SFA_INVALID_DATA);
	d->out.echo_filter = (enum sim_echo_filter)m->args[0];
	return ans_empty(d, out, cap, "sWA FREchoFilter ");
}

/* ---- field evaluation ---------------------------------------------------- */

/* The evaluation fields the simulated device carries: the set the recorded
 * LMS511 (REC-0302) had configured, a segmented, two rectangular and a
 * dynamic field, then six empty ones.  The device never evaluates them
 * here (nothing is pushed); they exist so that a client reading the field
 * set at start-up, as the vendor's driver does, gets the device's answers.
 * Distances are in units of FIELD_DIST_SCALE mm, angles in 1/10000 degree
 * from FIELD_ANGLE_OFFSET_1E4DEG, segment points are beam indices. */
#define FIELD_SLOTS               30     /* field000..field029 */
#define FIELD_DEFINED             10     /* field000..field009 carry a definition */
#define FIELD_DIST_SCALE          2.0f
#define FIELD_ANGLE_OFFSET_1E4DEG (-50000)

enum field_type { FIELD_RECTANGLE = 1, FIELD_SEGMENTED = 2, FIELD_DYNAMIC = 3 };

struct field_box {          /* rectangle, and the dynamic field's base */
	int32_t  ref_angle_1e4deg;
	uint16_t ref_dist;       /* FIELD_DIST_SCALE mm */
	int32_t  rotation_1e4deg;
	uint32_t width_mm, length_mm;
};

struct field_def {
	uint8_t  type, number;
	uint32_t step_1e4deg;
	unsigned n_points;                 /* segmented: (beam, start, stop) */
	uint16_t point[3][3];
	struct field_box box;
	int16_t  max_speed_mm_s;           /* dynamic only */
	uint32_t max_length_mm;
	const char *name;
};

static const struct field_def FIELDS[FIELD_DEFINED] = {
	{ FIELD_SEGMENTED, 1, 1667, 3, { { 300, 65535, 354 }, { 466, 65535, 419 }, { 486, 65535, 206 } },
	  { 0, 0, 0, 0, 0 }, 0, 0, "segmented_1" },
	{ FIELD_RECTANGLE, 2, 1667, 0, { { 0 } }, { 900000, 125, 0, 200, 200 }, 0, 0,
	  "rectangle_field_0_deg" },
	{ FIELD_RECTANGLE, 3, 1667, 0, { { 0 } }, { 1013099, 127, 450000, 200, 200 }, 0, 0,
	  "rectfield_45_deg" },
	{ FIELD_DYNAMIC, 4, 1667, 0, { { 0 } }, { 1800000, 250, 0, 1000, 300 }, 2400, 1500,
	  "dynamic_field" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
	{ FIELD_SEGMENTED, 0, 5000, 0, { { 0 } }, { 0, 0, 0, 0, 0 }, 0, 0, "" },
};

static void put_box(struct cola_writer *w, const struct field_box *b)
{
	cola_put_i32(w, b->ref_angle_1e4deg);
	cola_put_u16(w, b->ref_dist);
	cola_put_i32(w, b->rotation_1e4deg);
	cola_put_u32(w, b->width_mm);
	cola_put_u32(w, b->length_mm);
}

/* "field000".."field999" -> its number; -1 for any other name. */
static int field_index(const char *name)
{
	if (strncmp(name, "field", 5) != 0 || strlen(name) != 8)
		return -1;
	int n = 0;
	for (int i = 5; i < 8; i++) {
		if (name[i] < '0' || name[i] > '9')
			return -1;
		n = n * 10 + (name[i] - '0');
	}
	return n;
}

/* sRA fieldNNN: the definition layout of docs/cola-b.md §2.2 ("field
 * definitions"): distance scale and offset (float32), angular step and
 * offset, type, number, then the segmented, rectangular, radial (never
 * used on LMS5xx) and dynamic parts, each behind a uint16 presence flag,
 * then the name (uint16 1, flex string) and a closing uint16 0.  A slot
 * without a definition answers a single 00. */
static ssize_t read_field(struct sim_device *d, const struct cola_msg *m, int idx, uint8_t *out,
                          size_t cap)
{
	char head[COLA_NAME_MAX + 8];
	snprintf(head, sizeof head, "sRA %s ", m->name);
	if (idx >= FIELD_DEFINED)
		return ans_u8(d, out, cap, head, 0);
	const struct field_def *f = &FIELDS[idx];
	struct ans a;
	ans_begin(&a, d, out, cap, head);
	cola_put_f32(&a.w, FIELD_DIST_SCALE);
	cola_put_f32(&a.w, 0.0f);
	cola_put_u32(&a.w, f->step_1e4deg);
	cola_put_i32(&a.w, FIELD_ANGLE_OFFSET_1E4DEG);
	cola_put_u8(&a.w, f->type);
	cola_put_u8(&a.w, f->number);
	cola_put_u16(&a.w, f->n_points > 0);
	if (f->n_points > 0) {
		cola_put_u16(&a.w, (uint16_t)f->n_points);
		for (unsigned i = 0; i < f->n_points; i++)
			for (unsigned k = 0; k < 3; k++)
				cola_put_u16(&a.w, f->point[i][k]);
	}
	cola_put_u16(&a.w, f->type == FIELD_RECTANGLE);
	if (f->type == FIELD_RECTANGLE)
		put_box(&a.w, &f->box);
	cola_put_u16(&a.w, 0);   /* radial field */
	cola_put_u16(&a.w, f->type == FIELD_DYNAMIC);
	if (f->type == FIELD_DYNAMIC) {
		put_box(&a.w, &f->box);
		cola_put_i16(&a.w, f->max_speed_mm_s);
		cola_put_u32(&a.w, f->max_length_mm);
	}
	cola_put_u16(&a.w, 1);
	cola_put_flexstr(&a.w, f->name);
	cola_put_u16(&a.w, 0);
	return ans_end(&a);
}

/* sRA LIDinputstate: version, the tick of the last input change, the four
 * digital inputs, then a time block.  The inputs of the simulated device
 * never change, so the answer is the one of its power-up: inputs low,
 * last changed 2.7 s after power-up (as the recorded device reports). */
#define INPUTS_CHANGED_TICK_US 2716717u
static ssize_t read_input_state(struct sim_device *d, uint8_t *out, size_t cap)
{
	static const uint8_t inputs[4] = { 0, 0, 0, 0 };
	struct ans a;
	ans_begin(&a, d, out, cap, "sRA LIDinputstate ");
	cola_put_u16(&a.w, 0);
	cola_put_u32(&a.w, INPUTS_CHANGED_TICK_US);
	cola_put_bytes(&a.w, inputs, sizeof inputs);
	cola_put_u16(&a.w, 1);       /* a time block follows */
	cola_put_u16(&a.w, 1970);    /* the clock was never set */
	cola_put_u8(&a.w, 1);
	cola_put_u8(&a.w, 1);
	cola_put_u8(&a.w, 0);
	cola_put_u8(&a.w, 0);
	cola_put_u8(&a.w, 2);
	cola_put_u32(&a.w, 498000);
	return ans_end(&a);
}

/* The measured scan as one frame in out, or -1 with the reason in
 * d->error: a scan the telegram cannot carry is an error of its own, not
 * a short write. */
static ssize_t frame_scan(struct sim_device *d, uint8_t *out, size_t cap)
{
	if (sim_scan_check(&d->scan, d->error, sizeof d->error) < 0)
		return -1;
	ssize_t n = lmd_encode(&d->scan, d->payload, sizeof d->payload);
	if (n < 0) {
		snprintf(d->error, sizeof d->error, "telegram longer than %u bytes",
		         (unsigned)sizeof d->payload);
		return -1;
	}
	ssize_t f = cola_frame_encode(out, cap, d->payload, (size_t)n);
	if (f < 0)
		snprintf(d->error, sizeof d->error, "frame of %zd payload bytes larger than the %zu-byte buffer",
		         n, cap);
	return f;
}

static ssize_t poll_scan(struct sim_device *d, uint8_t *out, size_t cap)
{
	if (!d->have_scan) {
		/* Nothing measured yet: measure the current scene without
		 * advancing the counters. */
		struct sim_scan_meta meta = { d->telegram_counter, d->scan_counter, d->uptime_us,
		                              tx_delay(d) };
		sim_scan_make(d->scene, &d->out, d->scene_t_s, &meta, &d->noise, &d->scan);
		d->have_scan = 1;
	}
	d->scan.is_poll_answer = 1;
	ssize_t n = frame_scan(d, out, cap);
	d->scan.is_poll_answer = 0;
	return n;
}

static int name_is(const struct cola_msg *m, const char *name)
{
	return strcmp(m->name, name) == 0;
}

static ssize_t handle_read(struct sim_device *d, const struct cola_msg *m, uint8_t *out, size_t cap)
{
	char buf[32];
	if (name_is(m, "DeviceIdent"))
		return ans_flex(d, out, cap, "sRA DeviceIdent ", d->device_name, DEVICE_VERSION);
	if (name_is(m, "SerialNumber")) {
		snprintf(buf, sizeof buf, "%08u", (unsigned)d->scene->scanner.serial_number);
		return ans_flex(d, out, cap, "sRA SerialNumber ", buf, NULL);
	}
	if (name_is(m, "FirmwareVersion"))
		return ans_flex(d, out, cap, "sRA FirmwareVersion ", FIRMWARE, NULL);
	if (name_is(m, "LocationName")) {
		snprintf(buf, sizeof buf, "SN %u", (unsigned)d->scene->scanner.serial_number);
		return ans_flex(d, out, cap, "sRA LocationName ", buf, NULL);
	}
	if (name_is(m, "SCdevicestate"))   /* 0 busy (logged in), 1 ready */
		return ans_u8(d, out, cap, "sRA SCdevicestate ", d->access_level ? 0 : 1);
	if (name_is(m, "LMPscancfg"))
		return read_scancfg(d, out, cap);
	if (name_is(m, "LMPoutputRange"))
		return read_output_range(d, out, cap);
	if (name_is(m, "LMDscandatacfg"))
		return read_scandatacfg(d, out, cap);
	if (name_is(m, "LMDscandata"))
		return poll_scan(d, out, cap);
	/* Operating hours ×10 and power-on count, as REC-0302 asks them. */
	if (name_is(m, "ODoprh"))
		return ans_u32(d, out, cap, "sRA ODoprh ", 1195);
	if (name_is(m, "ODpwrc"))
		return ans_u32(d, out, cap, "sRA ODpwrc ", 99);
	if (name_is(m, "LIDinputstate"))
		return read_input_state(d, out, cap);
	int field = field_index(m->name);
	if (field >= 0 && field < FIELD_SLOTS)
		return read_field(d, m, field, out, cap);
	/* field030 and beyond, and any other name: REC-0301's LMS511 answers
	 * sFA 00 03 */
	return sim_dev_sfa(out, cap, SFA_UNKNOWN_VARIABLE);
}

static ssize_t handle_write(struct sim_device *d, const struct cola_msg *m, uint8_t *out, size_t cap)
{
	int known = name_is(m, "EIHstCola") || name_is(m, "LMPoutputRange") ||
	            name_is(m, "LMDscandatacfg") || name_is(m, "FREchoFilter");
	if (!known)
		return sim_dev_sfa(out, cap, SFA_UNKNOWN_VARIABLE);
	if (!d->access_level)
		return sim_dev_sfa(out, cap, SFA_WRITE_DENIED);
	if (name_is(m, "EIHstCola")) {
		/* Accepted like the device does; the simulator keeps speaking
		 * CoLa-B whatever the value. */
		if (m->args_len != 1)
			return sim_dev_sfa(out, cap, SFA_BUFFER_UNDERFLOW);
		return ans_empty(d, out, cap, "sWA EIHstCola ");
	}
	if (name_is(m, "LMPoutputRange"))
		return write_output_range(d, m, out, cap);
	if (name_is(m, "LMDscandatacfg"))
		return write_scandatacfg(d, m, out, cap);
	return write_echo_filter(d, m, out, cap);
}

static ssize_t handle_method(struct sim_device *d, const struct cola_msg *m, uint8_t *out,
                             size_t cap)
{
	if (name_is(m, "SetAccessMode"))
		return set_access_mode(d, m, out, cap);
	if (name_is(m, "Run")) {
		/* Log out: measurement resumes, a new scan configuration takes
		 * effect (XD-COMMON "activated only after log out"). */
		d->access_level = 0;
		/* The device flags the first telegram after Run (REC-0302:
		 * status 01 00, then 00 00). */
		d->fresh_run = 1;
		if (d->has_pending) {
			d->out.freq_hz100 = d->pending_freq_hz100;
			d->out.step_1e4deg = d->pending_step_1e4deg;
			d->has_pending = 0;
		}
		return ans_u8(d, out, cap, "sAN Run ", 1);
	}
	int known = name_is(m, "mLMPsetscancfg") || name_is(m, "LMCstartmeas") ||
	            name_is(m, "LMCstopmeas") || name_is(m, "mEEwriteall");
	if (!known)
		return sim_dev_sfa(out, cap, SFA_UNKNOWN_METHOD);
	if (!d->access_level)
		return sim_dev_sfa(out, cap, SFA_ACCESS_DENIED);
	if (name_is(m, "mLMPsetscancfg"))
		return set_scancfg(d, m, out, cap);
	if (name_is(m, "LMCstartmeas")) {
		d->meas_on = 1;
		return ans_u8(d, out, cap, "sAN LMCstartmeas ", 0);
	}
	if (name_is(m, "LMCstopmeas")) {
		d->meas_on = 0;
		return ans_u8(d, out, cap, "sAN LMCstopmeas ", 0);
	}
	return ans_u8(d, out, cap, "sAN mEEwriteall ", 1);
}

static ssize_t handle_event(struct sim_device *d, const struct cola_msg *m, uint8_t *out, size_t cap)
{
	/* The field-evaluation events REC-0302's host subscribes: accepted,
	 * never pushed (the simulated device has no fields configured). */
	int field_event = name_is(m, "LFErec") || name_is(m, "LIDoutputstate") ||
	                  name_is(m, "LIDinputstate");
	if (!name_is(m, "LMDscandata") && !field_event)
		return sim_dev_sfa(out, cap, SFA_UNKNOWN_VARIABLE);
	if (m->args_len != 1)
		return sim_dev_sfa(out, cap, m->args_len < 1 ? SFA_BUFFER_UNDERFLOW : SFA_INVALID_DATA);
	if (m->args[0] > 1)
		return sim_dev_sfa(out, cap, SFA_INVALID_DATA);
	char head[COLA_NAME_MAX + 8];
	snprintf(head, sizeof head, "sEA %s ", m->name);
	if (!field_event)
		d->subscribed = m->args[0];
	return ans_u8(d, out, cap, head, m->args[0]);
}

ssize_t sim_dev_request(struct sim_device *d, const uint8_t *payload, size_t len, uint8_t *out,
                        size_t cap)
{
	struct cola_msg m;
	if (cola_parse(payload, len, &m) < 0)
		return sim_dev_sfa(out, cap, SFA_UNKNOWN_COMMAND);
	switch (m.kind) {
	case COLA_SRN: return handle_read(d, &m, out, cap);
	case COLA_SWN: return handle_write(d, &m, out, cap);
	case COLA_SMN: return handle_method(d, &m, out, cap);
	case COLA_SEN: return handle_event(d, &m, out, cap);
	default:       return sim_dev_sfa(out, cap, SFA_UNKNOWN_COMMAND);
	}
}

ssize_t sim_dev_next_scan(struct sim_device *d, int may_output, uint8_t *out, size_t cap)
{
	uint32_t period_us = sim_dev_period_us(d);
	ssize_t ret = 0;
	if (d->access_level == 0 && d->meas_on) {
		struct sim_scan_meta meta = { d->telegram_counter, d->scan_counter, gen_tick(d),
		                              tx_delay(d) };
		sim_scan_make(d->scene, &d->out, d->scene_t_s, &meta, &d->noise, &d->scan);
		d->have_scan = 1;
		d->scan_counter++;
		d->scans_measured++;
		unsigned interval = d->out.data.output_interval ? d->out.data.output_interval : 1;
		int due = d->interval_phase == 0;
		d->interval_phase = (d->interval_phase + 1) % interval;
		if (d->subscribed && due && may_output) {
			if (d->fresh_run)
				d->scan.device_status[0] = 1;
			d->fresh_run = 0;
			ret = frame_scan(d, out, cap);
			if (ret < 0)
				return -1;
			d->telegram_counter++;
			d->telegrams_made++;
		}
	}
	d->uptime_us += period_us;
	d->scene_t_s += period_us * 1e-6;
	return ret;
}
