# SPDX-License-Identifier: BSD-2-Clause
# system_lib.sh — helpers for the whole-system tests (tests/e2e/test_system_*.sh):
# simulated scanners -> lmscald over loopback TCP -> results log -> lmscal
# solve -> extrinsics against each scene's truth.  Builds on daemon_common.sh
# (temp dir, process cleanup, bounded waits).
. tests/e2e/daemon_common.sh
SYS=tests/data/system
need_built "$LMSCAL"

# sys_sim NAME SCENE [SIM-ARGS...]: starts one simulated scanner; sets
# PORT_<NAME> and records "NAME PORT SIDE" in $T/scanners for sys_config.
sys_sim() {
	name=$1 scene=$2; shift 2
	# A fresh output file: the port of an earlier simulator of that name must
	# not be read before the new one has truncated the file.
	rm -f "$T/sim-$name.out"
	"$SIM" --scene "$scene" --bind 127.0.0.1 --port 0 --duration 120 "$@" \
		> "$T/sim-$name.out" 2> "$T/sim-$name.err" &
	PIDS="$PIDS $!"
	wait_for 5 grep -q '^port [0-9]' "$T/sim-$name.out" || fail "simulator $name printed no port"
	port=$(sed -n 's/^port \([0-9]*\).*/\1/p' "$T/sim-$name.out" | head -n 1)
	eval "PORT_$name=$port"
	echo "$name $port $(sys_side "$scene")" >> "$T/scanners"
}

# The side of the scan plane the scene's spheres are on (sign of y_scanner).
sys_side() {
	case "$1" in *left*|*right*) echo negative ;; *) echo positive ;; esac
}

# sys_config FILE: a daemon configuration with every scanner started so far.
sys_config() {
	{
		echo "scanners:"
		while read -r n p s; do
			printf '  - name: %s\n    host: 127.0.0.1\n    port: %s\n    side: %s\n' "$n" "$p" "$s"
			printf '    connect_timeout_s: 1\n    answer_timeout_s: 1\n'
		done < "$T/scanners"
		printf 'sphere:\n  radius_m: 0.075\nresults:\n  dir: %s/results\nbeep:\n  device: none\n' "$T"
	} > "$1"
	"$LMSCALD" -n -c "$1" || fail "generated configuration $1 is invalid"
}

# sys_daemon CONFIG LOG: starts lmscald; sets DAEMON_PID.
sys_daemon() {
	"$LMSCALD" -c "$1" -o "$2" 2>> "$T/daemon.err" &
	DAEMON_PID=$!
	PIDS="$PIDS $DAEMON_PID"
}

# sys_finals LOG SCANNER: number of distinct sphere ids with a final record.
sys_finals() {
	grep '"event":"sphere"' "$1" 2>/dev/null | grep "\"scanner\":\"$2\"" |
		grep '"state":"final"' | sed 's/.*"id":\([0-9]*\).*/\1/' | sort -u | wc -l
}
sys_wait_finals() { # LOG SCANNER N SECONDS
	wait_for "$4" awk -v sc="\"scanner\":\"$2\"" -v n="$3" '
		/"event":"sphere"/ && index($0, sc) && /"state":"final"/ {
			id = $0; sub(/.*"id":/, "", id); sub(/[^0-9].*/, "", id); seen[id] = 1 }
		END { for (i in seen) k++; exit !(k >= n) }' "$1"
}

# sys_stop_daemon: SIGTERM and wait (bounded).
sys_stop_daemon() {
	kill -TERM "$DAEMON_PID" 2>/dev/null
	wait_for 10 dead "$DAEMON_PID" || fail "lmscald did not stop on SIGTERM"
}

# sys_log_valid LOG: every complete line of the log is a JSON object.
sys_log_valid() {
	python3 - "$1" <<'PY' || fail "results log $1 has a line that is not JSON"
import json, sys
lines = open(sys.argv[1], encoding="utf-8").read().split("\n")
for i, line in enumerate(lines[:-1], 1):
    if line and not line.endswith("}"):
        continue          # a torn line fenced off after a crash: readers skip it
    if line:
        json.loads(line)
PY
}

# sys_solve NAME SCENE LOG: the survey of the scene, lmscal solve, and the
# comparison with the scene's truth (4 reported sigmas + rounding floor).
sys_solve() {
	name=$1 scene=$2 log=$3
	"$SIM" --scene "$scene" --survey "$T/survey-$name.csv" --seed 11 || fail "survey of $name"
	"$SIM" --scene "$scene" --truth > "$T/truth-$name.json" || fail "truth of $name"
	"$LMSCAL" solve --vehicle "$SYS/vehicle.yaml" --scanner "$name" \
		--survey "$T/survey-$name.csv" --spheres "$log" --json \
		> "$T/solve-$name.json" 2> "$T/solve-$name.err"
	rc=$?
	[ $rc -eq 0 ] || { cat "$T/solve-$name.err"; fail "lmscal solve $name exited $rc"; }
	python3 tools/compare-extrinsics.py "$T/solve-$name.json" "$T/truth-$name.json" ||
		fail "$name: extrinsics outside the tolerance of the simulated noise"
	ok "$name: extrinsics within tolerance of the truth"
}
