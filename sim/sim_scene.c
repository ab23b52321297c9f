/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_scene.c — strict YAML reader for lms511-sim scenes (libyaml document
 * API).  Unknown keys, duplicate keys, wrong types, values out of range and
 * missing required keys are errors "FILE:LINE:COL: message" (1-based, at
 * the offending node), through the shared schema walker (yamlwalk.h); the
 * first error is kept.  It does not simulate anything: sim_raycast.c does.
 *
 * Schema (all lengths in metres, angles in degrees, vehicle frame = origin at
 * the foot of the front antenna axis on the roof platform, X to the rear,
 * Z up; docs/method.md §2):
 *
 *   scanner:                        # required
 *     name: rear                    # default "scanner"
 *     pose: [x, y, z, alpha, beta, gamma]   # required; scanner -> vehicle,
 *                                   # p_vehicle = t + R3(γ)R2(β)R1(α) p_scanner
 *     frequency_hz: 25              # a pair the LMS5xx accepts (proto/lms5xx.c,
 *     resolution_deg: 0.1667        # listed by the error for another), step exact
 *                                   # to 1/10000° as on the wire
 *     start_deg: -5                 # telegram angles, within the field of view
 *     stop_deg: 185
 *     echoes: 1                     # 1..5 DIST channels (echo k = k-th surface)
 *     rssi: 8                       # none | 8 | 16 (bits)
 *     sigma_r_m: 0.007              # Gaussian range noise, 1 sigma, >= 0
 *     range_scale: 1.0              # systematic range error: r = scale·r + bias
 *     range_bias_m: 0.0             #   (0.9..1.1, ±0.5 m)
 *     dropout_p: 0.0                # probability a beam returns no echo at all
 *     spot_mrad: 0                  # beam divergence (LMS511 about 5): the footprint
 *                                   # is sampled, returns < 0.5 m apart blend into
 *                                   # mixed pixels; 0 = ideal thin beam, where echo k
 *                                   # is the k-th surface along the ray
 *     max_range_m: 80               # no surface nearer: DIST 0 (ranges above
 *                                   # 65.535 m, the uint16 mm limit, are 0 too)
 *     serial_number: 18110550
 *     device_number: 1
 *     first_telegram_counter: 0     # 0..65535, +1 per telegram sent
 *     first_scan_counter: 0         # 0..65535, +1 per scan measured
 *     first_tick_us: 0              # 0..4294967295: device tick of the first
 *                                   # scan; near 2^32 to test the wrap
 *     tx_delay_us: 40500            # transmission tick - generation tick
 *     tx_jitter_us: 0               # ± uniform jitter on it (REC-0302: ~400)
 *   spheres:                        # optional, up to 64
 *     - id: S1                      # required; the TS point id (a string)
 *       centre_m: [x, y, z]         # required
 *       radius_m: 0.075
 *       appear_s: 0                 # scene time it is put in place
 *       leave_s: 12                 # scene time it is taken away (default never)
 *   planes:                         # optional, up to 16; infinite planes
 *     - name: ground                # required
 *       point: [x, y, z]            # required
 *       normal: [x, y, z]           # required, non-zero (normalised here)
 *       transmit: false             # true: a glass pane, it returns an echo and the
 *                                   # beam goes on to the surfaces behind it
 *   poles:                          # optional, up to 32; vertical cylinders
 *     - name: post                  # required
 *       base: [x, y, z]             # required, centre of the bottom
 *       radius_m: 0.05              # required, > 0
 *       height_m: 2.0               # required, > 0
 *   walls:                          # optional, up to 16; finite vertical walls
 *     - name: partition             # required
 *       from: [x, y, z]             # required, one end of its foot
 *       to: [x, y, z]               # required, the other end (same z; not from)
 *       height_m: 2.5               # required, > 0
 *   walkers:                        # optional, up to 8; people walking to and fro
 *     - name: visitor               # required
 *       from: [x, y, z]             # required, feet at one end of the path
 *       to: [x, y, z]               # required, the other end (not from)
 *       speed_mps: 1.2              # > 0
 *       pause_s: 0                  # standing still at each end, >= 0
 *       leg_radius_m: 0.06          # > 0
 *       leg_height_m: 0.85          # > 0
 *   roof:                           # optional; needed for --survey
 *     C1: [x, y, z]                 # all six required (docs/method.md §6 roles)
 *     C2: ...  C6: ...
 *     antenna_height_m: 0.317
 *   total_station:                  # optional; needed for --survey
 *     vehicle_to_ts: [x, y, z, alpha, beta, gamma]   # required, p_ts = t + R p_vehicle
 *     sigma_m: 0.0                  # survey noise per coordinate, 1 sigma (CSV)
 *                                   # --survey-raw (GSI-16 readings, sim_survey_raw.c):
 *     setups: [[x, y, z], ...]      # set-up marks, TS frame, up to 8; default two,
 *                                   # 6 m either side (vehicle -y, +y) of the centroid
 *                                   # of the roof and the scanner, the instrument at
 *                                   # the scanner's height
 *     instrument_height_m: 1.6      # instrument centre above the mark
 *     faces: 2                      # 1: face I only; 2: face I and face II
 *     rounds: 1                     # readings per face, set-up and target (1..10)
 *     sigma_hz_arcsec: 1            # one reading's noise, 1 sigma
 *     sigma_v_arcsec: 1
 *     sigma_d_mm: 1                 # distance sigma = sigma_d_mm + sigma_d_ppm * D
 *     sigma_d_ppm: 1.5
 *     centring_mm: 0                # a target's centring, per axis, one offset per
 *                                   # set-up and target (shared by its faces, rounds)
 *     collimation_arcsec: 0         # the instrument's errors, +-600: face I Hz reads
 *     tilting_axis_arcsec: 0        # c/sin z + i cot z too much, face II as much
 *     vertical_index_arcsec: 0      # too little; V reads k too much in both faces
 *   feature:                        # optional
 *     id: "201"                     # TS point id of the housing feature point
 *     point_scanner_m: [0, -0.063, 0]
 */
