#!/usr/bin/env python3
"""netsim.py - simulate a raw total-station survey of a set of points.

Reads the true points (CSV with the header id,x,y,z; metres in the
total-station frame: x north, y east, z up) and writes what a levelled
total station would record from one or more set-ups: horizontal direction
Hz (clockwise from north, relative to the set-up's unknown orientation),
zenith angle V and slope distance SD, in face I and optionally face II, in
repeated rounds.  Standard library only; the same --seed gives the same
files.

Model (the one the network adjustment of lmscal uses):
  instrument centre  = station + (0, 0, hi)
  target centre      = mark + (0, 0, hr) + e,   e ~ N(0, c^2 I)
                       one e per (set-up, point), shared by every face and
                       round of that set-up (target centring, --centring-mm)
  azimuth            = atan2(dy, dx) from the instrument to the target centre
  face I:   Hz = azimuth - omega,        V = zenith angle
  face II:  Hz = azimuth - omega + 200 gon,  V = 400 gon - zenith angle
  each reading then gets N(0, s_hz), N(0, s_v), N(0, a + b*D) noise
  (D the true slope distance) and is rounded to the output's resolution
  (0.00001 gon, 0.00001 m: part of the noise).
omega, the set-up's orientation, is drawn uniformly in [0, 400) gon.

A round is every visible target in face I, then the same targets in
reverse order in face II; --rounds repeats it.

Set-ups:
  --setup ID:X,Y,Z[:HI]   a station at X,Y,Z with instrument height HI
  --setup ID[:HI]         a station on the point ID of the points file
  --auto-setups N         N stations S1..SN around the points, 4-8 m from
                          their centroid, evenly spread in bearing with a
                          random jitter, at the height --station-z
                          (default: the lowest point's z)
  --hi-m HI               instrument height when a set-up gives none (1.550)
  --hr-m HR               reflector height of every target (0)
  --hr-point ID:HR        reflector height of one point (repeatable); a
                          station that is also a target seen from other
                          set-ups gets hr = hi in forced centring
  hi and hr are rounded to millimetres (the resolution of the output).
  A station never observes its own point.

Visibility (default: every set-up sees every point):
  --visible-from ID:P1,P2,...   set-up ID sees exactly these points (the
                                rules below do not apply to it)
  --max-range R                 points further than R m are not seen
  --half-plane M                a set-up sees the points on its side of
                                the line through the centroid of the
                                points, perpendicular to the bearing
                                centroid -> station, and those within M
                                metres beyond it (the common points): one
                                set-up on each side of a van sees its side
                                and the roof between
Gross errors:
  --blunder SETUP,POINT,KIND,SIZE[,N]   add SIZE to the N-th reading (file
                          order, default the first) of POINT from SETUP;
                          KIND hz|v (SIZE in arc seconds) or sd (mm);
                          repeatable
Outputs:
  --gsi FILE         Leica GSI-16 as GeoEasy exports it: per set-up a code
                     block *41NNNN+0...0 42....+<station id> 43..10+<hi mm>,
                     then observation blocks *11NNNN+<target id>
                     21.322+<Hz> 22.322+<V> (0.00001 gon) 31..08+<SD>
                     (0.00001 m) 87..10+<hr mm>; NNNN a running block number
  --csv FILE         polar CSV: setup,id,hz_gon,v_gon,sd_m,hi_m,hr_m
  --truth-out FILE   setup,x,y,z,hi_m,omega_gon of the set-ups used
  --known ID,...     with --known-out FILE: the true coordinates of these
                     points (or stations) as id,x,y,z, a datum for the
                     adjustment

Instrument: --sigma-hz-arcsec (1), --sigma-v-arcsec (1), --sigma-d-mm (1),
--sigma-d-ppm (1.5), --centring-mm (0); --faces 1|2 (2), --rounds K (1).

Example:
  tools/netsim.py points.csv --auto-setups 2 --faces 2 --rounds 2 \\
      --centring-mm 0.5 --seed 7 --gsi net.gsi --truth-out truth.csv
"""

import argparse
import csv
import math
import random
import sys

GON = math.pi / 200.0           # radians per gon
ARCSEC = math.pi / 648000.0     # radians per arc second


class Setup:
    def __init__(self, sid, x, y, z, hi):
        self.id = sid
        self.x, self.y, self.z = x, y, z
        self.hi = hi
        self.omega = 0.0          # orientation, radians
        self.visible = []         # point ids, in observation order


