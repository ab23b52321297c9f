#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_plan_cli.sh — `lmscal plan` end to end with the demo van
# (etc/demo/vehicle.yaml): the demo geometry's prediction as contract JSON
# (alpha weakest, every sphere locked and used), the text report, a
# recommendation inside the reachable set whose worst angular sigma is no
# worse than a reachable hand placement's, the pose from a stored version, and exit 1
# with messages naming file and line for bad input and refused geometry; the
# whole van of the example vehicle file under one survey.
# Needs python3 for the JSON checks.
set -u
. tests/e2e/lib.sh
need_built "$LMSCAL"
VEH=etc/demo/vehicle.yaml

printf 'id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n' > "$T/demo.csv"
run_lmscal 0 "plan, demo geometry, --json" plan --vehicle "$VEH" --scanner rear --spheres "$T/demo.csv" \
	--seconds 12 --json
cp "$T/out" "$T/demo.json"
python3 - "$T/demo.json" <<'PY' && ok "  contract keys, alpha weakest, all spheres used" || bad "  demo JSON"
import json, sys
j = json.load(open(sys.argv[1]))
ps = j["predicted_sigma"]
assert all(isinstance(ps[k], float) and ps[k] > 0 for k in ("x", "y", "z", "alpha", "beta", "gamma"))
assert j["weakest"] == "alpha", j["weakest"]
assert j["recommended"] is None
assert [s["id"] for s in j["spheres"]] == ["202", "203", "204"]
for s in j["spheres"]:
    assert s["used"] and s["lock_s"] > 0 and all(s["sigma"][a] > 0 for a in "xyz"), s
    assert s["quality"] == "good", s
PY

run_lmscal 0 "plan, text" plan --vehicle "$VEH" --scanner rear --spheres "$T/demo.csv" --seconds 12
grep -q '^weakest: alpha' "$T/out" && ok "  weakest line" || bad "  no weakest line"

# The demo's spheres stand lower (0.26 m) than a stand reaches; the same
# positions on 0.5 m stands are a reachable hand placement to beat.
printf 'id,x,y,z\n1,-1.65,0.033,-0.56\n2,1.54,0.029,-0.56\n3,2.24,0.021,-0.56\n' > "$T/hand.csv"
run_lmscal 0 "plan, hand placement on 0.5 m stands" plan --vehicle "$VEH" --scanner rear --spheres "$T/hand.csv" \
	--seconds 12 --json
cp "$T/out" "$T/hand.json"
# The demo scene's road, and stands of 0.5-1.5 m (the vehicle file has no site: block).
printf 'ground_z_m: -1.74\nstand_height_m: [0.5, 1.5]\n' > "$T/site.yaml"
run_lmscal 1 "plan, recommendation without a ground" plan --vehicle "$VEH" --scanner rear --seconds 12
run_lmscal 0 "plan, recommendation" plan --vehicle "$VEH" --scanner rear --seconds 12 --site "$T/site.yaml" --json
python3 - "$T/out" "$T/hand.json" <<'PY' && ok "  reachable, no worse than the hand placement" || bad "  recommendation"
import json, sys
j = json.load(open(sys.argv[1])); d = json.load(open(sys.argv[2]))
rec = j["recommended"]
assert len(rec) == 3 and len(j["spheres"]) == 3
for s in j["spheres"]:
    assert 0.5 - 1e-9 <= s["height_m"] <= 1.5 + 1e-9, s
    assert 1.0 - 1e-9 <= s["range_m"] <= 4.0 + 1e-9, s
    assert 0.020 - 1e-9 <= s["s_m"] <= 0.050 + 1e-9, s
    assert s["used"] and s["quality"] == "good"
worst = lambda p: max(p[k] for k in ("alpha", "beta", "gamma"))
assert worst(j["predicted_sigma"]) <= worst(d["predicted_sigma"]), (j["predicted_sigma"], d["predicted_sigma"])
PY

# A target the cheapest procedure of the search meets: exit 0, and the
# target as given (0.5 deg, not 0.500000).
run_lmscal 0 "plan, a target the cheapest procedure meets" plan --vehicle "$VEH" --scanner rear --seconds 12 \
	--site "$T/site.yaml" --target-deg 0.5
grep -q '^target: 0.5 deg -> met with 2 spheres, 1 set-up, 1 face, 1 round (.* 1 procedure tried' "$T/out" &&
	ok "  the first procedure meets it" || bad "  target line: $(grep '^target' "$T/out")"

