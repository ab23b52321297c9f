# SPDX-License-Identifier: BSD-2-Clause
# bench_plan.sh — `lmscal plan` against the whole chain: for the demo
# geometry (etc/demo, three spheres 1.8–2.4 m away, 0.8 m below the scanner)
# and for the placement `lmscal plan` recommends with the same number of
# spheres, SEEDS simulated calibrations (lms511-sim -> lmscald -> results
# log, the simulated survey, lmscal solve), each with its own range-noise
# and survey seed; prints the spread of the solved extrinsics about the
# scene's truth next to the predicted sigma.
# Targets: each predicted σ within 25 % of the spread (demo geometry); the
# recommended placement's worst angular spread at least 2× smaller than the
# demo geometry's.  Figures only: the exit status is 1 when the chain breaks.
# BENCH_PLAN_SEEDS (default 40), BENCH_PLAN_SPEED (scene speed-up, default 2:
# faster starves the simulator on a busy machine),
# BENCH_PLAN_ONLY ("demo rec": the geometries run through the chain).
set -u
BUILDDIR=${BUILDDIR:-build}
SEEDS=${BENCH_PLAN_SEEDS:-40}
SPEED=${BENCH_PLAN_SPEED:-2}
ONLY=${BENCH_PLAN_ONLY:-demo rec}   # which geometries to run through the chain
DWELL=12     # scene seconds each sphere stands (as in the demo scene)
SIM=$BUILDDIR/lms511-sim
LMSCALD=$BUILDDIR/lmscald
LMSCAL=$BUILDDIR/lmscal
VEH=etc/demo/vehicle.yaml
POSE=2.4884,0.0000,-0.6819,358.4226,0.5101,268.7934   # the demo scene's scanner pose
T=$(mktemp -d /tmp/bench_plan.XXXXXX)
pids=""
cleanup() {
	for p in $pids; do kill "$p" 2>/dev/null; done
	wait 2>/dev/null
	rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
die() { echo "bench_plan: $*"; exit 1; }
for b in "$SIM" "$LMSCALD" "$LMSCAL"; do [ -x "$b" ] || die "$b not built"; done

# The demo's sphere centres in the scanner frame (etc/demo/scene.yaml).
printf 'id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n' > "$T/demo.csv"
"$LMSCAL" plan --vehicle "$VEH" --scanner rear --pose "$POSE" --spheres "$T/demo.csv" \
	--seconds $DWELL --json > "$T/plan-demo.json" || die "lmscal plan (demo geometry) failed"
printf 'ground_z_m: -1.74   # the demo scene road\n' > "$T/site.yaml"
"$LMSCAL" plan --vehicle "$VEH" --scanner rear --pose "$POSE" --count 3 --site "$T/site.yaml" \
	--seconds $DWELL --json > "$T/plan-rec.json" || die "lmscal plan (recommendation) failed"

# Scenes: the demo scene with its spheres replaced by the planned ones (all in
# view at once for DWELL s; the plan keeps them out of each other's beams)
# and without the sign post, which could stand in front of a recommended one.
python3 - "$T" <<'PY' || die "scene generation failed"
import json, re, sys
t = sys.argv[1]
base = open("etc/demo/scene.yaml").read()
base = re.sub(r"\npoles:\n(?:  .*\n|\s*#.*\n)*", "\n", base)
for name in ("demo", "rec"):
    plan = json.load(open(f"{t}/plan-{name}.json"))
    sph = "spheres:\n" + "".join(
        f'  - id: "{s["id"]}"\n    centre_m: [{s["vehicle_m"][0]:.6f}, {s["vehicle_m"][1]:.6f}, '
        f'{s["vehicle_m"][2]:.6f}]\n    radius_m: 0.075\n    appear_s: 0\n    leave_s: {12}\n'
        for s in plan["spheres"])
    scene = re.sub(r"\nspheres:\n(?:  .*\n)*", "\n" + sph, base)
    open(f"{t}/scene-{name}.yaml", "w").write(scene)
PY

# run_chain NAME SEED: one calibration; appends the solve JSON to $T/solves-NAME.
run_chain() {
	name=$1 seed=$2 d=$T/run-$1-$2
	mkdir -p "$d/results"
	"$SIM" --scene "$T/scene-$name.yaml" --port 0 --speed "$SPEED" --seed "$seed" --duration 60 \
		> "$d/sim.out" 2> "$d/sim.err" &
	spid=$!
	pids="$pids $spid"
	port=""
	for _ in $(seq 50); do
		port=$(awk '/^port /{print $2; exit}' "$d/sim.out" 2>/dev/null)
		[ -n "$port" ] && break
		sleep 0.1
	done
	[ -n "$port" ] || { kill $spid; echo "  $name seed $seed: simulator did not start"; return 1; }
	printf 'scanners:\n  - name: rear\n    host: 127.0.0.1\n    port: %s\n    side: positive\nsphere:\n  radius_m: 0.075\nresults:\n  dir: %s/results\nbeep:\n  device: none\n' \
		"$port" "$d" > "$d/lmscald.yaml"
	"$LMSCALD" -c "$d/lmscald.yaml" -o "$d/results.jsonl" 2> "$d/lmscald.err" &
	dpid=$!
	pids="$pids $dpid"
	n=0
	deadline=$(($(date +%s) + DWELL * 2 / SPEED + 20))
	while [ "$(date +%s)" -lt $deadline ]; do
		n=$(grep -c '"state":"final"' "$d/results.jsonl" 2>/dev/null)
		[ "${n:-0}" -ge 3 ] && break
		sleep 0.2
	done
	kill -TERM $dpid 2>/dev/null; wait $dpid 2>/dev/null
	kill -TERM $spid 2>/dev/null; wait $spid 2>/dev/null
	"$SIM" --scene "$T/scene-$name.yaml" --survey "$d/survey.csv" --seed "$((seed + 1000))" || return 1
	# A starved simulator (the machine busy) streams fewer scans than the
	# dwell holds: such a run does not test the prediction; counted apart.
	short=$(python3 -c '
import json, sys
need = 0.9 * float(sys.argv[2]) * 25
n = [json.loads(l)["scans"] for l in open(sys.argv[1]) if "\"state\":\"final\"" in l]
print(sum(1 for s in n if s < need) + max(0, 3 - len(n)))' "$d/results.jsonl" "$DWELL" 2>/dev/null)
	if [ "${short:-1}" != 0 ]; then
		echo "  $name seed $seed: $short of 3 spheres without a full-dwell fix (busy machine?); not counted"
		tail -n 3 "$d/lmscald.err" | sed 's/^/    /'
		echo x >> "$T/short-$name"
		rm -rf "$d"
		return 0
	fi
	if "$LMSCAL" solve --vehicle "$VEH" --scanner rear --survey "$d/survey.csv" \
		--spheres "$d/results.jsonl" --json > "$d/solve.json" 2> "$d/solve.err" ||
		[ $? -eq 3 ]; then
		python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["extrinsics"]))' \
			"$d/solve.json" >> "$T/solves-$name"
	else
		echo "  $name seed $seed: solve failed ($(head -c 200 "$d/solve.err"))"
	fi
	rm -rf "$d"
}

