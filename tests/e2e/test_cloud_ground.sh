#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_cloud_ground.sh — `lmscal ground` end to end: three simulated
# scanners of one parked van (tests/data/scenes/ground_*.yaml) pass with
# their true extrinsics (exit 0), and a deliberately perturbed scanner —
# 0.5° of roll in its scan plane (about its y axis; vehicle roll for the
# rear scanner) and 10 mm of height — is flagged by name (exit 3), whichever
# scanner it is.  Bad input exits 1.  No network; commands bounded by
# timeout; the temp dir goes in the EXIT trap.
. tests/e2e/lib.sh
SHOW_ON_FAIL="$T/err $T/out"
need_built "$LMSCAL" "$SIM"

for n in rear left right; do
	timeout 60 "$SIM" --scene "$SCENES/ground_$n.yaml" --capture "$T/$n.bin" --scans 30 --seed 11 \
		2> "$T/err" || fail "capture $n"
	timeout 10 "$SIM" --scene "$SCENES/ground_$n.yaml" --truth | sed 's/[{}"]//g; s/[a-z]*://g' \
		> "$T/$n.pose" || fail "truth $n"
done
RECS="rear=$T/rear.bin left=$T/left.bin right=$T/right.bin"

# perturb "x,y,z,a,b,g" DZ_M DB_DEG: height and a rotation about the
# scanner's y axis (the beam plane's normal, so the ground line tilts).
perturb() {
	echo "$1" | awk -F, -v dz="$2" -v db="$3" '{ printf "%s,%s,%.6f,%s,%.6f,%s\n", $1, $2, $3 + dz, $4, $5 + db, $6 }'
}

# ---- truth ------------------------------------------------------------------
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --pose rear="$(cat "$T/rear.pose")" --pose left="$(cat "$T/left.pose")" \
	--pose right="$(cat "$T/right.pose")" $RECS > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 0 ] || fail "truth: exit $rc, want 0"
grep -q '"ok":true' "$T/out" || fail "truth: not ok"
grep -q '"flagged":\[\]' "$T/out" || fail "truth: something flagged"
ok "true extrinsics: all three scanners agree (exit 0)"

# ---- each scanner perturbed in turn -----------------------------------------
for bad in rear left right; do
	args=""
	for n in rear left right; do
		p=$(cat "$T/$n.pose")
		[ "$n" = "$bad" ] && p=$(perturb "$p" 0.010 0.5)
		args="$args --pose $n=$p"
	done
	# shellcheck disable=SC2086
	timeout 60 "$LMSCAL" ground --json $args $RECS > "$T/out" 2> "$T/err"
	rc=$?
	[ $rc -eq 3 ] || fail "$bad perturbed: exit $rc, want 3"
	grep -q "\"flagged\":\[\"$bad\"\]" "$T/out" || fail "$bad perturbed: flagged list wrong"
	grep -q "flagged: $bad" "$T/err" || fail "$bad perturbed: stderr does not name it"
	ok "$bad rolled 0.5 deg in its plane and 10 mm high: flagged by name (exit 3)"
done

# Height alone, 10 mm, against a 5 mm limit (the text report this time).
args=""
for n in rear left right; do
	p=$(cat "$T/$n.pose")
	[ "$n" = left ] && p=$(perturb "$p" 0.010 0)
	args="$args --pose $n=$p"
done
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --max-height-mm 5 $args $RECS > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 3 ] || fail "10 mm height: exit $rc, want 3"
grep -q '^left .*FLAGGED' "$T/out" || fail "10 mm height: left not flagged"
h=$(awk '$1 == "left" { print $3 }' "$T/out")
awk -v h="$h" 'BEGIN { exit !(h > 8.5 && h < 11.5) }' || fail "10 mm height reported as $h mm"
ok "left 10 mm high: reported $h mm, flagged over a 5 mm limit"

# ---- bad input ---------------------------------------------------------------
timeout 20 "$LMSCAL" ground --pose rear="$(cat "$T/rear.pose")" rear="$T/rear.bin" > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "one scanner: want exit 1"
timeout 20 "$LMSCAL" ground --pose rear="$(cat "$T/rear.pose")" --pose left="$(cat "$T/left.pose")" \
	rear="$T/rear.bin" left="$T/nope.bin" > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "missing recording: want exit 1"
grep -q "nope.bin" "$T/err" || fail "missing recording not named"
ok "bad input: exit 1"
exit 0