# The whole van (the example vehicle file's three scanners, each from its
# empirical range) under one raw survey: a section per scanner, ids unique
# across the van, the set-ups the same for all, the van's worst the worst of
# its scanners, and a scanner's own options refused without --scanner.
run_lmscal 0 "plan, the van" plan --vehicle etc/vehicle.yaml --site "$T/site.yaml" --count 2 --setups 2 \
	--faces 1 --seconds 12 --json
python3 - "$T/out" <<'PY' && ok "  three scanners, one survey, unique ids" || bad "  van plan"
import json, sys
j = json.load(open(sys.argv[1]))
sc = j["scanners"]
assert [s["scanner"] for s in sc] == ["rear", "left", "right"], [s["scanner"] for s in sc]
ids = [p["id"] for s in sc for p in s["spheres"]]
assert len(ids) == 6 and len(set(ids)) == 6, ids
for s in sc:
    assert all(p["id"].startswith(s["scanner"] + "-R") and p["used"] for p in s["spheres"]), s["spheres"]
    assert s["recommended"] and len(s["recommended"]) == 2
pr = j["procedure"]
assert pr["survey"] == "raw" and len(pr["setups"]) == 2 and pr["faces"] == 1, pr
assert pr["spheres"] == 6 and pr["spheres_per_scanner"] == [2, 2, 2], pr
# 3 min per sphere; per set-up 10 min and 0.5 per pointing at 6 roof points + 3 x (feature + 2 spheres)
assert abs(pr["cost_min"] - (3 * 6 + 2 * (10 + 0.5 * (6 + 9)))) < 1e-9, pr["cost_min"]
ang = ("alpha", "beta", "gamma")
worst = max(s["predicted_sigma"][k] for s in sc for k in ang)
assert abs(j["worst"]["deg"] - worst) < 1e-12, (j["worst"], worst)
assert j["worst"]["deg_scanner"] in ("rear", "left", "right")
PY
run_lmscal 1 "plan, the van with --pose" plan --vehicle etc/vehicle.yaml --pose 0,0,0,0,0,0
grep -q -- '--pose is one scanner' "$T/err" && ok "  says --pose needs --scanner" || bad "  --pose message"

# The pose from a stored version: the demo's own solve from its rounded
# centres (1 mm), stored.
mkdir -p "$T/store"
sed 's/^precision:$/precision:\n  points_sigma_m: 0.001/' "$VEH" > "$T/vehicle.yaml"
printf 'id,x,y,z\n201,0,-0.063,0\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n' > "$T/pts.csv"
"$BUILDDIR/lms511-sim" --scene etc/demo/scene.yaml --survey "$T/survey.csv" --seed 3 >/dev/null 2>&1
if "$LMSCAL" solve --vehicle "$T/vehicle.yaml" --scanner rear --survey "$T/survey.csv" --points "$T/pts.csv" \
	--store "$T/store" --json >/dev/null 2>"$T/err"; then
	run_lmscal 0 "plan, --store" plan --vehicle "$T/vehicle.yaml" --scanner rear --store "$T/store" --spheres "$T/demo.csv" --json
	run_lmscal 1 "plan, --store and --station" plan --vehicle "$VEH" --scanner rear --store "$T/store" --station 1,2,3
else
	bad "solve for the store test"; sed 's/^/    /' "$T/err"
fi

printf 'id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,oops,-0.84\n' > "$T/bad.csv"
run_lmscal 1 "bad sphere file" plan --vehicle "$VEH" --scanner rear --spheres "$T/bad.csv"
expect_err "bad.csv:3: y"
printf 'id,x,y,z\n1,-1.0,-0.063,0\n2,1.0,-0.063,0\n' > "$T/line.csv"
run_lmscal 1 "collinear plan refused" plan --vehicle "$VEH" --scanner rear --spheres "$T/line.csv"
expect_err "collinear"
run_lmscal 1 "unknown scanner" plan --vehicle "$VEH" --scanner front
expect_err "no scanner 'front'"
run_lmscal 1 "bad --ts-sigma-mm" plan --vehicle "$VEH" --scanner rear --ts-sigma-mm -1 --spheres "$T/demo.csv"
expect_err "ts-sigma-mm"
run_lmscal 1 "--pose and --store" plan --vehicle "$VEH" --scanner rear --pose 0,0,0,0,0,0 --store "$T/store"

checks_end
echo "test_plan_cli: all passed"
