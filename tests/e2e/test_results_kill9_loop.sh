#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_results_kill9_loop.sh — lmscald killed with SIGKILL at random
# moments, again and again, while spheres come and go: every lock that was
# heard is in a file under the results directory afterwards, every
# complete line parses, and a restarted daemon never hands out an id that
# was used before.  Then a torn line with a 32-bit-maximum id and a line
# with a garbage id are put into the day file: ids go on from 2^32, they
# neither restart nor wrap.  SEED=N replays one sequence of kill moments.
DUR_TMPFS_SIZE=8m
. tests/e2e/durable_lib.sh
seed=${SEED:-$$}
echo "seed $seed"
write_cycle_scene 40 3
start_sim
dur_config "$T/cfg.yaml" "$SIM_PORT"
# Kill moments 0.2–5 s after a start: before the session is up, while a
# sphere is being locked, between a record and its tone.  The last three
# rounds last 5–7 s, two sphere windows each, so that locks are heard and
# killed after even when a busy machine makes the first ones short (draws
# of short moments alone gave 2 locks in 10 rounds beside a build).
delays=$(awk -v s="$seed" 'BEGIN { srand(s); for (i = 0; i < 10; i++) printf "%.2f ", i < 7 ? 0.2 + 4.8 * rand() : 5 + 2 * rand() }')
round=0
for d in $delays; do
	round=$((round + 1))
	dur_start "$T/cfg.yaml"
	sleep "$d"
	dur_kill9
	echo "round $round: killed after $d s"
done
# A last run long enough to lock, stopped in order.
dur_start "$T/cfg.yaml"
n0=$(n_saved)
wait_for 15 sh -c "[ \$(sed -n 's/.*locked: saved .*/x/p' '$T/daemon.err' | wc -l) -gt $n0 ]" ||
	fail "no lock in the last run"
stop_daemon
dur_check_heard
dur_log_valid
[ "$(n_saved)" -ge 3 ] || fail "only $(n_saved) locks in $round rounds: the loop tested little"

# No id twice: each lock id is locked once, and each run starts above
# everything logged before it.
dups=$(cat "$RDIR"/*.jsonl | grep '"state":"locked"' | sed 's/.*"id":\([0-9]*\),.*/\1/' | sort | uniq -d)
[ -z "$dups" ] || fail "ids locked twice: $dups"
prev=0
for from in $(sed -n 's/.*results id from \([0-9]*\).*/\1/p' "$T/daemon.err"); do
	[ "$from" -gt "$prev" ] || [ "$from" -eq "$prev" ] || fail "a restart went back to id $from after $prev"
	prev=$from
done
ok "$round kills, ids never went back (last run from $prev)"

# A torn line with the largest 32-bit id and a garbage id: ids go on above
# the first, the second (not an id this daemon can write) is ignored.
day=$(ls "$RDIR"/lmscald-*.jsonl | tail -n 1)
printf '{"event":"sphere","time":"x","scanner":"rear","id":99999999999999999999999,"state":"locked"}\n' >> "$day"
printf '{"event":"sphere","time":"x","scanner":"rear","id":4294967295,"state":"lo' >> "$day"
: > "$T/daemon.err"
dur_start "$T/cfg.yaml"
wait_for 5 has 'results id from 4294967296' "$T/daemon.err" ||
	fail "ids do not go on from 2^32: $(grep 'results id from' "$T/daemon.err")"
wait_for 15 has 'sphere 4294967296 locked: saved' "$T/daemon.err" || fail "no lock with id 4294967296"
stop_daemon
grep -q '"id":4294967296,"state":"locked"' "$day" || fail "id 4294967296 not in $day"
dur_log_valid
ok "after a torn id 4294967295 and a garbage id the next id is 4294967296"
echo PASS
