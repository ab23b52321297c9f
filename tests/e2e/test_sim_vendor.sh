#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_sim_vendor.sh — lms511-sim against the scanner vendor's own driver
# (sick_scan_xd, generic build without ROS), an independent CoLa-B peer:
# its stock LMS5xx launch completes start-up in one connection, no
# request is refused, and it receives the scan stream.  The driver is
# not part of this project: the test skips unless LMSCAL_SICK_SCAN_XD
# names a directory holding its sick_generic_caller and
# LMSCAL_SICK_SCAN_XD_SRC its source tree (for launch/sick_lms_5xx.launch).
# Its skip is optional (not a failure under LMSCAL_REQUIRE_ALL=1): the
# driver is not part of this project, nor of CI.
set -u
BUILDDIR=${BUILDDIR:-build}
SIM=$BUILDDIR/lms511-sim
XD=${LMSCAL_SICK_SCAN_XD:-}
XD_SRC=${LMSCAL_SICK_SCAN_XD_SRC:-}
if [ -z "$XD" ] || [ ! -x "$XD/sick_generic_caller" ] || [ ! -f "$XD_SRC/launch/sick_lms_5xx.launch" ]; then
	echo "SKIP (optional): the vendor's driver is not installed (LMSCAL_SICK_SCAN_XD, LMSCAL_SICK_SCAN_XD_SRC)"
	exit 77
fi
[ -x "$SIM" ] || { echo "FAIL: $SIM not built"; exit 1; }
T=$(mktemp -d /tmp/lmscal-vendor.XXXXXX) || exit 1
SIM_PID=""
cleanup() {
	[ -n "$SIM_PID" ] && kill "$SIM_PID" 2>/dev/null
	if [ -n "${KEEP:-}" ]; then echo "kept $T"; else rm -rf "$T"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM
fail() { echo "FAIL: $*"; tail -n 20 "$T/xd.log" 2>/dev/null; exit 1; }

"$SIM" --scene etc/demo/scene.yaml --bind 127.0.0.1 --port 0 --duration 60 > "$T/sim.out" 2> "$T/sim.err" &
SIM_PID=$!
n=50
while [ $n -gt 0 ] && ! grep -q '^port [0-9]*$' "$T/sim.out"; do sleep 0.1; n=$((n - 1)); done
PORT=$(sed -n 's/^port \([0-9]*\)$/\1/p' "$T/sim.out")
[ -n "$PORT" ] || fail "simulator printed no port"

# 12 s: start-up takes well under a second on loopback, the rest streams
# (the driver can hang in its exit after SIGINT: killed 3 s later)
(cd "$XD_SRC" && timeout -s INT -k 3 12 "$XD/sick_generic_caller" launch/sick_lms_5xx.launch \
	hostname:=127.0.0.1 port:="$PORT") > "$T/xd.log" 2>&1
sleep 1
kill "$SIM_PID" 2>/dev/null
wait "$SIM_PID" 2>/dev/null
SIM_PID=""
stats=$(grep 'stats connections=' "$T/sim.err" | tail -n 1)
[ -n "$stats" ] || fail "no simulator statistics"
echo "simulator: ${stats#*stats }"
conns=$(echo "$stats" | sed 's/.*connections=\([0-9]*\).*/\1/')
tele=$(echo "$stats" | sed 's/.*telegrams=\([0-9]*\).*/\1/')
[ "$conns" -eq 1 ] || fail "$conns connections: the driver restarted its start-up"
grep -q 'Receiving: <STX>sFA' "$T/xd.log" && fail "a request of the driver was answered sFA"
grep -q 'Receiving: <STX>sRA field029 ' "$T/xd.log" || fail "field029 not answered"
grep -q 'Receiving: <STX>sEA LMDscandata \\x01' "$T/xd.log" || fail "the driver did not subscribe the scans"
grep -q 'Software PLL' "$T/xd.log" || fail "the driver decoded no scan (no PLL message)"
[ "$tele" -ge 100 ] || fail "only $tele scans streamed to the driver"
echo "ok: the vendor's driver started in one connection and received $tele scans"
echo PASS
