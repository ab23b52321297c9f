#!/bin/sh
# test_daemon_noalloc.sh — "no heap allocation per scan" (DESIGN.md
# targets), counted rather than timed: valgrind's heap summary of
# `lmscald --replay` is the same for 100 and for 1000 simulated scans with
# three spheres, and memcheck finds no error.  Skipped without valgrind.
set -u
. tests/e2e/daemon_common.sh
command -v valgrind >/dev/null 2>&1 || { echo "SKIP: valgrind not installed"; exit 0; }
case "$BUILDDIR" in *san*) echo "SKIP: sanitizer build (valgrind cannot run it)"; exit 0 ;; esac

cat > "$T/scene.yaml" <<EOS
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
spheres:
  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075}
  - {id: S2, centre_m: [0.0, 0.04, -3.0], radius_m: 0.075}
  - {id: S3, centre_m: [1.5, 0.02, -2.0], radius_m: 0.075, leave_s: 2}
planes:
  - {name: ground, point: [0, 0, -4], normal: [0, 0, 1]}
EOS
write_config "$T/cfg.yaml" 2112
allocs() { # SCANS: prints "allocs frees" of a replay under memcheck
	timeout 60 "$SIM" --scene "$T/scene.yaml" --capture "$T/c$1.bin" --scans "$1" 2>/dev/null ||
		fail "capture of $1 scans"
	rm -f "$T/v.jsonl"
	timeout 240 valgrind --error-exitcode=9 "$LMSCALD" -c "$T/cfg.yaml" -o "$T/v.jsonl" \
		--replay "$T/c$1.bin" > "$T/v$1.out" 2> "$T/v$1.err"
	rc=$?
	[ $rc -eq 0 ] || { tail -n 20 "$T/v$1.err"; fail "replay of $1 scans under valgrind: exit $rc"; }
	grep -q '"scans":'"$1"',' "$T/v$1.out" || fail "replay of $1 scans: $(cat "$T/v$1.out")"
	sed -n 's/.*total heap usage: \([0-9,]*\) allocs, \([0-9,]*\) frees.*/\1 \2/p' "$T/v$1.err" | tr -d ,
}
a100=$(allocs 100)
a1000=$(allocs 1000)
[ -n "$a100" ] && [ -n "$a1000" ] || fail "no heap summary from valgrind"
[ "$a100" = "$a1000" ] || fail "heap allocations grow with scans: 100 scans '$a100', 1000 scans '$a1000'"
set -- $a1000
[ "$1" = "$2" ] || fail "allocs $1 != frees $2: a leak"
ok "allocs/frees for 100 and 1000 scans: $a100 / $a1000; memcheck clean"
echo PASS
