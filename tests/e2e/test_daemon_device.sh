#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_device.sh — lmscald owns the device's output: against
# lms511-sim with the demo scene it
#  1. sets 50 Hz / 0.3333°, reads back what the device applied after Run
#     and locks the demo's spheres;
#  2. with echo 2 (FREchoFilter answered sWA) streams every echo and stays
#     connected;
#  3. reconfigures a device a previous client left with a sector that
#     hides every sphere and RSSI off, and locks them all the same;
#  4. stops, without a reconnect loop, at a CoLa-A port or a device that
#     is no LMS5xx, naming the device and the fix.
set -u
. tests/e2e/daemon_common.sh

# The demo's three spheres pass one after the other in 40 s of scene
# time: 20 s of wall time at --speed 2 (a speed-up also multiplies the
# scan rate).  LOCKS is how many spheres must lock.
run_demo() {   # NAME SCENE EXTRA-SCANNER-LINES LOCKS
	SIM_N=$((SIM_N + 1))
	"$SIM" --scene "$2" --bind 127.0.0.1 --port 0 --duration 60 --speed 2 \
		> "$T/sim$SIM_N.out" 2> "$T/sim$SIM_N.err" &
	SIM_PID=$!
	PIDS="$PIDS $SIM_PID"
	wait_for 5 grep -q '^port [0-9][0-9]*$' "$T/sim$SIM_N.out" || fail "$1: simulator printed no port"
	SIM_PORT=$(sed -n 's/^port \([0-9][0-9]*\)$/\1/p' "$T/sim$SIM_N.out" | head -n 1)
	write_config "$T/$1.yaml" "$SIM_PORT" "$3"
	if [ -n "${NOTIFY:-}" ]; then
		NOTIFY_SOCKET=$NOTIFY "$LMSCALD" -c "$T/$1.yaml" -o "$T/$1.jsonl" > "$T/daemon.out" 2> "$T/daemon.err" &
	else
		"$LMSCALD" -c "$T/$1.yaml" -o "$T/$1.jsonl" > "$T/daemon.out" 2> "$T/daemon.err" &
	fi
	D_PID=$!
	PIDS="$PIDS $D_PID"
	R=$T/$1.jsonl
	wait_for 10 has '"event":"device"' "$R" || fail "$1: not streaming within 10 s"
	if [ "$4" -gt 0 ]; then
		wait_for 40 at_least "$4" '"state":"locked"' "$R" ||
			fail "$1: the demo's spheres not locked within 40 s"
	else
		sleep 3
	fi
	stop_daemon
	[ "$D_RC" -eq 0 ] || fail "$1: exit $D_RC after SIGTERM"
	kill "$SIM_PID" 2>/dev/null
	wait "$SIM_PID" 2>/dev/null
	cp "$T/daemon.err" "$T/$1.err"
}

run_demo fast etc/demo/scene.yaml "    scan_config: set
    frequency_hz: 50
    resolution_deg: 0.3333" 3
E=$T/fast.err
has 'device applied: 50.00 Hz 0.3333° -5..185° DIST RSSI8 time$' "$E" ||
	fail "fast: what the device applied is not logged"
has 'streaming: .* 50.00 Hz, 571 points from -5.0000° by 0.3333°' "$E" || fail "fast: not streaming 50 Hz / 571 points"
has 'scan config applied: 50.00 Hz' "$E" || fail "fast: the log does not show the new scan config"
has 'device scan config: 25.00 Hz' "$E" && fail "fast: the log shows the old scan config as the device's"
ok "50 Hz / 0.3333°: three spheres locked"

# Two echoes: the demo scanner sees a second surface behind the arc ends.
sed -e 's/^  echoes: 1$/  echoes: 2/' etc/demo/scene.yaml > "$T/two.yaml"
grep -q '^  echoes: 2$' "$T/two.yaml" || fail "two-echo scene not written"
# The simulator ray-casts every echo at 100 scans/s here; on a loaded
# machine under the sanitizers it can fall 0.5 s behind, which the
# default watchdog (25 periods) takes for a stalled stream.  What this
# checks is that the multi-echo telegrams keep the session up, so the
# watchdog gets 5 s.
run_demo echo2 "$T/two.yaml" "    scan_config: set
    frequency_hz: 50
    resolution_deg: 0.3333
    watchdog_scans: 250
    echo: 2" 0
