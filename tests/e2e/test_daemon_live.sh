#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_live.sh — lmscald against lms511-sim over loopback: the
# start-up sequence reaches streaming, spheres lock (with a tone line on
# the "stderr" beeper), SIGHUP with an invalid file keeps the daemon and
# its session, a valid SIGHUP reloads, SIGTERM writes the final records,
# unsubscribes and exits 0.
set -u
. tests/e2e/daemon_common.sh

write_scene 8
start_sim
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
R=$T/results.jsonl

wait_for 10 has '"event":"device"' "$R" || fail "no device record within 10 s"
has '"event":"connected".*"port":'"$SIM_PORT" "$R" || fail "no connected record"
ok "connected and streaming"
wait_for 10 at_least 2 '"state":"locked"' "$R" || fail "two spheres not locked within 10 s"
wait_for 5 has '^<6>beep: locked-good$' "$T/daemon.err" || fail "no locked-good tone on the stderr beeper"
ok "two spheres locked"
# S1 is taken away at 8 s of scene time: its fix becomes final (absent)
wait_for 12 has '"end":"absent"' "$R" || fail "S1 not final after it left"
wait_for 5 has '^<6>beep: lost$' "$T/daemon.err" || fail "no lost tone"
ok "S1 final after it left"

# SIGHUP with an invalid configuration: logged, the daemon keeps running
cp "$T/cfg.yaml" "$T/good.yaml"
printf 'scanners:\n  - name: rear\n    host: 127.0.0.1\n    side: sideways\n' > "$T/cfg.yaml"
n_connected=$(count '"event":"connected"' "$R")
kill -HUP "$D_PID"
wait_for 5 has 'keeping the running configuration' "$T/daemon.err" || fail "invalid reload not reported"
has "cfg.yaml:4:11: scanners\[0\].side: 'sideways' must be positive or negative" "$T/daemon.err" ||
	fail "invalid reload error lacks FILE:LINE:COL"
sleep 0.5
alive "$D_PID" || fail "daemon died on an invalid reload"
[ "$(count '"event":"connected"' "$R")" -eq "$n_connected" ] || fail "invalid reload reconnected"
has '"event":"disconnected"' "$R" && fail "invalid reload disconnected the scanner"
ok "invalid SIGHUP kept the daemon and its session"

# SIGHUP with a valid but changed configuration: the scanner restarts
# (and the results file is reopened: a rotated log continues in a new file)
write_config "$T/cfg.yaml" "$SIM_PORT" "    watchdog_scans: 8"
mv "$R" "$R.1"
kill -HUP "$D_PID"
wait_for 5 has 'configuration reloaded' "$T/daemon.err" || fail "valid reload not done"
wait_for 10 has '"event":"device"' "$R" || fail "scanner not back in a new results file after the reload"
has '"event":"start".*"mode":"reload"' "$R" || fail "no reload record in the new file"
ok "valid SIGHUP applied, results file reopened"

# SIGTERM: final records for every locked sphere, exit 0
wait_for 15 has '"state":"locked"' "$R" || fail "S2 not locked again after the reload"
stop_daemon
cat "$R.1" "$R" > "$T/all.jsonl"
tail -n 1 "$R" | grep -q '"event":"stop"' || fail "last record is not stop"
R=$T/all.jsonl
[ "$D_RC" -eq 0 ] || fail "exit $D_RC after SIGTERM, want 0"
locked=$(sed -n 's/.*"id":\([0-9]*\),"state":"locked".*/\1/p' "$R" | sort -n | tr '\n' ' ')
final=$(sed -n 's/.*"id":\([0-9]*\),"state":"final".*/\1/p' "$R" | sort -n | tr '\n' ' ')
[ "$locked" = "$final" ] || fail "locked ids '$locked' but final ids '$final'"
has '"end":"shutdown"' "$R" || fail "no final record with end shutdown"
has 'SIGTERM: stopping' "$T/daemon.err" || fail "SIGTERM not logged"
if grep -v '^<[0-7]>[a-z]*: ' "$T/daemon.err" | grep -q .; then
	grep -v '^<[0-7]>[a-z]*: ' "$T/daemon.err" | head -n 3
	fail "diagnostic lines without a <N>tag: prefix"
fi
# every line of the log is one JSON object with event and time
awk '!/^\{"event":"[a-z_]*","time":"[0-9T:.-]*Z".*\}$/ { print "bad line " NR ": " $0; exit 1 }' "$R" ||
	fail "malformed results line"
ok "SIGTERM: ids $final final, exit 0"
echo PASS
