#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_cloud_surfaces.sh — the surfaces seen by two scanners in `lmscal
# ground`, end to end: two simulated scanners of one parked van
# (tests/data/scenes/shared_{a,b}.yaml) both see two oblique walls.  With
# the true extrinsics both walls pair up with offsets at the noise level
# (exit 0); scanner b turned 0.5° in heading flags the pair a+b (exit 3,
# named on stderr, in --json and in the --report page) while the ground
# check stays clean; b shifted 10 mm along Y reads 10 mm times each wall
# normal's Y component.  The ground_* scenes, whose lines on their one wall
# are nearly parallel, find no shared surface.  Bad option exits 1.  Needs
# python3 for the JSON and HTML checks.  No network; commands bounded by
# timeout; the temp dir goes in the EXIT trap.
. tests/e2e/lib.sh
SHOW_ON_FAIL="$T/err $T/out"
need_built "$LMSCAL" "$SIM"
command -v python3 > /dev/null || fail "python3 not found"

# check_json FILE PYTHON-EXPRESSIONS...: each expression (j = the JSON) must hold.
check_json() {
	f=$1
	shift
	python3 - "$f" "$@" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for e in sys.argv[2:]:
    if not eval(e):
        print("does not hold: " + e)
        sys.exit(1)
PY
}

for n in a b; do
	timeout 60 "$SIM" --scene "$SCENES/shared_$n.yaml" --capture "$T/$n.bin" --scans 30 --seed 11 \
		2> "$T/err" || fail "capture $n"
	timeout 10 "$SIM" --scene "$SCENES/shared_$n.yaml" --truth | sed 's/[{}"]//g; s/[a-z]*://g' \
		> "$T/$n.pose" || fail "truth $n"
done
A=$(cat "$T/a.pose")
B=$(cat "$T/b.pose")
RECS="a=$T/a.bin b=$T/b.bin"
# with "x,y,z,a,b,g" DX DY DZ DA DB DG added
perturb() {
	echo "$1" | awk -F, -v d="$2" '{ split(d, q, ","); printf "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
		$1 + q[1], $2 + q[2], $3 + q[3], $4 + q[4], $5 + q[5], $6 + q[6] }'
}

# ---- truth ------------------------------------------------------------------
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --pose a="$A" --pose b="$B" $RECS > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 0 ] || fail "truth: exit $rc, want 0"
# Two walls, each seen by a and by b: two surfaces of the pair.  The offset's
# noise is about 0.1 mm (thousands of points per line); the offsets must be
# at that level, far below the 10 mm limit.
check_json "$T/out" 'j["ok"]' 'j["surfaces_flagged"] == []' 'len(j["surfaces"]) == 2' \
	'all(s["scanners"] == ["a", "b"] and s["ok"] for s in j["surfaces"])' \
	'all(min(s["points"]) > 2000 for s in j["surfaces"])' \
	'all(0.02 < s["noise_mm"] < 1.0 for s in j["surfaces"])' \
	'all(abs(s["offset_mm"]) < 4 * s["noise_mm"] + 0.05 for s in j["surfaces"])' \
	'all(60 < s["angle_deg"] < 90 for s in j["surfaces"])' \
	'sorted(round(abs(s["normal"][1]), 2) for s in j["surfaces"]) == [0.5, 0.71]' \
	'j["limits"]["max_surface_mm"] == 10' \
	'all(s["offset_sigma_mm"] is None and s["offset_sigma_basis"].startswith("poses given") for s in j["surfaces"])' \
	|| fail "truth: surfaces wrong"
timeout 60 "$LMSCAL" ground --pose a="$A" --pose b="$B" $RECS > "$T/out" 2> "$T/err" || fail "truth text: exit $?"
[ "$(grep -c '^a+b .* ok$' "$T/out")" -eq 2 ] || fail "truth text: want two 'a+b ... ok' lines"
ok "true extrinsics: both walls seen by a and b, offsets at the noise level (exit 0)"

# ---- b turned 0.5 deg in heading ----------------------------------------------
# Its lines on both walls swing about the vertical through b by D·0.5° (4–7 m
# away: 35–60 mm sideways), and the beams meet the walls obliquely, so the
# offsets are tens of mm; the ground lines only turn within the ground.
Bbad=$(perturb "$B" 0,0,0,0,0,0.5)
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --report "$T/page.html" --pose a="$A" --pose b="$Bbad" $RECS \
	> "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 3 ] || fail "b heading 0.5 deg: exit $rc, want 3"
