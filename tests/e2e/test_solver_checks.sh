#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# sanitized: no — runs lmscal alone, which make check leaves unsanitized (make check-solver sanitizes it)
# test_solver_checks.sh — the solve's checks through the real binary: the
# empirical range taken from the store's history once 10 accepted versions
# exist (a shift inside the vehicle file's window but outside the history
# is flagged, exit 3), and the roof geometry check (a vehicle file whose
# nominal edge disagrees with the survey by 2 cm is flagged, exit 3).
# No network; every command bounded by timeout; the temp dir always removed.
BUILDDIR=${BUILDDIR:-build}
LMSCAL=${LMSCAL_SOLVER:-$BUILDDIR/lmscal}
DATA=tests/data/solver
T=$(mktemp -d /tmp/lmscal-checks-e2e.XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
trap 'exit 1' INT TERM
fail() { echo "FAIL: $*"; exit 1; }
ok() { echo "ok: $*"; }
[ -x "$LMSCAL" ] || fail "$LMSCAL not built"
run() { timeout 30 "$LMSCAL" "$@"; }
solve() {
	pts=$1; shift
	run solve --vehicle etc/vehicle.yaml --scanner rear --survey $DATA/paper_survey.csv --points "$pts" "$@"
}

# Ten accepted versions: the history window takes over from the file's.
for i in 1 2 3 4 5 6 7 8 9 10; do
	solve $DATA/paper_points.csv --store "$T/s" >/dev/null 2>>"$T/err" || fail "solve $i exit $?: $(cat "$T/err")"
done
solve $DATA/paper_points.csv --store "$T/s" --json >"$T/eleventh.json" 2>>"$T/err" || fail "11th solve exit $?"
grep -q 'store history: mean of 10 accepted versions' "$T/eleventh.json" || fail "the 11th solve does not use the history"
ok "10 accepted versions: the window comes from the store's history"

# The scanner-frame points 8 mm off in y: inside the file's window
# (± 25 mm), far outside a history of one data set (± 3 mm).
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $3 = $3 + 0.008 } { print }' $DATA/paper_points.csv >"$T/shifted.csv"
solve "$T/shifted.csv" >/dev/null 2>"$T/nostore.err" || fail "shifted without a store: exit $? (the file's window should hold)"
solve "$T/shifted.csv" --store "$T/s" >/dev/null 2>"$T/shift.err"
rc=$?
[ $rc -eq 3 ] || fail "shifted with the store's history: exit $rc, wanted 3"
grep -q 'empirical_range: outside the empirical range of scanner rear (store history)' "$T/shift.err" ||
	fail "no history verdict: $(cat "$T/shift.err")"
[ "$(cat "$T/s/rear/current")" = 11 ] || fail "the flagged version became current"
ok "a shift inside the file's window is flagged by the history (exit 3), not made current"

# A vehicle file whose nominal edge a is 2 cm longer than the survey's.
sed 's/  edge_a_m: 0.9845/  edge_a_m: 1.0045/' etc/vehicle.yaml >"$T/roof.yaml"
grep -q 'edge_a_m: 1.0045' "$T/roof.yaml" || fail "could not make the roof vehicle file"
run solve --vehicle "$T/roof.yaml" --scanner rear --survey $DATA/paper_survey.csv --points $DATA/paper_points.csv \
	>"$T/roof.out" 2>"$T/roof.err"
rc=$?
[ $rc -eq 3 ] || fail "roof off by 2 cm: exit $rc, wanted 3"
grep -q 'roof_geometry: roof geometry differs from the vehicle file: edge C2-C1 0.9845 outside \[0.9945, 1.0145\] m' \
	"$T/roof.err" || fail "roof verdict: $(cat "$T/roof.err")"
ok "a roof that differs from the vehicle file is flagged (exit 3) with the edge named"
echo "PASS: test_solver_checks.sh"
