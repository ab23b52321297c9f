#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_multi.sh — one lmscald, two simulated scanners on one poll
# loop: both stream, sphere ids are unique across the scanners, one
# scanner's loss does not disturb the other, and a restart of the daemon
# continues the ids of the log.
set -u
. tests/e2e/daemon_common.sh
R=$T/results.jsonl
write_scene 1000
start_sim; P1=$SIM_PORT; S1_PID=$SIM_PID
start_sim; P2=$SIM_PORT; S2_PID=$SIM_PID
cat > "$T/cfg.yaml" <<EOC
scanners:
  - {name: left, host: 127.0.0.1, port: $P1, side: positive, answer_timeout_s: 1}
  - {name: right, host: 127.0.0.1, port: $P2, side: positive, answer_timeout_s: 1}
results:
  dir: $T/results
EOC
start_daemon "$T/cfg.yaml"
wait_line 10 '"event":"device","time":"[^"]*","scanner":"left"' "$R" || fail "left not streaming"
wait_line 10 '"event":"device","time":"[^"]*","scanner":"right"' "$R" || fail "right not streaming"
wait_lines 20 4 '"state":"locked"' "$R" || fail "not 4 locks (2 spheres x 2 scanners)"
ids=$(sed -n 's/.*"id":\([0-9]*\),"state":"locked".*/\1/p' "$R" | sort -n | uniq | tr '\n' ' ')
[ "$ids" = "1 2 3 4 " ] || fail "locked ids '$ids', want 1 2 3 4"
ok "two scanners streaming, ids $ids"

# the right scanner goes away: its fixes end, the left one keeps streaming.
# Every check looks only at what the log got after the loss (a mark), and
# waits for it, so a loaded machine makes it slower, never wrong.
m=$(mark "$R")
kill "$S2_PID"; wait_dead 5 "$S2_PID" || fail "right simulator did not stop"
wait_line 10 '"event":"disconnected","time":"[^"]*","scanner":"right"' "$R" "$m" ||
	fail "right loss not recorded"
wait_lines 10 2 '"scanner":"right","id":[0-9]*,"state":"final"' "$R" "$m" ||
	fail "right fixes not final after its loss"
m=$(mark "$R")
# (updates come while the estimate still improves: the first within seconds)
wait_line 20 '"scanner":"left","id":[0-9]*,"state":"update"' "$R" "$m" ||
	fail "left stopped streaming after the right scanner's loss"
has '"event":"disconnected","time":"[^"]*","scanner":"left"' "$R" && fail "left disconnected too"
[ "$(count '"scanner":"right","id":[0-9]*,"state":"final"' "$R")" -eq 2 ] || fail "right fixes final more than once"
ok "losing one scanner leaves the other streaming"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC"

# restart: new ids continue after the highest in the log (the left
# scanner's two spheres lock again; the right one is gone)
m=$(mark "$R")
start_daemon "$T/cfg.yaml"
wait_lines 20 2 '"scanner":"left","id":[0-9]*,"state":"locked"' "$R" "$m" ||
	fail "no new locks after the restart"
stop_daemon
ids=$(sed -n 's/.*"id":\([0-9]*\),"state":"locked".*/\1/p' "$R" | sort -n | uniq | tr '\n' ' ')
[ "$ids" = "1 2 3 4 5 6 " ] || fail "ids after the restart '$ids', want 1 … 6"
ok "restart continues ids: $ids"
echo PASS
