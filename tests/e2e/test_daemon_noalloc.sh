#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_noalloc.sh — "no heap allocation per scan" (docs/design.md
# targets), counted rather than timed: valgrind's heap summary of
# `lmscald --replay` is the same for 100 and for 1000 simulated scans with
# three spheres, and memcheck finds no error.  Skipped without valgrind.
set -u
. tests/e2e/daemon_common.sh
need_cmd valgrind
case "$BUILDDIR" in *san*) skip_optional "sanitizer build (valgrind cannot run it)" ;; esac

# the shared scene; S3 leaves at 2 s, so a track also ends during the run
scene "$T/scene.yaml" S3.leave_s=2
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
