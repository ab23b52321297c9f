#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# bench_live.sh — lmscald's CPU use and peak memory live with three
# simulated scanners at 25 Hz on loopback (docs/design.md targets: <= 1 % of
# one core, peak RSS <= 4 MiB).  The peak is the kernel's VmHWM after the
# run, split into the daemon's own pages (anonymous: static state, heap,
# stack) and the mapped files' (program and shared libraries, whose pages
# count as soon as they are touched).  Prints the figures; never fails on
# them.
set -u
. tests/e2e/lib.sh
SECONDS_RUN=${BENCH_LIVE_S:-10}
need_built "$LMSCALD" "$SIM"

# the shared scene without the ground: three spheres to track, nothing else
scene "$T/scene.yaml" -planes
echo "scanners:" > "$T/cfg.yaml"
for i in 1 2 3; do
	spawn "$SIM" --scene "$T/scene.yaml" --bind 127.0.0.1 --port 0 --duration $((SECONDS_RUN + 30)) \
		> "$T/sim$i.out" 2>/dev/null
	wait_line 5 '^port [0-9]' "$T/sim$i.out" || fail "bench_live: simulator $i printed no port"
	port=$(sed -n 's/^port \([0-9]*\)$/\1/p' "$T/sim$i.out")
	echo "  - {name: s$i, host: 127.0.0.1, port: $port, side: positive}" >> "$T/cfg.yaml"
done
printf 'results:\n  dir: %s/results\n' "$T" >> "$T/cfg.yaml"
spawn "$LMSCALD" -c "$T/cfg.yaml" -o "$T/r.jsonl" 2> "$T/err"
D=$BG_PID
# measure from when all three stream and their spheres are locked
wait_lines 20 3 '"event":"device"' "$T/r.jsonl" || fail "bench_live: not all three scanners streaming"
wait_lines 20 9 '"state":"locked"' "$T/r.jsonl" || echo "bench_live: not all nine spheres locked, measuring anyway"
ticks() { awk '{ print $14 + $15 }' "/proc/$D/stat"; }
hz=$(getconf CLK_TCK)
c0=$(ticks); t0=$(date +%s%N)
sleep "$SECONDS_RUN"
c1=$(ticks); t1=$(date +%s%N)
scans=$(grep -c '"event":"device"' "$T/r.jsonl")
awk -v c=$((c1 - c0)) -v hz="$hz" -v ns=$((t1 - t0)) -v n="$scans" 'BEGIN {
	printf "live 3 scanners x 25 Hz: %.2f %% of one core over %.1f s (%d streaming)  target <= 1 %%\n",
	       100 * c / hz / (ns / 1e9), ns / 1e9, n }'
# while it runs: VmHWM is the peak so far, RssAnon/RssFile the split now
awk '/^(VmHWM|RssAnon|RssFile):/ { v[$1] = $2 } END {
	printf "live 3 scanners x 25 Hz: peak RSS %d kB (%.2f MiB; now %d kB own, %d kB mapped files)  target <= 4096 kB\n",
	       v["VmHWM:"], v["VmHWM:"] / 1024, v["RssAnon:"], v["RssFile:"] }' "/proc/$D/status"
kill "$D"; wait "$D"
