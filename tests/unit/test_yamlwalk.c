/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_yamlwalk.c — the shared YAML schema walker: FILE:LINE:COL at the
 * offending node, unknown keys with the allowed list, duplicates naming the
 * first key's line, required keys, handlers, scalar ranges, one document
 * only, first-only and all-lines error collection, the file size limit.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "yamlwalk.h"

struct thing {
	double speed_mps;
	long   count;
	int    on;
	char   name[8];
};

static int h_speed(struct yw_doc *d, const char *where, const struct yw_key *k,
                   const yaml_node_t *v, void *base)
{
	return yw_double(d, v, where, k->name, 0, 10, &((struct thing *)base)->speed_mps);
}
static int h_count(struct yw_doc *d, const char *where, const struct yw_key *k,
                   const yaml_node_t *v, void *base)
{
	return yw_long(d, v, where, k->name, 1, 5, &((struct thing *)base)->count);
}
static int h_on(struct yw_doc *d, const char *where, const struct yw_key *k,
                const yaml_node_t *v, void *base)
{
	return yw_bool(d, v, where, k->name, &((struct thing *)base)->on);
}
static int h_name(struct yw_doc *d, const char *where, const struct yw_key *k,
                  const yaml_node_t *v, void *base)
{
	struct thing *t = base;
	return yw_string(d, v, where, k->name, t->name, sizeof t->name);
}

static const struct yw_key rows[] = {
	{ "speed_mps", 0, h_speed },
	{ "count", 0, h_count },
	{ "on", 0, h_on },
	{ "name", 1, h_name },
	{ NULL, 0, NULL }
};
static const struct yw_table table = YW_TABLE(rows);

static char text[1024];
static struct thing t;

/* Loads doc, walks its root as "thing"; returns the error count. */
static int walk(const char *doc, int first_only)
{
	struct yw_errors e = { text, sizeof text, 0, first_only };
	struct yw_doc d = { .file = "t.yaml", .err = &e };
	const yaml_node_t *seen[YW_MAX_ROWS];
	int rc;
	text[0] = '\0';
	memset(&t, 0, sizeof t);
	yaml_node_t *root = yw_load(&d, doc, strlen(doc), "test file", &rc);
	if (root)
		(void)yw_walk(&d, "thing", root, &table, &t, seen, NULL);
	else if (rc == 0)
		yw_error(&d, NULL, "empty");
	yw_unload(&d);
	return e.n;
}

static void expect(const char *doc, const char *want)
{
	int n = walk(doc, 0);
	if (n == 0 || strncmp(text, want, strlen(want)) != 0)
		print_error("doc:\n%s\nwant: %s\ngot:  %s\n", doc, want, text);
	assert_true(n >= 1);
	assert_memory_equal(text, want, strlen(want));
}

static void test_good(void **state)
{
	(void)state;
	assert_int_equal(walk("name: ab\nspeed_mps: 2.5\ncount: 5\non: true\n", 0), 0);
	assert_string_equal(text, "");
	assert_true(t.speed_mps == 2.5);
	assert_int_equal(t.count, 5);
	assert_int_equal(t.on, 1);
	assert_string_equal(t.name, "ab");
}

static void test_keys(void **state)
{
	(void)state;
	expect("name: a\ncolour: red\n",
	       "t.yaml:2:1: thing: unknown key 'colour' (allowed: speed_mps, count, on, name)\n");
	expect("name: a\n\ncount: 1\ncount: 2\n",
	       "t.yaml:4:1: thing: duplicate key 'count' (first at line 3)\n");
	expect("count: 1\n", "t.yaml:1:1: thing: missing required key 'name'\n");
	expect("[1, 2]\n", "t.yaml:1:1: thing: expected a mapping\n");
	expect("name: a\n[x]: 1\n", "t.yaml:2:1: thing: keys must be scalars\n");
}

