# SPDX-License-Identifier: BSD-2-Clause
# daemon_common.sh — helpers of the daemon scripts (tests/e2e/test_daemon_*.sh)
# on top of lib.sh: the simulator and the daemon as background processes on
# loopback, with the simulator's port read from its "port N" line.
. tests/e2e/lib.sh
SHOW_ON_FAIL="$T/daemon.err"
need_built "$LMSCALD" "$SIM"

# write_scene [LEAVE_S]: the shared scene with two spheres, S1 and S3 (the
# one the scanner sees at +x), no ground; S1 is taken away at LEAVE_S
# (default 3 s of scene time).
write_scene() {
	scene "$T/scene.yaml" -S2 -planes "S1.leave_s=${1:-3}"
}

# start_sim [ARGS...]: sets SIM_PID and SIM_PORT.  Each simulator gets
# its own output files, so a late flush of a previous one cannot mix in.
SIM_N=0
start_sim() {
	SIM_N=$((SIM_N + 1))
	spawn "$SIM" --scene "$T/scene.yaml" --bind 127.0.0.1 --port 0 --duration 120 "$@" \
		> "$T/sim$SIM_N.out" 2> "$T/sim$SIM_N.err"
	SIM_PID=$BG_PID
	wait_line 5 '^port [0-9][0-9]*$' "$T/sim$SIM_N.out" || fail "simulator printed no port"
	SIM_PORT=$(sed -n 's/^port \([0-9][0-9]*\)$/\1/p' "$T/sim$SIM_N.out" | head -n 1)
	[ -n "$SIM_PORT" ] || fail "simulator port unreadable"
}

# write_config FILE PORT [EXTRA-SCANNER-LINES [RESULTS-DIR]]
write_config() {
	cat > "$1" <<EOC
scanners:
  - name: rear
    host: 127.0.0.1
    port: $2
    side: positive
    connect_timeout_s: 1
    answer_timeout_s: 1
${3:-}
sphere:
  radius_m: 0.075
results:
  dir: ${4:-$T/results}
beep:
  device: stderr
EOC
}

# start_daemon CONFIG [ARGS...]: sets D_PID; results go to $T/results.jsonl.
start_daemon() {
	cfg=$1; shift
	spawn "$LMSCALD" -c "$cfg" -o "$T/results.jsonl" "$@" > "$T/daemon.out" 2> "$T/daemon.err"
	D_PID=$BG_PID
}

# stop_daemon: SIGTERM, wait (bounded), sets D_RC.
stop_daemon() {
	kill -TERM "$D_PID" 2>/dev/null
	wait_dead 10 "$D_PID" || fail "daemon did not stop within 10 s of SIGTERM"
	wait "$D_PID"; D_RC=$?
}
