#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# sanitized: no — runs lmscal alone, which make check leaves unsanitized (make check-solver sanitizes it)
# test_solver_store.sh — the version store through the real `lmscal` binary:
# solves of the paper's data saved as immutable versions, `current` moving
# only for accepted results, a flagged solve kept but not current, eight
# concurrent solvers getting distinct numbers, history/show/diff/export/repeat
# on what was stored, the HTML report, a damaged store reported by name, and
# bad usage exiting 1 in every subcommand.
# No network; every command bounded by timeout; the temp dir always removed.
. tests/e2e/lib.sh
need_built "$LMSCAL"
DATA=tests/data/solver

S=$T/store
run() { timeout 30 "$LMSCAL" "$@"; }
solve() {
	veh=$1; shift
	run solve --vehicle "$veh" --scanner rear --survey $DATA/paper_survey.csv \
		--points $DATA/paper_points.csv --store "$S" "$@"
}
solve_paper() { solve "$@" >/dev/null 2>>"$T/err"; }

# Two accepted solves.
solve_paper etc/vehicle.yaml --report "$T/r.html" || fail "first solve exit $?"
solve_paper etc/vehicle.yaml || fail "second solve exit $?"
[ -f "$S/rear/v0001.json" ] && [ -f "$S/rear/v0002.json" ] || fail "version files missing"
[ "$(cat "$S/rear/current")" = 2 ] || fail "current is not 2"
sum1=$(sha256sum "$S/rear/v0001.json")
for f in etc/vehicle.yaml $DATA/paper_survey.csv $DATA/paper_points.csv; do
	h=$(sha256sum "$f" | cut -d' ' -f1)
	grep -q "\"sha256\": \"$h\"" "$S/rear/v0001.json" || fail "v0001 lacks the SHA-256 of $f"
done
ok "two versions, current 2, inputs' SHA-256 recorded"

# A flagged solve (the empirical range moved 1 m away): stored, not current.
sed 's/x_m: \[2.488, 0.03\]/x_m: [3.49, 0.01]/' etc/vehicle.yaml >"$T/vehicle-off.yaml"
grep -q '3.49' "$T/vehicle-off.yaml" || fail "could not make the shifted vehicle file"
solve_paper "$T/vehicle-off.yaml"; rc=$?
[ $rc -eq 3 ] || fail "flagged solve exit $rc, want 3"
[ -f "$S/rear/v0003.json" ] || fail "flagged version not stored"
[ "$(cat "$S/rear/current")" = 2 ] || fail "current moved to a flagged version"
grep -q '"flagged": true' "$S/rear/v0003.json" || fail "v0003 not marked flagged"
ok "flagged v0003 stored, current still 2"

# Eight solvers at once: eight new, distinct versions, no temporary files.
i=0
while [ $i -lt 8 ]; do
	solve_paper etc/vehicle.yaml &
	PIDS="$PIDS $!"
	i=$((i + 1))
done
for p in $PIDS; do wait "$p" || fail "a concurrent solve failed"; done
PIDS=""
n=$(ls "$S/rear" | grep -c '^v[0-9]*\.json$')
[ "$n" -eq 11 ] || fail "$n version files after 8 concurrent solves, want 11"
[ -z "$(ls -A "$S/rear" | grep tmp)" ] || fail "temporary files left"
[ "$(cat "$S/rear/current")" = 11 ] || fail "current is $(cat "$S/rear/current"), want 11"
[ "$(sha256sum "$S/rear/v0001.json")" = "$sum1" ] || fail "v0001 changed"
ok "8 concurrent solves -> v0004..v0011, v0001 unchanged"

# history: one line per version plus the header; markers.
run history --store "$S" --scanner rear >"$T/hist" || fail "history exit $?"
[ "$(wc -l <"$T/hist")" -eq 12 ] || fail "history has $(wc -l <"$T/hist") lines"
grep '^v0003 ' "$T/hist" | grep -q flagged || fail "history: v0003 not flagged"
grep '^v0011 ' "$T/hist" | grep -q current || fail "history: v0011 not current"
grep '^v0002 ' "$T/hist" | grep -q 'v0001' || fail "history: v0002 does not supersede v0001"
grep '^v0001 ' "$T/hist" | grep -q ' 2\.4884 ' || fail "history: v0001 x is not 2.4884"
ok "history"

