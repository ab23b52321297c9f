#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# test_cloud_ply.sh — `lmscal cloud` end to end with the real binaries:
# the two real recordings convert with point counts equal to their valid
# returns (README of the captures) and exactly sized binary PLY files; three
# simulated scanners of one parked van (tests/data/scenes/ground_*.yaml) with
# their true extrinsics give one cloud whose ground points lie on the true
# ground plane within the simulated noise (RMS < 3 σ_r).  No network; every
# command is bounded by timeout; the temp dir goes in the EXIT trap.
. tests/e2e/lib.sh
need_built "$LMSCAL" "$SIM"

# ply_count FILE: the vertex count from the header.
ply_count() { sed -n '/^element vertex /{s/^element vertex 0*\([0-9]\)/\1/p;q}' "$1"; }
# ply_header_bytes FILE: bytes up to and including "end_header\n".
ply_header_bytes() {
	n=$(grep -a -b -m1 '^end_header$' "$1" | cut -d: -f1)
	echo $((n + 11))
}
# check_ply FILE COUNT: header count and byte size exact.
check_ply() {
	c=$(ply_count "$1")
	[ "$c" = "$2" ] || fail "$1: vertex count $c, want $2"
	h=$(ply_header_bytes "$1")
	size=$(wc -c < "$1")
	[ "$size" -eq $((h + 22 * $2)) ] || fail "$1: $size bytes, want $h + 22 x $2"
	head -c "$h" "$1" | grep -q '^format binary_little_endian 1.0$' || fail "$1: format line"
	props=$(head -c "$h" "$1" | sed -n 's/^property //p' | tr '\n' ';')
	[ "$props" = "float x;float y;float z;float intensity;uchar scanner;uint scan;uchar echo;" ] ||
		fail "$1: properties '$props'"
}

# ---- the real recordings -------------------------------------------------
timeout 60 "$LMSCAL" cloud --out "$T/lms.ply" --pose rear=2.4884,0,-0.6819,358.4226,0.5101,268.7934 \
	rear="$CAPTURES/lms511-20210302-device.bin" > "$T/out" 2> "$T/err" || fail "cloud of the LMS511 recording"
check_ply "$T/lms.ply" 198519
grep -q '"points":198519' "$T/out" || fail "summary line: $(cat "$T/out")"
grep -q '"scans":174' "$T/out" || fail "summary scans: $(cat "$T/out")"
ok "LMS511 recording: 174 scans, 198519 points, PLY exact"

timeout 60 "$LMSCAL" cloud --out "$T/tim.ply" --pose tim=0,0,0,0,0,0 \
	tim="$CAPTURES/tim7xx-device.bin" > "$T/out" 2> "$T/err" || fail "cloud of the TiM recording"
check_ply "$T/tim.ply" 12798
ok "TiM recording: 16 scans, 12798 points, PLY exact"

# Bad input: exit 1 and no output file.
if timeout 20 "$LMSCAL" cloud --out "$T/bad.ply" --pose rear=0,0,0,0,0,0 rear="$T/missing.bin" 2> "$T/err"; then
	fail "a missing recording was accepted"
fi
[ ! -e "$T/bad.ply" ] || fail "output left behind after an error"
grep -q "missing.bin" "$T/err" || fail "the error does not name the file"
ok "missing recording: exit 1, file named, no output"

# ---- three simulated scanners, true extrinsics ---------------------------
poses=""
recs=""
origins=""
for n in rear left right; do
	timeout 60 "$SIM" --scene "$SCENES/ground_$n.yaml" --capture "$T/$n.bin" --scans 40 --seed 7 \
		2> "$T/err" || fail "capture $n"
	truth=$(timeout 10 "$SIM" --scene "$SCENES/ground_$n.yaml" --truth) || fail "truth $n"
	p=$(printf '%s\n' "$truth" | sed 's/[{}"]//g; s/[a-z]*://g')
	poses="$poses --pose $n=$p"
	recs="$recs $n=$T/$n.bin"
	origins="$origins $(echo "$p" | cut -d, -f1-3)"
done
# shellcheck disable=SC2086
timeout 60 "$LMSCAL" cloud --out "$T/van.ply" $poses $recs > "$T/out" 2> "$T/err" || fail "cloud of the van"
count=$(ply_count "$T/van.ply")
check_ply "$T/van.ply" "$count"
[ "$count" -gt 100000 ] || fail "only $count points"

# Ground plane of the scenes: point (0, 0, -2.4), normal (0.004, -0.002, 1).
# Points within 0.1 m of it and not within 0.15 m of the wall (y = 8, whose
# foot would otherwise count) are the ground; their RMS distance must be below 3 sigma_r = 21 mm, and
# each scanner must contribute.  Sharper: a range error e along the beam
# direction d moves a point by e*(n.d) off the plane, so the expected RMS is
# sigma_r * sqrt(mean((n.d)^2)) over the scanner's ground points (d from the
# scanner's origin, the pose's translation); measured within 10 % of it.
command -v python3 >/dev/null 2>&1 || fail "python3 is needed to read the PLY back"
h=$(ply_header_bytes "$T/van.ply")
# shellcheck disable=SC2086
timeout 120 python3 - "$T/van.ply" "$h" "$count" $origins > "$T/rms" <<'PY' || fail "PLY read-back: $(cat "$T/rms")"
import math, struct, sys
path, h, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
origins = [[float(v) for v in a.split(",")] for a in sys.argv[4:7]]
nx, ny, nz = 0.004, -0.002, 1.0
k = math.sqrt(nx * nx + ny * ny + nz * nz)
nx, ny, nz = nx / k, ny / k, nz / k
d0 = nz * -2.4
rec = struct.Struct("<ffffBIB")
assert rec.size == 22
ss = [0.0, 0.0, 0.0]
ee = [0.0, 0.0, 0.0]
cnt = [0, 0, 0]
with open(path, "rb") as f:
    f.seek(h)
    data = f.read()
assert len(data) == 22 * n, "size"
for x, y, z, inten, s, scan, echo in rec.iter_unpack(data):
    d = nx * x + ny * y + nz * z - d0
    if abs(d) < 0.1 and abs(y - 8.0) > 0.15:
        ss[s] += d * d
        o = origins[s]
        bx, by, bz = x - o[0], y - o[1], z - o[2]
        nd = (nx * bx + ny * by + nz * bz) / math.sqrt(bx * bx + by * by + bz * bz)
        ee[s] += nd * nd
        cnt[s] += 1
for s in range(3):
    assert cnt[s] > 10000, "scanner %d has %d ground points" % (s, cnt[s])
    print("%d %d %.5f %.5f" % (s, cnt[s], math.sqrt(ss[s] / cnt[s]),
                                0.007 * math.sqrt(ee[s] / cnt[s])))
PY
while read -r s c rms want; do
	awk -v r="$rms" 'BEGIN { exit !(r < 0.021) }' ||
		fail "scanner $s: ground RMS $rms m against the true plane (want < 3 sigma_r = 0.021)"
	awk -v r="$rms" -v w="$want" 'BEGIN { exit !(r > 0.9 * w && r < 1.1 * w) }' ||
		fail "scanner $s: ground RMS $rms m, expected $want m from sigma_r and the incidence"
	echo "   scanner $s: $c ground points, RMS $rms m to the true plane (expected $want)"
done < "$T/rms"
ok "simulated van: ground points on the true plane within the noise"
exit 0
