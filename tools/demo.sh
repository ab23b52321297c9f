#!/bin/bash
# make demo: the whole calibration on one machine.
#   lms511-sim (etc/demo/scene.yaml, time sped up) -> lmscald over TCP on
#   loopback -> results log; the simulated total-station survey; lmscal solve;
#   the recovered extrinsics next to the scene's truth; then the same van
#   surveyed as raw readings from two free set-ups and solved again.
# Exits 0 only when every parameter is within the tolerance the simulated
# noise implies (4 reported sigmas plus a rounding floor).
set -u
BUILDDIR=${1:-build}
SPEED=${DEMO_SPEED:-4}
OUT=$BUILDDIR/demo
SCENE=etc/demo/scene.yaml
pids=()

cleanup() {
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	wait 2>/dev/null
}
trap cleanup EXIT
trap 'echo "demo: interrupted"; exit 130' INT TERM

say() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

rm -rf "$OUT" && mkdir -p "$OUT/results" || exit 1

say "starting the simulated LMS511 (scene $SCENE, ${SPEED}x speed)"
"$BUILDDIR/lms511-sim" --scene "$SCENE" --port 0 --speed "$SPEED" --duration 60 \
	>"$OUT/sim.out" 2>"$OUT/sim.err" &
pids+=($!)
port=""
for _ in $(seq 50); do
	port=$(awk '/^port /{print $2; exit}' "$OUT/sim.out" 2>/dev/null)
	[ -n "$port" ] && break
	sleep 0.1
done
[ -n "$port" ] || { echo "demo: the simulator did not start:"; cat "$OUT/sim.err"; exit 1; }
echo "simulator listening on 127.0.0.1:$port"

# The daemon also keeps the raw stream, so that the report can draw the
# scanner's ground profile with the new extrinsics.
sed "s|port: 2112|port: $port\n    record: $OUT/rear.bin|; s|dir: build/demo/results|dir: $OUT/results|" \
	etc/demo/lmscald.yaml >"$OUT/lmscald.yaml"
"$BUILDDIR/lmscald" -n -c "$OUT/lmscald.yaml" || exit 1

say "starting lmscald; place the spheres... (the scene places three, one after another)"
"$BUILDDIR/lmscald" -c "$OUT/lmscald.yaml" -o "$OUT/results.jsonl" 2> >(tee "$OUT/lmscald.err" | \
	grep --line-buffered -E 'beep:|locked|final|connected|error' >&2) &
dpid=$!
pids+=($dpid)

# The scene's spheres leave at 40 s of scene time; wait for three final fixes.
deadline=$((SECONDS + 40 * 2 / SPEED + 30))
while [ $SECONDS -lt $deadline ]; do
	n=$(grep -c '"state":"final"' "$OUT/results.jsonl" 2>/dev/null)
	[ "${n:-0}" -ge 3 ] && break
	kill -0 $dpid 2>/dev/null || { echo "demo: lmscald exited early"; exit 1; }
	sleep 0.5
done
kill -TERM $dpid 2>/dev/null
wait $dpid 2>/dev/null
n=$(grep -c '"state":"final"' "$OUT/results.jsonl" 2>/dev/null)
echo "lmscald logged ${n:-0} final sphere fixes in $OUT/results.jsonl"

say "the total station surveys the roof points, the feature point and the sphere centres"
"$BUILDDIR/lms511-sim" --scene "$SCENE" --survey "$OUT/survey.csv" --seed 7 || exit 1
cat "$OUT/survey.csv"

say "lmscal solve"
"$BUILDDIR/lmscal" solve --vehicle etc/demo/vehicle.yaml --scanner rear \
	--survey "$OUT/survey.csv" --spheres "$OUT/results.jsonl" \
	--store "$OUT/store" --report "$OUT/report.html" --recording "$OUT/rear.bin"
rc=$?
"$BUILDDIR/lmscal" solve --vehicle etc/demo/vehicle.yaml --scanner rear \
	--survey "$OUT/survey.csv" --spheres "$OUT/results.jsonl" --json >"$OUT/solve.json"
[ $rc -eq 0 ] || echo "demo: lmscal solve exited $rc"

say "recovered extrinsics against the scene's truth"
"$BUILDDIR/lms511-sim" --scene "$SCENE" --truth >"$OUT/truth.json" || exit 1
python3 tools/compare-extrinsics.py "$OUT/solve.json" "$OUT/truth.json"
cmp=$?

# The survey as a surveyor measures it: raw readings from two free set-ups
# either side of the van, both faces, two rounds, tied to three control
# marks on the floor (tools/netsim.py from the scene's exact marks).
say "the same van surveyed from two free set-ups in two faces (raw readings, one network)"
awk '/^total_station:/{ts=1} ts && /^  sigma_m:/{sub(/sigma_m: .*/, "sigma_m: 0"); ts=0} {print}' \
	"$SCENE" >"$OUT/scene-exact.yaml"
"$BUILDDIR/lms511-sim" --scene "$OUT/scene-exact.yaml" --survey "$OUT/marks.csv" || exit 1
printf 'K1,-0.5,-2.0,-1.74\nK2,8.0,1.4,-1.74\nK3,0.0,5.0,-1.74\n' >>"$OUT/marks.csv"
python3 tools/netsim.py "$OUT/marks.csv" --setup L:3.0,-3.6,-1.74:1.6 --setup R:2.5,6.2,-1.74:1.6 \
	--faces 2 --rounds 2 --sigma-hz-arcsec 1 --sigma-v-arcsec 1 --sigma-d-mm 1 --sigma-d-ppm 1.5 \
	--centring-mm 0.5 --seed 7 --gsi "$OUT/survey-raw.gsi" --known K1,K2,K3 \
	--known-out "$OUT/control.csv" || exit 1
echo "$(grep -c '^\*11' "$OUT/survey-raw.gsi") observation blocks in $OUT/survey-raw.gsi, control marks in $OUT/control.csv"
"$BUILDDIR/lmscal" solve --vehicle etc/demo/vehicle.yaml --scanner rear \
	--survey "$OUT/survey-raw.gsi" --survey "$OUT/control.csv" --spheres "$OUT/results.jsonl" \
	--report "$OUT/report-raw.html" | sed -n '/^survey network/,/^$/p'
rc_raw=${PIPESTATUS[0]}
"$BUILDDIR/lmscal" solve --vehicle etc/demo/vehicle.yaml --scanner rear \
	--survey "$OUT/survey-raw.gsi" --survey "$OUT/control.csv" --spheres "$OUT/results.jsonl" \
	--json >"$OUT/solve-raw.json"
[ $rc_raw -eq 0 ] || echo "demo: lmscal solve (raw survey) exited $rc_raw"
python3 tools/compare-extrinsics.py "$OUT/solve-raw.json" "$OUT/truth.json"
cmp_raw=$?
echo
echo "report: $OUT/report.html (raw survey: $OUT/report-raw.html)   store: $OUT/store   log: $OUT/results.jsonl"
[ $rc -eq 0 ] && [ $cmp -eq 0 ] && [ $rc_raw -eq 0 ] && [ $cmp_raw -eq 0 ] && { echo "demo: OK"; exit 0; }
echo "demo: FAILED"
exit 1
