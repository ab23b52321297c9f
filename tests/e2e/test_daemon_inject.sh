#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_inject.sh — real rooms through the whole daemon: the LMS511
# recording looped to 28 s (4 passes) alone gives no fix at all; with a
# reference sphere put into it 2 m away, placed 1 s after the stream
# starts (bench_inject, tests/support/sim_inject.c), `lmscald --replay` locks
# exactly that one sphere, within 1.5 mm in x and z and 5 mm in y, and
# logs the measured range noise.
set -u
. tests/e2e/daemon_common.sh

INJECT=$BUILDDIR/bench/bench_inject
# the tool is a bench binary, which `make test` does not build by itself
[ -x "$INJECT" ] || ${MAKE:-make} --no-print-directory -s BUILDDIR="$BUILDDIR" "$INJECT" >/dev/null ||
	fail "$INJECT could not be built"

write_config "$T/cfg.yaml" 2112 >/dev/null
replay() {
	rm -f "$T/replay.jsonl"
	timeout 120 "$LMSCALD" -c "$T/cfg.yaml" -o "$T/replay.jsonl" --replay "$1" 2> "$T/daemon.err"
}
REC=$CAPTURES/lms511-20210302-device.bin

"$INJECT" "$REC" "$T/room.bin" --loops 4 > "$T/inject.out" || fail "bench_inject (room only)"
s=$(replay "$T/room.bin") || fail "replay of the looped room: exit $?"
[ "$s" = '{"frames":750,"bad_frames":0,"scans":696,"gaps":0,"fixes":0}' ] || fail "looped room: $s"
[ "$(count '"event":"sphere"' "$T/replay.jsonl")" -eq 0 ] || fail "a sphere record in the empty room"
ok "the room alone, 696 scans (27.8 s): $s"

# telegram 150°, 2 m: (x, z) = 2·(cos 30°, −sin 30°); S = 30 mm on +y
"$INJECT" "$REC" "$T/sphere.bin" --loops 4 --sigma-mm 3.6 --seed 5 \
	--sphere 1.7320508,0.03,-1.0,1.0 > "$T/inject.out" || fail "bench_inject (sphere)"
s=$(replay "$T/sphere.bin") || fail "replay with the sphere: exit $?"
case "$s" in
	*'"scans":696,"gaps":0,"fixes":1}') ok "room with a sphere: $s" ;;
	*) fail "room with a sphere: $s" ;;
esac
[ "$(count '"state":"locked"' "$T/replay.jsonl")" -eq 1 ] || fail "want exactly one locked record"
grep '"state":"final"' "$T/replay.jsonl" | awk '{
	split($0, a, "\"x\":"); x = a[2] + 0; split($0, b, "\"y\":"); y = b[2] + 0;
	split($0, c, "\"z\":"); z = c[2] + 0;
	if (x < 1.7305 || x > 1.7336 || y < 0.025 || y > 0.035 || z < -1.0015 || z > -0.9985) {
		print "fix at " x " " y " " z; exit 1 } }' || fail "the fix is not at the sphere"
grep '"state":"final"' "$T/replay.jsonl" | grep -q '"sigma_range":0\.00[34]' ||
	fail "no measured range noise of 3–5 mm in the fix"
grep '"state":"final"' "$T/replay.jsonl" | grep -q '"standing"' && fail "a placed sphere reported as standing"
ok "one fix at the sphere, range noise measured"
