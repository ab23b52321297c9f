/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * config.c — table-driven YAML configuration loader (config.h).
 *
 * libyaml's document API gives every node its position, so each error can
 * name FILE:LINE:COL.  The tables below are the single list of keys: a key
 * not in a table is an error, a key in it has a default unless required.
 * Allocation happens only while loading (libyaml's tree), never later.
 */
#include "config.h"
#include "cola.h"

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
	const char   *key;
	enum cfg_type type;
	size_t        off;     /* into the section's struct */
	size_t        size;    /* for strings: buffer size */
	double        min, max;
	int           required;
};

#define F(s, m) offsetof(s, m), sizeof(((s *)0)->m)

static const struct cfg_key scanner_keys[] = {
	{ "name",              CT_NAME,     F(struct cfg_scanner, name), 0, 0, 1 },
	{ "host",              CT_STR,      F(struct cfg_scanner, host), 0, 0, 1 },
	{ "port",              CT_INT,      F(struct cfg_scanner, port), 1, 65535, 0 },
	{ "side",              CT_SIDE,     F(struct cfg_scanner, side), 0, 0, 1 },
	{ "scan_config",       CT_SCANMODE, F(struct cfg_scanner, scan_mode), 0, 0, 0 },
	/* LMS5xx: 25…100 Hz, 0.0417°…1° (docs/cola-b.md §4 item 2); the device
	 * has the final word through the mLMPsetscancfg status byte. */
	{ "frequency_hz",      CT_DOUBLE,   F(struct cfg_scanner, frequency_hz), 1, 100, 0 },
	{ "resolution_deg",    CT_DOUBLE,   F(struct cfg_scanner, resolution_deg), 0.04, 1, 0 },
	{ "echo",              CT_INT,      F(struct cfg_scanner, echo), 1, 5, 0 },
	{ "connect_timeout_s", CT_DOUBLE,   F(struct cfg_scanner, connect_timeout_s), 0.1, 600, 0 },
	{ "answer_timeout_s",  CT_DOUBLE,   F(struct cfg_scanner, answer_timeout_s), 0.1, 600, 0 },
	{ "boot_timeout_s",    CT_DOUBLE,   F(struct cfg_scanner, boot_timeout_s), 0, 3600, 0 },
	{ "watchdog_scans",    CT_INT,      F(struct cfg_scanner, watchdog_scans), 2, 10000, 0 },
	{ "login_level",       CT_INT,      F(struct cfg_scanner, login_level), 2, 4, 0 },
	{ "password_hash",     CT_HEX32,    F(struct cfg_scanner, password_hash), 0, 0, 0 },
	{ "record",            CT_STR,      F(struct cfg_scanner, record), 0, 0, 0 },
	{ "range_noise_m",     CT_DOUBLE,   F(struct cfg_scanner, range_noise_m), 0.0001, 0.5, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

static const struct cfg_key sphere_keys[] = {
	{ "radius_m", CT_DOUBLE, F(struct cfg, sphere_radius_m), 0.005, 1.0, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

static const struct cfg_key detection_keys[] = {
	{ "min_range_m",    CT_DOUBLE, F(struct cfg, detect.min_range_m), 0, 100, 0 },
	{ "max_range_m",    CT_DOUBLE, F(struct cfg, detect.max_range_m), 0.1, 1000, 0 },
	{ "min_points",     CT_INT,    F(struct cfg, detect.min_points), 3, 1141, 0 },
	{ "trim_end_beams", CT_INT,    F(struct cfg, detect.trim_end_beams), 0, 100, 0 },
	{ "radius_tol_m",   CT_DOUBLE, F(struct cfg, detect.radius_tol_m), 0, 1, 0 },
	{ "rms_factor",     CT_DOUBLE, F(struct cfg, detect.rms_factor), 0.1, 100, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

static const struct cfg_key tracking_keys[] = {
	{ "lock_min_scans",    CT_INT,    F(struct cfg, track.lock_min_scans), 1, 100000, 0 },
	{ "lock_sigma_m",      CT_DOUBLE, F(struct cfg, track.lock_sigma_m), 1e-6, 1, 0 },
	{ "assoc_dist_m",      CT_DOUBLE, F(struct cfg, track.assoc_dist_m), 1e-4, 10, 0 },
	{ "absent_s",          CT_DOUBLE, F(struct cfg, track.absent_s), 0.01, 3600, 0 },
	{ "update_interval_s", CT_DOUBLE, F(struct cfg, track.update_interval_s), 0.01, 3600, 0 },
	{ "s_min_good_m",      CT_DOUBLE, F(struct cfg, track.s_min_good_m), 0, 1, 0 },
	{ "s_max_good_m",      CT_DOUBLE, F(struct cfg, track.s_max_good_m), 0, 1, 0 },
	{ "min_points_good",   CT_INT,    F(struct cfg, track.min_points_good), 1, 1141, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

static const struct cfg_key results_keys[] = {
	{ "dir",  CT_STR, F(struct cfg, results_dir), 0, 0, 0 },
	{ "file", CT_STR, F(struct cfg, results_file), 0, 0, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

static const struct cfg_key beep_keys[] = {
	{ "device",   CT_STR,      F(struct cfg, beep_device), 0, 0, 0 },
	{ "patterns", CT_PATTERNS, F(struct cfg, beep_pattern), 0, 0, 0 },
	{ NULL, 0, 0, 0, 0, 0, 0 }
};

#undef F

/* ---- error collection ---------------------------------------------- */

struct cfg_ctx {
	const char *file;
	yaml_document_t *doc;
	struct cfg_errors *e;
};

__attribute__((format(printf, 3, 4)))
static void cfg_err(struct cfg_ctx *x, const yaml_node_t *at, const char *fmt, ...)
{
	struct cfg_errors *e = x->e;
	size_t used = strlen(e->text);
	unsigned line = at ? (unsigned)at->start_mark.line + 1 : 0;
	unsigned col  = at ? (unsigned)at->start_mark.column + 1 : 0;
	e->n++;
	if (used + 1 >= sizeof e->text)
		return;
	int n = snprintf(e->text + used, sizeof e->text - used, "%s:%u:%u: ", x->file, line, col);
	if (n < 0 || used + (size_t)n >= sizeof e->text - 1)
		return;
	used += (size_t)n;
	va_list ap;
	va_start(ap, fmt);
	n = vsnprintf(e->text + used, sizeof e->text - used, fmt, ap);
	va_end(ap);
	if (n < 0)
		return;
	used += (size_t)n;
	if (used >= sizeof e->text - 1)
		used = sizeof e->text - 2;
	e->text[used] = '\n';
	e->text[used + 1] = '\0';
}

/* ---- scalars ------------------------------------------------------- */

static const char *scalar(const yaml_node_t *n)
{
	return (const char *)n->data.scalar.value;
}

static int is_null_scalar(const yaml_node_t *n)
{
	if (n->type != YAML_SCALAR_NODE)
		return 0;
	if (n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
		return 0;
	const char *s = scalar(n);
	return s[0] == '\0' || !strcmp(s, "~") || !strcmp(s, "null");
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
	return pattern_keys[p];
}

/* A scalar that is a plain number: not null, no NUL bytes. */
static const char *number_text(const yaml_node_t *n)
{
	if (n->type != YAML_SCALAR_NODE || is_null_scalar(n))
		return NULL;
	const char *s = scalar(n);
	if (strlen(s) != n->data.scalar.length)
		return NULL;
	return s;
}

/* One step [hz, seconds] of pattern name, the i-th of its list. */
static int parse_step(struct cfg_ctx *x, const char *name, int i, const yaml_node_t *n,
                      struct beep_step *out)
{
	int pair = n->type == YAML_SEQUENCE_NODE &&
	           n->data.sequence.items.top - n->data.sequence.items.start == 2;
	if (!pair) {
		cfg_err(x, n, "beep.patterns.%s[%d]: expected a pair [hz, seconds]", name, i);
		return -1;
	}
	yaml_node_t *hn = yaml_document_get_node(x->doc, n->data.sequence.items.start[0]);
	yaml_node_t *dn = yaml_document_get_node(x->doc, n->data.sequence.items.start[1]);
	if (!hn || !dn)
		return -1;
	int rc = 0;
	const char *hs = number_text(hn), *ds = number_text(dn);
	char *end;
	long hz = 0;
	if (!hs) {
		cfg_err(x, hn, "beep.patterns.%s[%d]: hz: expected an integer", name, i);
		rc = -1;
	} else {
		errno = 0;
		hz = strtol(hs, &end, 10);
		if (end == hs || *end != '\0' || errno == ERANGE) {
			cfg_err(x, hn, "beep.patterns.%s[%d]: hz '%s' is not an integer", name, i, hs);
			rc = -1;
		} else if (hz != 0 && (hz < BEEP_HZ_MIN || hz > BEEP_HZ_MAX)) {
			cfg_err(x, hn, "beep.patterns.%s[%d]: hz %ld must be 0 (silence) or %d..%d",
			        name, i, hz, BEEP_HZ_MIN, BEEP_HZ_MAX);
			rc = -1;
		}
	}
	double d_s = 0;
	if (!ds) {
		cfg_err(x, dn, "beep.patterns.%s[%d]: seconds: expected a number", name, i);
		rc = -1;
	} else {
		errno = 0;
		d_s = strtod(ds, &end);
		if (end == ds || *end != '\0' || errno == ERANGE || !isfinite(d_s)) {
			cfg_err(x, dn, "beep.patterns.%s[%d]: seconds '%s' is not a number", name, i, ds);
			rc = -1;
		} else if (d_s < BEEP_STEP_MS_MIN * 1e-3 || d_s > BEEP_STEP_MS_MAX * 1e-3) {
			cfg_err(x, dn, "beep.patterns.%s[%d]: %g s out of range [%g, %g]", name, i, d_s,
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
static int parse_patterns(struct cfg_ctx *x, const yaml_node_t *map, struct beep_steps *pat)
{
	if (map->type != YAML_MAPPING_NODE) {
		cfg_err(x, map, "beep.patterns: expected a mapping of pattern names");
		return -1;
	}
	const yaml_node_t *seen[BEEP_N_PATTERNS] = { 0 };
	int rc = 0;
	for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
		yaml_node_t *kn = yaml_document_get_node(x->doc, p->key);
		yaml_node_t *vn = yaml_document_get_node(x->doc, p->value);
		if (!kn || !vn)
			continue;
		if (kn->type != YAML_SCALAR_NODE) {
			cfg_err(x, kn, "beep.patterns: keys must be scalars");
			rc = -1;
			continue;
		}
		const char *name = scalar(kn);
		int k;
		for (k = 0; k < BEEP_N_PATTERNS; k++)
			if (!strcmp(name, pattern_keys[k]))
				break;
		if (k == BEEP_N_PATTERNS) {
			cfg_err(x, kn, "beep.patterns: unknown pattern '%s' (locked_good, locked_poor, lost, disconnected, not_saved, standing)",
			        name);
			rc = -1;
			continue;
		}
		if (seen[k]) {
			cfg_err(x, kn, "beep.patterns: duplicate pattern '%s' (first at line %u)", name,
			        (unsigned)seen[k]->start_mark.line + 1);
			rc = -1;
			continue;
		}
		seen[k] = kn;
		if (vn->type != YAML_SEQUENCE_NODE) {
			cfg_err(x, vn, "beep.patterns.%s: expected a list of [hz, seconds] steps", name);
			rc = -1;
			continue;
		}
		int n = (int)(vn->data.sequence.items.top - vn->data.sequence.items.start);
		if (n == 0) {
			cfg_err(x, vn, "beep.patterns.%s: empty list: a pattern needs at least one step", name);
			rc = -1;
			continue;
		}
		if (n > BEEP_MAX_STEPS) {
			cfg_err(x, vn, "beep.patterns.%s: %d steps, at most %d", name, n, BEEP_MAX_STEPS);
			rc = -1;
			continue;
		}
		struct beep_steps got;
		memset(&got, 0, sizeof got);
		int ok = 1;
		for (int i = 0; i < n; i++) {
			yaml_node_t *sn = yaml_document_get_node(x->doc, vn->data.sequence.items.start[i]);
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

static int set_value(struct cfg_ctx *x, const char *where, const struct cfg_key *k,
                     const yaml_node_t *v, void *base)
{
	char *dst = (char *)base + k->off;
	if (k->type == CT_PATTERNS)
		return parse_patterns(x, v, (struct beep_steps *)(void *)dst);
	if (v->type != YAML_SCALAR_NODE) {
		cfg_err(x, v, "%s.%s: expected a scalar value", where, k->key);
		return -1;
	}
	if (is_null_scalar(v)) {
		cfg_err(x, v, "%s.%s: missing value", where, k->key);
		return -1;
	}
	const char *s = scalar(v);
	size_t len = v->data.scalar.length;
	if (strlen(s) != len) {
		cfg_err(x, v, "%s.%s: NUL byte in value", where, k->key);
		return -1;
	}
	char *end;
	switch (k->type) {
	case CT_DOUBLE: {
		errno = 0;
		double d = strtod(s, &end);
		if (end == s || *end != '\0' || errno == ERANGE || !isfinite(d)) {
			cfg_err(x, v, "%s.%s: '%s' is not a number", where, k->key, s);
			return -1;
		}
		if (d < k->min || d > k->max) {
			cfg_err(x, v, "%s.%s: %g out of range [%g, %g]", where, k->key, d, k->min, k->max);
			return -1;
		}
		*(double *)dst = d;
		return 0;
	}
	case CT_INT: {
		errno = 0;
		long l = strtol(s, &end, 10);
		if (end == s || *end != '\0' || errno == ERANGE) {
			cfg_err(x, v, "%s.%s: '%s' is not an integer", where, k->key, s);
			return -1;
		}
		if ((double)l < k->min || (double)l > k->max) {
			cfg_err(x, v, "%s.%s: %ld out of range [%.0f, %.0f]", where, k->key, l, k->min, k->max);
			return -1;
		}
		if (k->size == sizeof(uint16_t))
			*(uint16_t *)dst = (uint16_t)l;
		else
			*(int *)dst = (int)l;
		return 0;
	}
	case CT_STR:
	case CT_NAME:
		if (len == 0) {
			cfg_err(x, v, "%s.%s: empty string", where, k->key);
			return -1;
		}
		if (len >= k->size) {
			cfg_err(x, v, "%s.%s: longer than %zu characters", where, k->key, k->size - 1);
			return -1;
		}
		if (k->type == CT_NAME) {
			for (const char *p = s; *p; p++) {
				if (!((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '_' || *p == '-')) {
					cfg_err(x, v, "%s.%s: '%s' must match [a-z0-9_-]+", where, k->key, s);
					return -1;
				}
			}
		} else {
			for (const char *p = s; *p; p++) {
				if ((unsigned char)*p < 0x20) {
					cfg_err(x, v, "%s.%s: control character in value", where, k->key);
					return -1;
				}
			}
		}
		memcpy(dst, s, len + 1);
		return 0;
	case CT_SIDE:
		if (!strcmp(s, "positive"))
			*(int *)dst = 1;
		else if (!strcmp(s, "negative"))
			*(int *)dst = -1;
		else {
			cfg_err(x, v, "%s.%s: '%s' must be positive or negative", where, k->key, s);
			return -1;
		}
		return 0;
	case CT_SCANMODE:
		if (!strcmp(s, "keep"))
			*(enum cfg_scan_mode *)dst = CFG_SCAN_KEEP;
		else if (!strcmp(s, "set"))
			*(enum cfg_scan_mode *)dst = CFG_SCAN_SET;
		else {
			cfg_err(x, v, "%s.%s: '%s' must be keep or set", where, k->key, s);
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
			cfg_err(x, v, "%s.%s: '%s' is not a 32-bit hex number", where, k->key, s);
			return -1;
		}
		*(uint32_t *)dst = (uint32_t)u;
		return 0;
	}
	case CT_PATTERNS:   /* handled before the scalar checks */
		break;
	}
	return -1;
}

/* Looks key k up in table; NULL when unknown. */
static const struct cfg_key *find_key(const struct cfg_key *table, const char *k)
{
	for (const struct cfg_key *t = table; t->key; t++)
		if (!strcmp(t->key, k))
			return t;
	return NULL;
}

/* Walks one mapping node against a key table.  seen[] (one per table row)
 * receives the value node of each key found. */
static void parse_mapping(struct cfg_ctx *x, const char *where, const yaml_node_t *map,
                          const struct cfg_key *table, void *base, const yaml_node_t **seen)
{
	if (map->type != YAML_MAPPING_NODE) {
		cfg_err(x, map, "%s: expected a mapping", where);
		return;
	}
	for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
		yaml_node_t *kn = yaml_document_get_node(x->doc, p->key);
		yaml_node_t *vn = yaml_document_get_node(x->doc, p->value);
		if (!kn || !vn)
			continue;
		if (kn->type != YAML_SCALAR_NODE) {
			cfg_err(x, kn, "%s: keys must be scalars", where);
			continue;
		}
		const struct cfg_key *k = find_key(table, scalar(kn));
		if (!k) {
			cfg_err(x, kn, "%s: unknown key '%s'", where, scalar(kn));
			continue;
		}
		size_t idx = (size_t)(k - table);
		if (seen[idx]) {
			cfg_err(x, kn, "%s: duplicate key '%s' (first at line %u)", where, k->key,
			        (unsigned)seen[idx]->start_mark.line + 1);
			continue;
		}
		seen[idx] = vn;
		set_value(x, where, k, vn, base);
	}
	for (const struct cfg_key *t = table; t->key; t++)
		if (t->required && !seen[t - table])
			cfg_err(x, map, "%s: missing required key '%s'", where, t->key);
}

#define MAX_TABLE 24   /* rows of the longest key table, with room */

static void parse_scanner(struct cfg_ctx *x, struct cfg *c, int i, const yaml_node_t *n,
                          const yaml_node_t **name_node)
{
	struct cfg_scanner *s = &c->scanner[i];
	const yaml_node_t *seen[MAX_TABLE] = { 0 };
	char where[32];
	snprintf(where, sizeof where, "scanners[%d]", i);
	parse_mapping(x, where, n, scanner_keys, s, seen);
	const struct cfg_key *mode = find_key(scanner_keys, "scan_config");
	const struct cfg_key *fq = find_key(scanner_keys, "frequency_hz");
	const struct cfg_key *rs = find_key(scanner_keys, "resolution_deg");
	const struct cfg_key *nm = find_key(scanner_keys, "name");
	const yaml_node_t *mode_n = seen[mode - scanner_keys];
	const yaml_node_t *fq_n = seen[fq - scanner_keys];
	const yaml_node_t *rs_n = seen[rs - scanner_keys];
	*name_node = seen[nm - scanner_keys];
	const struct cfg_key *ph = find_key(scanner_keys, "password_hash");
	if (!seen[ph - scanner_keys])   /* the documented hash of the chosen level */
		s->password_hash = s->login_level == 2 ? COLA_HASH_MAINTENANCE
		                 : s->login_level == 4 ? COLA_HASH_SERVICE : COLA_HASH_CLIENT;
	if (!mode_n && (fq_n || rs_n))
		s->scan_mode = CFG_SCAN_SET;   /* naming a setting means "set it" */
	if (mode_n && s->scan_mode == CFG_SCAN_KEEP && (fq_n || rs_n))
		cfg_err(x, fq_n ? fq_n : rs_n, "%s: scan_config: keep contradicts %s", where,
		        fq_n ? "frequency_hz" : "resolution_deg");
}

static void cfg_scanner_defaults(struct cfg_scanner *s)
{
	memset(s, 0, sizeof *s);
	s->port = 2112;
	s->side = 1;
	s->scan_mode = CFG_SCAN_KEEP;
	s->frequency_hz = 25.0;
	s->resolution_deg = 0.1667;
	s->echo = 1;
	s->connect_timeout_s = 5.0;
	s->answer_timeout_s = 5.0;
	s->boot_timeout_s = 120.0;
	s->watchdog_scans = 25;   /* 1 s at 25 Hz: a host or network hiccup of a few periods must not cost a reconnection */
	s->login_level = 3;
	s->password_hash = 0xF4724744u;
	s->range_noise_m = 0.007;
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

struct section {
	const char *name;
	const struct cfg_key *keys;
};
static const struct section sections[] = {
	{ "sphere", sphere_keys },
	{ "detection", detection_keys },
	{ "tracking", tracking_keys },
	{ "results", results_keys },
	{ "beep", beep_keys },
};
#define N_SECTIONS (sizeof sections / sizeof sections[0])

static void parse_root(struct cfg_ctx *x, struct cfg *c, const yaml_node_t *root)
{
	const yaml_node_t *seen_sec[N_SECTIONS] = { 0 };
	const yaml_node_t *scanners = NULL;
	const yaml_node_t *name_nodes[CFG_MAX_SCANNERS] = { 0 };

	if (root->type != YAML_MAPPING_NODE) {
		cfg_err(x, root, "top level: expected a mapping");
		return;
	}
	for (yaml_node_pair_t *p = root->data.mapping.pairs.start; p < root->data.mapping.pairs.top; p++) {
		yaml_node_t *kn = yaml_document_get_node(x->doc, p->key);
		yaml_node_t *vn = yaml_document_get_node(x->doc, p->value);
		if (!kn || !vn)
			continue;
		if (kn->type != YAML_SCALAR_NODE) {
			cfg_err(x, kn, "top level: keys must be scalars");
			continue;
		}
		const char *k = scalar(kn);
		if (!strcmp(k, "scanners")) {
			if (scanners) {
				cfg_err(x, kn, "top level: duplicate key 'scanners' (first at line %u)",
				        (unsigned)scanners->start_mark.line + 1);
				continue;
			}
			scanners = vn;
			continue;
		}
		size_t i;
		for (i = 0; i < N_SECTIONS; i++)
			if (!strcmp(k, sections[i].name))
				break;
		if (i == N_SECTIONS) {
			cfg_err(x, kn, "top level: unknown key '%s'", k);
			continue;
		}
		if (seen_sec[i]) {
			cfg_err(x, kn, "top level: duplicate key '%s' (first at line %u)", k,
			        (unsigned)seen_sec[i]->start_mark.line + 1);
			continue;
		}
		seen_sec[i] = vn;
		const yaml_node_t *seen[MAX_TABLE] = { 0 };
		parse_mapping(x, sections[i].name, vn, sections[i].keys, c, seen);
	}

	if (!scanners) {
		cfg_err(x, root, "top level: missing required key 'scanners'");
	} else if (scanners->type != YAML_SEQUENCE_NODE) {
		cfg_err(x, scanners, "scanners: expected a list of scanners");
	} else {
		int n = (int)(scanners->data.sequence.items.top - scanners->data.sequence.items.start);
		if (n == 0)
			cfg_err(x, scanners, "scanners: at least one scanner is needed");
		if (n > CFG_MAX_SCANNERS) {
			cfg_err(x, scanners, "scanners: %d scanners, at most %d supported", n, CFG_MAX_SCANNERS);
			n = CFG_MAX_SCANNERS;
		}
		for (int i = 0; i < n; i++) {
			yaml_node_t *sn = yaml_document_get_node(x->doc, scanners->data.sequence.items.start[i]);
			if (sn)
				parse_scanner(x, c, i, sn, &name_nodes[i]);
		}
		c->n_scanners = n;
		for (int i = 0; i < n; i++)
			for (int j = 0; j < i; j++)
				if (name_nodes[i] && name_nodes[j] && c->scanner[i].name[0] &&
				    !strcmp(c->scanner[i].name, c->scanner[j].name)) {
					cfg_err(x, name_nodes[i], "scanners[%d].name: duplicate scanner name '%s' (first at line %u)",
					        i, c->scanner[i].name, (unsigned)name_nodes[j]->start_mark.line + 1);
					break;
				}
	}

	/* Cross-field checks, reported at the section that holds them. */
	const yaml_node_t *det = seen_sec[1], *trk = seen_sec[2], *res = seen_sec[3];
	if (c->detect.min_range_m >= c->detect.max_range_m)
		cfg_err(x, det ? det : root, "detection: min_range_m %g must be below max_range_m %g",
		        c->detect.min_range_m, c->detect.max_range_m);
	if (c->track.s_min_good_m >= c->track.s_max_good_m)
		cfg_err(x, trk ? trk : root, "tracking: s_min_good_m %g must be below s_max_good_m %g",
		        c->track.s_min_good_m, c->track.s_max_good_m);
	if (c->track.s_max_good_m > c->sphere_radius_m)
		cfg_err(x, trk ? trk : root, "tracking: s_max_good_m %g exceeds sphere.radius_m %g",
		        c->track.s_max_good_m, c->sphere_radius_m);
	if (!c->results_dir[0] && !c->results_file[0])
		cfg_err(x, res ? res : root, "results: dir or file is needed");
}

int cfg_load_buffer(const char *name, const char *text, size_t len,
                    struct cfg *c, struct cfg_errors *e)
{
	yaml_parser_t parser;
	yaml_document_t doc;
	struct cfg_ctx x = { name, &doc, e };

	e->n = 0;
	e->text[0] = '\0';
	cfg_defaults(c);
	snprintf(c->path, sizeof c->path, "%s", name);
	if (!yaml_parser_initialize(&parser)) {
		cfg_err(&x, NULL, "cannot initialise the YAML parser");
		return -1;
	}
	yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
	if (!yaml_parser_load(&parser, &doc)) {
		yaml_node_t at;
		memset(&at, 0, sizeof at);
		at.start_mark = parser.problem_mark;
		cfg_err(&x, &at, "YAML syntax: %s%s%s", parser.problem ? parser.problem : "error",
		        parser.context ? " " : "", parser.context ? parser.context : "");
		yaml_parser_delete(&parser);
		return -1;
	}
	yaml_node_t *root = yaml_document_get_root_node(&doc);
	if (!root) {
		yaml_node_t at;
		memset(&at, 0, sizeof at);
		cfg_err(&x, &at, "empty configuration");
	} else {
		parse_root(&x, c, root);
	}
	yaml_document_delete(&doc);
	/* A second document would be silently ignored by a one-document
	 * load: refuse it instead. */
	if (root) {
		if (yaml_parser_load(&parser, &doc)) {
			yaml_node_t *extra = yaml_document_get_root_node(&doc);
			if (extra)
				cfg_err(&x, extra, "a second YAML document: the configuration is one document");
			yaml_document_delete(&doc);
		} else {
			yaml_node_t at;
			memset(&at, 0, sizeof at);
			at.start_mark = parser.problem_mark;
			cfg_err(&x, &at, "YAML syntax: %s", parser.problem ? parser.problem : "error");
		}
	}
	yaml_parser_delete(&parser);
	return e->n ? -1 : 0;
}

int cfg_load(const char *path, struct cfg *c, struct cfg_errors *e)
{
	/* A configuration is a few kB; the cap keeps a wrong path (a device,
	 * a huge file) from being read whole. */
	enum { CFG_FILE_MAX = 1 << 20 };
	struct cfg_ctx x = { path, NULL, e };
	e->n = 0;
	e->text[0] = '\0';
	FILE *f = fopen(path, "rb");
	if (!f) {
		cfg_defaults(c);
		cfg_err(&x, NULL, "cannot open: %s", strerror(errno));
		return -1;
	}
	char *buf = malloc(CFG_FILE_MAX + 1);
	if (!buf) {
		fclose(f);
		cfg_defaults(c);
		cfg_err(&x, NULL, "out of memory");
		return -1;
	}
	size_t n = fread(buf, 1, CFG_FILE_MAX + 1, f);
	int rd_err = ferror(f);
	fclose(f);
	if (rd_err || n > CFG_FILE_MAX) {
		free(buf);
		cfg_defaults(c);
		cfg_err(&x, NULL, rd_err ? "read error" : "larger than 1 MiB");
		return -1;
	}
	buf[n] = '\0';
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