"$SIM" --scene "$T/scene-demo.yaml" --truth > "$T/truth.json" || die "truth"
start=$(date +%s)
for name in demo rec; do
	: > "$T/solves-$name"
	case " $ONLY " in *" $name "*) ;; *) continue ;; esac
	for s in $(seq 1 "$SEEDS"); do run_chain "$name" "$s"; done
done
echo "bench_plan: $SEEDS seeds per geometry, ${SPEED}x scene speed, $(($(date +%s) - start)) s wall"

python3 - "$T" <<'PY'
import json, math, sys
t = sys.argv[1]
truth = json.load(open(f"{t}/truth.json"))
tv = truth.get("extrinsics", truth)
names = ["x", "y", "z", "alpha", "beta", "gamma"]
def spread(name):
    rows = [json.loads(l) for l in open(f"{t}/solves-{name}") if l.strip()]
    if not rows:
        return 0, None
    out = {}
    for k in names:
        errs = []
        for r in rows:
            e = r[k] - tv[k]
            if k in ("alpha", "beta", "gamma"):
                e = (e + 180) % 360 - 180
            errs.append(e)
        n = len(errs)
        rms = math.sqrt(sum(e * e for e in errs) / n) if n else float("nan")
        mean = sum(errs) / n if n else float("nan")
        sd = math.sqrt(sum((e - mean) ** 2 for e in errs) / (n - 1)) if n > 1 else float("nan")
        out[k] = (rms, sd, mean)
    return len(rows), out
def unit(k, v):
    return (v * 1e3, "mm") if k in ("x", "y", "z") else (v, "deg")
worst = {}
for name, label in (("demo", "demo geometry"), ("rec", "recommended placement")):
    plan = json.load(open(f"{t}/plan-{name}.json"))
    n, sp = spread(name)
    try:
        short = len(open(f"{t}/short-{name}").read().split())
    except OSError:
        short = 0
    print(f"{label}: {n} calibrations ({short} runs without full-dwell fixes left out); "
          f"weakest predicted: {plan['weakest']}")
    if sp is None:
        continue
    if name == "rec":
        for s in plan["spheres"]:
            print(f"  sphere {s['id']}: scanner ({s['x']:.3f}, {s['y']:.3f}, {s['z']:.3f}) m, "
                  f"range {s['range_m']:.2f} m, {s['height_m']:.2f} m above the ground")
    print("  param   predicted    RMS error    std        mean      pred/RMS")
    for k in names:
        p = plan["predicted_sigma"][k]
        rms, sd, mean = sp[k]
        pv, u = unit(k, p); rv, _ = unit(k, rms); sv, _ = unit(k, sd); mv, _ = unit(k, mean)
        ratio = p / rms if rms > 0 else float("nan")
        mark = "" if name != "demo" else ("  within 25 %" if abs(ratio - 1) <= 0.25 else "  OUTSIDE 25 %")
        print(f"  {k:6s} {pv:9.4f} {u:3s} {rv:9.4f}  {sv:9.4f}  {mv:+9.4f}   {ratio:5.2f}{mark}")
    worst[name] = max(sp[k][0] for k in ("alpha", "beta", "gamma"))
    worst[name + "_pred"] = max(plan["predicted_sigma"][k] for k in ("alpha", "beta", "gamma"))
if "demo" not in worst or "rec" not in worst:
    sys.exit(0)
f = worst["demo"] / worst["rec"] if worst["rec"] > 0 else float("nan")
print(f"worst angular: demo {worst['demo']:.4f} deg (predicted {worst['demo_pred']:.4f}), "
      f"recommended {worst['rec']:.4f} deg (predicted {worst['rec_pred']:.4f}): "
      f"{f:.2f}x smaller (target >= 2x: {'met' if f >= 2 else 'missed'})")
PY
