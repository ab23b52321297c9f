# SPDX-License-Identifier: BSD-2-Clause
# lib.sh — the shared library of the end-to-end scripts (tests/e2e/test_*.sh),
# sourced first by every one of them, from the top of the repository:
#
#   . tests/e2e/lib.sh
#
# It gives each script a temporary directory of its own ($T, removed on exit
# unless KEEP is set), background processes that the EXIT trap always stops
# by their own pids, one fail() / ok() / skip() / skip_part(), and waits on events — a line
# in a log, a notify message, a file — each bounded by a deadline, instead of
# fixed sleeps.  Scripts may run side by side (tools/run-tests.sh does): $T is
# unique and every listening socket uses port 0.
#
# Set before sourcing, or any time after:
#   SHOW_ON_FAIL  files whose last lines fail() prints (default: $T/err)
# Environment: BUILDDIR (default build), LMSCAL_CAPTURES (the recordings),
# LMSCAL_SOLVER (the lmscal binary, default $BUILDDIR/lmscal).
BUILDDIR=${BUILDDIR:-build}
LMSCALD=$BUILDDIR/lmscald
# make check runs the sanitized daemon and simulator with the regular solver.
LMSCAL=${LMSCAL_SOLVER:-$BUILDDIR/lmscal}
SIM=$BUILDDIR/lms511-sim
CAPTURES=${LMSCAL_CAPTURES:-tests/data/captures}
SCENES=tests/data/scenes
E2E_NAME=$(basename "$0" .sh)
T=$(mktemp -d "${TMPDIR:-/tmp}/lmscal-$E2E_NAME.XXXXXX") || exit 1
PIDS=""
SHOW_ON_FAIL=${SHOW_ON_FAIL:-$T/err}

e2e_cleanup() {
	for p in $PIDS; do kill "$p" 2>/dev/null; done
	for p in $PIDS; do
		n=20
		while [ $n -gt 0 ] && kill -0 "$p" 2>/dev/null; do sleep 0.05; n=$((n - 1)); done
		kill -9 "$p" 2>/dev/null
	done
	if [ -n "${KEEP:-}" ]; then echo "kept $T"; else rm -rf "$T"; fi
}
trap e2e_cleanup EXIT
trap 'exit 1' INT TERM

# fail MESSAGE: the message, the tail of every SHOW_ON_FAIL file, exit 1.
fail() {
	echo "FAIL: $*"
	for f in $SHOW_ON_FAIL; do
		[ -s "$f" ] || continue
		echo "--- last lines of $f:"
		tail -n 30 "$f"
	done
	exit 1
}
ok() { echo "ok: $*"; }
# skip REASON: the script cannot run here (a missing tool, no root): says
# why and exits 77, automake's code for a skip, which tools/run-tests.sh
# counts as skipped, never as passed.
skip() { echo "SKIP: $*"; exit 77; }
# skip_part REASON: one part of the script cannot run here; the rest goes
# on.  The "SKIP: " line is what the runner reads: a script that passes
# with one is counted as skipped, with the reason.
skip_part() { echo "SKIP: $*"; }
# skip_optional REASON: the script does not apply here by design (a
# sanitized build, a tool that is not part of the project): a skip that
# LMSCAL_REQUIRE_ALL=1 (CI) accepts too.  The others fail there.
skip_optional() { echo "SKIP (optional): $*"; exit 77; }

# For scripts that go on after a failed check to report them all: bad()
# counts a failure, checks_end exits 1 if any.  fail() is for what leaves
# nothing to check.
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
checks_end() {
	[ "$fails" -eq 0 ] || { echo "$E2E_NAME: $fails failure(s)"; exit 1; }
}
# run_lmscal EXPECTED_RC NAME ARGS...: lmscal ARGS within RUN_TIMEOUT_S
# (default 60) s, stdout to $T/out, stderr to $T/err; bad() unless it exits
# EXPECTED_RC.
run_lmscal() {
	want=$1; name=$2; shift 2
	timeout "${RUN_TIMEOUT_S:-60}" "$LMSCAL" "$@" >"$T/out" 2>"$T/err"
	rc=$?
	if [ "$rc" -eq "$want" ]; then ok "$name (exit $rc)"; else
		bad "$name: exit $rc, wanted $want"; sed 's/^/    /' "$T/err"; fi
}
# expect_err TEXT: bad() unless the last run_lmscal's stderr has TEXT.
expect_err() {
	if grep -q -- "$1" "$T/err"; then ok "  message has '$1'"; else
		bad "  stderr lacks '$1':"; sed 's/^/    /' "$T/err"; fi
}

# need_built BINARY...: fail unless each binary was built.
need_built() {
	for b in "$@"; do [ -x "$b" ] || fail "$b not built"; done
}
# need_cmd COMMAND...: skip unless each command is installed.
need_cmd() {
	for c in "$@"; do command -v "$c" > /dev/null 2>&1 || skip "$c not installed"; done
}

# spawn CMD...: starts CMD in the background, stopped on exit; sets BG_PID.
spawn() {
	"$@" &
	BG_PID=$!
	PIDS="$PIDS $BG_PID"
}
alive() { kill -0 "$1" 2>/dev/null; }
# gone, or a zombie not yet reaped
dead() { ! kill -0 "$1" 2>/dev/null || [ "$(ps -o stat= -p "$1" 2>/dev/null | cut -c1)" = Z ]; }

