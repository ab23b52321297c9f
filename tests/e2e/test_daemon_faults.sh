#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_faults.sh — lmscald's recovery from the device faults of
# docs/design.md "Behaviour under faults", each against lms511-sim on loopback:
# a stalled stream (scan watchdog), a dropped connection, a refused login
# (bounded backoff), a scanner that is off and then boots, a device that
# does not answer while booting, sFA answers and a stream split into tiny
# writes.
set -u
. tests/e2e/daemon_common.sh
write_scene 1000
R=$T/results.jsonl

reset() { # stop both, clear the logs
	for p in ${D_PID:-} ${SIM_PID:-}; do kill "$p" 2>/dev/null; done
	for p in ${D_PID:-} ${SIM_PID:-}; do wait_for 5 dead "$p"; wait "$p" 2>/dev/null; done
	rm -f "$R" "$T/daemon.err"
}

# 1. stall: scans stop after 1 s, the socket stays open
start_sim --faults stall=1
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
wait_for 10 has 'stream stalled' "$T/daemon.err" || fail "stall not detected"
has '"event":"disconnected".*stalled' "$R" || fail "no disconnected record for the stall"
wait_for 10 at_least 2 '"event":"device"' "$R" || fail "no streaming again after the stall"
ok "stalled stream: watchdog reconnect"
reset

# 2. drop: the device closes the connection after 1 s
start_sim --faults drop=1
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
wait_for 10 has '"event":"disconnected".*closed by the device' "$R" || fail "drop not recorded"
wait_for 10 at_least 2 '"event":"device"' "$R" || fail "no reconnection after the drop"
ok "dropped connection: reconnect"
reset

# 3. refused login: backoff 0.5, 1, 2, 4 … s — in 4.5 s at most 5 attempts
start_sim --faults refuse-login
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
wait_for 5 has 'login at level 3 refused' "$T/daemon.err" || fail "refused login not reported"
# Four attempts come within seconds; the backoff shows in the time they take:
# the waits before attempts 2, 3, 4 are at least 0.375, 0.75 and 1.5 s (the
# nominal 0.5, 1, 2 s less 25 % jitter), 2.6 s in all.  A slow machine can
# only stretch that.
wait_lines 15 4 '"event":"connected"' "$R" || fail "fewer than 4 connection attempts in 15 s of refused logins"
span=$(grep '"event":"connected"' "$R" | head -n 4 |
	sed 's/.*"time":"[0-9-]*T\([0-9]*\):\([0-9]*\):\([0-9.]*\)Z".*/\1 \2 \3/' |
	awk 'NR == 1 { t0 = $1 * 3600 + $2 * 60 + $3 } { t = $1 * 3600 + $2 * 60 + $3 }
	     END { if (t < t0) t += 86400; printf "%.3f", t - t0 }')
awk -v s="$span" 'BEGIN { exit !(s >= 2.6) }' ||
	fail "4 connection attempts within $span s of refused logins, want >= 2.6 s (backoff 0.5, 1, 2 s)"
has '"event":"device"' "$R" && fail "streaming despite the refused login"
alive "$D_PID" || fail "daemon died"
ok "refused login: 4 attempts over $span s, backing off"
reset

# 4. scanner off, then on: connection refused is retried until it boots
start_sim
port=$SIM_PORT
kill "$SIM_PID"; wait_for 5 dead "$SIM_PID"
write_config "$T/cfg.yaml" "$port"
start_daemon "$T/cfg.yaml"
wait_for 5 has '<5>session: \[rear\] 127.0.0.1:'"$port"': connect: Connection refused (device may be booting)' "$T/daemon.err" ||
	fail "refused connection not reported as booting"
"$SIM" --scene "$T/scene.yaml" --bind 127.0.0.1 --port "$port" --duration 60 > "$T/simup.out" 2> "$T/simup.err" &
SIM_PID=$!; PIDS="$PIDS $SIM_PID"
wait_for 15 has '"event":"device"' "$R" || fail "no streaming after the scanner came up"
[ "$(count '"event":"error"' "$R")" -eq 1 ] || fail "want one error record for the whole outage"
ok "scanner off then on: connected after it came up"
reset

# 5. booting device: no answers for 2.5 s (answer timeout 1 s), then fine
start_sim --faults slowstart=2.5
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
wait_for 5 has 'no answer to SetAccessMode within 1.0 s' "$T/daemon.err" || fail "answer timeout not reported"
wait_for 15 has '"event":"device"' "$R" || fail "no streaming after the device booted"
ok "booting device: answer timeouts, then streaming"
reset

# 6. sFA answers (30 %) and a stream in 1..64-byte writes: it still streams
start_sim --faults sfa=0.3,split --seed 5
write_config "$T/cfg.yaml" "$SIM_PORT"
start_daemon "$T/cfg.yaml"
wait_for 20 has '"event":"device"' "$R" || fail "no streaming despite sFA retries"
has 'sFA 6 (' "$T/daemon.err" || has 'not supported: sFA 6' "$T/daemon.err" || fail "sFA not reported by name"
wait_for 10 at_least 2 '"state":"locked"' "$R" || fail "no locks over a split stream"
ok "sFA and split writes: streaming and locking"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC after SIGTERM"
echo PASS