#include "sim_scene.h"
#include "lms5xx.h"
#include "yamlwalk.h"

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

/* Largest scene file read: scenes are hand-written, 1 MiB is generous and
 * bounds what a wrong path (a device, a huge log) can make us read. */
#define SCENE_FILE_MAX (1u << 20)

struct ctx {
	struct yw_doc d;
};

#define fail_at(c, n, ...) yw_error(&(c)->d, (n), __VA_ARGS__)

/* ---- values: the walker's readers (yamlwalk.h), with the scene's own
 * rules on top — a number is a plain scalar (a quoted "3" is a string),
 * an id is CSV-safe, a point is a list of numbers ---------------------- */

/* key is "section.name": the walker's messages read the same. */
static void split_key(const char *key, char *where, size_t cap, const char **name)
{
	const char *dot = strrchr(key, '.');
	size_t n = dot ? (size_t)(dot - key) : 0;
	if (n >= cap)
		n = cap - 1;
	memcpy(where, key, n);
	where[n] = '\0';
	*name = dot ? dot + 1 : key;
}

static int get_ranged(struct ctx *c, const yaml_node_t *n, const char *key, double lo, double hi,
                      double *out)
{
	char where[64];
	const char *name;
	split_key(key, where, sizeof where, &name);
	if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) {
		fail_at(c, n, "%s: expected a number", key);
		return -1;
	}
	return yw_double(&c->d, n, where, name, lo, hi, out);
}

static int get_double(struct ctx *c, const yaml_node_t *n, const char *key, double *out)
{
	return get_ranged(c, n, key, -INFINITY, INFINITY, out);
}

static int get_uint(struct ctx *c, const yaml_node_t *n, const char *key, long min, long max,
                    unsigned long *out)
{
	char where[64];
	const char *name;
	long v;
	split_key(key, where, sizeof where, &name);
	if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) {
		fail_at(c, n, "%s: expected an integer", key);
		return -1;
	}
	if (yw_long(&c->d, n, where, name, min, max, &v) < 0)
		return -1;
	*out = (unsigned long)v;
	return 0;
}

/* An id or a name: it ends up in the survey's CSV, so printable ASCII
 * without blanks or commas. */
static int get_string(struct ctx *c, const yaml_node_t *n, const char *key, char *dst,
                      size_t cap)
{
	char where[64];
	const char *name;
	split_key(key, where, sizeof where, &name);
	if (yw_string(&c->d, n, where, name, dst, cap) < 0)
		return -1;
	for (const char *p = dst; *p; p++) {
		unsigned char ch = (unsigned char)*p;
		if (ch < 0x21 || ch > 0x7e || ch == ',') {
			fail_at(c, n, "%s: only printable ASCII without blanks or commas allowed", key);
			return -1;
		}
	}
	return 0;
}

static int get_vec(struct ctx *c, const yaml_node_t *n, const char *key, double *out,
                   int count)
{
	if (n->type != YAML_SEQUENCE_NODE) {
		fail_at(c, n, "%s: expected a list of %d numbers", key, count);
		return -1;
	}
	size_t have = yw_count(n);
	if (have != (size_t)count) {
		fail_at(c, n, "%s: expected %d numbers, found %zu", key, count, have);
		return -1;
	}
	for (int i = 0; i < count; i++)
		if (get_double(c, yw_item(&c->d, n, (size_t)i), key, &out[i]) < 0)
			return -1;
	return 0;
}

/* ---- mappings: a table of the allowed keys ----------------------------- */

#define MAP_MAX_KEYS YW_MAX_ROWS

/* Collects a mapping's values into vals[] by row (NULL when absent),
 * rejecting non-mappings, non-scalar keys, unknown keys and duplicates. */
static int read_map(struct ctx *c, const yaml_node_t *n, const char *what,
                    const struct yw_key *allowed, const yaml_node_t **vals)
{
	const struct yw_table t = { allowed, sizeof *allowed };
	return yw_walk(&c->d, what, n, &t, NULL, vals, NULL);
}

/* A row of a key table: each section's reader takes the values in its own
 * order, so no handler and no required flag (need() names what is missing). */
#define K(name) { name, 0, NULL }

static int need(struct ctx *c, const yaml_node_t *map, const yaml_node_t *v, const char *what,
                const char *key)
{
	if (v)
		return 0;
	fail_at(c, map, "%s: missing required key '%s'", what, key);
	return -1;
}

