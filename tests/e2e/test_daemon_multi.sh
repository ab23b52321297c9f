#!/bin/sh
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
wait_for 10 has '"event":"device","time":"[^"]*","scanner":"left"' "$R" || fail "left not streaming"
wait_for 10 has '"event":"device","time":"[^"]*","scanner":"right"' "$R" || fail "right not streaming"
wait_for 15 at_least 4 '"state":"locked"' "$R" || fail "not 4 locks (2 spheres x 2 scanners)"
ids=$(sed -n 's/.*"id":\([0-9]*\),"state":"locked".*/\1/p' "$R" | sort -n | uniq | tr '\n' ' ')
[ "$ids" = "1 2 3 4 " ] || fail "locked ids '$ids', want 1 2 3 4"
ok "two scanners streaming, ids $ids"

# the right scanner goes away: its fixes end, the left one keeps streaming
kill "$S2_PID"; wait_for 5 dead "$S2_PID"
wait_for 5 has '"event":"disconnected","time":"[^"]*","scanner":"right"' "$R" || fail "right loss not recorded"
n_left=$(count '"scanner":"left","id":[0-9]*,"state":"update"' "$R")
sleep 2.5
[ "$(count '"scanner":"left","id":[0-9]*,"state":"update"' "$R")" -gt "$n_left" ] || fail "left stopped updating"
has '"event":"disconnected","time":"[^"]*","scanner":"left"' "$R" && fail "left disconnected too"
[ "$(count '"scanner":"right","id":[0-9]*,"state":"final"' "$R")" -eq 2 ] || fail "right fixes not final"
ok "losing one scanner leaves the other streaming"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC"

# restart: new ids continue after the highest in the log
start_daemon "$T/cfg.yaml"
wait_for 15 at_least 6 '"state":"locked"' "$R" || fail "no new locks after the restart"
stop_daemon
ids=$(sed -n 's/.*"id":\([0-9]*\),"state":"locked".*/\1/p' "$R" | sort -n | uniq | tr '\n' ' ')
[ "$ids" = "1 2 3 4 5 6 " ] || fail "ids after the restart '$ids', want 1 … 6"
ok "restart continues ids: $ids"
echo PASS
