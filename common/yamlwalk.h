/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * yamlwalk.h — the strict YAML schema walker shared by lmscald's
 * configuration (daemon/config.c) and the simulator's scene (sim/sim_scene.c).
 *
 * One document is loaded with libyaml's document API, which keeps every
 * node's position, so every error reads "FILE:LINE:COL: message" (1-based,
 * at the offending node).  A mapping is walked against a key table: a key
 * not in the table is an error listing the allowed keys, a key twice is an
 * error naming the line of the first, a required key that is absent is an
 * error at the mapping.  Each row may carry a handler for its value.
 */
#ifndef LMSCAL_YAMLWALK_H
#define LMSCAL_YAMLWALK_H

#include <stddef.h>
#include <yaml.h>

/* Where the messages go.  With first_only the first message is kept alone
 * (no newline): later ones are often follow-ups.  Otherwise every message
 * is appended as one line ending in '\n' while text has room; n counts all. */
struct yw_errors {
	char  *text;
	size_t cap;
	int    n;
	int    first_only;
};

struct yw_doc {
	const char       *file;   /* the name messages give */
	yaml_document_t   doc;
	int               loaded;
	struct yw_errors *err;
};

/* The one formatter: "FILE:LINE:COL: message".  A NULL node is 0:0. */
void yw_error(struct yw_doc *d, const yaml_node_t *at, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
void yw_error_mark(struct yw_doc *d, const yaml_mark_t *at, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Reads at most max_bytes of path into a NUL-terminated malloc'd buffer. */
enum yw_read { YW_READ_OK, YW_READ_OPEN, YW_READ_NOMEM, YW_READ_IO, YW_READ_TOO_BIG };
enum yw_read yw_read_file(const char *path, size_t max_bytes, char **text, size_t *len);

/* Parses text as exactly one YAML document (a second one is refused, what
 * names the file's kind in that message).  Returns the root node, or NULL:
 * on an error (reported, -1 in *rc) or for an empty document (0 in *rc, the
 * caller says what is missing).  yw_unload frees the document either way. */
yaml_node_t *yw_load(struct yw_doc *d, const char *text, size_t len, const char *what, int *rc);
void yw_unload(struct yw_doc *d);

/* ---- nodes ------------------------------------------------------------ */

/* 1-based line of a node, for "first at line N". */
unsigned yw_line(const yaml_node_t *n);
const char *yw_text(const yaml_node_t *n);        /* a scalar's value */
int yw_is_null(const yaml_node_t *n);             /* plain '', '~' or 'null' */
size_t yw_count(const yaml_node_t *seq);          /* items of a sequence */
yaml_node_t *yw_item(struct yw_doc *d, const yaml_node_t *seq, size_t i);

/* Scalar values of where.key; -1 after reporting at v.  A scalar is a
 * plain value: not a mapping or list, not null, without NUL bytes. */
const char *yw_scalar(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key);
int yw_double(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
              double min, double max, double *out);
int yw_long(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
            long min, long max, long *out);
int yw_bool(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key, int *out);
/* 1..cap-1 characters, no control characters. */
int yw_string(struct yw_doc *d, const yaml_node_t *v, const char *where, const char *key,
              char *dst, size_t cap);

/* ---- key tables ------------------------------------------------------- */

struct yw_key;
/* Handles the value v of row k for the mapping at where; base is the
 * caller's.  Returns -1 after reporting. */
typedef int (*yw_handler)(struct yw_doc *d, const char *where, const struct yw_key *k,
                          const yaml_node_t *v, void *base);

/* A table row.  A caller's row type may begin with a struct yw_key and add
 * its own fields (the handler casts back); yw_table gives its size. */
struct yw_key {
	const char *name;
	int         required;
	yw_handler  fn;         /* NULL: the value is only recorded */
};

struct yw_table {
	const void *rows;       /* ends with a row whose name is NULL */
	size_t      stride;     /* sizeof the caller's row type */
};
#define YW_TABLE(rows) { (rows), sizeof (rows)[0] }

/* Rows a table may have (a larger one is reported as an error). */
#define YW_MAX_ROWS 64

const struct yw_key *yw_row(const struct yw_table *t, size_t i);
/* Row index of name, or -1. */
int yw_find(const struct yw_table *t, const char *name);

/* Walks the mapping map of where against t: seen[i] (one slot per row,
 * zeroed here) receives the value node of row i, keys[i] (may be NULL) its
 * key node.  Every error is reported; returns -1 when there was one. */
int yw_walk(struct yw_doc *d, const char *where, const yaml_node_t *map,
            const struct yw_table *t, void *base, const yaml_node_t **seen,
            const yaml_node_t **keys);

#endif