/* ---- sections ----------------------------------------------------------- */

enum { SC_NAME, SC_POSE, SC_FREQ, SC_RES, SC_START, SC_STOP, SC_ECHOES, SC_RSSI, SC_SIGMA,
       SC_MAXR, SC_SERIAL, SC_DEVNO, SC_TGC, SC_SCC, SC_TICK, SC_TXD, SC_SCALE, SC_BIAS,
       SC_DROP, SC_JIT, SC_SPOT };
static const struct yw_key scanner_keys[] = {
	K("name"), K("pose"), K("frequency_hz"), K("resolution_deg"), K("start_deg"), K("stop_deg"),
	K("echoes"), K("rssi"), K("sigma_r_m"), K("max_range_m"), K("serial_number"),
	K("device_number"), K("first_telegram_counter"), K("first_scan_counter"), K("first_tick_us"),
	K("tx_delay_us"), K("range_scale"), K("range_bias_m"), K("dropout_p"), K("tx_jitter_us"),
	K("spot_mrad"), { NULL, 0, NULL }
};

static int read_scanner(struct ctx *c, const yaml_node_t *n, struct sim_scanner *sc)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	unsigned long u;
	if (read_map(c, n, "scanner", scanner_keys, v) < 0)
		return -1;
	if (v[SC_NAME] && get_string(c, v[SC_NAME], "scanner.name", sc->name, sizeof sc->name) < 0)
		return -1;
	if (need(c, n, v[SC_POSE], "scanner", "pose") < 0 ||
	    get_vec(c, v[SC_POSE], "scanner.pose", sc->pose, 6) < 0)
		return -1;
	if (v[SC_FREQ] && get_double(c, v[SC_FREQ], "scanner.frequency_hz", &sc->frequency_hz) < 0)
		return -1;
	char modes[256];
	if (!lms5xx_frequency_known(lms5xx_hz100_of_hz(sc->frequency_hz))) {
		fail_at(c, v[SC_FREQ] ? v[SC_FREQ] : n,
		        "scanner.frequency_hz: %g Hz is not one of the %s's (%s)", sc->frequency_hz,
		        lms5xx.family, lms5xx_modes_text(modes, sizeof modes));
		return -1;
	}
	if (v[SC_RES] && get_double(c, v[SC_RES], "scanner.resolution_deg", &sc->resolution_deg) < 0)
		return -1;
	if (!lms5xx_config_accepted(sc->frequency_hz, sc->resolution_deg)) {
		fail_at(c, v[SC_RES] ? v[SC_RES] : n,
		        "scanner.resolution_deg: %g deg is not offered at %g Hz (the %s offers %s)",
		        sc->resolution_deg, sc->frequency_hz, lms5xx.family,
		        lms5xx_modes_text(modes, sizeof modes));
		return -1;
	}
	if (v[SC_START] && get_double(c, v[SC_START], "scanner.start_deg", &sc->start_deg) < 0)
		return -1;
	if (v[SC_STOP] && get_double(c, v[SC_STOP], "scanner.stop_deg", &sc->stop_deg) < 0)
		return -1;
	if (sc->start_deg < lms5xx_fov_start_deg() || sc->stop_deg > lms5xx_fov_stop_deg() ||
	    sc->start_deg >= sc->stop_deg) {
		fail_at(c, v[SC_START] ? v[SC_START] : (v[SC_STOP] ? v[SC_STOP] : n),
		        "scanner: need %g <= start_deg < stop_deg <= %g (have %g, %g)",
		        lms5xx_fov_start_deg(), lms5xx_fov_stop_deg(), sc->start_deg, sc->stop_deg);
		return -1;
	}
	if (v[SC_ECHOES]) {
		if (get_uint(c, v[SC_ECHOES], "scanner.echoes", 1, LMS5XX_MAX_ECHOES, &u) < 0)
			return -1;
		sc->echoes = (int)u;
	}
	if (v[SC_RSSI]) {
		const yaml_node_t *r = v[SC_RSSI];
		const char *s = yw_scalar(&c->d, r, "scanner", "rssi");
		if (!s)
			return -1;
		if (strcmp(s, "none") == 0)
			sc->rssi = SIM_RSSI_NONE;
		else if (strcmp(s, "8") == 0)
			sc->rssi = SIM_RSSI_8;
		else if (strcmp(s, "16") == 0)
			sc->rssi = SIM_RSSI_16;
		else {
			fail_at(c, r, "scanner.rssi: expected none, 8 or 16");
			return -1;
		}
	}
	if (v[SC_SIGMA]) {
		if (get_ranged(c, v[SC_SIGMA], "scanner.sigma_r_m", 0.0, 1.0, &sc->sigma_r_m) < 0)
			return -1;
	}
	if (v[SC_MAXR]) {
		if (get_double(c, v[SC_MAXR], "scanner.max_range_m", &sc->max_range_m) < 0)
			return -1;
		/* DIST1 is a uint16 in mm with scale 1.0: 65.535 m is the most it
		 * can carry; beyond that the device would report no echo. */
		if (sc->max_range_m <= 0.0 || sc->max_range_m > lms5xx.max_range_m) {
			fail_at(c, v[SC_MAXR], "scanner.max_range_m: must be in (0, %g]", lms5xx.max_range_m);
			return -1;
		}
	}
	if (v[SC_SERIAL]) {
		if (get_uint(c, v[SC_SERIAL], "scanner.serial_number", 0, UINT32_MAX, &u) < 0)
			return -1;
		sc->serial_number = (uint32_t)u;
	}
	if (v[SC_DEVNO]) {
		if (get_uint(c, v[SC_DEVNO], "scanner.device_number", 0, UINT16_MAX, &u) < 0)
			return -1;
		sc->device_number = (uint16_t)u;
	}
	if (v[SC_TGC]) {
		if (get_uint(c, v[SC_TGC], "scanner.first_telegram_counter", 0, UINT16_MAX, &u) < 0)
			return -1;
		sc->first_telegram_counter = (uint16_t)u;
	}
	if (v[SC_SCC]) {
		if (get_uint(c, v[SC_SCC], "scanner.first_scan_counter", 0, UINT16_MAX, &u) < 0)
			return -1;
		sc->first_scan_counter = (uint16_t)u;
	}
	if (v[SC_TICK]) {
		if (get_uint(c, v[SC_TICK], "scanner.first_tick_us", 0, UINT32_MAX, &u) < 0)
			return -1;
		sc->first_tick_us = (uint32_t)u;
	}
	if (v[SC_TXD]) {
		if (get_uint(c, v[SC_TXD], "scanner.tx_delay_us", 0, 1000000, &u) < 0)
			return -1;
		sc->tx_delay_us = (uint32_t)u;
	}
	if (v[SC_JIT]) {
		if (get_uint(c, v[SC_JIT], "scanner.tx_jitter_us", 0, 100000, &u) < 0)
			return -1;
		if (u > sc->tx_delay_us) {
			fail_at(c, v[SC_JIT], "scanner.tx_jitter_us: larger than tx_delay_us");
			return -1;
		}
		sc->tx_jitter_us = (uint32_t)u;
	}
	if (v[SC_SCALE] &&
	    get_ranged(c, v[SC_SCALE], "scanner.range_scale", 0.9, 1.1, &sc->range_scale) < 0)
		return -1;
	if (v[SC_BIAS] &&
	    get_ranged(c, v[SC_BIAS], "scanner.range_bias_m", -0.5, 0.5, &sc->range_bias_m) < 0)
		return -1;
	if (v[SC_DROP] && get_ranged(c, v[SC_DROP], "scanner.dropout_p", 0.0, 1.0, &sc->dropout_p) < 0)
		return -1;
	if (v[SC_SPOT] && get_ranged(c, v[SC_SPOT], "scanner.spot_mrad", 0.0, 20.0, &sc->spot_mrad) < 0)
		return -1;
	return 0;
}

