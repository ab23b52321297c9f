/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * yamlwalk.c — strict YAML schema walker (yamlwalk.h).  Allocation happens
 * only while loading: libyaml's tree and the file buffer.
 */
#include "yamlwalk.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- messages --------------------------------------------------------- */

static void verror(struct yw_doc *d, unsigned line, unsigned col, const char *fmt, va_list ap)
{
	struct yw_errors *e = d->err;
	e->n++;
	if (e->cap == 0 || (e->first_only && e->n > 1))
		return;
	size_t used = e->first_only ? 0 : strlen(e->text);
	size_t room = e->first_only ? e->cap : e->cap - 1;   /* keep one for '\n' */
	if (used + 1 >= room)
		return;
	int k = snprintf(e->text + used, room - used, "%s:%u:%u: ", d->file, line, col);
	if (k < 0 || used + (size_t)k >= room - 1)
		return;
	used += (size_t)k;
	k = vsnprintf(e->text + used, room - used, fmt, ap);
	if (k < 0)
		return;
	used += (size_t)k;
	if (used > room - 1)
		used = room - 1;
	if (!e->first_only) {
		e->text[used] = '\n';
		e->text[used + 1] = '\0';
	}
}

void yw_error_mark(struct yw_doc *d, const yaml_mark_t *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	verror(d, at ? (unsigned)at->line + 1 : 0, at ? (unsigned)at->column + 1 : 0, fmt, ap);
	va_end(ap);
}

void yw_error(struct yw_doc *d, const yaml_node_t *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	verror(d, at ? (unsigned)at->start_mark.line + 1 : 0,
	       at ? (unsigned)at->start_mark.column + 1 : 0, fmt, ap);
	va_end(ap);
}

/* ---- files and documents ---------------------------------------------- */

enum yw_read yw_read_file(const char *path, size_t max_bytes, char **text, size_t *len)
{
	*text = NULL;
	*len = 0;
	FILE *f = fopen(path, "rb");
	if (!f)
		return YW_READ_OPEN;   /* errno says why */
	char *buf = malloc(max_bytes + 1);
	if (!buf) {
		fclose(f);
		return YW_READ_NOMEM;
	}
	/* One byte more than allowed tells "too big" from "exactly max". */
	size_t n = fread(buf, 1, max_bytes + 1, f);
	int bad = ferror(f);
	fclose(f);
	if (bad || n > max_bytes) {
		free(buf);
		return bad ? YW_READ_IO : YW_READ_TOO_BIG;
	}
	buf[n] = '\0';
	*text = buf;
	*len = n;
	return YW_READ_OK;
}

static void syntax_error(struct yw_doc *d, const yaml_parser_t *p)
{
	yw_error_mark(d, &p->problem_mark, "YAML syntax: %s%s%s", p->problem ? p->problem : "error",
	              p->context ? " " : "", p->context ? p->context : "");
}

yaml_node_t *yw_load(struct yw_doc *d, const char *text, size_t len, const char *what, int *rc)
{
	yaml_parser_t parser;
	d->loaded = 0;
	*rc = -1;
	if (!yaml_parser_initialize(&parser)) {
		yw_error(d, NULL, "cannot initialise the YAML parser");
		return NULL;
	}
	yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
	if (!yaml_parser_load(&parser, &d->doc)) {
		syntax_error(d, &parser);
		yaml_parser_delete(&parser);
		return NULL;
	}
	d->loaded = 1;
	yaml_node_t *root = yaml_document_get_root_node(&d->doc);
	if (!root) {
		yaml_parser_delete(&parser);
		*rc = 0;
		return NULL;
	}
	/* A second document would be silently ignored by a one-document
	 * load: refuse it instead. */
	yaml_document_t next;
	if (yaml_parser_load(&parser, &next)) {
		yaml_node_t *extra = yaml_document_get_root_node(&next);
		if (extra)
			yw_error(d, extra, "a second YAML document: the %s is one document", what);
		yaml_document_delete(&next);
		if (extra) {
			yaml_parser_delete(&parser);
			return NULL;
		}
	} else {
		syntax_error(d, &parser);
		yaml_parser_delete(&parser);
		return NULL;
	}
	yaml_parser_delete(&parser);
	*rc = 0;
	return root;
}

