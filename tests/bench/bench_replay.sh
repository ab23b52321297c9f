#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# bench_replay.sh — lmscald --replay throughput and peak RSS (docs/design.md
# targets: >= 50 000 scans/s on one core for 25 Hz 1141-point DIST1+RSSI1
# scans with 3 spheres; peak RSS <= 4 MiB).  Prints figures; timing is
# never a pass/fail criterion, only a failed run is.
set -u
. tests/e2e/lib.sh
SCANS=${BENCH_SCANS:-10000}
need_built "$LMSCALD" "$SIM"

# the shared scene with 8-bit RSSI, the device's telegram layout
scene "$T/scene.yaml" scanner.rssi=8
cat > "$T/cfg.yaml" <<EOC
scanners:
  - {name: rear, host: 127.0.0.1, port: 2112, side: positive}
results:
  dir: $T/results
EOC

timeout 300 "$SIM" --scene "$T/scene.yaml" --capture "$T/sim.bin" --scans "$SCANS" 2> "$T/sim.err" ||
	{ echo "bench_replay: capture failed: $(cat "$T/sim.err")"; exit 1; }

now_ns() { date +%s%N; }
run() { # NAME FILE: prints scans/s and peak RSS
	name=$1 file=$2
	rm -f "$T/out.jsonl"
	t0=$(now_ns)
	if [ -x /usr/bin/time ]; then
		/usr/bin/time -v "$LMSCALD" -c "$T/cfg.yaml" -o "$T/out.jsonl" --replay "$file" \
			> "$T/summary" 2> "$T/err" || { echo "bench_replay: $name failed"; tail -n 5 "$T/err"; return 1; }
	else
		"$LMSCALD" -c "$T/cfg.yaml" -o "$T/out.jsonl" --replay "$file" > "$T/summary" 2> "$T/err" ||
			{ echo "bench_replay: $name failed"; return 1; }
	fi
	t1=$(now_ns)
	scans=$(sed -n 's/.*"scans":\([0-9]*\).*/\1/p' "$T/summary")
	fixes=$(sed -n 's/.*"fixes":\([0-9]*\).*/\1/p' "$T/summary")
	rss=$(sed -n 's/.*Maximum resident set size (kbytes): *\([0-9]*\).*/\1/p' "$T/err")
	user=$(sed -n 's/.*User time (seconds): *\([0-9.]*\).*/\1/p' "$T/err")
	sys=$(sed -n 's/.*System time (seconds): *\([0-9.]*\).*/\1/p' "$T/err")
	awk -v n="$name" -v s="$scans" -v f="$fixes" -v ns=$((t1 - t0)) -v rss="${rss:-0}" \
	    -v u="${user:-0}" -v sy="${sys:-0}" 'BEGIN {
		wall = ns / 1e9; cpu = u + sy;
		printf "replay %-22s %6d scans %3d fixes  wall %.3f s  %8.0f scans/s (wall)", n, s, f, wall, s / wall;
		if (cpu > 0) printf "  %8.0f scans/s (cpu)", s / cpu;
		printf "  target >= 50000\n";
		if (rss > 0) printf "replay %-22s peak RSS %.2f MiB  target <= 4 MiB\n", n, rss / 1024;
	}'
}

# What the dynamic libraries alone cost (libc, libm, libyaml): the
# replay's own memory is the difference.
if [ -x /usr/bin/time ]; then
	base=$(/usr/bin/time -v "$LMSCALD" --help 2>&1 >/dev/null | sed -n 's/.*Maximum resident set size (kbytes): *\([0-9]*\).*/\1/p')
	awk -v b="$base" 'BEGIN { printf "lmscald --help peak RSS %.2f MiB (shared libraries, the floor of every run)\n", b / 1024 }'
fi
echo "bench_replay: $SCANS simulated scans, 1141 points DIST1+RSSI1, 3 spheres"
run "simulated-3-spheres" "$T/sim.bin" || exit 1
run "lms511-20210302" "$CAPTURES/lms511-20210302-device.bin" || exit 1