/* Calls fn for each item of an optional sequence, bounded by max. */
static int for_each_item(struct ctx *c, const yaml_node_t *n, const char *what, unsigned max,
                         unsigned *count,
                         int (*fn)(struct ctx *, const yaml_node_t *, struct sim_scene *, unsigned),
                         struct sim_scene *s)
{
	if (n->type != YAML_SEQUENCE_NODE) {
		fail_at(c, n, "%s: expected a list", what);
		return -1;
	}
	unsigned have = (unsigned)yw_count(n);
	if (have > max) {
		fail_at(c, n, "%s: at most %u entries (found %u)", what, max, have);
		return -1;
	}
	for (unsigned i = 0; i < have; i++) {
		if (fn(c, yw_item(&c->d, n, i), s, i) < 0)
			return -1;
	}
	*count = have;
	return 0;
}

static const struct yw_key sphere_keys[] = {
	K("id"), K("centre_m"), K("radius_m"), K("appear_s"), K("leave_s"), { NULL, 0, NULL }
};

static int read_sphere(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	struct sim_sphere *sp = &s->spheres[i];
	if (read_map(c, n, "spheres[]", sphere_keys, v) < 0)
		return -1;
	if (need(c, n, v[0], "spheres[]", "id") < 0 ||
	    get_string(c, v[0], "spheres[].id", sp->id, sizeof sp->id) < 0)
		return -1;
	for (unsigned j = 0; j < i; j++)
		if (strcmp(s->spheres[j].id, sp->id) == 0) {
			fail_at(c, v[0], "spheres[].id: '%s' used twice", sp->id);
			return -1;
		}
	if (need(c, n, v[1], "spheres[]", "centre_m") < 0 ||
	    get_vec(c, v[1], "spheres[].centre_m", sp->centre_m, 3) < 0)
		return -1;
	sp->radius_m = 0.075;
	if (v[2]) {
		if (get_double(c, v[2], "spheres[].radius_m", &sp->radius_m) < 0)
			return -1;
		if (sp->radius_m <= 0.0 || sp->radius_m > 10.0) {
			fail_at(c, v[2], "spheres[].radius_m: must be in (0, 10] m");
			return -1;
		}
	}
	sp->appear_s = 0.0;
	sp->leave_s = INFINITY;
	if (v[3] && get_double(c, v[3], "spheres[].appear_s", &sp->appear_s) < 0)
		return -1;
	if (v[4] && get_double(c, v[4], "spheres[].leave_s", &sp->leave_s) < 0)
		return -1;
	if (sp->appear_s < 0.0 || sp->leave_s <= sp->appear_s) {
		fail_at(c, v[4] ? v[4] : n, "spheres[]: need 0 <= appear_s < leave_s");
		return -1;
	}
	return 0;
}