def fail(msg):
    sys.stderr.write("netsim: " + msg + "\n")
    sys.exit(2)


def read_points(path):
    pts = {}
    order = []
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f)
                if r and r[0].strip() and not r[0].lstrip().startswith("#")]
    if not rows:
        fail(path + ": empty")
    head = [h.strip().lower() for h in rows[0]]
    try:
        ci = [head.index(k) for k in ("id", "x", "y", "z")]
    except ValueError:
        fail(path + ": the header must name id,x,y,z")
    for n, r in enumerate(rows[1:], 2):
        try:
            pid = r[ci[0]].strip()
            xyz = tuple(float(r[i]) for i in ci[1:])
        except (IndexError, ValueError):
            fail("%s:%d: bad row" % (path, n))
        if pid in pts:
            fail("%s:%d: point %s given twice" % (path, n, pid))
        pts[pid] = xyz
        order.append(pid)
    return pts, order


def parse_setup(spec, pts, hi_default):
    parts = spec.split(":")
    sid = parts[0].strip()
    if not sid:
        fail("--setup %s: no station id" % spec)
    if len(sid) > 16:
        fail("--setup %s: id longer than 16 characters" % spec)
    coords = None
    hi = hi_default
    rest = parts[1:]
    if len(rest) > 2:
        fail("--setup %s: expected ID:X,Y,Z[:HI] or ID[:HI]" % spec)
    try:
        if rest and "," in rest[0]:
            coords = tuple(float(v) for v in rest[0].split(","))
            if len(coords) != 3:
                raise ValueError
            rest = rest[1:]
        if rest:
            if len(rest) > 1:
                raise ValueError
            hi = float(rest[0])
    except ValueError:
        fail("--setup %s: expected ID:X,Y,Z[:HI] or ID[:HI]" % spec)
    if coords is None:
        if sid not in pts:
            fail("--setup %s: no coordinates and no point %s" % (spec, sid))
        coords = pts[sid]
    return Setup(sid, coords[0], coords[1], coords[2], round(hi, 3))


def auto_setups(n, pts, order, z, hi, rng):
    cx = sum(pts[p][0] for p in order) / len(order)
    cy = sum(pts[p][1] for p in order) / len(order)
    start = rng.uniform(0.0, 2.0 * math.pi)
    out = []
    for k in range(n):
        b = start + 2.0 * math.pi * k / n + rng.uniform(-0.2, 0.2) * math.pi / n
        r = rng.uniform(4.0, 8.0)
        out.append(Setup("S%d" % (k + 1), cx + r * math.cos(b),
                         cy + r * math.sin(b), z, round(hi, 3)))
    return out


def visible_points(st, pts, order, args, explicit):
    if st.id in explicit:
        for p in explicit[st.id]:
            if p not in pts:
                fail("--visible-from %s: no point %s" % (st.id, p))
        cand = list(explicit[st.id])
    else:
        cand = list(order)
    cx = sum(pts[p][0] for p in order) / len(order)
    cy = sum(pts[p][1] for p in order) / len(order)
    ux, uy = st.x - cx, st.y - cy
    un = math.hypot(ux, uy)
    out = []
    for p in cand:
        x, y, z = pts[p]
        if p == st.id or math.hypot(x - st.x, y - st.y) < 0.1:
            continue                    # the station's own mark
        if st.id in explicit:
            out.append(p)
            continue
        if args.max_range is not None:
            d = math.sqrt((x - st.x) ** 2 + (y - st.y) ** 2 + (z - st.z) ** 2)
            if d > args.max_range:
                continue
        if args.half_plane is not None and un > 0:
            if ((x - cx) * ux + (y - cy) * uy) / un < -args.half_plane:
                continue
        out.append(p)
    return out


