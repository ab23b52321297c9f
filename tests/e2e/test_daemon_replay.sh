#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_replay.sh — `lmscald --replay`: the real recordings give
# their documented figures (captures/README.md), a simulated capture with
# spheres gives its fixes, and a capture with faults its gaps.
set -u
. tests/e2e/daemon_common.sh

write_config "$T/cfg.yaml" 2112 >/dev/null
replay() { # FILE [ARGS]: summary line on stdout of the daemon
	f=$1; shift
	rm -f "$T/replay.jsonl"
	timeout 60 "$LMSCALD" -c "$T/cfg.yaml" -o "$T/replay.jsonl" --replay "$f" "$@" 2> "$T/daemon.err"
}

s=$(replay "$CAPTURES/lms511-20210302-device.bin") || fail "replay of the LMS511 recording: exit $?"
[ "$s" = '{"frames":228,"bad_frames":0,"scans":174,"gaps":0,"fixes":0}' ] ||
	fail "LMS511 recording: $s"
ok "LMS511 recording: $s"
has '"event":"start"' "$T/replay.jsonl" || fail "no start record"

s=$(replay "$CAPTURES/tim7xx-device.bin" --scanner rear) || fail "replay of the TiM recording: exit $?"
case "$s" in
	'{"frames":16,"bad_frames":0,"scans":16,"gaps":0,"fixes":'*) ok "TiM recording: $s" ;;
	*) fail "TiM recording: $s" ;;
esac

# unknown scanner, missing file
replay "$CAPTURES/tim7xx-device.bin" --scanner nosuch >/dev/null && fail "--scanner nosuch accepted"
replay "$T/none.bin" >/dev/null && fail "missing replay file accepted"
ok "bad replay arguments refused"

# A simulated capture: 250 scans = 10 s; S1 leaves at 6 s, S2 stays.
write_scene 6
timeout 60 "$SIM" --scene "$T/scene.yaml" --capture "$T/sim.bin" --scans 250 2> "$T/sim.err" ||
	fail "simulator capture: $(cat "$T/sim.err")"
s=$(replay "$T/sim.bin") || fail "replay of the simulated capture: exit $?"
case "$s" in
	*'"bad_frames":0,"scans":250,"gaps":0,"fixes":2}') ok "simulated capture: $s" ;;
	*) fail "simulated capture: $s" ;;
esac
[ "$(count '"state":"locked"' "$T/replay.jsonl")" -eq 2 ] || fail "want 2 locked records"
[ "$(count '"state":"final"' "$T/replay.jsonl")" -eq 2 ] || fail "want 2 final records"
has '"state":"final".*"end":"absent"' "$T/replay.jsonl" ||
	has '"end":"absent"' "$T/replay.jsonl" || fail "S1 did not end as absent"
# S1 at x -1.5, z -2.5 m; S2 at x 1.5, z -2.0 m (scanner frame = vehicle frame)
awk -F'"x":' '/"state":"final"/ { split($2, a, ","); x = a[1] + 0;
	split($0, b, "\"z\":"); split(b[2], c, ","); z = c[1] + 0;
	if (!((x > -1.515 && x < -1.485 && z > -2.515 && z < -2.485) ||
	      (x > 1.485 && x < 1.515 && z > -2.015 && z < -1.985))) { print "bad fix " x " " z; exit 1 } }' \
	"$T/replay.jsonl" || fail "a fix is not at a sphere"
ok "fixes at the spheres"

# replaying again into the same log continues the ids
replay "$T/sim.bin" >/dev/null || fail "second replay"
cp "$T/replay.jsonl" "$T/first.jsonl"
timeout 60 "$LMSCALD" -c "$T/cfg.yaml" -o "$T/replay.jsonl" --replay "$T/sim.bin" >/dev/null 2>&1 || fail "third replay"
ids=$(sed -n 's/.*"state":"final".*"id":\([0-9]*\).*/\1/p; s/.*"id":\([0-9]*\),"state":"final".*/\1/p' "$T/replay.jsonl" | sort -n | uniq | tr '\n' ' ')
[ "$ids" = "1 2 3 4 " ] || fail "ids over two replays into one log: '$ids', want 1 2 3 4"
ok "ids continue across runs: $ids"

# Faults in the capture: duplicates, skipped scans, garbage, bad XOR.
timeout 60 "$SIM" --scene "$T/scene.yaml" --capture "$T/faults.bin" --scans 500 --seed 3 \
	--faults dup=0.05,skip=0.05,garbage=0.05,badcrc=0.02 2> "$T/sim.err" || fail "faulty capture: $(cat "$T/sim.err")"
s=$(replay "$T/faults.bin") || fail "replay of the faulty capture: exit $?"
gaps=$(printf '%s' "$s" | sed -n 's/.*"gaps":\([0-9]*\).*/\1/p')
bad=$(printf '%s' "$s" | sed -n 's/.*"bad_frames":\([0-9]*\).*/\1/p')
scans=$(printf '%s' "$s" | sed -n 's/.*"scans":\([0-9]*\).*/\1/p')
[ "$gaps" -gt 0 ] && [ "$bad" -gt 0 ] || fail "faulty capture: $s"
# each skipped or corrupted scan is missing from the count, duplicates are not counted twice
[ "$scans" -lt 500 ] && [ "$scans" -gt 400 ] || fail "faulty capture scans: $s"
has '"event":"gap"' "$T/replay.jsonl" || fail "no gap records"
ok "faulty capture: $s"
echo PASS
