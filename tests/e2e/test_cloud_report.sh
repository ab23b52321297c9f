#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_cloud_report.sh — the fused ground profile pages end to end: the
# three simulated scanners of one parked van (tests/data/scenes/ground_*.yaml)
# through `lmscal ground --report`, with the true extrinsics and with one
# scanner 10 mm high and rolled 0.5°, and one recording through
# `lmscal solve --report --recording`.  The pages must be well formed (tags
# balance), name every scanner with the height and tilt `--json` printed
# (rounded as on the page), hold one point group of at most 2000 points per
# scanner, and mark the perturbed scanner flagged.  Bad input exits 1 and
# leaves no page.  No network; commands bounded by timeout; the temp dir
# goes in the EXIT trap.  Needs python3 for the HTML checks.
. tests/e2e/lib.sh
need_built "$LMSCAL" "$SIM"
command -v python3 > /dev/null || fail "python3 not found"

for n in rear left right; do
	timeout 60 "$SIM" --scene "$SCENES/ground_$n.yaml" --capture "$T/$n.bin" --scans 30 --seed 11 \
		2> "$T/err" || fail "capture $n"
	timeout 10 "$SIM" --scene "$SCENES/ground_$n.yaml" --truth | sed 's/[{}"]//g; s/[a-z]*://g' \
		> "$T/$n.pose" || fail "truth $n"
done
RECS="rear=$T/rear.bin left=$T/left.bin right=$T/right.bin"