static const struct yw_key plane_keys[] = {
	K("name"), K("point"), K("normal"), K("transmit"), { NULL, 0, NULL }
};

static int read_plane(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	struct sim_plane *pl = &s->planes[i];
	if (read_map(c, n, "planes[]", plane_keys, v) < 0)
		return -1;
	if (need(c, n, v[0], "planes[]", "name") < 0 ||
	    get_string(c, v[0], "planes[].name", pl->name, sizeof pl->name) < 0)
		return -1;
	if (need(c, n, v[1], "planes[]", "point") < 0 ||
	    get_vec(c, v[1], "planes[].point", pl->point_m, 3) < 0)
		return -1;
	if (need(c, n, v[2], "planes[]", "normal") < 0 ||
	    get_vec(c, v[2], "planes[].normal", pl->normal, 3) < 0)
		return -1;
	double len = sim_norm3(pl->normal);
	if (!(len > 1e-9)) {
		fail_at(c, v[2], "planes[].normal: must not be zero");
		return -1;
	}
	for (int k = 0; k < 3; k++)
		pl->normal[k] /= len;
	if (v[3]) {
		if (yw_bool(&c->d, v[3], "planes[]", "transmit", &pl->transmit) < 0)
			return -1;
	}
	return 0;
}

static const struct yw_key pole_keys[] = {
	K("name"), K("base"), K("radius_m"), K("height_m"), { NULL, 0, NULL }
};

static int read_pole(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	struct sim_pole *po = &s->poles[i];
	if (read_map(c, n, "poles[]", pole_keys, v) < 0)
		return -1;
	if (need(c, n, v[0], "poles[]", "name") < 0 ||
	    get_string(c, v[0], "poles[].name", po->name, sizeof po->name) < 0)
		return -1;
	if (need(c, n, v[1], "poles[]", "base") < 0 ||
	    get_vec(c, v[1], "poles[].base", po->base_m, 3) < 0)
		return -1;
	if (need(c, n, v[2], "poles[]", "radius_m") < 0 ||
	    get_double(c, v[2], "poles[].radius_m", &po->radius_m) < 0)
		return -1;
	if (need(c, n, v[3], "poles[]", "height_m") < 0 ||
	    get_double(c, v[3], "poles[].height_m", &po->height_m) < 0)
		return -1;
	if (po->radius_m <= 0.0 || po->height_m <= 0.0) {
		fail_at(c, n, "poles[]: radius_m and height_m must be > 0");
		return -1;
	}
	return 0;
}

static const struct yw_key wall_keys[] = {
	K("name"), K("from"), K("to"), K("height_m"), { NULL, 0, NULL }
};

static int read_wall(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	struct sim_wall *wa = &s->walls[i];
	if (read_map(c, n, "walls[]", wall_keys, v) < 0)
		return -1;
	if (need(c, n, v[0], "walls[]", "name") < 0 ||
	    get_string(c, v[0], "walls[].name", wa->name, sizeof wa->name) < 0)
		return -1;
	if (need(c, n, v[1], "walls[]", "from") < 0 || get_vec(c, v[1], "walls[].from", wa->from_m, 3) < 0)
		return -1;
	if (need(c, n, v[2], "walls[]", "to") < 0 || get_vec(c, v[2], "walls[].to", wa->to_m, 3) < 0)
		return -1;
	if (need(c, n, v[3], "walls[]", "height_m") < 0 ||
	    get_double(c, v[3], "walls[].height_m", &wa->height_m) < 0)
		return -1;
	if (!(wa->height_m > 0.0)) {
		fail_at(c, v[3], "walls[].height_m: must be > 0");
		return -1;
	}
	if (hypot(wa->to_m[0] - wa->from_m[0], wa->to_m[1] - wa->from_m[1]) < 1e-3) {
		fail_at(c, v[2], "walls[].to: must be at least 1 mm from 'from' in x-y");
		return -1;
	}
	return 0;
}

static const struct yw_key walker_keys[] = {
	K("name"), K("from"), K("to"), K("speed_mps"), K("pause_s"), K("leg_radius_m"),
	K("leg_height_m"), { NULL, 0, NULL }
};

