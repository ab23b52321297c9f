#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# tests/e2e/test_sim_cli.sh — lms511-sim's command line: usage text, exit
# codes and FILE:LINE:COL errors, --capture size and decodability by frame
# count, --survey/--truth output, the "port N" line.  POSIX sh, bounded by
# timeout, loopback only, cleans up after itself.
set -u
. tests/e2e/lib.sh
need_built "$SIM"

# --help lists every fault
timeout 10 "$SIM" --help >"$T/help" || fail "--help exit code"
for f in garbage= badcrc= truncate= split drop= stall= refuse-login sfa= slowstart= dup= skip=; do
	grep -q -- "$f" "$T/help" || fail "--help does not describe $f"
done

# bad scene: exit 2, FILE:LINE:COL message
printf 'scanner:\n  pose: [0, 0, 0, 0, 0, 0]\n  colour: red\n' >"$T/bad.yaml"
timeout 10 "$SIM" --scene "$T/bad.yaml" --truth >/dev/null 2>"$T/err"
rc=$?
[ $rc -eq 2 ] || fail "bad scene: exit $rc, want 2"
grep -q "^$T/bad.yaml:3:3: scanner: unknown key 'colour'" "$T/err" || fail "bad scene message: $(cat "$T/err")"

# bad command lines: exit 2
timeout 10 "$SIM" --truth >/dev/null 2>&1; [ $? -eq 2 ] || fail "missing --scene not rejected"
timeout 10 "$SIM" --scene etc/demo/scene.yaml --faults nosuch=1 >/dev/null 2>"$T/err"
[ $? -eq 2 ] || fail "bad --faults not rejected"
grep -q "unknown fault 'nosuch'" "$T/err" || fail "bad --faults message"
timeout 10 "$SIM" --scene etc/demo/scene.yaml --capture "$T/x.bin" >/dev/null 2>&1
[ $? -eq 2 ] || fail "--capture without --scans not rejected"
timeout 10 "$SIM" --scene etc/demo/scene.yaml --capture "$T/x.bin" --scans 2 --faults drop=1 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--capture with a socket fault not rejected"
timeout 10 "$SIM" --scene etc/demo/scene.yaml --port 70000 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--port 70000 not rejected"

# --capture: 25 scans of 3553 bytes (DIST1 + RSSI1, 1141 points, time block)
timeout 30 "$SIM" --scene etc/demo/scene.yaml --capture "$T/c.bin" --scans 25 2>/dev/null || fail "--capture"
size=$(wc -c <"$T/c.bin" | tr -d ' ')
[ "$size" -eq $((25 * 3553)) ] || fail "capture is $size bytes, want $((25 * 3553))"
# the same seed gives the same bytes, another seed other noise
timeout 30 "$SIM" --scene etc/demo/scene.yaml --capture "$T/c2.bin" --scans 25 2>/dev/null
cmp -s "$T/c.bin" "$T/c2.bin" || fail "capture not reproducible"
timeout 30 "$SIM" --scene etc/demo/scene.yaml --capture "$T/c3.bin" --scans 25 --seed 9 2>/dev/null
cmp -s "$T/c.bin" "$T/c3.bin" && fail "capture does not depend on --seed"
# skip=1 sends nothing at all
timeout 30 "$SIM" --scene etc/demo/scene.yaml --capture "$T/c4.bin" --scans 25 --faults skip=1 2>/dev/null
[ "$(wc -c <"$T/c4.bin" | tr -d ' ')" -eq 0 ] || fail "skip=1 capture not empty"

# --survey: header + C1..C6 + 201 + three spheres; --truth JSON
timeout 10 "$SIM" --scene etc/demo/scene.yaml --survey "$T/s.csv" --truth >"$T/truth" || fail "--survey"
[ "$(head -n 1 "$T/s.csv")" = "id,x,y,z" ] || fail "survey header"
[ "$(wc -l <"$T/s.csv" | tr -d ' ')" -eq 11 ] || fail "survey rows"
for id in C1 C2 C3 C4 C5 C6 201 202 203 204; do
	grep -q "^$id," "$T/s.csv" || fail "survey lacks $id"
done
grep -q '^{"x":2.4884000000,"y":0.0000000000,"z":-0.6819000000,"alpha":358.4226000000,"beta":0.5101000000,"gamma":268.7934000000}$' "$T/truth" \
	|| fail "truth JSON: $(cat "$T/truth")"
timeout 10 "$SIM" --scene tests/data/scenes/flat_ground.yaml --survey "$T/n.csv" 2>"$T/err"
[ $? -eq 2 ] || fail "survey of a scene without roof not rejected"

# --port 0: exactly one line "port N" on stdout, then it runs --duration
spawn timeout 20 "$SIM" --scene etc/demo/scene.yaml --port 0 --duration 1 >"$T/out" 2>/dev/null
wait "$BG_PID"; rc=$?
[ $rc -eq 0 ] || fail "--duration run exit $rc"
[ "$(wc -l <"$T/out" | tr -d ' ')" -eq 1 ] || fail "stdout: $(cat "$T/out")"
grep -Eq '^port [0-9]+$' "$T/out" || fail "port line: $(cat "$T/out")"
echo "test_sim_cli: ok"
