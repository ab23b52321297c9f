#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_echo.sh — spheres behind a glass pane: the shared three-sphere
# scene with a 5 mrad beam footprint, two echoes and a transmitting plane
# 1 m below the scanner, in front of every sphere.  The pane returns the
# first echo of every downward beam, the spheres are in DIST2.  lmscald at
# 50 Hz / 0.3333°
#  1. with echo 2 locks all three, each centre near the scene's;
#  2. with echo 1 locks none of them in as many scans (the pane hides them).
set -u
. tests/e2e/daemon_common.sh

# The spheres are put in place 0.5 s into the stream, as an operator does:
# present from the first scan they would be "standing" and need twice the
# dwell, which a sanitized simulator on a loaded machine, raycasting the
# spot at 50 Hz, does not always give within the run.
scene "$T/scene.yaml" scanner.echoes=2 scanner.spot_mrad=5 S1.appear_s=0.5 S2.appear_s=0.5 S3.appear_s=0.5
printf '  - {name: glass, point: [0, 0, -1.0], normal: [0, 0, 1], transmit: true}\n' >> "$T/scene.yaml"
"$SIM" --scene "$T/scene.yaml" --capture "$T/one.bin" --scans 1 > /dev/null 2> "$T/err" ||
	fail "glass scene refused by the simulator"

# run_echo NAME ECHO DURATION_S: a simulator that stops after DURATION_S s
# of wall time and a daemon on it, until the simulator has gone and the
# daemon has logged the loss.
run_echo() {
	start_sim --duration "$3"
	write_config "$T/$1.yaml" "$SIM_PORT" "    scan_config: set
    frequency_hz: 50
    resolution_deg: 0.3333
    echo: $2"
	start_daemon "$T/$1.yaml"
	R=$T/results.jsonl
	wait_for 10 has '"event":"device"' "$R" || fail "$1: not streaming within 10 s"
	has 'streaming: .* 50.00 Hz, 571 points' "$T/daemon.err" || fail "$1: not streaming 50 Hz / 571 points"
	wait_for $(($3 + 10)) has '"event":"disconnected"' "$R" ||
		fail "$1: the simulator's end not seen within $(($3 + 10)) s"
	stop_daemon
	[ "$D_RC" -eq 0 ] || fail "$1: exit $D_RC after SIGTERM"
	wait "$SIM_PID" 2>/dev/null
	mv "$R" "$T/$1.jsonl"
	cp "$T/daemon.err" "$T/$1.err"
}

run_echo echo2 2 8
R=$T/echo2.jsonl
[ "$(count '"state":"locked"' "$R")" -ge 3 ] ||
	fail "echo 2: $(count '"state":"locked"' "$R") spheres locked behind the glass, want 3"
# Each locked centre against the scene (scanner frame = vehicle frame):
# x, z within 1.5 mm or 3 sigma of the fix the daemon states, whichever is
# larger (7 mm range noise on 7..8 points a scan at 0.3333°); y, the offset
# from the scan plane that the cut circle's radius gives, within 5 mm or
# 3 sigma_y (a 1 mm error of that radius moves y by r/y = 2..4 mm).
awk -F'[:,]' '
function tol(floor, sig) { return 3 * sig > floor ? 3 * sig : floor }
function out(d, t) { return d < -t || d > t }
BEGIN { x["S1"] = -1.5; y["S1"] = 0.03; z["S1"] = -2.5
        x["S2"] = 0.0;  y["S2"] = 0.04; z["S2"] = -3.0
        x["S3"] = 1.5;  y["S3"] = 0.02; z["S3"] = -2.0 }
/"state":"locked"/ {
	for (i = 1; i < NF; i++) {
		if ($i == "\"x\"") px = $(i + 1)
		if ($i == "\"y\"") py = $(i + 1)
		if ($i == "\"z\"") pz = $(i + 1)
		if ($i == "\"sigma_x\"") sx = $(i + 1)
		if ($i == "\"sigma_y\"") sy = $(i + 1)
		if ($i == "\"sigma_z\"") sz = $(i + 1)
	}
	best = ""
	for (s in x) if (best == "" || (px - x[s])^2 < (px - x[best])^2) best = s
	dx = px - x[best]; dy = py - y[best]; dz = pz - z[best]
	printf "%s: dx %.4f dy %.4f dz %.4f m (sigma %.4f %.4f %.4f)\n", best, dx, dy, dz, sx, sy, sz
	if (out(dx, tol(0.0015, sx)) || out(dz, tol(0.0015, sz)) || out(dy, tol(0.005, sy))) bad = 1
	seen[best]++
}
END { n = 0; for (s in seen) n++; if (bad || n != 3) exit 1 }' "$R" > "$T/centres" ||
	{ cat "$T/centres"; fail "echo 2: locked centres not the scene's three within tolerance"; }
cat "$T/centres"
ok "echo 2: three spheres behind the glass locked at their centres"

run_echo echo1 1 8
R=$T/echo1.jsonl
[ "$(count '"state":"locked"' "$R")" -eq 0 ] ||
	fail "echo 1: $(count '"state":"locked"' "$R") spheres locked, the pane hides them in DIST1"
ok "echo 1: no sphere locked (the pane is the first echo)"
echo PASS