void yw_unload(struct yw_doc *d)
{
	if (d->loaded)
		yaml_document_delete(&d->doc);
	d->loaded = 0;
}

/* ---- nodes ------------------------------------------------------------ */

unsigned yw_line(const yaml_node_t *n)
{
	return (unsigned)n->start_mark.line + 1;
}

const char *yw_text(const yaml_node_t *n)
{
	return n->type == YAML_SCALAR_NODE ? (const char *)n->data.scalar.value : "";
}

int yw_is_null(const yaml_node_t *n)
{
	if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
		return 0;
	const char *s = yw_text(n);
	return s[0] == '\0' || !strcmp(s, "~") || !strcmp(s, "null");
}

size_t yw_count(const yaml_node_t *seq)
{
	if (seq->type != YAML_SEQUENCE_NODE)
		return 0;
	return (size_t)(seq->data.sequence.items.top - seq->data.sequence.items.start);
}

yaml_node_t *yw_item(struct yw_doc *d, const yaml_node_t *seq, size_t i)
{
	if (i >= yw_count(seq))
		return NULL;
	return yaml_document_get_node(&d->doc, seq->data.sequence.items.start[i]);
}

/* ---- scalars ---------------------------------------------------------- */

const char *yw_scalar(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key)
{
	if (v->type != YAML_SCALAR_NODE) {
		yw_error(d, v, "%s.%s: expected a scalar value", where, key);
		return NULL;
	}
	if (yw_is_null(v)) {
		yw_error(d, v, "%s.%s: missing value", where, key);
		return NULL;
	}
	const char *s = yw_text(v);
	if (strlen(s) != v->data.scalar.length) {
		yw_error(d, v, "%s.%s: NUL byte in value", where, key);
		return NULL;
	}
	return s;
}

int yw_double(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
              double min, double max, double *out)
{
	const char *s = yw_scalar(d, v, where, key);
	if (!s)
		return -1;
	char *end;
	errno = 0;
	double x = strtod(s, &end);
	if (end == s || *end != '\0' || errno == ERANGE || !isfinite(x)) {
		yw_error(d, v, "%s.%s: '%s' is not a number", where, key, s);
		return -1;
	}
	if (x < min || x > max) {
		yw_error(d, v, "%s.%s: %g out of range [%g, %g]", where, key, x, min, max);
		return -1;
	}
	*out = x;
	return 0;
}

int yw_long(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
            long min, long max, long *out)
{
	const char *s = yw_scalar(d, v, where, key);
	if (!s)
		return -1;
	char *end;
	errno = 0;
	long x = strtol(s, &end, 10);
	if (end == s || *end != '\0' || errno == ERANGE) {
		yw_error(d, v, "%s.%s: '%s' is not an integer", where, key, s);
		return -1;
	}
	if (x < min || x > max) {
		yw_error(d, v, "%s.%s: %ld out of range [%ld, %ld]", where, key, x, min, max);
		return -1;
	}
	*out = x;
	return 0;
}

int yw_bool(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key, int *out)
{
	const char *s = yw_scalar(d, v, where, key);
	if (!s)
		return -1;
	if (!strcmp(s, "true"))
		*out = 1;
	else if (!strcmp(s, "false"))
		*out = 0;
	else {
		yw_error(d, v, "%s.%s: '%s' must be true or false", where, key, s);
		return -1;
	}
	return 0;
}

