#!/bin/sh
# bench_live.sh — lmscald's CPU use live with three simulated scanners at
# 25 Hz on loopback (DESIGN.md target: <= 1 % of one core).  Prints the
# figure; never fails on it.
set -u
BUILDDIR=${BUILDDIR:-build}
LMSCALD=$BUILDDIR/lmscald
SIM=$BUILDDIR/lms511-sim
SECONDS_RUN=${BENCH_LIVE_S:-10}
T=$(mktemp -d /tmp/lmscald-bench.XXXXXX) || exit 1
PIDS=""
trap 'for p in $PIDS; do kill "$p" 2>/dev/null; done; sleep 0.3; rm -rf "$T"' EXIT INT TERM

cat > "$T/scene.yaml" <<EOS
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
spheres:
  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075}
  - {id: S2, centre_m: [0.0, 0.04, -3.0], radius_m: 0.075}
  - {id: S3, centre_m: [1.5, 0.02, -2.0], radius_m: 0.075}
EOS
echo "scanners:" > "$T/cfg.yaml"
for i in 1 2 3; do
	"$SIM" --scene "$T/scene.yaml" --port 0 --duration $((SECONDS_RUN + 30)) > "$T/sim$i.out" 2>/dev/null &
	PIDS="$PIDS $!"
	n=50
	while [ $n -gt 0 ] && ! grep -q '^port [0-9]' "$T/sim$i.out" 2>/dev/null; do sleep 0.1; n=$((n - 1)); done
	port=$(sed -n 's/^port \([0-9]*\)$/\1/p' "$T/sim$i.out")
	[ -n "$port" ] || { echo "bench_live: simulator $i printed no port"; exit 1; }
	echo "  - {name: s$i, host: 127.0.0.1, port: $port, side: positive}" >> "$T/cfg.yaml"
done
printf 'results:\n  dir: %s/results\n' "$T" >> "$T/cfg.yaml"
"$LMSCALD" -c "$T/cfg.yaml" -o "$T/r.jsonl" 2> "$T/err" &
D=$!; PIDS="$PIDS $D"
sleep 3   # connect and settle
ticks() { awk '{ print $14 + $15 }' "/proc/$D/stat"; }
hz=$(getconf CLK_TCK)
c0=$(ticks); t0=$(date +%s%N)
sleep "$SECONDS_RUN"
c1=$(ticks); t1=$(date +%s%N)
scans=$(grep -c '"event":"device"' "$T/r.jsonl")
awk -v c=$((c1 - c0)) -v hz="$hz" -v ns=$((t1 - t0)) -v n="$scans" 'BEGIN {
	printf "live 3 scanners x 25 Hz: %.2f %% of one core over %.1f s (%d streaming)  target <= 1 %%\n",
	       100 * c / hz / (ns / 1e9), ns / 1e9, n }'
kill "$D"; wait "$D"