static int read_walker(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	struct sim_walker *wk = &s->walkers[i];
	wk->speed_mps = 1.2;        /* an unhurried walk */
	wk->pause_s = 0.0;
	wk->leg_radius_m = 0.06;    /* a trousered calf, 12 cm across */
	wk->leg_height_m = 0.85;
	if (read_map(c, n, "walkers[]", walker_keys, v) < 0)
		return -1;
	if (need(c, n, v[0], "walkers[]", "name") < 0 ||
	    get_string(c, v[0], "walkers[].name", wk->name, sizeof wk->name) < 0)
		return -1;
	if (need(c, n, v[1], "walkers[]", "from") < 0 ||
	    get_vec(c, v[1], "walkers[].from", wk->from_m, 3) < 0)
		return -1;
	if (need(c, n, v[2], "walkers[]", "to") < 0 || get_vec(c, v[2], "walkers[].to", wk->to_m, 3) < 0)
		return -1;
	if ((v[3] && get_double(c, v[3], "walkers[].speed_mps", &wk->speed_mps) < 0) ||
	    (v[4] && get_double(c, v[4], "walkers[].pause_s", &wk->pause_s) < 0) ||
	    (v[5] && get_double(c, v[5], "walkers[].leg_radius_m", &wk->leg_radius_m) < 0) ||
	    (v[6] && get_double(c, v[6], "walkers[].leg_height_m", &wk->leg_height_m) < 0))
		return -1;
	if (!(wk->speed_mps > 0.0) || !(wk->pause_s >= 0.0) || !(wk->leg_radius_m > 0.0) ||
	    !(wk->leg_height_m > 0.0)) {
		fail_at(c, n, "walkers[]: speed_mps, leg_radius_m and leg_height_m must be > 0, pause_s >= 0");
		return -1;
	}
	if (hypot(wk->to_m[0] - wk->from_m[0], wk->to_m[1] - wk->from_m[1]) < 0.1) {
		fail_at(c, v[2], "walkers[].to: the path must be at least 0.1 m long in x-y");
		return -1;
	}
	return 0;
}

/* Gait: a step of WALK_STEP_M, legs WALK_STANCE_M apart across the path;
 * each foot swings ±half a step about the body's position. */
#define WALK_STEP_M 0.7
#define WALK_STANCE_M 0.2

void sim_walker_legs(const struct sim_walker *w, double t_s, struct sim_pole legs[2])
{
	double dx = w->to_m[0] - w->from_m[0], dy = w->to_m[1] - w->from_m[1];
	double L = hypot(dx, dy), ux = dx / L, uy = dy / L;
	double leg_s = L / w->speed_mps, cycle = 2.0 * (leg_s + w->pause_s);
	double tc = fmod(t_s >= 0.0 ? t_s : 0.0, cycle), along, swing = 0.0;
	if (tc < leg_s) {                        /* from -> to */
		along = tc * w->speed_mps;
		swing = sin(M_PI * along / WALK_STEP_M);
	} else if (tc < leg_s + w->pause_s) {    /* standing at 'to' */
		along = L;
	} else if (tc < 2.0 * leg_s + w->pause_s) { /* back */
		along = L - (tc - leg_s - w->pause_s) * w->speed_mps;
		swing = sin(M_PI * along / WALK_STEP_M);
	} else {                                 /* standing at 'from' */
		along = 0.0;
	}
	for (int k = 0; k < 2; k++) {
		double side = k ? 0.5 * WALK_STANCE_M : -0.5 * WALK_STANCE_M;
		double fore = (k ? 1.0 : -1.0) * 0.5 * WALK_STEP_M * 0.5 * swing;
		struct sim_pole *p = &legs[k];
		p->name[0] = '\0'; /* called per ray: no formatting here */
		p->base_m[0] = w->from_m[0] + (along + fore) * ux - side * uy;
		p->base_m[1] = w->from_m[1] + (along + fore) * uy + side * ux;
		p->base_m[2] = w->from_m[2];
		p->radius_m = w->leg_radius_m;
		p->height_m = w->leg_height_m;
	}
}

static const struct yw_key roof_keys[] = {
	K("C1"), K("C2"), K("C3"), K("C4"), K("C5"), K("C6"), K("antenna_height_m"), { NULL, 0, NULL }
};

static int read_roof(struct ctx *c, const yaml_node_t *n, struct sim_scene *s)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	if (read_map(c, n, "roof", roof_keys, v) < 0)
		return -1;
	for (int i = 0; i < SIM_ROOF_POINTS; i++) {
		char key[16];
		snprintf(key, sizeof key, "roof.%s", roof_keys[i].name);
		if (need(c, n, v[i], "roof", roof_keys[i].name) < 0 || get_vec(c, v[i], key, s->roof_m[i], 3) < 0)
			return -1;
	}
	if (v[6]) {
		if (get_ranged(c, v[6], "roof.antenna_height_m", 0.0, 5.0, &s->antenna_height_m) < 0)
			return -1;
	}
	s->has_roof = 1;
	return 0;
}

enum { TS_POSE, TS_SIGMA, TS_SETUPS, TS_HI, TS_FACES, TS_ROUNDS, TS_SHZ, TS_SV, TS_SD, TS_PPM,
       TS_CENTRING, TS_COLL, TS_TILT, TS_INDEX };
static const struct yw_key ts_keys[] = {
	K("vehicle_to_ts"), K("sigma_m"), K("setups"), K("instrument_height_m"), K("faces"),
	K("rounds"), K("sigma_hz_arcsec"), K("sigma_v_arcsec"), K("sigma_d_mm"), K("sigma_d_ppm"),
	K("centring_mm"), K("collimation_arcsec"), K("tilting_axis_arcsec"),
	K("vertical_index_arcsec"), { NULL, 0, NULL }
};

static int read_setup(struct ctx *c, const yaml_node_t *n, struct sim_scene *s, unsigned i)
{
	return get_vec(c, n, "total_station.setups[]", s->setup_mark_ts_m[i], 3);
}