# show: text and stored JSON.
run show --store "$S" --scanner rear >"$T/show" || fail "show exit $?"
grep -q 'v0011 (current)' "$T/show" || fail "show does not default to current"
for id in 201 202 203 204; do grep -q "^  $id " "$T/show" || fail "show lacks residual $id"; done
run show --store "$S" --scanner rear v1 --json >"$T/v1.json" || fail "show --json exit $?"
cmp -s "$T/v1.json" "$S/rear/v0001.json" || fail "show --json is not the stored file"
# Each common point traced to its row of the points file, in the version and in show.
for n in 4 5 6 7; do
	grep -q "\"source\": \"$DATA/paper_points.csv:$n\"" "$S/rear/v0001.json" ||
		fail "v0001 does not trace a point to $DATA/paper_points.csv:$n"
	grep -q "points file $DATA/paper_points.csv:$n" "$T/show" || fail "show does not trace line $n"
done
ok "show"

# diff of two solves of the same data: zero differences.
run diff --store "$S" --scanner rear 1 2 >"$T/diff" || fail "diff exit $?"
[ "$(grep -c '+0.00 mm' "$T/diff")" -eq 3 ] || fail "diff: translations not zero"
[ "$(grep -c '+0.0000 deg' "$T/diff")" -eq 3 ] || fail "diff: angles not zero"
run diff --store "$S" --scanner rear 2 3 >"$T/diff23" || fail "diff 2 3 exit $?"
grep -q '^x ' "$T/diff23" || fail "diff 2 3 has no x row"
ok "diff"

# export: matrix row 1 ends with x; the ROS 2 line names its arguments; the
# URDF is a robot that check_urdf accepts (when liburdfdom-tools is there).
run export --store "$S" --scanner rear --format matrix >"$T/m" || fail "export matrix exit $?"
[ "$(wc -l <"$T/m")" -eq 4 ] || fail "matrix is not 4 rows"
awk 'NR==1 { d = $4 - 2.4884; if (d < 0) d = -d; exit !(NF == 4 && d < 0.0001) }' "$T/m" || fail "matrix x"
awk 'NR==4 { exit !($1 == 0 && $2 == 0 && $3 == 0 && $4 == 1) }' "$T/m" || fail "matrix last row"
run export --store "$S" --scanner rear --format ros >"$T/ros" || fail "export ros exit $?"
grep -Eq '^ros2 run tf2_ros static_transform_publisher --x [-0-9.e]+ --y [-0-9.e]+ --z [-0-9.e]+ --qx [-0-9.e]+ --qy [-0-9.e]+ --qz [-0-9.e]+ --qw [-0-9.e]+ --frame-id vehicle --child-frame-id rear$' "$T/ros" ||
	fail "ros line: $(cat "$T/ros")"
run export --store "$S" --scanner rear v3 --format urdf >"$T/urdf" 2>"$T/urdf.err" || fail "export urdf exit $?"
grep -q '<origin xyz="' "$T/urdf" || fail "urdf has no origin"
if command -v check_urdf >/dev/null 2>&1; then
	check_urdf "$T/urdf" >"$T/urdf.check" 2>&1 || fail "check_urdf refuses the export: $(cat "$T/urdf.check")"
	grep -q 'child(1):  rear' "$T/urdf.check" || fail "check_urdf: $(cat "$T/urdf.check")"
else
	skip_part "check_urdf not installed (Debian package liburdfdom-tools)"
fi
grep -q 'flagged' "$T/urdf.err" || fail "exporting a flagged version gives no warning"
run export --store "$S" --scanner rear --format yaml | grep -q '^version: 11$' || fail "yaml version"
ok "export"

