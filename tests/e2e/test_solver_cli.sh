#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_solver_cli.sh — `lmscal solve` end to end on the paper's worked
# example (docs/method.md §9): --points with both headings, the free scale, a
# Leica GSI-16 survey, the results log with automatic matching (torn last
# line, a reconnection duplicate, another scanner's fixes) and --match; the
# exit codes: 0 accepted, 3 flagged (a 6 cm blunder), 1 for bad input with
# FILE:LINE: field messages.  Needs python3 for the JSON checks.
set -u
. tests/e2e/lib.sh
need_built "$LMSCAL"
D=tests/data/solver
# Goes on after a failed check (bad) to report them all; each lmscal run
# within 20 s.
RUN_TIMEOUT_S=20

# check_json FILE EXPECTED... : python compares the --json object with docs/method.md §9.
check_json() {
	python3 - "$@" <<'PY'
import json, sys
path, mode = sys.argv[1], sys.argv[2]
j = json.load(open(path))
def ang(a, b):
    return abs((a - b + 180) % 360 - 180)
def check(block, want, tol_m, tol_deg, what):
    bad = []
    for k, w in zip(("x", "y", "z", "alpha", "beta", "gamma"), want):
        v = j[block][k]
        d = abs(v - w) if k in "xyz" else ang(v, w)
        tol = tol_m if k in "xyz" else tol_deg
        if not d <= tol:
            bad.append("%s.%s %.6f vs %.6f (tol %g)" % (block, k, v, w, tol))
        if k not in "xyz" and not 0 <= v < 360:
            bad.append("%s.%s %.6f not in [0,360)" % (block, k, v))
        if not j[block]["sigma"][k] > 0:
            bad.append("%s.sigma.%s not positive" % (block, k))
    return bad
errs = []
for key in ("vehicle_to_ts", "scanner_to_ts", "extrinsics", "residuals", "rms_mm", "sigma0", "checks"):
    if key not in j:
        errs.append("missing key " + key)
if mode == "horizontal":
    errs += check("vehicle_to_ts", (1.6987, 1.3792, 0.0001, -0.4158, 1.5698, 0.3845), 6e-5, 6e-5, "v")
    errs += check("scanner_to_ts", (4.2047, 1.3638, -0.6145, 0.0014, 0.8924, 269.2598), 0.0015, 0.002, "s")
    errs += check("extrinsics", (2.4883, -0.0041, -0.6816, 358.4242, 0.5091, 268.8997), 0.002, 0.005, "e")
    errs += check("extrinsics", (2.4884, -0.0047, -0.6818, 358.4233, 0.5072, 268.9005), 6e-5, 6e-5, "e")
    res = {r["id"] if isinstance(r, dict) else r: r for r in j["residuals"]} if isinstance(j["residuals"], list) else j["residuals"]
    for pid, mm in (("201", 5.5), ("202", 7.0), ("203", 10.3), ("204", 11.5)):
        r = res.get(pid)
        n = r.get("norm_mm", r.get("norm")) if isinstance(r, dict) else r
        if n is None or abs(n - mm) > 0.05:
            errs.append("residual %s = %r, wanted %.1f mm" % (pid, n, mm))
    if abs(j["rms_mm"] - 8.9) > 0.05:
        errs.append("rms_mm %r" % j["rms_mm"])
elif mode == "platform":
    errs += check("vehicle_to_ts", (1.6987, 1.3791, 0.0001, -0.3991, 1.5726, 0.4874), 6e-5, 6e-5, "v")
    errs += check("extrinsics", (2.4883, 0.0001, -0.6820, 358.4202, 0.5268, 268.7977), 6e-5, 6e-5, "e")
elif mode == "scale":
    errs += check("scanner_to_ts", (4.2047, 1.3638, -0.6145, 0.0014, 0.8924, 269.2598), 0.00015, 0.002, "s")
elif mode == "extrinsics":
    # Another survey file of the same points, maybe on a grid or from rounded
    # polar observations (a few µm, up to 3e-4° on 1 m baselines): the
    # extrinsics and the residuals, not the TS-side poses.
    errs += check("extrinsics", (2.4884, -0.0047, -0.6818, 358.4233, 0.5072, 268.9005), 1e-4, 5e-4, "e")
    if abs(j["rms_mm"] - 8.9) > 0.05:
        errs.append("rms_mm %r" % j["rms_mm"])
elif mode == "spheres":
    # Matching must pair the logged spheres with 202-204; the weights differ
    # from the rigid table (the feature point is known to 1 mm), so the
    # extrinsics agree with the paper to a few sigma only.
    ids = sorted(r["id"] for r in j["residuals"]) if isinstance(j["residuals"], list) else sorted(j["residuals"])
    if ids != ["201", "202", "203", "204"]:
        errs.append("residual ids %r" % ids)
    errs += check("extrinsics", (2.4884, -0.0047, -0.6818, 358.4233, 0.5072, 268.9005), 0.006, 0.15, "e")
for e in errs:
    print("    " + e)
sys.exit(1 if errs else 0)
PY
}