# ---- waiting on events ---------------------------------------------------
# wait_for SECONDS CMD...: polls CMD until it succeeds; 1 when the deadline
# passes first.  Every 0.1 s for the first second, then every 0.25 s: each
# poll forks a few processes over a growing log, and at ten a second the
# polls of a long wait cost more processor time than the daemon and the
# simulator they wait on.
wait_for() {
	left_cs=$(awk -v s="$1" 'BEGIN { print int(s * 100) }'); shift
	waited_cs=0
	while [ "$waited_cs" -lt "$left_cs" ]; do
		if "$@" > /dev/null 2>&1; then return 0; fi
		if [ "$waited_cs" -lt 100 ]; then
			sleep 0.1; waited_cs=$((waited_cs + 10))
		else
			sleep 0.25; waited_cs=$((waited_cs + 25))
		fi
	done
	return 1
}

# mark FILE: the number of lines FILE has now (0 if it does not exist yet).
# The *_after helpers look only at the lines that came after a mark, so an
# event is the one that happened after the mark, not an older one.
mark() {
	if [ -f "$1" ]; then wc -l < "$1" | tr -d ' '; else echo 0; fi
}
# lines_after MARK FILE: the lines after the mark.
lines_after() { tail -n +"$(($1 + 1))" "$2" 2>/dev/null; }

count() { grep -c -- "$1" "$2" 2>/dev/null || true; }
has() { grep -q -- "$1" "$2" 2>/dev/null; }
at_least() { [ "$(count "$2" "$3")" -ge "$1" ]; }
count_after() { lines_after "$1" "$3" | grep -c -- "$2" || true; }   # MARK PATTERN FILE
has_after() { lines_after "$1" "$3" | grep -q -- "$2"; }             # MARK PATTERN FILE

# wait_line SECONDS PATTERN FILE [MARK]: a line matching PATTERN (grep BRE)
# in FILE, after MARK when given.
wait_line() {
	wait_for "$1" has_after "${4:-0}" "$2" "$3"
}
# wait_lines SECONDS N PATTERN FILE [MARK]: N such lines.
wait_lines() {
	wait_for "$1" e2e_at_least_after "${5:-0}" "$2" "$3" "$4"
}
e2e_at_least_after() { [ "$(count_after "$1" "$3" "$4")" -ge "$2" ]; }
# wait_file SECONDS FILE: FILE exists and is not empty.
wait_file() { wait_for "$1" test -s "$2"; }
# wait_socket SECONDS PATH: a socket exists at PATH.
wait_socket() { wait_for "$1" test -S "$2"; }
# wait_dead SECONDS PID
wait_dead() { wait_for "$1" dead "$2"; }

# start_notify SECONDS: a datagram socket at $T/notify.sock that stands in
# for systemd's $NOTIFY_SOCKET for SECONDS s (needs python3); each assignment
# it receives goes to $T/notify.log as one line "TIME ASSIGNMENT", TIME in
# seconds since the epoch.
start_notify() {
	cat > "$T/notify.py" <<'EOP'
import socket, sys, time
path, out, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
s.settimeout(0.2)
end = time.time() + seconds
with open(out, "w") as f:
    while time.time() < end:
        try:
            m = s.recv(4096).decode("utf-8", "replace")
        except socket.timeout:
            continue
        for line in m.split("\n"):
            f.write("%.3f %s\n" % (time.time(), line))
        f.flush()
EOP
	spawn python3 "$T/notify.py" "$T/notify.sock" "$T/notify.log" "$1"
	wait_socket 5 "$T/notify.sock" || fail "notify socket not created"
}

# ---- the shared scene ----------------------------------------------------
# scene OUT [EDIT...]: tests/data/scenes/three_spheres.yaml, written to OUT
# with small edits, so that every script states only how its scene differs:
#   -ID              without sphere ID (S1, S2, S3)
#   -planes          without the planes
#   ID.KEY=VALUE     KEY: VALUE added to sphere ID (e.g. S1.leave_s=3)
#   scanner.KEY=VAL  KEY: VALUE added to the scanner (e.g. scanner.rssi=8)
scene() {
	out=$1; shift
	awk -v edits="$*" '
	BEGIN {
		n = split(edits, e, " ")
		for (i = 1; i <= n; i++) {
			if (e[i] == "-planes") noplanes = 1
			else if (e[i] ~ /^-/) drop[substr(e[i], 2)] = 1
			else if (e[i] ~ /^[A-Za-z0-9_]+\.[a-z_]+=/) {
				split(e[i], kv, "="); split(kv[1], kk, ".")
				if (kk[1] == "scanner") scan_add = scan_add "  " kk[2] ": " kv[2] "\n"
				else add[kk[1]] = add[kk[1]] ", " kk[2] ": " kv[2]
			} else { print "scene: bad edit " e[i] > "/dev/stderr"; bad = 1; exit 1 }
		}
	}
	/^[a-z_]+:/ { sec = $1; sub(/:.*/, "", sec) }
	sec == "planes" && noplanes { next }
	sec == "spheres" && /id: *[A-Za-z0-9_]+/ {
		id = $0; sub(/.*id: */, "", id); sub(/[^A-Za-z0-9_].*/, "", id)
		if (id in drop) next
		if (id in add) sub(/}[[:space:]]*$/, add[id] "}")
		seen[id] = 1
	}
	{ print }
	sec == "scanner" && /^scanner:/ && scan_add != "" { printf "%s", scan_add }
	END {
		if (bad) exit 1
		for (id in add) if (!(id in seen)) { print "scene: no sphere " id > "/dev/stderr"; exit 1 }
	}' "$SCENES/three_spheres.yaml" > "$out" || fail "scene $*: bad edit"
}