grep -q "flagged surface: a+b" "$T/err" || fail "b heading: stderr does not name the pair"
check_json "$T/out" 'not j["ok"]' 'j["flagged"] == []' 'j["surfaces_flagged"] == ["a+b"]' \
	'len(j["surfaces"]) == 2' 'all(not s["ok"] and abs(s["offset_mm"]) > 20 for s in j["surfaces"])' \
	|| fail "b heading: surfaces wrong"
python3 - "$T/page.html" <<'PY' || fail "b heading: report page wrong"
import re, sys
h = open(sys.argv[1]).read()
assert "<h2>Surfaces seen by two scanners</h2>" in h
rows = re.findall(r'<tr data-scanners="([^"]*)" data-verdict="([^"]*)">', h)
assert rows == [("a+b", "flagged"), ("a+b", "flagged")], rows
assert "FLAGGED surfaces: a+b" in h
# The plan view: one group per surface, two segments each.
groups = re.findall(r'<g class="surface" data-scanners="a\+b">(.*?)</g>', h, re.S)
assert len(groups) == 2, len(groups)
assert all(g.count('class="surface-line"') == 2 for g in groups)
PY
ok "b turned 0.5 deg in heading: pair a+b flagged (exit 3, stderr, JSON, report page)"

# ---- b shifted 10 mm along Y ----------------------------------------------------
# The offset is the shift along each wall's normal: 10 mm · |n_y| = 5.0 mm
# (wall_left) and 7.07 mm (wall_right), within 0.5 mm; flagged over a 4 mm limit.
Bbad=$(perturb "$B" 0,0.010,0,0,0,0)
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --max-surface-mm 4 --pose a="$A" --pose b="$Bbad" $RECS \
	> "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 3 ] || fail "b 10 mm in Y: exit $rc, want 3"
check_json "$T/out" 'j["flagged"] == []' 'j["surfaces_flagged"] == ["a+b"]' 'len(j["surfaces"]) == 2' \
	'all(abs(abs(s["offset_mm"]) - 10 * abs(s["normal"][1])) < 0.5 for s in j["surfaces"])' \
	'all(not s["ok"] for s in j["surfaces"])' || fail "b 10 mm in Y: offsets wrong"
# ... and within a 10 mm limit it passes: a shift smaller than the limit is not flagged.
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --pose a="$A" --pose b="$Bbad" $RECS > "$T/out" 2> "$T/err"
[ $? -eq 0 ] || fail "b 10 mm in Y, 10 mm limit: want exit 0"
ok "b shifted 10 mm in Y: offsets 10 mm x |n_y| of each wall, flagged over 4 mm"

# ---- the ground scenes: one wall, nearly parallel lines -------------------------
for n in rear left right; do
	timeout 60 "$SIM" --scene "$SCENES/ground_$n.yaml" --capture "$T/g_$n.bin" --scans 30 --seed 11 \
		2> "$T/err" || fail "capture $n"
	timeout 10 "$SIM" --scene "$SCENES/ground_$n.yaml" --truth | sed 's/[{}"]//g; s/[a-z]*://g' \
		> "$T/g_$n.pose" || fail "truth $n"
done
timeout 60 "$LMSCAL" ground --json --pose rear="$(cat "$T/g_rear.pose")" --pose left="$(cat "$T/g_left.pose")" \
	--pose right="$(cat "$T/g_right.pose")" rear="$T/g_rear.bin" left="$T/g_left.bin" right="$T/g_right.bin" \
	> "$T/out" 2> "$T/err"
[ $? -eq 0 ] || fail "ground scenes: want exit 0"
check_json "$T/out" 'j["surfaces"] == []' 'j["segments"] == {"rear": 1, "left": 1, "right": 1}' \
	|| fail "ground scenes: want no shared surface, one wall segment each"
ok "ground scenes: each scanner's wall line found, none paired (within 10 deg of parallel)"

# ---- bad input -------------------------------------------------------------------
# shellcheck disable=SC2086
timeout 20 "$LMSCAL" ground --max-surface-mm 0 --pose a="$A" --pose b="$B" $RECS > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "--max-surface-mm 0: want exit 1"
grep -q -- "--max-surface-mm" "$T/err" || fail "--max-surface-mm 0: option not named"
ok "bad --max-surface-mm: exit 1"
exit 0