[ -x "$LMSCAL" ] || { echo "FAIL $LMSCAL not built"; exit 1; }
command -v python3 >/dev/null || { echo "FAIL python3 needed"; exit 1; }

run_lmscal 0 "help" --help
grep -q "3  computed but flagged" "$T/out" && ok "  help documents exit 3" || bad "  help lacks the exit codes"

run_lmscal 0 "paper, --points, heading horizontal" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --json
check_json "$T/out" horizontal && ok "  docs/method.md §9 values" || bad "  docs/method.md §9 values"

sed 's/^heading: horizontal.*/heading: platform/' etc/vehicle.yaml >"$T/platform.yaml"
run_lmscal 0 "paper, --points, heading platform" solve --vehicle "$T/platform.yaml" --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --json
check_json "$T/out" platform && ok "  docs/method.md §9 platform rows" || bad "  docs/method.md §9 platform rows"

run_lmscal 0 "paper, --scale" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --scale --json
check_json "$T/out" scale && ok "  free-scale table" || bad "  free-scale table"

run_lmscal 0 "paper, GSI-16 survey" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.gsi --points $D/paper_points.csv --json
check_json "$T/out" horizontal && ok "  GSI gives the same values" || bad "  GSI values"

# Depot dialects (docs/survey-formats.md): the same values from each, on a
# national grid too; the CSV dialect detected or forced.
for f in paper_survey_gsi8.gsi paper_survey_gsi16.gsi paper_survey_polar16.gsi paper_survey_polar8.gsi \
	paper_survey_semicolon.csv paper_survey.xml paper_survey_grid_gsi16.gsi paper_survey_grid_polar16.gsi \
	paper_survey_grid_semicolon.csv paper_survey_grid.xml; do
	run_lmscal 0 "paper, $f" solve --vehicle etc/vehicle.yaml --scanner rear \
		--survey $D/$f --points $D/paper_points.csv --json
	check_json "$T/out" extrinsics && ok "  $f gives the same values" || bad "  $f values"
done
run_lmscal 0 "paper, forced ';' and decimal comma" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey_semicolon.csv --points $D/paper_points.csv --json \
	--csv-delimiter semicolon --csv-decimal comma
check_json "$T/out" horizontal && ok "  forced dialect gives the same values" || bad "  forced dialect values"
run_lmscal 1 "forced decimal point on a decimal-comma file" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey_semicolon.csv --points $D/paper_points.csv --csv-decimal point
expect_err "paper_survey_semicolon.csv:2: Northing: '2,6420' has a ','"
run_lmscal 1 "bad --csv-delimiter" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --csv-delimiter pipe
expect_err "csv-delimiter takes comma, semicolon or tab"

run_lmscal 0 "paper, text report" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv
grep -q "scanner -> vehicle" "$T/out" && grep -q "^204 .* 11\.5 " "$T/out" && grep -q "result: accepted" "$T/out" \
	&& ok "  text report tables" || { bad "  text report"; cat "$T/out"; }

run_lmscal 0 "paper, --store and --report" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --store "$T/store" --report "$T/report.html"
grep -q "stored as version 1" "$T/out" && [ -s "$T/report.html" ] && ok "  version 1 stored, report written" \
	|| { bad "  store/report"; cat "$T/out"; }
run_lmscal 3 "flagged result stored" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --store "$T/store" --match 202=203,203=202,204=204
grep -q "stored as version 2" "$T/out" && grep -q "not made current" "$T/out" && ok "  version 2 stored, flagged" \
	|| { bad "  flagged store"; cat "$T/out"; }