# repeat over stored versions: identical runs, zero spread.
run repeat --store "$S" --scanner rear 1 2 4 --json --report "$T/rep.html" >"$T/rep" || fail "repeat exit $?"
grep -q '</html>' "$T/rep.html" || fail "repeat report incomplete"
grep -q '"std":{"alpha_deg":0.0' "$T/rep" || fail "repeat std not zero: $(cat "$T/rep")"
printf 'run,x,y,z,alpha,beta,gamma\na,0,0,0,359.55,0,0\nb,0,0,0,0.51,0,0\n' >"$T/runs.csv"
run repeat --runs "$T/runs.csv" >"$T/rep2" || fail "repeat --runs exit $?"
# 359.55 and 0.51 are 0.96 apart; their mean is 0.03 (docs/method.md §8).
awk '$1 == "mean" { m = $5 } $1 == "b" && NF == 7 && $5 ~ /^\+/ { d = $5 }
     END { exit !(m == "0.0300" && d == "+0.9600") }' "$T/rep2" || fail "repeat mean: $(cat "$T/rep2")"
printf 'run,x,y,z,alpha,beta,gamma\na,0,0,0,1,0,0\nb,0,zero,0,1,0,0\n' >"$T/bad.csv"
run repeat --runs "$T/bad.csv" 2>"$T/bad.err"; rc=$?
[ $rc -eq 1 ] || fail "bad runs file exit $rc"
grep -q "bad.csv:3: y:" "$T/bad.err" || fail "bad runs file message: $(cat "$T/bad.err")"
ok "repeat"

# The report of the first solve.
grep -q '</html>' "$T/r.html" || fail "report incomplete"
for id in 201 202 203 204 C1 C6; do grep -q ">$id<\\|>$id " "$T/r.html" || fail "report lacks $id"; done
grep -q '<svg' "$T/r.html" || fail "report has no drawing"
! grep -q 'http' "$T/r.html" || fail "report refers to something outside itself"
ok "report"

# Damage is reported with the file's name.
printf 'eleven\n' >"$S/rear/current"
run history --store "$S" --scanner rear >/dev/null 2>"$T/dmg"; rc=$?
[ $rc -ne 0 ] || fail "history accepted a damaged current"
grep -q "$S/rear/current:1" "$T/dmg" || fail "damage message: $(cat "$T/dmg")"
printf '11\n' >"$S/rear/current"
head -c 100 "$S/rear/v0005.json" >"$T/torn" && cp "$T/torn" "$S/rear/v0005.json"
run show --store "$S" --scanner rear 5 >/dev/null 2>"$T/dmg"; rc=$?
[ $rc -eq 1 ] || fail "show of a torn version exit $rc"
grep -q "v0005.json: not JSON" "$T/dmg" || fail "torn message: $(cat "$T/dmg")"
run history --store "$S" --scanner rear >"$T/hist2" 2>/dev/null
[ "$(grep -c '^v00' "$T/hist2")" -eq 10 ] || fail "history does not list the 10 intact versions"
ok "damage named"

# Bad usage exits 1 in every subcommand (lmscal(1), EXIT STATUS), with a message.
for args in "history --store $S" "show --store $S --scanner rear 1 2" "diff --store $S --scanner rear 1" \
	"export --store $S --scanner rear --format pdf" "repeat --store $S --scanner rear 1" \
	"repeat --runs x.csv --store $S" "history --bogus" "solve --vehicle" "solve --bogus" \
	"plan --bogus" "cloud --bogus" "ground --bogus"; do
	# shellcheck disable=SC2086
	run $args >/dev/null 2>"$T/use"; rc=$?
	[ $rc -eq 1 ] || fail "lmscal $args: exit $rc, want 1"
	[ -s "$T/use" ] || fail "lmscal $args: no message"
done
ok "usage errors exit 1"

# An option's value may follow an '=' in every subcommand.
run export --store "$S" --scanner rear v3 --format json >"$T/sp" || fail "export, spaced: exit $?"
run export --store="$S" --scanner=rear v3 --format=json >"$T/eq" || fail "export --name=value: exit $?"
cmp -s "$T/sp" "$T/eq" || fail "export --name=value differs from --name value"
run solve --vehicle=etc/vehicle.yaml --scanner=rear --survey=$DATA/paper_survey.csv \
	--points=$DATA/paper_points.csv --json >"$T/eqsolve" || fail "solve --name=value: exit $?"
grep -q '"scanner": "rear"' "$T/eqsolve" || fail "solve --name=value: no result"
ok "--name=value"
echo "PASS: test_solver_store.sh"
