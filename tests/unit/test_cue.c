/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_cue.c — which event plays which pattern (daemon/cue.c), as a
 * table: every cue against the patterns it queues on a "stderr" beeper,
 * in order, and nothing at all without a beeper.  When a lock is heard
 * (only once durable) is test_results' question, the tones' timing
 * test_beep's.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "beep.h"
#include "cue.h"

static struct beep B;

/* The k-th pattern asked of B: the first starts at once (nothing ticks
 * the beeper here), the others wait in its queue. */
static int asked(int k)
{
	return k == 0 ? B.playing : B.queue[(B.q_head + k - 1) % BEEP_QUEUE_LEN];
}

static int n_asked(void)
{
	return (int)B.n_played + B.q_n;
}

enum cue_kind { LOCKED, NOT_SAVED, FINAL, DISCONNECTED };

static const struct {
	enum cue_kind kind;
	int arg, standing;
	int n;
	enum beep_pattern want[2];
} cases[] = {
	{ LOCKED, TRACK_GOOD, 0, 1, { BEEP_LOCKED_GOOD } },
	{ LOCKED, TRACK_GOOD, 1, 2, { BEEP_LOCKED_GOOD, BEEP_STANDING } },
	{ LOCKED, TRACK_POOR_NEAR_DIAMETER, 0, 1, { BEEP_LOCKED_POOR } },
	{ LOCKED, TRACK_POOR_SHORT_ARC, 1, 2, { BEEP_LOCKED_POOR, BEEP_STANDING } },
	{ LOCKED, TRACK_POOR_FEW_POINTS, 0, 1, { BEEP_LOCKED_POOR } },
	{ LOCKED, TRACK_POOR_UNSTABLE, 0, 1, { BEEP_LOCKED_POOR } },
	{ NOT_SAVED, 0, 0, 1, { BEEP_NOT_SAVED } },
	{ FINAL, TRACK_END_ABSENT, 0, 1, { BEEP_LOST } },
	{ FINAL, TRACK_END_MOVED, 0, 1, { BEEP_LOST } },
	{ FINAL, TRACK_END_SHUTDOWN, 0, 0, { 0 } },
	{ FINAL, TRACK_END_NONE, 0, 0, { 0 } },
	{ DISCONNECTED, 0, 0, 1, { BEEP_DISCONNECTED } },
};

static void give(int i)
{
	switch (cases[i].kind) {
	case LOCKED:       cue_locked((enum track_quality)cases[i].arg, cases[i].standing, 1.0); break;
	case NOT_SAVED:    cue_not_saved(1.0); break;
	case FINAL:        cue_final((enum track_end)cases[i].arg, 1.0); break;
	case DISCONNECTED: cue_disconnected(1.0); break;
	}
}

static void test_table(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char err[128];
		assert_int_equal(beep_init(&B, "stderr", 0, err, sizeof err), 0);
		cue_set_beep(&B);
		give((int)i);
		assert_int_equal(n_asked(), cases[i].n);
		for (int k = 0; k < cases[i].n; k++)
			assert_int_equal(asked(k), cases[i].want[k]);
		cue_set_beep(NULL);
		beep_fini(&B);
	}
}

static void test_no_beeper_is_silent(void **state)
{
	(void)state;
	char err[128];
	assert_int_equal(beep_init(&B, "stderr", 0, err, sizeof err), 0);
	cue_set_beep(NULL);
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
		give((int)i);
	assert_int_equal(n_asked(), 0);
	beep_fini(&B);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table),
		cmocka_unit_test(test_no_beeper_is_silent),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