run_lmscal 0 "paper, --spheres with automatic matching" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres $D/paper_spheres.jsonl --json
check_json "$T/out" spheres && ok "  matched 202-204" || bad "  matching"
expect_err "paper_spheres.jsonl:10: torn or unparseable last line skipped"
expect_err "fixes 2 and 3 are the same sphere; merged"

# A value the daemon could not compute (null) costs that fix only: with
# sphere 2/3 unusable the other fixes still solve, 203's place left empty.
sed 's/"id":3,"state":"final","x":1.5447,/"id":3,"state":"final","x":null,/; s/"id":2,"state":"update","x":1.5443,/"id":2,"state":"update","x":null,/' \
	$D/paper_spheres.jsonl >"$T/null.jsonl"
run_lmscal 0 "a null in two sphere records" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres "$T/null.jsonl" --match 204=4,202=1 --json
expect_err "null.jsonl:5: x: null; sphere 2 not usable, skipped"
expect_err "null.jsonl:8: x: null; sphere 3 not usable, skipped"

run_lmscal 0 "paper, --spheres with --match" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres $D/paper_spheres.jsonl --match 204=4,202=1,203=3 --json
check_json "$T/out" spheres && ok "  explicit match" || bad "  explicit match"

run_lmscal 1 "--match naming an unknown sphere" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres $D/paper_spheres.jsonl --match 202=9
expect_err "sphere '9' is not among the fixes"

# A 6 cm blunder on sphere 204's survey: computed, then flagged.
sed 's/^204,4.1458,/204,4.2058,/' $D/paper_survey.csv >"$T/blunder.csv"
run_lmscal 3 "blunder flagged" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey "$T/blunder.csv" --points $D/paper_points.csv
expect_err "flagged:"

# Outside the empirical range: the rear range applied to a shifted scanner.
sed 's/x_m: \[2.488, 0.03\]/x_m: [2.40, 0.01]/' etc/vehicle.yaml >"$T/range.yaml"
run_lmscal 3 "outside the empirical range" solve --vehicle "$T/range.yaml" --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv
expect_err "empirical_range: outside the empirical range of scanner rear (vehicle file): x_m 2.4884 outside 2.4000 ± 0.0100"

# Bad inputs: exit 1, message naming the file and line.
sed 's/^203,4.1660,2.9205/203,4.1660,2.92x5/' $D/paper_survey.csv >"$T/badnum.csv"
run_lmscal 1 "bad number in the survey" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey "$T/badnum.csv" --points $D/paper_points.csv
expect_err "badnum.csv:12: y: '2.92x5' is not a decimal number"

printf 'id,east,north\n' >"$T/header.csv"
run_lmscal 1 "bad survey header" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey "$T/header.csv" --points $D/paper_points.csv
expect_err "header.csv:1: header:"

# A point measured twice: within the TS precision (2 mm: 9.5 mm) one mean
# point with a note; further apart an error where the point is needed (201
# is the feature point), a warning where it is not.
printf 'id,x,y,z\n201,4.2684,1.3639,-0.6090\n' >"$T/dup.csv"
run_lmscal 0 "the same id 1.2 mm apart in two surveys" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --survey "$T/dup.csv" --points $D/paper_points.csv
expect_err "point '201' measured 2 times ($D/paper_survey.csv:10, $T/dup.csv:2), at most 1.2 mm apart; their mean is used"
# The note is part of the result: in the report, the stored version, show.
grep -q "^notes on the inputs:" "$T/out" && grep -q "^  survey: point '201' measured 2 times" "$T/out" &&
	ok "  the merge is noted in the report" || { bad "  report lacks the merge note"; cat "$T/out"; }
run_lmscal 0 "the same, stored with an HTML report" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --survey "$T/dup.csv" --points $D/paper_points.csv \
	--store "$T/notes" --report "$T/notes.html"
python3 -c '
import json, sys
n = json.load(open(sys.argv[1]))["input_notes"]
sys.exit(0 if len(n) == 1 and "point \x27201\x27 measured 2 times" in n[0] else 1)' "$T/notes/rear/v0001.json" &&
	ok "  input_notes in the stored version" || bad "  input_notes missing from $T/notes/rear/v0001.json"
grep -q "<h2>Notes on the inputs</h2>" "$T/notes.html" && grep -q "point &#39;201&#39; measured 2 times\|point '201' measured 2 times" "$T/notes.html" &&
	ok "  and in the HTML report" || bad "  the HTML report lacks the merge note"