# check_page HTML JSON FLAGGED... : python checks the page against the
# --json output; FLAGGED names the scanners that must be marked flagged.
check_page() {
	python3 - "$@" <<'PY'
import json, sys
from html.parser import HTMLParser
html_path, json_path, flagged = sys.argv[1], sys.argv[2], set(sys.argv[3:])
h = open(html_path, encoding="utf-8").read()
j = json.load(open(json_path))
errs = []
VOID = {"meta", "br", "hr", "img", "input", "link"}

class Check(HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack, self.rows, self.row, self.cells, self.cell = [], {}, None, [], None
        self.groups, self.paths, self.group = {}, {}, None
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag not in VOID:
            self.stack.append(tag)
        if tag == "tr" and "data-verdict" in a:
            self.row, self.cells = a["data-scanner"], []
            self.rows[self.row] = {"verdict": a["data-verdict"], "cells": self.cells}
        if tag == "td" and self.row is not None:
            self.cell = ""
        if tag == "g" and a.get("class") == "ground-scanner":
            self.group = a["data-scanner"]
            self.groups[self.group] = self.groups.get(self.group, 0) + 1
        if tag == "path" and a.get("class") == "ground-points":
            self.paths.setdefault(self.group, []).append(a["d"].count("M"))
    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.handle_endtag(tag)
    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            errs.append("</%s> closes <%s>" % (tag, self.stack[-1] if self.stack else ""))
            return
        self.stack.pop()
        if tag == "td" and self.cell is not None:
            self.cells.append(self.cell.strip())
            self.cell = None
        if tag == "tr":
            self.row = None
        if tag == "g":
            self.group = None
    def handle_data(self, d):
        if self.cell is not None:
            self.cell += d

p = Check()
p.feed(h)
p.close()
if p.stack:
    errs.append("never closed: " + ",".join(p.stack))
for s in j["scanners"]:
    n = s["name"]
    r = p.rows.get(n)
    if r is None:
        errs.append(n + ": no verdict row")
        continue
    c = r["cells"]
    # scanner, points, height, tilt, rms, limit h, limit tilt, reference, verdict
    if c[0] != n:
        errs.append(n + ": row names " + c[0])
    if c[1] != str(s["ground_points"]):
        errs.append("%s: points %s, json %d" % (n, c[1], s["ground_points"]))
    if c[2] != "%.2f" % s["height_offset_mm"]:
        errs.append("%s: height %s, json %.2f" % (n, c[2], s["height_offset_mm"]))
    if c[3] != "%.3f" % s["tilt_deg"]:
        errs.append("%s: tilt %s, json %.3f" % (n, c[3], s["tilt_deg"]))
    want = "flagged" if n in flagged else "ok"
    if r["verdict"] != want or c[-1] != ("FLAGGED" if n in flagged else "ok"):
        errs.append("%s: verdict %s / %s, want %s" % (n, r["verdict"], c[-1], want))
    if s["ok"] == (n in flagged):
        errs.append("%s: --json ok=%s disagrees with the expected verdict" % (n, s["ok"]))
    if p.groups.get(n) != 1 or len(p.paths.get(n, [])) != 1:
        errs.append("%s: %s point groups, %s paths, want 1" % (n, p.groups.get(n), p.paths.get(n)))
    elif not 500 <= p.paths[n][0] <= 2000:
        errs.append("%s: %d points drawn, want 500..2000" % (n, p.paths[n][0]))
if len(p.groups) != len(j["scanners"]):
    errs.append("point groups for %s" % sorted(p.groups))
banner = ("FLAGGED: " + ", ".join(s["name"] for s in j["scanners"] if s["name"] in flagged)) if flagged \
    else "all scanners agree"
if banner not in h:
    errs.append("banner '%s' missing" % banner)
for e in errs:
    print("  " + e)
sys.exit(1 if errs else 0)
PY
}

# ---- truth ------------------------------------------------------------------
POSES="--pose rear=$(cat "$T/rear.pose") --pose left=$(cat "$T/left.pose") --pose right=$(cat "$T/right.pose")"
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --report "$T/truth.html" $POSES $RECS > "$T/truth.json" 2> "$T/err"
rc=$?
[ $rc -eq 0 ] || fail "truth: exit $rc, want 0"
[ -s "$T/truth.html" ] || fail "truth: no page"
check_page "$T/truth.html" "$T/truth.json" || fail "truth: page does not match --json"
grep -q 'FLAGGED' "$T/truth.html" && fail "truth: page says FLAGGED"
ok "true extrinsics: page well formed, 3 point groups, figures as --json, nobody flagged"

# ---- left 10 mm high and rolled 0.5° in its scan plane -----------------------
bad=$(awk -F, '{ printf "%s,%s,%.6f,%s,%.6f,%s\n", $1, $2, $3 + 0.010, $4, $5 + 0.5, $6 }' "$T/left.pose")
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --json --report "$T/bad.html" --pose rear="$(cat "$T/rear.pose")" \
	--pose left="$bad" --pose right="$(cat "$T/right.pose")" $RECS > "$T/bad.json" 2> "$T/err"
rc=$?
[ $rc -eq 3 ] || fail "perturbed: exit $rc, want 3"
[ -s "$T/bad.html" ] || fail "perturbed: no page (a flagged check must still write it)"
check_page "$T/bad.html" "$T/bad.json" left || fail "perturbed: page wrong"
grep -q 'left — FLAGGED' "$T/bad.html" || fail "perturbed: the profile strip does not say flagged"
ok "left perturbed: exit 3, page marks left flagged, the others ok"

# ---- solve --report --recording ------------------------------------------------
D=tests/data/solver
SOLVE="solve --vehicle etc/vehicle.yaml --scanner rear --survey $D/paper_survey.csv --points $D/paper_points.csv"
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" $SOLVE --report "$T/solve.html" --recording "$T/rear.bin" > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 0 ] || fail "solve --recording: exit $rc, want 0"
python3 - "$T/solve.html" <<'PY' || fail "solve --recording: page wrong"
import sys
from html.parser import HTMLParser
h = open(sys.argv[1], encoding="utf-8").read()
VOID = {"meta", "br", "hr", "img", "input", "link"}
stack, errs, paths = [], [], []
class P(HTMLParser):
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "path" and a.get("class") == "ground-points":
            paths.append(a["d"].count("M"))
        if tag not in VOID:
            stack.append(tag)
    def handle_startendtag(self, tag, attrs):
        a = dict(attrs)
        if tag == "path" and a.get("class") == "ground-points":
            paths.append(a["d"].count("M"))
    def handle_endtag(self, tag):
        if not stack or stack[-1] != tag:
            errs.append("</%s> closes <%s>" % (tag, stack[-1] if stack else ""))
        else:
            stack.pop()
P().feed(h)
if stack: errs.append("never closed: " + ",".join(stack))
if len(paths) != 1 or not 500 <= paths[0] <= 2000: errs.append("point paths %s" % paths)
for w in ("Extrinsic calibration of scanner rear", "Ground profile (recording)", 'data-scanner="rear"'):
    if w not in h: errs.append("missing " + w)
for e in errs: print("  " + e)
sys.exit(1 if errs else 0)
PY
ok "solve --report --recording: the solve page with rear's ground profile"

# ---- bad input: exit 1, no page ----------------------------------------------
# shellcheck disable=SC2086
timeout 20 "$LMSCAL" $SOLVE --recording "$T/rear.bin" > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "--recording without --report: want exit 1"
grep -q -- "--report" "$T/err" || fail "--recording without --report: message does not say --report"
# shellcheck disable=SC2086
timeout 20 "$LMSCAL" $SOLVE --report "$T/nope.html" --recording "$T/nope.bin" > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "missing recording: want exit 1"
grep -q "nope.bin" "$T/err" || fail "missing recording not named"
[ -e "$T/nope.html" ] && fail "missing recording: a page was written"
head -c 20000 /dev/urandom > "$T/junk.bin"
# shellcheck disable=SC2086
timeout 20 "$LMSCAL" $SOLVE --report "$T/junk.html" --recording "$T/junk.bin" > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "junk recording: want exit 1"
grep -q "junk.bin" "$T/err" || fail "junk recording not named"
[ -e "$T/junk.html" ] && fail "junk recording: a page was written"
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" ground --report "$T/no/such/dir/g.html" $POSES $RECS > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "unwritable report: want exit 1"
grep -q "no/such/dir/g.html" "$T/err" || fail "unwritable report not named"
# shellcheck disable=SC2086
timeout 20 "$LMSCAL" ground $POSES $RECS --report > "$T/out" 2> "$T/err"
[ $? -eq 1 ] || fail "--report without a value: want exit 1"
ok "bad input: exit 1, the file named, no page left"
exit 0