/* The raw survey's keys: the instrument model's bounds are wider than any
 * total station in use (0.5" to 20", 0.3 to 10 mm; errors of a few tens of
 * seconds, an instrument out of adjustment a few minutes). */
static int read_ts_raw(struct ctx *c, const yaml_node_t **v, struct sim_scene *s)
{
	if (v[TS_SETUPS]) {
		if (for_each_item(c, v[TS_SETUPS], "total_station.setups", SIM_TS_MAX_SETUPS,
		                  &s->n_setups, read_setup, s) < 0)
			return -1;
		if (s->n_setups == 0) {
			fail_at(c, v[TS_SETUPS], "total_station.setups: at least one set-up");
			return -1;
		}
	}
	unsigned long u;
	if (v[TS_FACES]) {
		if (get_uint(c, v[TS_FACES], "total_station.faces", 1, 2, &u) < 0)
			return -1;
		s->faces = (int)u;
	}
	if (v[TS_ROUNDS]) {
		if (get_uint(c, v[TS_ROUNDS], "total_station.rounds", 1, 10, &u) < 0)
			return -1;
		s->rounds = (int)u;
	}
	const struct { int row; const char *key; double lo, hi; double *dst; } r[] = {
		{ TS_HI, "total_station.instrument_height_m", 0.0, 3.0, &s->instrument_height_m },
		{ TS_SHZ, "total_station.sigma_hz_arcsec", 0.0, 60.0, &s->sigma_hz_arcsec },
		{ TS_SV, "total_station.sigma_v_arcsec", 0.0, 60.0, &s->sigma_v_arcsec },
		{ TS_SD, "total_station.sigma_d_mm", 0.0, 50.0, &s->sigma_d_mm },
		{ TS_PPM, "total_station.sigma_d_ppm", 0.0, 100.0, &s->sigma_d_ppm },
		{ TS_CENTRING, "total_station.centring_mm", 0.0, 50.0, &s->centring_mm },
		{ TS_COLL, "total_station.collimation_arcsec", -600.0, 600.0, &s->collimation_arcsec },
		{ TS_TILT, "total_station.tilting_axis_arcsec", -600.0, 600.0, &s->tilting_axis_arcsec },
		{ TS_INDEX, "total_station.vertical_index_arcsec", -600.0, 600.0,
		  &s->vertical_index_arcsec },
	};
	for (size_t k = 0; k < sizeof r / sizeof r[0]; k++)
		if (v[r[k].row] && get_ranged(c, v[r[k].row], r[k].key, r[k].lo, r[k].hi, r[k].dst) < 0)
			return -1;
	return 0;
}

static int read_ts(struct ctx *c, const yaml_node_t *n, struct sim_scene *s)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	if (read_map(c, n, "total_station", ts_keys, v) < 0)
		return -1;
	if (need(c, n, v[TS_POSE], "total_station", "vehicle_to_ts") < 0 ||
	    get_vec(c, v[TS_POSE], "total_station.vehicle_to_ts", s->vehicle_to_ts, 6) < 0)
		return -1;
	if (v[TS_SIGMA]) {
		if (get_ranged(c, v[TS_SIGMA], "total_station.sigma_m", 0.0, 1.0, &s->ts_sigma_m) < 0)
			return -1;
	}
	if (read_ts_raw(c, v, s) < 0)
		return -1;
	s->has_total_station = 1;
	return 0;
}

static const struct yw_key feature_keys[] = {
	K("id"), K("point_scanner_m"), { NULL, 0, NULL }
};

static int read_feature(struct ctx *c, const yaml_node_t *n, struct sim_scene *s)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	if (read_map(c, n, "feature", feature_keys, v) < 0)
		return -1;
	if (v[0] && get_string(c, v[0], "feature.id", s->feature_id, sizeof s->feature_id) < 0)
		return -1;
	if (v[1] && get_vec(c, v[1], "feature.point_scanner_m", s->feature_scanner_m, 3) < 0)
		return -1;
	return 0;
}

static const struct yw_key top_keys[] = {
	K("scanner"), K("spheres"), K("planes"), K("poles"), K("roof"), K("total_station"),
	K("feature"), K("walls"), K("walkers"), { NULL, 0, NULL }
};

static void set_defaults(struct sim_scene *s)
{
	memset(s, 0, sizeof *s);
	struct sim_scanner *sc = &s->scanner;
	snprintf(sc->name, sizeof sc->name, "scanner");
	sc->frequency_hz = lms5xx_mode_hz(lms5xx.default_mode);
	sc->resolution_deg = lms5xx_mode_deg(lms5xx.default_mode);
	sc->start_deg = lms5xx_fov_start_deg();
	sc->stop_deg = lms5xx_fov_stop_deg();
	sc->echoes = 1;
	sc->rssi = SIM_RSSI_8;
	sc->sigma_r_m = lms5xx.range_noise_m;
	sc->range_scale = 1.0;
	sc->max_range_m = lms5xx.max_range_m;
	sc->serial_number = 18110550u;
	sc->device_number = 1;
	sc->tx_delay_us = 40500;
	s->antenna_height_m = 0.317;
	/* The raw survey's defaults: a 1" instrument with 1 mm + 1.5 ppm, as
	 * on the data sheets of the total stations used for such work. */
	s->instrument_height_m = 1.6;
	s->faces = 2;
	s->rounds = 1;
	s->sigma_hz_arcsec = 1.0;
	s->sigma_v_arcsec = 1.0;
	s->sigma_d_mm = 1.0;
	s->sigma_d_ppm = 1.5;
	snprintf(s->feature_id, sizeof s->feature_id, "201");
	s->feature_scanner_m[1] = -0.063;
}