def gsi_word(wi, info, value):
    """One GSI-16 word: WI, 4 info characters, sign, 16 data characters."""
    if isinstance(value, str):
        sign, data = "+", value
    else:
        sign = "-" if value < 0 else "+"
        data = "%d" % abs(value)
    if len(data) > 16:
        fail("value %s does not fit a GSI-16 word" % data)
    return "%s%s%s%s" % (wi, info, sign, data.rjust(16, "0"))


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Simulate a raw total-station survey (see the header "
                    "of this file).")
    ap.add_argument("points", help="true points, CSV id,x,y,z")
    ap.add_argument("--setup", action="append", default=[],
                    help="ID:X,Y,Z[:HI] or ID[:HI] (a point of the file)")
    ap.add_argument("--auto-setups", type=int, default=0, metavar="N")
    ap.add_argument("--station-z", type=float, default=None)
    ap.add_argument("--hi-m", type=float, default=1.55)
    ap.add_argument("--hr-m", type=float, default=0.0)
    ap.add_argument("--hr-point", action="append", default=[],
                    metavar="ID:HR", help="reflector height of one point")
    ap.add_argument("--faces", type=int, choices=(1, 2), default=2)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--sigma-hz-arcsec", type=float, default=1.0)
    ap.add_argument("--sigma-v-arcsec", type=float, default=1.0)
    ap.add_argument("--sigma-d-mm", type=float, default=1.0)
    ap.add_argument("--sigma-d-ppm", type=float, default=1.5)
    ap.add_argument("--centring-mm", type=float, default=0.0)
    ap.add_argument("--visible-from", action="append", default=[],
                    metavar="ID:P1,P2,...")
    ap.add_argument("--max-range", type=float, default=None, metavar="R")
    ap.add_argument("--half-plane", type=float, default=None, metavar="M")
    ap.add_argument("--blunder", action="append", default=[],
                    metavar="SETUP,POINT,KIND,SIZE[,N]")
    ap.add_argument("--known", default="", metavar="ID,...")
    ap.add_argument("--known-out", metavar="FILE")
    ap.add_argument("--gsi", metavar="FILE")
    ap.add_argument("--csv", metavar="FILE")
    ap.add_argument("--truth-out", metavar="FILE")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)

    if args.rounds < 1:
        fail("--rounds must be at least 1")
    pts, order = read_points(args.points)
    rng = random.Random(args.seed)

    setups = [parse_setup(s, pts, args.hi_m) for s in args.setup]
    if args.auto_setups:
        z = args.station_z
        if z is None:
            z = min(p[2] for p in pts.values())
        setups += auto_setups(args.auto_setups, pts, order, z, args.hi_m, rng)
    if not setups:
        fail("no set-up (--setup or --auto-setups)")
    ids = [s.id for s in setups]
    if len(set(ids)) != len(ids):
        fail("two set-ups share a station id")

    hr = {p: round(args.hr_m, 3) for p in order}
    for spec in args.hr_point:
        try:
            pid, v = spec.rsplit(":", 1)
            hr[pid] = round(float(v), 3)
        except ValueError:
            fail("--hr-point %s: expected ID:HR" % spec)
        if pid not in pts:
            fail("--hr-point %s: no point %s" % (spec, pid))

    explicit = {}
    for spec in args.visible_from:
        sid, _, lst = spec.partition(":")
        explicit[sid] = [p.strip() for p in lst.split(",") if p.strip()]
    for sid in explicit:
        if sid not in ids:
            fail("--visible-from %s: no such set-up" % sid)

    for st in setups:
        st.omega = rng.uniform(0.0, 2.0 * math.pi)
        st.visible = visible_points(st, pts, order, args, explicit)
        if not st.visible:
            fail("set-up %s sees no point" % st.id)

    blunders = {}
    for spec in args.blunder:
        f = spec.split(",")
        if len(f) not in (4, 5) or f[2] not in ("hz", "v", "sd"):
            fail("--blunder %s: expected SETUP,POINT,hz|v|sd,SIZE[,N]" % spec)
        try:
            size = float(f[3])
            nth = int(f[4]) if len(f) == 5 else 1
        except ValueError:
            fail("--blunder %s: bad number" % spec)
        if f[0] not in ids:
            fail("--blunder %s: no set-up %s" % (spec, f[0]))
        key = (f[0], f[1], nth)
        blunders.setdefault(key, []).append((f[2], size))
    used = set()

    c = args.centring_mm / 1000.0
    rows = []       # (setup, target, hz_gon, v_gon, sd_m, hi, hr)
    for st in setups:
        ox, oy, oz = st.x, st.y, st.z + st.hi
        centre = {}
        for p in st.visible:
            x, y, z = pts[p]
            e = (rng.gauss(0.0, c), rng.gauss(0.0, c), rng.gauss(0.0, c)) \
                if c > 0 else (0.0, 0.0, 0.0)
            centre[p] = (x + e[0], y + e[1], z + hr[p] + e[2])
        seq = []
        for _ in range(args.rounds):
            seq += [(p, 1) for p in st.visible]
            if args.faces == 2:
                seq += [(p, 2) for p in reversed(st.visible)]
        count = {}
        for p, face in seq:
            tx, ty, tz = centre[p]
            dx, dy, dz = tx - ox, ty - oy, tz - oz
            h = math.hypot(dx, dy)
            d = math.sqrt(h * h + dz * dz)
            az = math.atan2(dy, dx)
            zen = math.atan2(h, dz)
            hz = az - st.omega + rng.gauss(0.0, args.sigma_hz_arcsec * ARCSEC)
            v = zen + rng.gauss(0.0, args.sigma_v_arcsec * ARCSEC)
            sd_sigma = (args.sigma_d_mm + args.sigma_d_ppm * d / 1000.0) / 1000.0
            sd = d + rng.gauss(0.0, sd_sigma)
            if face == 2:
                hz += math.pi
                v = 2.0 * math.pi - v
            count[p] = count.get(p, 0) + 1
            for kind, size in blunders.get((st.id, p, count[p]), []):
                if kind == "hz":
                    hz += size * ARCSEC
                elif kind == "v":
                    v += size * ARCSEC
                else:
                    sd += size / 1000.0
                used.add((st.id, p, count[p]))
            hz_u = round((hz / GON) % 400.0 * 1e5)
            if hz_u >= 40000000:
                hz_u -= 40000000
            v_u = round(v / GON * 1e5)
            sd_u = round(sd * 1e5)
            rows.append((st, p, hz_u, v_u, sd_u, hr[p]))
    for key in blunders:
        if key not in used:
            fail("--blunder: set-up %s has no reading %d of point %s"
                 % (key[0], key[2], key[1]))

    if args.gsi:
        with open(args.gsi, "w", newline="\n") as f:
            block = 0
            last = None
            for st, p, hz_u, v_u, sd_u, hrp in rows:
                if st is not last:
                    block += 1
                    f.write("*" + " ".join([
                        gsi_word("41", "%04d" % (block % 10000), "0"),
                        gsi_word("42", "....", st.id),
                        gsi_word("43", "..10", round(st.hi * 1000))]) + " \n")
                    last = st
                if len(p) > 16:
                    fail("point id %s longer than 16 characters" % p)
                block += 1
                f.write("*" + " ".join([
                    gsi_word("11", "%04d" % (block % 10000), p),
                    gsi_word("21", ".322", hz_u),
                    gsi_word("22", ".322", v_u),
                    gsi_word("31", "..08", sd_u),
                    gsi_word("87", "..10", round(hrp * 1000))]) + " \n")
    if args.csv:
        with open(args.csv, "w", newline="\n") as f:
            f.write("setup,id,hz_gon,v_gon,sd_m,hi_m,hr_m\n")
            for st, p, hz_u, v_u, sd_u, hrp in rows:
                f.write("%s,%s,%d.%05d,%d.%05d,%d.%05d,%.3f,%.3f\n" % (
                    st.id, p, hz_u // 100000, hz_u % 100000,
                    v_u // 100000, v_u % 100000,
                    sd_u // 100000, sd_u % 100000, st.hi, hrp))
    if args.truth_out:
        with open(args.truth_out, "w", newline="\n") as f:
            f.write("setup,x,y,z,hi_m,omega_gon\n")
            for st in setups:
                f.write("%s,%.6f,%.6f,%.6f,%.3f,%.9f\n" % (
                    st.id, st.x, st.y, st.z, st.hi, st.omega / GON))
    known = [k.strip() for k in args.known.split(",") if k.strip()]
    if known:
        if not args.known_out:
            fail("--known needs --known-out FILE")
        stations = {s.id: (s.x, s.y, s.z) for s in setups}
        with open(args.known_out, "w", newline="\n") as f:
            f.write("id,x,y,z\n")
            for k in known:
                xyz = pts.get(k, stations.get(k))
                if xyz is None:
                    fail("--known: no point %s" % k)
                f.write("%s,%.6f,%.6f,%.6f\n" % ((k,) + tuple(xyz)))
    if not (args.gsi or args.csv):
        sys.stderr.write("netsim: no --gsi or --csv: nothing written but "
                         "the truth\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