E=$T/echo2.err
has 'device applied: 50.00 Hz 0.3333° -5..185° DIST RSSI8 time all-echoes' "$E" ||
	fail "echo2: what the device applied is not logged"
has 'streaming: .* 50.00 Hz, 571 points' "$E" || fail "echo2: not streaming"
has 'FREchoFilter' "$E" && fail "echo2: FREchoFilter not answered"
has 'disconnected' "$E" && fail "echo2: the session dropped"
ok "echo 2: FREchoFilter answered, streaming every echo"

# The device as a previous client left it: 40°..140° only (none of the
# demo's spheres, at about 25°, 151° and 159°, inside) and no RSSI.
sed -e 's/^  start_deg: -5$/  start_deg: 40/' -e 's/^  stop_deg: 185$/  stop_deg: 140/' \
	-e 's/^  rssi: 8$/  rssi: none/' etc/demo/scene.yaml > "$T/narrow.yaml"
grep -q '^  start_deg: 40$' "$T/narrow.yaml" && grep -q '^  rssi: none$' "$T/narrow.yaml" ||
	fail "narrowed scene not written"
"$SIM" --scene "$T/narrow.yaml" --capture "$T/narrow.bin" --scans 1 > /dev/null 2>&1 ||
	fail "narrowed scene refused by the simulator"
# STATUS= (a datagram socket in place of systemd's, when python3 is there)
NOTIFY=""
if command -v python3 >/dev/null 2>&1; then
	start_notify 60
	NOTIFY=$T/notify.sock
fi
run_demo narrow "$T/narrow.yaml" "" 3
if [ -n "$NOTIFY" ]; then
	has 'STATUS=rear: streaming .*, device 25.00 Hz 0.1667° -5..185° DIST RSSI8 time' "$T/notify.log" ||
		{ grep STATUS "$T/notify.log" | tail -n 2; fail "narrow: STATUS= does not show what the device applied"; }
	ok "STATUS= shows what the device applied"
fi
E=$T/narrow.err
has 'device applied: 25.00 Hz 0.1667° -5..185° DIST RSSI8 time' "$E" ||
	fail "narrow: the device was not reconfigured to the full sector with RSSI"
has 'streaming: .* 1141 points from -5.0000°' "$E" || fail "narrow: not streaming the full sector"
ok "narrowed sector and RSSI off: reconfigured, three spheres locked"

# A port in the other dialect, a device of another kind: one connection,
# one clear error, then nothing more.
for fault in cola-a tim; do
	write_scene
	start_sim --faults "$fault"
	write_config "$T/$fault.yaml" "$SIM_PORT"
	start_daemon "$T/$fault.yaml"
	case $fault in
	cola-a) want="127.0.0.1:$SIM_PORT speaks CoLa-A (ASCII): a 'LMS511-10100'.* use the device's CoLa-B port (2112)" ;;
	tim) want="127.0.0.1:$SIM_PORT is a 'TiM781S' (DeviceIdent), not an LMS5xx" ;;
	esac
	wait_for 10 has "<3>session: \[rear\] $want" "$T/daemon.err" ||
		{ tail -n 5 "$T/daemon.err"; fail "$fault: no clear error"; }
	has 'not reconnecting' "$T/daemon.err" || fail "$fault: the error does not say it stops"
	sleep 2
	[ "$(count 'connected to' "$T/daemon.err")" -eq 1 ] || fail "$fault: reconnected"
	case $fault in cola-a) ev='speaks CoLa-A.*in SOPAS (EIHstCola)' ;; tim) ev="is a 'TiM781S'" ;; esac
	has '"event":"error".*"reason":"[^"]*'"$ev" "$T/results.jsonl" || fail "$fault: no error record"
	alive "$D_PID" || fail "$fault: the daemon died"
	stop_daemon
	[ "$D_RC" -eq 0 ] || fail "$fault: exit $D_RC after SIGTERM"
	kill "$SIM_PID" 2>/dev/null
	wait "$SIM_PID" 2>/dev/null
	ok "$fault: stopped with a clear error, no reconnect loop"
done
echo PASS