static int read_root(struct ctx *c, const yaml_node_t *root, struct sim_scene *s)
{
	const yaml_node_t *v[MAP_MAX_KEYS];
	if (read_map(c, root, "scene", top_keys, v) < 0)
		return -1;
	if (need(c, root, v[0], "scene", "scanner") < 0 || read_scanner(c, v[0], &s->scanner) < 0)
		return -1;
	if (v[1] && for_each_item(c, v[1], "spheres", SIM_SCENE_MAX_SPHERES, &s->n_spheres,
	                          read_sphere, s) < 0)
		return -1;
	if (v[2] && for_each_item(c, v[2], "planes", SIM_SCENE_MAX_PLANES, &s->n_planes,
	                          read_plane, s) < 0)
		return -1;
	if (v[3] && for_each_item(c, v[3], "poles", SIM_SCENE_MAX_POLES, &s->n_poles,
	                          read_pole, s) < 0)
		return -1;
	if (v[4] && read_roof(c, v[4], s) < 0)
		return -1;
	if (v[5] && read_ts(c, v[5], s) < 0)
		return -1;
	if (v[6] && read_feature(c, v[6], s) < 0)
		return -1;
	if (v[7] && for_each_item(c, v[7], "walls", SIM_SCENE_MAX_WALLS, &s->n_walls, read_wall, s) < 0)
		return -1;
	if (v[8] && for_each_item(c, v[8], "walkers", SIM_SCENE_MAX_WALKERS, &s->n_walkers,
	                          read_walker, s) < 0)
		return -1;
	/* The survey names every point by id: C1..C6, the feature point and
	 * the spheres must not share one. */
	for (unsigned i = 0; i < s->n_spheres; i++) {
		const char *id = s->spheres[i].id;
		int roof = id[0] == 'C' && id[1] >= '1' && id[1] <= '6' && id[2] == '\0';
		if (roof || strcmp(id, s->feature_id) == 0) {
			fail_at(c, v[1], "spheres: id '%s' is also the id of a %s point", id,
			        roof ? "roof" : "feature");
			return -1;
		}
	}
	return 0;
}

int sim_scene_parse(const char *name, const char *text, size_t len, struct sim_scene *s,
                    char *err, size_t err_cap)
{
	set_defaults(s);
	snprintf(s->path, sizeof s->path, "%s", name);
	if (err_cap)
		err[0] = '\0';

	struct yw_errors e = { err, err_cap, 0, 1 };
	struct ctx c = { { .file = name, .err = &e } };
	int rc;
	yaml_node_t *root = yw_load(&c.d, text, len, "scene", &rc);
	if (root) {
		rc = read_root(&c, root, s) < 0 || e.n ? -1 : 0;
	} else if (rc == 0) {
		yaml_mark_t start = { 0, 0, 0 };
		yw_error_mark(&c.d, &start, "empty scene (need at least 'scanner:')");
		rc = -1;
	}
	yw_unload(&c.d);
	if (rc == 0) {
		/* What the scan builder relies on once the scene is valid: a
		 * scan line fits a telegram, and every echo has its channel. */
		assert(sim_beam_count(s->scanner.start_deg, s->scanner.stop_deg, s->scanner.resolution_deg) <=
		       LMS5XX_MAX_POINTS);
		assert(s->scanner.echoes >= 1 && s->scanner.echoes <= LMS5XX_MAX_ECHOES);
		sim_pose_from6(&s->scanner.vehicle_T_scanner, s->scanner.pose);
		sim_pose_from6(&s->ts_T_vehicle, s->vehicle_to_ts);
	}
	return rc;
}

int sim_scene_load(const char *path, struct sim_scene *s, char *err, size_t err_cap)
{
	char *buf;
	size_t n;
	switch (yw_read_file(path, SCENE_FILE_MAX, &buf, &n)) {
	case YW_READ_OK:
		break;
	case YW_READ_OPEN:
		snprintf(err, err_cap, "%s: %s", path, strerror(errno));
		return -1;
	case YW_READ_NOMEM:
		snprintf(err, err_cap, "%s: out of memory", path);
		return -1;
	case YW_READ_IO:
		snprintf(err, err_cap, "%s: read error", path);
		return -1;
	case YW_READ_TOO_BIG:
		snprintf(err, err_cap, "%s: larger than %u bytes, not a scene", path, SCENE_FILE_MAX);
		return -1;
	}
	int rc = sim_scene_parse(path, buf, n, s, err, err_cap);
	free(buf);
	return rc;
}

/* ---- LMS511 scan geometry ----------------------------------------------- */

unsigned sim_beam_count(double start_deg, double stop_deg, double resolution_deg)
{
	return (unsigned)lround((stop_deg - start_deg) / resolution_deg) + 1u;
}
