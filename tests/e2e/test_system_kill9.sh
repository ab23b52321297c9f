# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# Whole system across a crash: lmscald is killed with SIGKILL while a sphere
# is locked, then restarted on the same results log.  Every fix logged as
# locked before the crash must still be in the log and reach the solver, the
# restarted daemon must not reuse ids, every complete line must parse, and
# the solve must recover the truth within the tolerance of the noise.
. tests/e2e/system_lib.sh
sys_sim rear "$SYS/rear.yaml" --speed 4 --seed 9
sys_config "$T/lmscald.yaml"
sys_daemon "$T/lmscald.yaml" "$T/results.jsonl"
# Kill while the second sphere is locked (the first is final by then).
wait_for 40 grep -q '"x":1\.5[0-9]*,"y":[0-9.]*,"z":-0\.8[0-9]*,"r":[0-9.]*,"s":[0-9.]*,"sigma_x' \
	"$T/results.jsonl" || fail "the second sphere was never locked"
kill -9 "$DAEMON_PID"
wait_for 5 dead "$DAEMON_PID" || fail "lmscald survived SIGKILL"
before=$(grep '"event":"sphere"' "$T/results.jsonl" | sed 's/.*"id":\([0-9]*\).*/\1/' | sort -un)
maxid=$(echo "$before" | tail -n 1)
ok "killed with locked fixes: $(echo $before)"

sys_daemon "$T/lmscald.yaml" "$T/results.jsonl"
wait_for 40 sh -c "grep '\"state\":\"final\"' '$T/results.jsonl' | grep -q '\"x\":2\.2'" ||
	fail "after the restart the third sphere was never finished"
sys_stop_daemon
sys_log_valid "$T/results.jsonl"
for id in $before; do
	grep -q "\"id\":$id," "$T/results.jsonl" || fail "fix $id logged before the crash is gone"
done
after=$(grep '"event":"sphere"' "$T/results.jsonl" | sed 's/.*"id":\([0-9]*\).*/\1/' | sort -un)
for id in $after; do
	case " $(echo $before) " in *" $id "*) continue ;; esac
	[ "$id" -gt "$maxid" ] || fail "the restarted daemon reused id $id (<= $maxid)"
done
ok "ids before the crash: $(echo $before); after the restart: $(echo $after)"
sys_solve rear "$SYS/rear.yaml" "$T/results.jsonl"
