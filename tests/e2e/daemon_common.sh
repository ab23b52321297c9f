# daemon_common.sh — helpers sourced by tests/e2e/test_daemon_*.sh:
# a temp dir, the simulator and the daemon as background processes that
# the EXIT trap always stops (by their own pids), and bounded waits.
# Loopback only; every wait has a deadline.
BUILDDIR=${BUILDDIR:-build}
LMSCALD=$BUILDDIR/lmscald
SIM=$BUILDDIR/lms511-sim
CAPTURES=${LMSCAL_CAPTURES:-tests/data/captures}
T=$(mktemp -d /tmp/lmscald-e2e.XXXXXX) || exit 1
PIDS=""

cleanup() {
	for p in $PIDS; do kill "$p" 2>/dev/null; done
	sleep 0.2
	for p in $PIDS; do kill -9 "$p" 2>/dev/null; done
	if [ -n "${KEEP:-}" ]; then echo "kept $T"; else rm -rf "$T"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

fail() { echo "FAIL: $*"; [ -f "$T/daemon.err" ] && tail -n 30 "$T/daemon.err"; exit 1; }
ok() { echo "ok: $*"; }

for b in "$LMSCALD" "$SIM"; do [ -x "$b" ] || fail "$b not built"; done

# wait_for SECONDS CMD...: polls CMD every 0.1 s until it succeeds.
wait_for() {
	n=$(awk -v s="$1" 'BEGIN { print int(s * 10) }'); shift
	while [ "$n" -gt 0 ]; do
		if "$@" >/dev/null 2>&1; then return 0; fi
		sleep 0.1; n=$((n - 1))
	done
	return 1
}
count() { grep -c "$1" "$2" 2>/dev/null || true; }
has() { grep -q "$1" "$2" 2>/dev/null; }
at_least() { [ "$(count "$2" "$3")" -ge "$1" ]; }
alive() { kill -0 "$1" 2>/dev/null; }
# gone, or a zombie not yet reaped
dead() { ! kill -0 "$1" 2>/dev/null || [ "$(ps -o stat= -p "$1" 2>/dev/null | cut -c1)" = Z ]; }

# The scene: the scanner at the vehicle origin, two spheres on +y, one of
# them taken away at 3 s.
write_scene() {
	cat > "$T/scene.yaml" <<EOS
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
spheres:
  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075, appear_s: 0, leave_s: ${1:-3}}
  - {id: S2, centre_m: [1.5, 0.03, -2.0], radius_m: 0.075, appear_s: 0}
EOS
}

# start_sim [ARGS...]: sets SIM_PID and SIM_PORT.  Each simulator gets
# its own output files, so a late flush of a previous one cannot mix in.
SIM_N=0
start_sim() {
	SIM_N=$((SIM_N + 1))
	"$SIM" --scene "$T/scene.yaml" --bind 127.0.0.1 --port 0 --duration 120 "$@" \
		> "$T/sim$SIM_N.out" 2> "$T/sim$SIM_N.err" &
	SIM_PID=$!
	PIDS="$PIDS $SIM_PID"
	wait_for 5 grep -q '^port [0-9][0-9]*$' "$T/sim$SIM_N.out" || fail "simulator printed no port"
	SIM_PORT=$(sed -n 's/^port \([0-9][0-9]*\)$/\1/p' "$T/sim$SIM_N.out" | head -n 1)
	[ -n "$SIM_PORT" ] || fail "simulator port unreadable"
}

# write_config FILE PORT [EXTRA-SCANNER-LINES]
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
  dir: $T/results
beep:
  device: stderr
EOC
}

# start_daemon CONFIG [ARGS...]: sets D_PID; results go to $T/results.jsonl.
start_daemon() {
	cfg=$1; shift
	"$LMSCALD" -c "$cfg" -o "$T/results.jsonl" "$@" > "$T/daemon.out" 2> "$T/daemon.err" &
	D_PID=$!
	PIDS="$PIDS $D_PID"
}

# stop_daemon: SIGTERM, wait (bounded), sets D_RC.
stop_daemon() {
	kill -TERM "$D_PID" 2>/dev/null
	wait_for 10 dead "$D_PID" || fail "daemon did not stop within 10 s of SIGTERM"
	wait "$D_PID"; D_RC=$?
}
