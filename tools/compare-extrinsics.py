#!/usr/bin/env python3
"""Compares the solver's extrinsics (lmscal solve --json) with a scene's truth.

Prints the recovered parameters next to the truth with the difference and the
reported standard deviation, and exits 0 only when every difference is within
K reported sigmas (plus a floor for the rounding of the log and survey files).
Angles are compared wrapped to (-180, 180].

usage: compare-extrinsics.py SOLVE.json TRUTH.json [--k 4] [--floor-mm 0.5] [--floor-deg 0.005]
"""
import json
import sys


def wrap180(d):
    d = (d + 180.0) % 360.0 - 180.0
    return 180.0 if d == -180.0 else d


def main(argv):
    args, opts, rest = [], {}, list(argv[1:])
    while rest:
        a = rest.pop(0)
        if a.startswith("--") and rest:
            opts[a] = rest.pop(0)
        else:
            args.append(a)
    k = float(opts.get("--k", 4))
    floor_m = float(opts.get("--floor-mm", 0.5)) / 1000.0
    floor_deg = float(opts.get("--floor-deg", 0.005))
    if len(args) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        with open(args[0]) as f:
            solved = json.load(f)
        with open(args[1]) as f:
            truth = json.load(f)
        ext = solved["extrinsics"]
        sig = ext["sigma"]
    except (OSError, ValueError, KeyError) as e:
        print(f"compare: cannot read the inputs: {e}", file=sys.stderr)
        return 2
    ok = True
    print(f"{'':6} {'recovered':>12} {'truth':>12} {'difference':>12} {'sigma':>10}  verdict")
    for key, unit in (("x", "m"), ("y", "m"), ("z", "m"),
                      ("alpha", "deg"), ("beta", "deg"), ("gamma", "deg")):
        got, want, s = float(ext[key]), float(truth[key]), float(sig[key])
        if unit == "m":
            diff = got - want
            tol = k * s + floor_m
            shown = (f"{got:12.4f} {want:12.4f} {diff * 1000:9.2f} mm "
                     f"{s * 1000:7.2f} mm")
        else:
            diff = wrap180(got - want)
            tol = k * s + floor_deg
            shown = (f"{got:12.4f} {want:12.4f} {diff:8.4f} deg "
                     f"{s:6.4f} deg")
        good = abs(diff) <= tol
        ok = ok and good
        print(f"{key:6} {shown}  {'ok' if good else 'OUT OF TOLERANCE'}")
    print(f"tolerance: |difference| <= {k:g} sigma + floor"
          f" ({floor_m * 1000:g} mm, {floor_deg:g} deg)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
