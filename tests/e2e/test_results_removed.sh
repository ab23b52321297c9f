#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_results_removed.sh — the day's results file, then the whole results
# directory, removed under the running daemon (an operator's rm, a
# cleanup job).  The daemon notices that the path no longer names its open
# file, makes the directory again when it is gone, and the next records go
# to a new file of the same name: every lock heard is in a file under the
# directory afterwards, and the daemon says what happened.
DUR_TMPFS_SIZE=4m
. tests/e2e/durable_lib.sh
write_cycle_scene 30 4
start_sim
dur_config "$T/cfg.yaml" "$SIM_PORT"
dur_start "$T/cfg.yaml"
wait_for 15 at_least 1 'locked: saved in' "$T/daemon.err" || fail "no lock saved"
day=$(ls "$RDIR"/lmscald-*.jsonl) || fail "no day file"

rm -f "$day"
n0=$(n_saved)
wait_for 20 sh -c "[ \$(sed -n 's/.*locked: saved .*/x/p' '$T/daemon.err' | wc -l) -gt $n0 ]" ||
	fail "no lock saved after the day file was removed"
[ -f "$day" ] || fail "$day not made again"
has "results: $day: removed or replaced while open" "$T/daemon.err" || fail "the removal was not reported"
id=$(saved_ids | tail -n 1)
grep -q "\"id\":$id,\"state\":\"locked\"" "$day" || fail "sphere $id is not in the new $day"
ok "day file removed: reported, made again, sphere $id in it"

rm -rf "$RDIR"
n0=$(n_saved)
wait_for 20 sh -c "[ \$(sed -n 's/.*locked: saved .*/x/p' '$T/daemon.err' | wc -l) -gt $n0 ]" ||
	fail "no lock saved after the directory was removed"
[ -d "$RDIR" ] || fail "$RDIR not made again"
has "results: $RDIR: the directory was gone: made it again" "$T/daemon.err" || fail "the new directory was not reported"
id=$(saved_ids | tail -n 1)
grep -q "\"id\":$id,\"state\":\"locked\"" "$day" || fail "sphere $id is not in the new $day"
ok "directory removed: reported, made again, sphere $id in it"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC"
# The spheres heard before a removal went with the removed file; the check
# is over the locks heard since the last removal, and that none is lost
# silently: every saved lock after it is in the directory.
last_rm=$(grep -n 'the directory was gone' "$T/daemon.err" | head -n 1 | cut -d: -f1)
for id in $(tail -n +"$last_rm" "$T/daemon.err" | sed -n 's/.*\] sphere \([0-9]*\) locked: saved .*/\1/p'); do
	grep -q "\"id\":$id,\"state\":\"locked\"" "$RDIR"/*.jsonl || fail "sphere $id heard after the removal but not in $RDIR"
done
dur_log_valid
echo PASS
