#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_sim_survey_raw.sh — lms511-sim --survey-raw end to end: the demo's
# spheres (standing together for 12 s) captured and replayed through
# lmscald, the survey written as raw GSI-16 readings from two free set-ups
# in two faces (1", 1 mm + 1.5 ppm, 0.5 mm centring: the vehicle file's
# instrument block), and `lmscal solve` reading it with its own GSI reader
# as one network.  Checks: 2 set-ups and 2 x 10 x 2 pointings (120
# readings) adjusted with none rejected and every check ok; the extrinsics
# within 3 of the solve's own sigmas of --truth; the distance between the
# two set-up marks, which no datum changes, within 3 sigma of the scene's
# 12 m; reproducible by --seed; --survey-raw alone refused.  Then an
# instrument out of adjustment (collimation 10", tilting axis 8", vertical
# index 5"): the solve's estimates of the three within 3 of their sigmas,
# and the extrinsics still within 3 sigma.  POSIX sh.
set -u
. tests/e2e/lib.sh
need_built "$SIM" "$LMSCALD" "$LMSCAL"

# The demo scene with its three spheres in view together for 12 s (300
# scans), and two set-ups 6 m either side of the van, marks 2.3 m below
# the TS origin (the instrument 1.6 m above them).
awk '/appear_s:/ { sub(/appear_s: .*/, "appear_s: 0") } /leave_s:/ { sub(/leave_s: .*/, "leave_s: 12") }
     { print }
     /^total_station:/ { print "  setups: [[2.6, -4.6, -2.3], [2.6, 7.4, -2.3]]"; print "  centring_mm: 0.5" }' \
	etc/demo/scene.yaml >"$T/scene.yaml"

timeout 10 "$SIM" --scene "$T/scene.yaml" --survey "$T/s.gsi" --survey-raw --seed 11 \
	--truth >"$T/truth.json" 2>"$T/err" || fail "--survey --survey-raw --truth"
[ "$(grep -c '^\*41' "$T/s.gsi")" -eq 2 ] || fail "want 2 set-up blocks: $(head -3 "$T/s.gsi")"
[ "$(grep -c '^\*11' "$T/s.gsi")" -eq 40 ] || fail "want 40 pointings (2 set-ups x 10 targets x 2 faces)"
timeout 10 "$SIM" --scene "$T/scene.yaml" --survey "$T/s2.gsi" --survey-raw --seed 11 2>"$T/err" &&
	cmp -s "$T/s.gsi" "$T/s2.gsi" || fail "the raw survey is not reproducible by --seed"
timeout 10 "$SIM" --scene "$T/scene.yaml" --survey "$T/s3.gsi" --survey-raw --seed 12 2>"$T/err" &&
	! cmp -s "$T/s.gsi" "$T/s3.gsi" || fail "the raw survey does not depend on --seed"
timeout 10 "$SIM" --scene "$T/scene.yaml" --survey-raw >/dev/null 2>"$T/err"
[ $? -eq 2 ] || fail "--survey-raw without --survey: exit $?, want 2"
grep -q -- '--survey-raw needs --survey' "$T/err" || fail "--survey-raw message: $(cat "$T/err")"
ok "GSI-16 raw survey written"

timeout 30 "$SIM" --scene "$T/scene.yaml" --capture "$T/c.bin" --scans 300 --seed 10 2>"$T/err" ||
	fail "--capture"
cat >"$T/lmscald.yaml" <<EOF
scanners:
  - name: rear
    host: 127.0.0.1
    port: 2112
    side: positive
sphere:
  radius_m: 0.075
results:
  dir: $T/results
beep:
  device: none
EOF
mkdir -p "$T/results"
timeout 20 "$LMSCALD" -c "$T/lmscald.yaml" -o "$T/results.jsonl" --replay "$T/c.bin" >"$T/replay" 2>"$T/err" ||
	fail "lmscald --replay"
[ "$(grep -c '"state":"final"' "$T/results.jsonl")" -eq 3 ] || fail "want 3 final fixes"

timeout 20 "$LMSCAL" solve --vehicle etc/demo/vehicle.yaml --scanner rear --survey "$T/s.gsi" \
	--spheres "$T/results.jsonl" --json >"$T/solve.json" 2>"$T/err" || fail "lmscal solve exit $?"
