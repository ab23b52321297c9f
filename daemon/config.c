/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * config.c — table-driven YAML configuration loader (config.h).
 *
 * The walk itself (positions, duplicate and unknown keys, the message
 * format FILE:LINE:COL) is the shared schema walker, yamlwalk.h.  The tables
 * below are the single list of keys: a key not in a table is an error, a key
 * in it has a default unless required.  Allocation happens only while
 * loading (libyaml's tree), never later.
 */
#include "config.h"
#include "cola.h"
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

enum cfg_type {
	CT_DOUBLE,    /* finite real in [min, max] */
	CT_INT,       /* integer in [min, max] */
	CT_STR,       /* any non-empty string up to size-1 */
	CT_NAME,      /* [a-z0-9_-]+ */
	CT_SIDE,      /* positive | negative -> +1 / -1 */
	CT_SCANMODE,  /* keep | set */
	CT_HEX32,     /* 8 hex digits (SOPAS password hash) */
	CT_PATTERNS,  /* mapping of tone pattern name -> [[hz, s], ...] */
};

struct cfg_key {
	struct yw_key k;       /* name, required, handler (set_value) */
	enum cfg_type type;
	size_t        off;     /* into the section's struct */
	size_t        size;    /* for strings: buffer size */
	double        min, max;
};

static int set_value(struct yw_doc *d, const char *where, const struct yw_key *row,
                     const yaml_node_t *v, void *base);

#define F(s, m) offsetof(s, m), sizeof(((s *)0)->m)

static const struct cfg_key scanner_keys[] = {
	{ { "name", 1, set_value }, CT_NAME,      F(struct cfg_scanner, name), 0, 0 },
	{ { "host", 1, set_value }, CT_STR,       F(struct cfg_scanner, host), 0, 0 },
	{ { "port", 0, set_value }, CT_INT,       F(struct cfg_scanner, port), 1, 65535 },
	{ { "side", 1, set_value }, CT_SIDE,      F(struct cfg_scanner, side), 0, 0 },
	{ { "scan_config", 0, set_value }, CT_SCANMODE,  F(struct cfg_scanner, scan_mode), 0, 0 },
	/* Bounds of the number alone; the pair must then be one the device
	 * accepts (proto/lms5xx.h, checked in parse_scanner), and the device
	 * still has the final word through the mLMPsetscancfg status byte. */
	{ { "frequency_hz", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, frequency_hz), 1, 100 },
	{ { "resolution_deg", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, resolution_deg), 0.04, 1 },
	{ { "echo", 0, set_value }, CT_INT,       F(struct cfg_scanner, echo), 1, LMS5XX_MAX_ECHOES },
	{ { "connect_timeout_s", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, connect_timeout_s), 0.1, 600 },
	{ { "answer_timeout_s", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, answer_timeout_s), 0.1, 600 },
	{ { "boot_timeout_s", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, boot_timeout_s), 0, 3600 },
	{ { "watchdog_scans", 0, set_value }, CT_INT,       F(struct cfg_scanner, watchdog_scans), 2, 10000 },
	{ { "login_level", 0, set_value }, CT_INT,       F(struct cfg_scanner, login_level), 2, 4 },
	{ { "password_hash", 0, set_value }, CT_HEX32,     F(struct cfg_scanner, password_hash), 0, 0 },
	{ { "record", 0, set_value }, CT_STR,       F(struct cfg_scanner, record), 0, 0 },
	{ { "range_noise_m", 0, set_value }, CT_DOUBLE,    F(struct cfg_scanner, range_noise_m), 0.0001, 0.5 },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

static const struct cfg_key sphere_keys[] = {
	{ { "radius_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, sphere_radius_m), 0.005, 1.0 },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

static const struct cfg_key detection_keys[] = {
	{ { "min_range_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, detect.min_range_m), 0, 100 },
	{ { "max_range_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, detect.max_range_m), 0.1, 1000 },
	{ { "min_points", 0, set_value }, CT_INT,     F(struct cfg, detect.min_points), 3, LMS5XX_MAX_POINTS },
	{ { "trim_end_beams", 0, set_value }, CT_INT,     F(struct cfg, detect.trim_end_beams), 0, 100 },
	{ { "radius_tol_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, detect.radius_tol_m), 0, 1 },
	{ { "rms_factor", 0, set_value }, CT_DOUBLE,  F(struct cfg, detect.rms_factor), 0.1, 100 },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

static const struct cfg_key tracking_keys[] = {
	{ { "lock_min_scans", 0, set_value }, CT_INT,     F(struct cfg, track.lock_min_scans), 1, 100000 },
	{ { "lock_sigma_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.lock_sigma_m), 1e-6, 1 },
	{ { "assoc_dist_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.assoc_dist_m), 1e-4, 10 },
	{ { "absent_s", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.absent_s), 0.01, 3600 },
	{ { "update_interval_s", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.update_interval_s), 0.01, 3600 },
	{ { "s_min_good_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.s_min_good_m), 0, 1 },
	{ { "s_max_good_m", 0, set_value }, CT_DOUBLE,  F(struct cfg, track.s_max_good_m), 0, 1 },
	{ { "min_points_good", 0, set_value }, CT_INT,     F(struct cfg, track.min_points_good), 1, LMS5XX_MAX_POINTS },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

static const struct cfg_key results_keys[] = {
	{ { "dir", 0, set_value }, CT_STR,  F(struct cfg, results_dir), 0, 0 },
	{ { "file", 0, set_value }, CT_STR,  F(struct cfg, results_file), 0, 0 },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

static const struct cfg_key beep_keys[] = {
	{ { "device", 0, set_value }, CT_STR,       F(struct cfg, beep_device), 0, 0 },
	{ { "patterns", 0, set_value }, CT_PATTERNS,  F(struct cfg, beep_pattern), 0, 0 },
	{ { NULL, 0, NULL }, 0, 0, 0, 0, 0 }
};

#undef F

/* ---- scalars ------------------------------------------------------- */

static const char *scalar(const yaml_node_t *n)
{
	return yw_text(n);
}

/* ---- beep.patterns -------------------------------------------------- */

/* Configuration names of the patterns, by enum beep_pattern. */
static const char *const pattern_keys[BEEP_N_PATTERNS] = {
	[BEEP_LOCKED_GOOD] = "locked_good",
	[BEEP_LOCKED_POOR] = "locked_poor",
	[BEEP_LOST] = "lost",
	[BEEP_DISCONNECTED] = "disconnected",
	[BEEP_NOT_SAVED] = "not_saved",
	[BEEP_STANDING] = "standing",
};

const char *cfg_beep_pattern_key(enum beep_pattern p)
{
	if ((int)p < 0 || p >= BEEP_N_PATTERNS)
		return NULL;
	assert(pattern_keys[p] != NULL);   /* every pattern has its key */
	return pattern_keys[p];
}

/* A scalar that is a plain number: not null, no NUL bytes. */
static const char *number_text(const yaml_node_t *n)
{
	if (n->type != YAML_SCALAR_NODE || yw_is_null(n))
		return NULL;
	const char *s = scalar(n);
	if (strlen(s) != n->data.scalar.length)
		return NULL;
	return s;
}

/* One step [hz, seconds] of pattern name, the i-th of its list. */
static int parse_step(struct yw_doc *x, const char *name, int i, const yaml_node_t *n,
                      struct beep_step *out)
{
	int pair = n->type == YAML_SEQUENCE_NODE &&
	           n->data.sequence.items.top - n->data.sequence.items.start == 2;
	if (!pair) {
		yw_error(x, n, "beep.patterns.%s[%d]: expected a pair [hz, seconds]", name, i);
		return -1;
	}
	yaml_node_t *hn = yaml_document_get_node(&x->doc, n->data.sequence.items.start[0]);
	yaml_node_t *dn = yaml_document_get_node(&x->doc, n->data.sequence.items.start[1]);
	if (!hn || !dn)
		return -1;
	int rc = 0;
	const char *hs = number_text(hn), *ds = number_text(dn);
	char *end;
	long hz = 0;
	if (!hs) {
		yw_error(x, hn, "beep.patterns.%s[%d]: hz: expected an integer", name, i);
		rc = -1;
	} else {
		errno = 0;
		hz = strtol(hs, &end, 10);
		if (end == hs || *end != '\0' || errno == ERANGE) {
			yw_error(x, hn, "beep.patterns.%s[%d]: hz '%s' is not an integer", name, i, hs);
			rc = -1;
		} else if (hz != 0 && (hz < BEEP_HZ_MIN || hz > BEEP_HZ_MAX)) {
			yw_error(x, hn, "beep.patterns.%s[%d]: hz %ld must be 0 (silence) or %d..%d",
			        name, i, hz, BEEP_HZ_MIN, BEEP_HZ_MAX);
			rc = -1;
		}
	}
	double d_s = 0;
	if (!ds) {
		yw_error(x, dn, "beep.patterns.%s[%d]: seconds: expected a number", name, i);
		rc = -1;
	} else {
		errno = 0;
		d_s = strtod(ds, &end);
		if (end == ds || *end != '\0' || errno == ERANGE || !isfinite(d_s)) {
			yw_error(x, dn, "beep.patterns.%s[%d]: seconds '%s' is not a number", name, i, ds);
			rc = -1;
		} else if (d_s < BEEP_STEP_MS_MIN * 1e-3 || d_s > BEEP_STEP_MS_MAX * 1e-3) {
			yw_error(x, dn, "beep.patterns.%s[%d]: %g s out of range [%g, %g]", name, i, d_s,
			        BEEP_STEP_MS_MIN * 1e-3, BEEP_STEP_MS_MAX * 1e-3);
			rc = -1;
		}
	}
	if (rc == 0) {
		out->hz = (int)hz;
		out->ms = (int)lround(d_s * 1e3);   /* the beeper counts whole ms */
	}
	return rc;
}

/* beep.patterns: a mapping of pattern names, each to a list of steps.
 * Patterns not named keep their built-in steps. */
static int parse_patterns(struct yw_doc *x, const yaml_node_t *map, struct beep_steps *pat)
{
	if (map->type != YAML_MAPPING_NODE) {
		yw_error(x, map, "beep.patterns: expected a mapping of pattern names");
		return -1;
	}
	const yaml_node_t *seen[BEEP_N_PATTERNS] = { 0 };
	int rc = 0;
	for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
		yaml_node_t *kn = yaml_document_get_node(&x->doc, p->key);
		yaml_node_t *vn = yaml_document_get_node(&x->doc, p->value);
		if (!kn || !vn)
			continue;
		if (kn->type != YAML_SCALAR_NODE) {
			yw_error(x, kn, "beep.patterns: keys must be scalars");
			rc = -1;
			continue;
		}
		const char *name = scalar(kn);
		int k;
		for (k = 0; k < BEEP_N_PATTERNS; k++)
			if (!strcmp(name, pattern_keys[k]))
				break;
		if (k == BEEP_N_PATTERNS) {
			yw_error(x, kn, "beep.patterns: unknown pattern '%s' (locked_good, locked_poor, lost, disconnected, not_saved, standing)",
			        name);
			rc = -1;
			continue;
		}
		if (seen[k]) {
			yw_error(x, kn, "beep.patterns: duplicate pattern '%s' (first at line %u)", name,
			        (unsigned)seen[k]->start_mark.line + 1);
			rc = -1;
			continue;
		}
		seen[k] = kn;
		if (vn->type != YAML_SEQUENCE_NODE) {
			yw_error(x, vn, "beep.patterns.%s: expected a list of [hz, seconds] steps", name);
			rc = -1;
			continue;
		}
		int n = (int)(vn->data.sequence.items.top - vn->data.sequence.items.start);
		if (n == 0) {
			yw_error(x, vn, "beep.patterns.%s: empty list: a pattern needs at least one step", name);
			rc = -1;
			continue;
		}
		if (n > BEEP_MAX_STEPS) {
			yw_error(x, vn, "beep.patterns.%s: %d steps, at most %d", name, n, BEEP_MAX_STEPS);
			rc = -1;
			continue;
		}
		struct beep_steps got;
		memset(&got, 0, sizeof got);
		int ok = 1;
		for (int i = 0; i < n; i++) {
			yaml_node_t *sn = yaml_document_get_node(&x->doc, vn->data.sequence.items.start[i]);
			if (!sn || parse_step(x, name, i, sn, &got.step[i]) < 0)
				ok = 0;
		}
		if (!ok) {
			rc = -1;
			continue;
		}
		got.n = n;
		pat[k] = got;
	}
	return rc;
}

void cfg_apply_beep_patterns(const struct cfg *c, struct beep *b)
{
	for (int p = 0; p < BEEP_N_PATTERNS; p++)
		/* Cannot fail: the loader checked the same limits. */
		(void)beep_set_pattern(b, (enum beep_pattern)p, c->beep_pattern[p].step, c->beep_pattern[p].n);
}

/* ---- key values ---------------------------------------------------- */

/* The handler of every cfg_key row: converts v by the row's type. */
static int set_value(struct yw_doc *x, const char *where, const struct yw_key *row,
                     const yaml_node_t *v, void *base)
{
	const struct cfg_key *k = (const struct cfg_key *)(const void *)row;
	char *dst = (char *)base + k->off;
	if (k->type == CT_PATTERNS)
		return parse_patterns(x, v, (struct beep_steps *)(void *)dst);
	const char *s = yw_scalar(x, v, where, k->k.name);
	if (!s)
		return -1;
	char *end;
	switch (k->type) {
	case CT_DOUBLE:
		return yw_double(x, v, where, k->k.name, k->min, k->max, (double *)(void *)dst);
	case CT_INT: {
		long l;
		if (yw_long(x, v, where, k->k.name, (long)k->min, (long)k->max, &l) < 0)
			return -1;
		if (k->size == sizeof(uint16_t))
			*(uint16_t *)(void *)dst = (uint16_t)l;
		else
			*(int *)(void *)dst = (int)l;
		return 0;
	}
	case CT_STR:
		return yw_string(x, v, where, k->k.name, dst, k->size);
	case CT_NAME:
		if (yw_string(x, v, where, k->k.name, dst, k->size) < 0)
			return -1;
		for (const char *p = s; *p; p++) {
			if (!((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '_' || *p == '-')) {
				yw_error(x, v, "%s.%s: '%s' must match [a-z0-9_-]+", where, k->k.name, s);
				return -1;
			}
		}
		return 0;
	case CT_SIDE:
		if (!strcmp(s, "positive"))
			*(int *)(void *)dst = 1;
		else if (!strcmp(s, "negative"))
			*(int *)(void *)dst = -1;
		else {
			yw_error(x, v, "%s.%s: '%s' must be positive or negative", where, k->k.name, s);
			return -1;
		}
		return 0;
	case CT_SCANMODE:
		if (!strcmp(s, "keep"))
			*(enum cfg_scan_mode *)(void *)dst = CFG_SCAN_KEEP;
		else if (!strcmp(s, "set"))
			*(enum cfg_scan_mode *)(void *)dst = CFG_SCAN_SET;
		else {
			yw_error(x, v, "%s.%s: '%s' must be keep or set", where, k->k.name, s);
			return -1;
		}
		return 0;
	case CT_HEX32: {
		const char *h = s;
		if (h[0] == '0' && (h[1] == 'x' || h[1] == 'X'))
			h += 2;
		size_t hl = strlen(h);
		errno = 0;
		unsigned long u = strtoul(h, &end, 16);
		if (hl == 0 || hl > 8 || *end != '\0' || errno == ERANGE || h[0] == '-' || h[0] == '+') {
			yw_error(x, v, "%s.%s: '%s' is not a 32-bit hex number", where, k->k.name, s);
			return -1;
		}
		*(uint32_t *)(void *)dst = (uint32_t)u;
		return 0;
	}
	case CT_PATTERNS:   /* handled before the scalar checks */
		break;
	}
	return -1;
}

static void parse_scanner(struct yw_doc *x, struct cfg *c, int i, const yaml_node_t *n,
                          const yaml_node_t **name_node)
{
	static const struct yw_table table = YW_TABLE(scanner_keys);
	struct cfg_scanner *s = &c->scanner[i];
	const yaml_node_t *seen[YW_MAX_ROWS];
	char where[32];
	snprintf(where, sizeof where, "scanners[%d]", i);
	yw_walk(x, where, n, &table, s, seen, NULL);
	const yaml_node_t *mode_n = seen[yw_find(&table, "scan_config")];
	const yaml_node_t *fq_n = seen[yw_find(&table, "frequency_hz")];
	const yaml_node_t *rs_n = seen[yw_find(&table, "resolution_deg")];
	*name_node = seen[yw_find(&table, "name")];
	if (!seen[yw_find(&table, "password_hash")])   /* the documented hash of the chosen level */
		s->password_hash = s->login_level == 2 ? COLA_HASH_MAINTENANCE
		                 : s->login_level == 4 ? COLA_HASH_SERVICE : COLA_HASH_CLIENT;
	if (!mode_n && (fq_n || rs_n))
		s->scan_mode = CFG_SCAN_SET;   /* naming a setting means "set it" */
	if (mode_n && s->scan_mode == CFG_SCAN_KEEP && (fq_n || rs_n))
		yw_error(x, fq_n ? fq_n : rs_n, "%s: scan_config: keep contradicts %s", where,
		         fq_n ? "frequency_hz" : "resolution_deg");
	else if (s->scan_mode == CFG_SCAN_SET && !lms5xx_config_accepted(s->frequency_hz, s->resolution_deg)) {
		/* Refused here rather than by the device at every connection, with
		 * what it would take instead.  Reported at the key that was given
		 * last in the pair: the one to change, most often. */
		char modes[256];
		const yaml_node_t *at = rs_n ? rs_n : fq_n ? fq_n : mode_n;
		yw_error(x, at ? at : n, "%s: %g Hz at %g° is not a scan configuration of the %s "
		         "(it accepts %s)", where, s->frequency_hz, s->resolution_deg, lms5xx.family,
		         lms5xx_modes_text(modes, sizeof modes));
	}
}

static void cfg_scanner_defaults(struct cfg_scanner *s)
{
	memset(s, 0, sizeof *s);
	s->port = lms5xx.port_cola_b;
	s->side = 1;
	s->scan_mode = CFG_SCAN_KEEP;
	s->frequency_hz = lms5xx_mode_hz(lms5xx.default_mode);
	s->resolution_deg = lms5xx_mode_deg(lms5xx.default_mode);
	s->echo = 1;
	s->connect_timeout_s = 5.0;
	s->answer_timeout_s = 5.0;
	s->boot_timeout_s = 120.0;
	s->watchdog_scans = 25;   /* 1 s at 25 Hz: a host or network hiccup of a few periods must not cost a reconnection */
	s->login_level = 3;
	s->password_hash = 0xF4724744u;
	s->range_noise_m = lms5xx.range_noise_m;
}

void cfg_defaults(struct cfg *c)
{
	memset(c, 0, sizeof *c);
	c->sphere_radius_m = 0.075;
	detect_params_default(&c->detect);
	track_params_default(&c->track);
	snprintf(c->results_dir, sizeof c->results_dir, "%s", "/var/lib/lmscald");
	snprintf(c->beep_device, sizeof c->beep_device, "%s", "none");
	for (int p = 0; p < BEEP_N_PATTERNS; p++)
		c->beep_pattern[p].n = beep_default_pattern((enum beep_pattern)p, c->beep_pattern[p].step);
	for (int i = 0; i < CFG_MAX_SCANNERS; i++)
		cfg_scanner_defaults(&c->scanner[i]);
}

/* Top-level rows: the scanner list, then sections, each walked against
 * its own key table. */
struct section {
	struct yw_key   k;
	struct yw_table keys;
};

static int parse_section(struct yw_doc *x, const char *where, const struct yw_key *row,
                         const yaml_node_t *v, void *base)
{
	(void)where;
	const struct section *sec = (const struct section *)(const void *)row;
	const yaml_node_t *seen[YW_MAX_ROWS];
	return yw_walk(x, sec->k.name, v, &sec->keys, base, seen, NULL);
}

enum { TOP_SCANNERS, TOP_SPHERE, TOP_DETECTION, TOP_TRACKING, TOP_RESULTS, TOP_BEEP };
static const struct section top_keys[] = {
	[TOP_SCANNERS]  = { { "scanners", 1, NULL }, { NULL, 0 } },
	[TOP_SPHERE]    = { { "sphere", 0, parse_section }, YW_TABLE(sphere_keys) },
	[TOP_DETECTION] = { { "detection", 0, parse_section }, YW_TABLE(detection_keys) },
	[TOP_TRACKING]  = { { "tracking", 0, parse_section }, YW_TABLE(tracking_keys) },
	[TOP_RESULTS]   = { { "results", 0, parse_section }, YW_TABLE(results_keys) },
	[TOP_BEEP]      = { { "beep", 0, parse_section }, YW_TABLE(beep_keys) },
	{ { NULL, 0, NULL }, { NULL, 0 } }
};

static void parse_root(struct yw_doc *x, struct cfg *c, const yaml_node_t *root)
{
	static const struct yw_table table = YW_TABLE(top_keys);
	const yaml_node_t *seen[YW_MAX_ROWS];
	const yaml_node_t *name_nodes[CFG_MAX_SCANNERS] = { 0 };

	if (root->type != YAML_MAPPING_NODE) {
		yw_error(x, root, "top level: expected a mapping");
		return;
	}
	yw_walk(x, "top level", root, &table, c, seen, NULL);

	const yaml_node_t *scanners = seen[TOP_SCANNERS];
	if (!scanners) {
		/* reported by the walk */
	} else if (scanners->type != YAML_SEQUENCE_NODE) {
		yw_error(x, scanners, "scanners: expected a list of scanners");
	} else {
		int n = (int)yw_count(scanners);
		if (n == 0)
			yw_error(x, scanners, "scanners: at least one scanner is needed");
		if (n > CFG_MAX_SCANNERS) {
			yw_error(x, scanners, "scanners: %d scanners, at most %d supported", n, CFG_MAX_SCANNERS);
			n = CFG_MAX_SCANNERS;
		}
		for (int i = 0; i < n; i++) {
			yaml_node_t *sn = yw_item(x, scanners, (size_t)i);
			if (sn)
				parse_scanner(x, c, i, sn, &name_nodes[i]);
		}
		c->n_scanners = n;
		for (int i = 0; i < n; i++)
			for (int j = 0; j < i; j++)
				if (name_nodes[i] && name_nodes[j] && c->scanner[i].name[0] &&
				    !strcmp(c->scanner[i].name, c->scanner[j].name)) {
					yw_error(x, name_nodes[i], "scanners[%d].name: duplicate scanner name '%s' (first at line %u)",
					         i, c->scanner[i].name, yw_line(name_nodes[j]));
					break;
				}
	}

	/* Cross-field checks, reported at the section that holds them. */
	const yaml_node_t *det = seen[TOP_DETECTION], *trk = seen[TOP_TRACKING], *res = seen[TOP_RESULTS];
	if (c->detect.min_range_m >= c->detect.max_range_m)
		yw_error(x, det ? det : root, "detection: min_range_m %g must be below max_range_m %g",
		         c->detect.min_range_m, c->detect.max_range_m);
	if (c->track.s_min_good_m >= c->track.s_max_good_m)
		yw_error(x, trk ? trk : root, "tracking: s_min_good_m %g must be below s_max_good_m %g",
		         c->track.s_min_good_m, c->track.s_max_good_m);
	if (c->track.s_max_good_m > c->sphere_radius_m)
		yw_error(x, trk ? trk : root, "tracking: s_max_good_m %g exceeds sphere.radius_m %g",
		         c->track.s_max_good_m, c->sphere_radius_m);
	if (!c->results_dir[0] && !c->results_file[0])
		yw_error(x, res ? res : root, "results: dir or file is needed");
}

int cfg_load_buffer(const char *name, const char *text, size_t len,
                    struct cfg *c, struct cfg_errors *e)
{
	struct yw_errors we = { e->text, sizeof e->text, 0, 0 };
	struct yw_doc x = { .file = name, .err = &we };
	int rc;

	e->text[0] = '\0';
	cfg_defaults(c);
	snprintf(c->path, sizeof c->path, "%s", name);
	yaml_node_t *root = yw_load(&x, text, len, "configuration", &rc);
	if (root) {
		parse_root(&x, c, root);
	} else if (rc == 0) {
		yaml_mark_t start = { 0, 0, 0 };
		yw_error_mark(&x, &start, "empty configuration");
	}
	yw_unload(&x);
	e->n = we.n;
	return e->n ? -1 : 0;
}

int cfg_load(const char *path, struct cfg *c, struct cfg_errors *e)
{
	/* A configuration is a few kB; the cap keeps a wrong path (a device,
	 * a huge file) from being read whole. */
	enum { CFG_FILE_MAX = 1 << 20 };
	struct yw_errors we = { e->text, sizeof e->text, 0, 0 };
	struct yw_doc x = { .file = path, .err = &we };
	char *buf;
	size_t n;
	e->text[0] = '\0';
	enum yw_read r = yw_read_file(path, CFG_FILE_MAX, &buf, &n);
	if (r != YW_READ_OK) {
		int err = errno;
		cfg_defaults(c);
		if (r == YW_READ_OPEN)
			yw_error(&x, NULL, "cannot open: %s", strerror(err));
		else
			yw_error(&x, NULL, "%s", r == YW_READ_NOMEM ? "out of memory"
			                       : r == YW_READ_IO ? "read error" : "larger than 1 MiB");
		e->n = we.n;
		return -1;
	}
	int rc = cfg_load_buffer(path, buf, n, c, e);
	free(buf);
	return rc;
}

const struct cfg_scanner *cfg_find_scanner(const struct cfg *c, const char *name)
{
	if (!name)
		return c->n_scanners > 0 ? &c->scanner[0] : NULL;
	for (int i = 0; i < c->n_scanners; i++)
		if (!strcmp(c->scanner[i].name, name))
			return &c->scanner[i];
	return NULL;
}

void cfg_detect_params(const struct cfg *c, const struct cfg_scanner *s, struct detect_params *p)
{
	*p = c->detect;
	p->radius_m = c->sphere_radius_m;
	p->sigma_r_m = s->range_noise_m;
	p->echo = s->echo;
}

void cfg_track_params(const struct cfg *c, const struct cfg_scanner *s, struct track_params *p)
{
	*p = c->track;
	p->radius_m = c->sphere_radius_m;
	p->side = s->side;
}
