# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# Whole system under faults: the simulated scanner sends garbage, false
# starts, bad checksums, truncated, duplicated and skipped scans in small
# pieces, then drops the connection.  The daemon must resynchronise and
# reconnect, lose no fix, and the solver must give the answer of a clean run
# within the tolerance of the simulated noise.  (A stalling stream:
# test_system_stall.sh.)
. tests/e2e/system_lib.sh

# Frame-level faults and a dropped connection at 4 s (the scene's
# second sphere is in view then: its fix is ended and restarted under a new id).
sys_sim rear "$SYS/rear.yaml" --speed 4 --seed 5 \
	--faults garbage=0.05,badcrc=0.02,truncate=0.02,dup=0.02,skip=0.02,split,drop=4
sys_config "$T/faults.yaml"
sys_daemon "$T/faults.yaml" "$T/faults.jsonl"
wait_for 60 at_least 2 '"event":"connected"' "$T/faults.jsonl" ||
	fail "no reconnection after the dropped connection"
sys_wait_finals "$T/faults.jsonl" rear 3 40 || fail "fewer than 3 final fixes under faults"
# Wait for the scene to end: its last sphere (x = 2.24 m) leaves at 40 s scene time.
wait_for 30 has '"state":"final".*"x":2\.2' "$T/faults.jsonl" || fail "the third sphere was never finished"
sys_stop_daemon
sys_log_valid "$T/faults.jsonl"
grep -q '"event":"gap"' "$T/faults.jsonl" || fail "skipped scans were not logged as gaps"
# No lost fix: every id that was locked has its last record in the log, and
# every locked id is final after the orderly stop.
locked=$(grep '"state":"locked"' "$T/faults.jsonl" | sed 's/.*"id":\([0-9]*\).*/\1/' | sort -u)
for id in $locked; do
	grep "\"id\":$id," "$T/faults.jsonl" | tail -n 1 | grep -q '"state":"final"' ||
		fail "locked sphere $id has no final record"
done
ok "faults: $(echo $locked | wc -w) locked fixes, all final; gaps logged"
sys_solve rear "$SYS/rear.yaml" "$T/faults.jsonl"