python3 - "$T/solve.json" "$T/truth.json" >"$T/check" 2>&1 <<'PY' || { cat "$T/check"; fail "solve against the truth"; }
import json, math, sys
j, truth = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
bad = []
n = j["network"]
nobs, rej = len(n["observations"]), len(n["rejections"])
print("network: %d set-ups, %d readings, %d rejected, sigma0 %.3f" % (len(n["setups"]), nobs, rej, n["sigma0"]))
if len(n["setups"]) != 2 or nobs != 120 or rej:
    bad.append("network: want 2 set-ups, 120 readings, none rejected")
for c in j["checks"]:
    if not c["ok"]:
        bad.append("check %s: %s" % (c["name"], c["message"]))
e = j["extrinsics"]
for k in ("x", "y", "z", "alpha", "beta", "gamma"):
    d = e[k] - truth[k]
    if k in ("alpha", "beta", "gamma"):
        d = (d + 180) % 360 - 180
    s = e["sigma"][k]
    print("%-5s error %+.5f, sigma %.5f (%+.2f sigma)" % (k, d, s, d / s))
    if not abs(d) <= 3 * s:
        bad.append("%s: error %.6f beyond 3 sigma %.6f" % (k, d, s))
# The marks stand 12 m apart; the datum (the first station at the origin,
# its orientation 0) moves and turns both alike.
a, b = n["setups"]
dist = math.dist((a["x"], a["y"], a["z"]), (b["x"], b["y"], b["z"]))
sd = math.hypot(math.hypot(b["sigma"]["x"], b["sigma"]["y"]), b["sigma"]["z"])
print("set-up marks %.5f m apart, sigma <= %.5f" % (dist, sd))
if not abs(dist - 12.0) <= 3 * sd:
    bad.append("set-up marks %.6f m apart, want 12 within %.6f" % (dist, 3 * sd))
for m in bad:
    print("BAD:", m)
sys.exit(1 if bad else 0)
PY
cat "$T/check"
ok "lmscal solve read the raw survey as one network; extrinsics within 3 sigma of the truth"

# The instrument's own errors: the faces differ by them, the solve estimates them.
sed 's/^  centring_mm: 0.5$/  centring_mm: 0.5\
  collimation_arcsec: 10\
  tilting_axis_arcsec: 8\
  vertical_index_arcsec: 5/' "$T/scene.yaml" >"$T/scene-errors.yaml"
grep -q 'vertical_index_arcsec: 5' "$T/scene-errors.yaml" || fail "scene with instrument errors not written"
timeout 10 "$SIM" --scene "$T/scene-errors.yaml" --survey "$T/e.gsi" --survey-raw --seed 11 2>"$T/err" ||
	fail "--survey-raw with instrument errors"
timeout 20 "$LMSCAL" solve --vehicle etc/demo/vehicle.yaml --scanner rear --survey "$T/e.gsi" \
	--spheres "$T/results.jsonl" --json >"$T/solve-e.json" 2>"$T/err" || fail "lmscal solve (instrument errors) exit $?"
python3 - "$T/solve-e.json" "$T/truth.json" >"$T/check" 2>&1 <<'PY' || { cat "$T/check"; fail "instrument errors"; }
import json, sys
j, truth = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
bad = []
ie = j["network"]["instrument_errors"]
for k, want in (("collimation_deg", 10), ("tilting_axis_deg", 8), ("vertical_index_deg", 5)):
    v, s = ie[k]["value"] * 3600, ie[k]["sigma"] * 3600
    print('%-18s %+6.2f" +- %.2f" (scene %+d")' % (k, v, s, want))
    if not abs(v - want) <= 3 * s:
        bad.append("%s: %.2f\" not within 3 sigma (%.2f\") of %d\"" % (k, v, s, want))
e = j["extrinsics"]
for k in ("x", "y", "z", "alpha", "beta", "gamma"):
    d = e[k] - truth[k]
    if k in ("alpha", "beta", "gamma"):
        d = (d + 180) % 360 - 180
    if not abs(d) <= 3 * e["sigma"][k]:
        bad.append("%s: error %.6f beyond 3 sigma %.6f" % (k, d, e["sigma"][k]))
if len(j["network"]["rejections"]):
    bad.append("readings rejected: %d" % len(j["network"]["rejections"]))
for m in bad:
    print("BAD:", m)
sys.exit(1 if bad else 0)
PY
cat "$T/check"
ok "the instrument's collimation, tilting axis and vertical index recovered within 3 sigma"