static void test_scalars(void **state)
{
	(void)state;
	expect("name: a\nspeed_mps: fast\n", "t.yaml:2:12: thing.speed_mps: 'fast' is not a number\n");
	expect("name: a\nspeed_mps: 10.5\n", "t.yaml:2:12: thing.speed_mps: 10.5 out of range [0, 10]\n");
	expect("name: a\nspeed_mps: .inf\n", "t.yaml:2:12: thing.speed_mps: '.inf' is not a number\n");
	expect("name: a\ncount: 6\n", "t.yaml:2:8: thing.count: 6 out of range [1, 5]\n");
	expect("name: a\ncount: 1.5\n", "t.yaml:2:8: thing.count: '1.5' is not an integer\n");
	expect("name: a\non: yes\n", "t.yaml:2:5: thing.on: 'yes' must be true or false\n");
	expect("name: a\ncount:\n", "t.yaml:2:7: thing.count: missing value\n");
	expect("name: [a]\n", "t.yaml:1:7: thing.name: expected a scalar value\n");
	expect("name: abcdefgh\n", "t.yaml:1:7: thing.name: longer than 7 characters\n");
	expect("name: \"a\\tb\"\n", "t.yaml:1:7: thing.name: control character in value\n");
	expect("name: \"a\\0b\"\n", "t.yaml:1:7: thing.name: NUL byte in value\n");
}

static void test_documents(void **state)
{
	(void)state;
	expect("name: a\n---\nname: b\n", "t.yaml:3:1: a second YAML document: the test file is one document\n");
	expect("name: [a\n", "t.yaml:2:1: YAML syntax: ");
	expect("", "t.yaml:0:0: empty\n");
}

static void test_collection(void **state)
{
	(void)state;
	/* all lines: every error, each ending in a newline */
	assert_int_equal(walk("colour: red\ncount: 9\n", 0), 3);
	assert_string_equal(text,
	        "t.yaml:1:1: thing: unknown key 'colour' (allowed: speed_mps, count, on, name)\n"
	        "t.yaml:2:8: thing.count: 9 out of range [1, 5]\n"
	        "t.yaml:1:1: thing: missing required key 'name'\n");
	/* first only: the first error, no newline, but every one counted */
	assert_int_equal(walk("colour: red\ncount: 9\n", 1), 3);
	assert_string_equal(text, "t.yaml:1:1: thing: unknown key 'colour' (allowed: speed_mps, count, on, name)");
	/* a full buffer truncates, never overflows */
	char small[24];
	struct yw_errors e = { small, sizeof small, 0, 0 };
	struct yw_doc d = { .file = "t.yaml", .err = &e };
	small[0] = '\0';
	yw_error(&d, NULL, "a message longer than the buffer");
	yw_error(&d, NULL, "another");
	assert_int_equal(e.n, 2);
	assert_true(strlen(small) < sizeof small);
	assert_memory_equal(small, "t.yaml:0:0: a message", 21);
	assert_int_equal(small[strlen(small) - 1], '\n');
}

static void test_read_file(void **state)
{
	(void)state;
	char path[] = "/tmp/test_yamlwalk.XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	FILE *f = fdopen(fd, "w");
	assert_non_null(f);
	fputs("name: abc\n", f);   /* 10 bytes */
	fclose(f);
	char *buf;
	size_t len;
	assert_int_equal(yw_read_file(path, 10, &buf, &len), YW_READ_OK);
	assert_int_equal(len, 10);
	assert_string_equal(buf, "name: abc\n");
	free(buf);
	assert_int_equal(yw_read_file(path, 9, &buf, &len), YW_READ_TOO_BIG);
	assert_null(buf);
	remove(path);
	assert_int_equal(yw_read_file(path, 10, &buf, &len), YW_READ_OPEN);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_good),
		cmocka_unit_test(test_keys),
		cmocka_unit_test(test_scalars),
		cmocka_unit_test(test_documents),
		cmocka_unit_test(test_collection),
		cmocka_unit_test(test_read_file),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
