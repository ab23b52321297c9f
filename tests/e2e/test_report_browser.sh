#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# sanitized: no — runs lmscal alone, which make check leaves unsanitized (make check-solver sanitizes it)
# test_report_browser.sh — the solve report in a real browser: headless
# Chromium loads the page (a copy with a small script appended; the report
# itself has none), and the script measures every drawing's label boxes as
# rendered.  Passes when the page renders (title, the drawings, labels with
# a size) and no two labels of one drawing intersect.  The reports: the
# paper's van from its sphere log, the same with a flagged result, and the
# demo's report when `make demo` has left its inputs in BUILDDIR/demo.
# Skips with a message when Chromium (Debian package `chromium`) is absent.
# Only file:// URLs; no network; every step bounded by timeout.
BUILDDIR=${BUILDDIR:-build}
LMSCAL=${LMSCAL_SOLVER:-$BUILDDIR/lmscal}
DATA=tests/data/solver
fail() { echo "FAIL: $*"; exit 1; }
ok() { echo "ok: $*"; }
[ -x "$LMSCAL" ] || fail "$LMSCAL not built"
CHROMIUM=""
for c in chromium chromium-browser; do
	command -v "$c" >/dev/null 2>&1 && { CHROMIUM=$c; break; }
done
if [ -z "$CHROMIUM" ]; then
	echo "SKIP: chromium not installed (Debian package chromium)"
	exit 77
fi
T=$(mktemp -d /tmp/lmscal-browser-e2e.XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
trap 'exit 1' INT TERM

# Appended before </body>: per <svg>, the rendered box of every label
# (class "lbl") and every pair that intersects; the verdict as JSON in a
# <pre id="label-check"> that --dump-dom prints.
cat >"$T/check.js" <<'EOF'
<script>
(function () {
	var out = {svgs: 0, labels: 0, empty: 0, overlaps: [], h1: "", fonts: 0};
	var h1 = document.querySelector("h1");
	out.h1 = h1 ? h1.textContent : "";
	var svgs = document.querySelectorAll("svg");
	out.svgs = svgs.length;
	for (var s = 0; s < svgs.length; s++) {
		var ts = svgs[s].querySelectorAll("text.lbl"), boxes = [];
		for (var i = 0; i < ts.length; i++) {
			var b = ts[i].getBBox();
			if (!(b.width > 0 && b.height > 0)) out.empty++;
			// The placement pass assumes at most 7 px per character.
			var n = Array.from(ts[i].textContent).length;
			if (n > 0) out.px_per_char = Math.max(out.px_per_char || 0, b.width / n);
			out.excess = Math.max(out.excess || -1e9, b.width - (7.0 * n + 2));
			out.hexcess = Math.max(out.hexcess || -1e9, b.height - 15);
			boxes.push({x0: b.x, y0: b.y, x1: b.x + b.width, y1: b.y + b.height, t: ts[i].textContent});
			out.labels++;
		}
		for (var a = 0; a < boxes.length; a++)
			for (var c = a + 1; c < boxes.length; c++) {
				var p = boxes[a], q = boxes[c];
				if (p.x0 < q.x1 && q.x0 < p.x1 && p.y0 < q.y1 && q.y0 < p.y1)
					out.overlaps.push("svg " + s + ": '" + p.t + "' / '" + q.t + "'");
			}
	}
	var pre = document.createElement("pre");
	pre.id = "label-check";
	pre.textContent = JSON.stringify(out);
	document.body.appendChild(pre);
})();
</script>
EOF

check_page() {
	name=$1; page=$2
	# The report ends with </body></html> lines: the script goes before them.
	grep -v '^</body>$' "$page" | grep -v '^</html>$' >"$T/$name.2.html"
	cat "$T/check.js" >>"$T/$name.2.html"
	printf '</body>\n</html>\n' >>"$T/$name.2.html"
	rm -rf "$T/profile"
	mkdir "$T/profile"
	timeout 90 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
		--disable-background-networking --disable-component-update --disable-sync \
		--user-data-dir="$T/profile" --dump-dom "file://$T/$name.2.html" >"$T/$name.dom" 2>"$T/$name.err" ||
		fail "$name: chromium exit $?: $(tail -3 "$T/$name.err")"
	res=$(sed -n 's/.*<pre id="label-check">\(.*\)<\/pre>.*/\1/p' "$T/$name.dom" | sed 's/&quot;/"/g; s/&amp;/\&/g; s/&lt;/</g; s/&gt;/>/g')
	[ -n "$res" ] || fail "$name: the page did not run the check (not rendered?)"
	printf '%s\n' "$res" | python3 -c '
import json, sys
r = json.load(sys.stdin)
name = sys.argv[1]
print("%s: %d drawings, %d labels, %d overlapping pairs, widest %.2f px per character; rendered minus assumed box: width %+.1f px, height %+.1f px" %
      (name, r["svgs"], r["labels"], len(r["overlaps"]), r.get("px_per_char", 0), r.get("excess", 0), r.get("hexcess", 0)))
for o in r["overlaps"]:
	print("  overlap:", o)
ok = r["h1"].startswith("Extrinsic calibration") and r["svgs"] >= 2 and r["labels"] >= 16 \
	and r["empty"] == 0 and not r["overlaps"]
sys.exit(0 if ok else 1)
' "$name" || fail "$name: rendered labels overlap or the page is incomplete"
	ok "$name renders, no two labels overlap"
}

timeout 30 "$LMSCAL" solve --vehicle etc/vehicle.yaml --scanner rear --survey $DATA/paper_survey.csv \
	--spheres $DATA/paper_spheres.jsonl --report "$T/paper.html" >/dev/null 2>"$T/solve.err" ||
	fail "solve exit $?: $(cat "$T/solve.err")"
check_page paper "$T/paper.html"

# Flagged (outside a moved window): the same drawings, longer check texts.
sed 's/x_m: \[2.488, 0.03\]/x_m: [2.40, 0.01]/' etc/vehicle.yaml >"$T/off.yaml"
timeout 30 "$LMSCAL" solve --vehicle "$T/off.yaml" --scanner rear --survey $DATA/paper_survey.csv \
	--spheres $DATA/paper_spheres.jsonl --report "$T/flagged.html" >/dev/null 2>&1
[ $? -eq 3 ] || fail "moved window: solve did not exit 3"
check_page flagged "$T/flagged.html"

# The demo's inputs, when `make demo` left them, solved again by this binary
# into the demo's report (with the ground profile of its recording).
D=$BUILDDIR/demo
if [ -f "$D/survey.csv" ] && [ -f "$D/results.jsonl" ] && [ -f "$D/rear.bin" ]; then
	timeout 60 "$LMSCAL" solve --vehicle etc/demo/vehicle.yaml --scanner rear --survey "$D/survey.csv" \
		--spheres "$D/results.jsonl" --report "$T/demo.html" --recording "$D/rear.bin" >/dev/null 2>"$T/demo.err" ||
		fail "demo solve exit $?: $(cat "$T/demo.err")"
	check_page demo "$T/demo.html"
else
	echo "note: no demo inputs in $D (make demo leaves them): the demo's report is not checked"
fi
echo "PASS: test_report_browser.sh"