int yw_string(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
              char *dst, size_t cap)
{
	const char *s = yw_scalar(d, v, where, key);
	if (!s)
		return -1;
	size_t len = v->data.scalar.length;
	if (len == 0) {
		yw_error(d, v, "%s.%s: empty string", where, key);
		return -1;
	}
	if (len >= cap) {
		yw_error(d, v, "%s.%s: longer than %zu characters", where, key, cap - 1);
		return -1;
	}
	for (const char *p = s; *p; p++) {
		if ((unsigned char)*p < 0x20) {
			yw_error(d, v, "%s.%s: control character in value", where, key);
			return -1;
		}
	}
	memcpy(dst, s, len + 1);
	return 0;
}

/* ---- key tables ------------------------------------------------------- */

const struct yw_key *yw_row(const struct yw_table *t, size_t i)
{
	return (const struct yw_key *)(const void *)((const char *)t->rows + i * t->stride);
}

int yw_find(const struct yw_table *t, const char *name)
{
	for (size_t i = 0; yw_row(t, i)->name; i++)
		if (!strcmp(yw_row(t, i)->name, name))
			return (int)i;
	return -1;
}

/* "a, b, c" into buf, cut short with "..." if it does not fit. */
static void allowed_list(const struct yw_table *t, char *buf, size_t cap)
{
	size_t used = 0;
	buf[0] = '\0';
	for (size_t i = 0; yw_row(t, i)->name; i++) {
		int k = snprintf(buf + used, cap - used, "%s%s", i ? ", " : "", yw_row(t, i)->name);
		if (k < 0 || used + (size_t)k >= cap) {
			if (cap > 4)
				memcpy(buf + cap - 4, "...", 4);
			return;
		}
		used += (size_t)k;
	}
}

int yw_walk(struct yw_doc *d, const char *where, const yaml_node_t *map,
            const struct yw_table *t, void *base, const yaml_node_t **seen,
            const yaml_node_t **keys)
{
	const yaml_node_t *key_at[YW_MAX_ROWS];
	size_t rows = 0;
	while (yw_row(t, rows)->name)
		rows++;
	if (rows > YW_MAX_ROWS) {
		yw_error(d, map, "%s: key table of %zu rows, at most %d", where, rows, YW_MAX_ROWS);
		return -1;
	}
	for (size_t i = 0; i < rows; i++) {
		seen[i] = NULL;
		key_at[i] = NULL;
		if (keys)
			keys[i] = NULL;
	}
	if (map->type != YAML_MAPPING_NODE) {
		yw_error(d, map, "%s: expected a mapping", where);
		return -1;
	}
	int rc = 0;
	for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
		yaml_node_t *kn = yaml_document_get_node(&d->doc, p->key);
		yaml_node_t *vn = yaml_document_get_node(&d->doc, p->value);
		if (!kn || !vn)
			continue;
		if (kn->type != YAML_SCALAR_NODE) {
			yw_error(d, kn, "%s: keys must be scalars", where);
			rc = -1;
			continue;
		}
		int i = yw_find(t, yw_text(kn));
		if (i < 0) {
			char list[512];
			allowed_list(t, list, sizeof list);
			yw_error(d, kn, "%s: unknown key '%s' (allowed: %s)", where, yw_text(kn), list);
			rc = -1;
			continue;
		}
		if (seen[i]) {
			yw_error(d, kn, "%s: duplicate key '%s' (first at line %u)", where, yw_text(kn),
			         yw_line(key_at[i]));
			rc = -1;
			continue;
		}
		seen[i] = vn;
		key_at[i] = kn;
		if (keys)
			keys[i] = kn;
		const struct yw_key *k = yw_row(t, (size_t)i);
		if (k->fn && k->fn(d, where, k, vn, base) < 0)
			rc = -1;
	}
	for (size_t i = 0; i < rows; i++)
		if (yw_row(t, i)->required && !seen[i]) {
			yw_error(d, map, "%s: missing required key '%s'", where, yw_row(t, i)->name);
			rc = -1;
		}
	return rc;
}