run_lmscal 0 "show the stored version" show --store "$T/notes" --scanner rear
grep -q "^  survey: point '201' measured 2 times" "$T/out" && ok "  show prints the note" ||
	{ bad "  show lacks the merge note"; cat "$T/out"; }
printf 'id,x,y,z\n201,4.2684,1.3639,-0.6278\nX9,1,2,3\nX9,1,2,3.5\n' >"$T/dup.csv"
run_lmscal 1 "the same id 20 mm apart in two surveys" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --survey "$T/dup.csv" --points $D/paper_points.csv
expect_err "dup.csv:2: id: point '201' measured at $D/paper_survey.csv:10 and $T/dup.csv:2, 20.0 mm apart"
expect_err "(needed as the feature point of scanner rear)"
printf 'id,x,y,z\nX9,1,2,3\nX9,1,2,3.5\n' >"$T/dup.csv"
run_lmscal 0 "an unused id twice, 500 mm apart" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --survey "$T/dup.csv" --points $D/paper_points.csv
expect_err "warning: $T/dup.csv:3: id: point 'X9' measured at $T/dup.csv:2 and $T/dup.csv:3, 500.0 mm apart"

sed 's/^heading: horizontal/heading: horizontal\nheadnig: platform/' etc/vehicle.yaml >"$T/badkey.yaml"
run_lmscal 1 "unknown key in vehicle.yaml" solve --vehicle "$T/badkey.yaml" --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv
expect_err "badkey.yaml:11:1: headnig: unknown key"

sed 's/^edge_a: \[C2, C1\]/edge_a: [C1, C2]/' etc/vehicle.yaml >"$T/reversed.yaml"
run_lmscal 1 "roof roles reversed" solve --vehicle "$T/reversed.yaml" --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv
expect_err "paper_survey.csv:0: roof points: edge_a/edge_b do not run front -> rear"

run_lmscal 1 "unknown scanner" solve --vehicle etc/vehicle.yaml --scanner front \
	--survey $D/paper_survey.csv --points $D/paper_points.csv
expect_err "no scanner 'front' (known: rear, left, right)"

head -n 5 $D/paper_points.csv >"$T/two.csv"
run_lmscal 1 "two common points" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points "$T/two.csv"
expect_err "at least 3 needed"

printf 'id,x,y,z\n201,0,-0.063,0\n202,1,0,0\n203,2,0,0\n204,3,0,0.001\n' >"$T/line.csv"
printf 'id,x,y,z\n201,0,0,0\n202,1,0,0\n203,2,0,0\n204,3,0,0.001\n' >"$T/linets.csv"
grep '^C' $D/paper_survey.csv >>"$T/linets.csv"
run_lmscal 1 "collinear common points" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey "$T/linets.csv" --points "$T/line.csv"
expect_err "nearly collinear"

# A damaged line that still ends like a record is an error ...
head -n 9 $D/paper_spheres.jsonl >"$T/mid.jsonl"
printf '{"event":"sphere",}\n' >>"$T/mid.jsonl"
sed -n 9p $D/paper_spheres.jsonl >>"$T/mid.jsonl"
run_lmscal 1 "unparseable line inside the log" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres "$T/mid.jsonl"
expect_err "mid.jsonl:10: not a JSON object"
# ... a torn write that a restarted daemon fenced off is skipped with a warning.
head -n 9 $D/paper_spheres.jsonl >"$T/fenced.jsonl"
printf '{"event":"sphere",\n' >>"$T/fenced.jsonl"
sed -n '10,$p' $D/paper_spheres.jsonl >>"$T/fenced.jsonl"
run_lmscal 0 "torn line fenced off inside the log" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --spheres "$T/fenced.jsonl"
expect_err "fenced.jsonl:10: torn line (an interrupted write) skipped"

run_lmscal 1 "--points and --spheres together" solve --vehicle etc/vehicle.yaml --scanner rear \
	--survey $D/paper_survey.csv --points $D/paper_points.csv --spheres $D/paper_spheres.jsonl
expect_err "exactly one of --spheres LOG and --points FILE"

run_lmscal 1 "unknown option" solve --vehicle etc/vehicle.yaml --scanner rear --bogus
expect_err "unknown argument '--bogus'"

checks_end
echo "test_solver_cli: all passed"
