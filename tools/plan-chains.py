#!/usr/bin/env python3
"""`lmscal plan` against simulated calibrations through the whole chain.

For each geometry (a set of planned sphere positions) on each scene (the
demo scene, with its road at a given height in the vehicle frame), RUNS
calibrations, each with seeds of its own for the range noise and for the
survey noise:

    lms511-sim --capture   (the scene as the device would stream it, all the
                            spheres in view for the dwell, at ray-casting speed)
    lmscald --replay       (session parser, detector, tracker, results log)
    lms511-sim --survey    (the total station's coordinates at ts_sigma_m, or
                            with --raw-survey its raw readings as GSI-16)
    lmscal solve           (the extrinsics)

and compares the spread of the solved extrinsics with the sigmas `lmscal
plan` predicts for that geometry, dwell and survey.  For n runs the ratio
s/sigma of the sample standard deviation to the true sigma has a chi
distribution with n-1 degrees of freedom; its interval at level P is
sqrt(chi2_{(1-P)/2, n-1}/(n-1)) .. sqrt(chi2_{(1+P)/2, n-1}/(n-1)).  The
pooled ratio of one parameter over several geometries is the root of the
(n-1)-weighted mean of (s/sigma)^2, chi with N-G degrees of freedom.

Geometries (per scene; the recommendations depend on its ground):
    demo   the demo's three spheres (etc/demo/scene.yaml, scanner frame)
    rec    lmscal plan --count 3 --site (ground_z_m of the scene)
    rec4   lmscal plan --count 4 --site
    spread four hand-placed spheres at 1.3 to 3.2 m, two on each side of
           the scanner, at different heights and S
    recK   lmscal plan --count K --site, for each K of --more-counts (2, 5, 6)

usage: plan-chains.py [--builddir DIR] [--lmscal PATH] [--runs N] [--jobs J]
                      [--grounds Z,Z] [--only SCENE:GEOMETRY,...] [--seed N]
                      [--dwell S] [--ts-sigma-mm MM] [--feature-sigma-mm MM]
                      [--jitter-mm MM] [--feature-draw 0|1] [--more-counts K,...]
                      [--level P] [--noiseless 0|1]
                      [--check FAMILY_P] [--workdir DIR] [--raw-survey SETUPS,FACES]

Scenes are named by their road height, g-1.74 and g-2.34 by default
(--grounds).  Runs are independent: run i of the geometry with index g has
the range-noise seed SEED + 100000 g + 2 i and the survey seed one more.
--noiseless 1 (default) also runs each geometry once without range and
survey noise: what error is left is the chain's bias.  --level: of the
printed intervals (0.95).  --ts-sigma-mm: the total station's noise per axis
in the scenes, and ts_sigma_m of a copy of the vehicle file that plan and
solve are given (default: the demo's 1 mm, whose vehicle frame is most of
the translations' sigma; a finer one leaves the spheres' fixes to dominate).
--feature-sigma-mm: feature_sigma_m of that copy (the demo's 1 mm is an
allowance for where the feature mark sits on the housing; the simulator puts
it exactly there, so the spread cannot show that part of the prediction).
--feature-draw 1: each run's survey sees the feature mark off its nominal
place by a normal draw of feature_sigma_m per axis (the vehicle file's, or
--feature-sigma-mm), where the solve keeps the nominal one: the mark as it
sits on one housing, so that the spread holds the part of the prediction
the allowance makes (on the demo's spheres under a raw survey, 40 % of
alpha's variance and 70 % of x's).
--jitter-mm J: each run moves every sphere by up to J mm (uniform) along the
scanner's x and z from its planned place; the beam footprint's error of a
fix depends on where the beams fall on the sphere, fixed for one placement
and random from one to the next: with J about a beam spacing (6 mm at 2 m)
it enters the spread as it enters the fix sigmas.

--raw-survey N,F: the survey as a surveyor takes it, raw readings from N
free set-ups in F faces (lms511-sim --survey-raw, GSI-16): the plan is
given --setups N --faces F (its automatic set-ups at the scene's ground,
the vehicle file's instrument block), the scenes the same set-ups, faces,
rounds and instrument, and the solve adjusts the readings as one network.
The noiseless chain has an exact instrument too.

The last lines give, per geometry, the root mean square error about the
truth (bias and spread) beside the plan's sigma, and how far the worst
angle's lies below that of the demo's spheres on the same scene.

--check P: exit 1 unless every parameter's pooled ratio is inside its
interval at 1-(1-P)/6 and every geometry's ratio inside its interval at
1-(1-P)/(6 G) (Bonferroni: the whole family of checks fails by chance with
probability at most 1-P when the plan is right), and no run is lost.
Without it, the exit status is 1 only when a chain breaks.
"""
import concurrent.futures
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

PARAMS = ("x", "y", "z", "alpha", "beta", "gamma")
VEH = "etc/demo/vehicle.yaml"
SCENE = "etc/demo/scene.yaml"
POSE = "2.4884,0.0000,-0.6819,358.4226,0.5101,268.7934"   # the demo scene's scanner
RADIUS_M = 0.075
FREQ_HZ = 25
DEMO_CSV = "id,x,y,z\n202,-1.65,0.033,-0.78\n203,1.54,0.029,-0.84\n204,2.24,0.021,-0.85\n"
# Polar form (range in the scan plane, telegram angle, S): two spheres on each
# side of the scanner (angles below and above 90 degrees), one near and one far
# on each, at different heights below the scanner.
SPREAD_CSV = ("id,range_m,angle_deg,s_m\n"
              "301,1.30,25,0.025\n302,3.20,8,0.030\n303,2.10,160,0.028\n304,3.20,172,0.032\n")
GEOMETRIES = ("demo", "rec", "rec4", "spread")
PROG = {}        # program name -> path
DWELL = 12       # scene seconds the spheres stand in view
TS_SIGMA_M = None   # --ts-sigma-mm: the total station's noise instead of the demo's
FEATURE_SIGMA_M = None   # --feature-sigma-mm: the vehicle file's feature_sigma_m instead
JITTER_M = 0.0   # --jitter-mm: each run's spheres moved by up to this in the scan plane
MORE_COUNTS = ()   # --more-counts: further recommended geometries, recK with K spheres
FEATURE_DRAW = False   # --feature-draw 1: each run's feature mark off its nominal place
VEH_FEATURE_SIGMA_M = [None]   # the demo vehicle file's feature_sigma_m
RAW = None       # --raw-survey: (set-ups, faces) of a raw survey instead of coordinates
INSTRUMENT_KEYS = ("sigma_hz_arcsec", "sigma_v_arcsec", "sigma_d_mm", "sigma_d_ppm", "centring_mm")


# ---- chi distribution -----------------------------------------------------

def gamma_p(a, x):
    """Regularised lower incomplete gamma P(a, x)."""
    if x <= 0:
        return 0.0
    lg = math.lgamma(a)
    if x < a + 1:
        term = s = 1.0 / a
        ap = a
        for _ in range(10000):
            ap += 1
            term *= x / ap
            s += term
            if abs(term) < abs(s) * 1e-15:
                break
        return s * math.exp(-x + a * math.log(x) - lg)
    # Lentz's continued fraction for Q(a, x).
    b = x + 1 - a
    c = 1e300
    d = 1 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        dl = d * c
        h *= dl
        if abs(dl - 1) < 1e-15:
            break
    return 1.0 - math.exp(-x + a * math.log(x) - lg) * h


def chi2_quantile(p, dof):
    lo, hi = 0.0, max(10.0, dof * 10.0)
    for _ in range(200):
        mid = (lo + hi) / 2
        if gamma_p(dof / 2.0, mid / 2.0) < p:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def ratio_interval(level, dof):
    """The interval of s/sigma for dof degrees of freedom at this level."""
    t = (1.0 - level) / 2.0
    return (math.sqrt(chi2_quantile(t, dof) / dof), math.sqrt(chi2_quantile(1 - t, dof) / dof))


# ---- set-up: plans and scenes -----------------------------------------------

def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def die(msg):
    print(f"plan-chains: {msg}", flush=True)
    sys.exit(1)


def plan(work, name, args):
    if RAW:
        args = args + ["--setups", str(RAW[0]), "--faces", str(RAW[1])]
    r = run([PROG["lmscal"], "plan", "--vehicle", PROG["vehicle"], "--scanner", "rear", "--pose", POSE,
             "--seconds", str(DWELL), "--json"] + args)
    if r.returncode != 0:
        die(f"lmscal plan ({name}) exit {r.returncode}: {r.stderr.strip()}")
    j = json.loads(r.stdout)
    with open(f"{work}/plan-{name}.json", "w") as f:
        f.write(r.stdout)
    return j


def pose_apply(six, p):
    """t + R3(gamma) R2(beta) R1(alpha) p with the matrices of docs/method.md
    3 (R1(alpha) has +sin in its second row), as sim/sim_geom.c builds them."""
    a, b, g = (math.radians(v) for v in six[3:])
    x, y, z = p
    y, z = math.cos(a) * y + math.sin(a) * z, -math.sin(a) * y + math.cos(a) * z
    x, z = math.cos(b) * x - math.sin(b) * z, math.sin(b) * x + math.cos(b) * z
    x, y = math.cos(g) * x + math.sin(g) * y, -math.sin(g) * x + math.cos(g) * y
    return [six[0] + x, six[1] + y, six[2] + z]


def raw_survey_keys(text, procedure):
    """The scene's total_station keys of the plan's raw survey: its set-ups
    (instrument centres, vehicle frame) as marks in the TS frame 1.6 m
    below the instrument, its faces, rounds and instrument."""
    m = re.search(r"\n  vehicle_to_ts: \[([^\]]*)\]", text)
    if not m:
        die(f"{SCENE}: no total_station vehicle_to_ts")
    six = [float(v) for v in m.group(1).split(",")]
    hi = 1.6
    marks = []
    for su in procedure["setups"]:
        i = pose_apply(six, (su["x"], su["y"], su["z"]))
        marks.append(f"[{i[0]:.6f}, {i[1]:.6f}, {i[2] - hi:.6f}]")
    inst = procedure["instrument"]
    return (f"  setups: [{', '.join(marks)}]\n  instrument_height_m: {hi}\n"
            f"  faces: {procedure['faces']}\n  rounds: {procedure['rounds']}\n" +
            "".join(f"  {k}: {inst[k]:.6g}\n" for k in INSTRUMENT_KEYS))


def scene_text(base, ground_z, spheres, procedure=None):
    """The demo scene with the road at ground_z (at the scanner's x, its tilt
    kept), without the sign post (it could stand in front of a planned
    sphere), and with the planned spheres all in view for the dwell."""
    m = re.search(r"(  - name: road\n    point: \[)([^\]]*)(\])", base)
    if not m:
        die(f"{SCENE}: no road plane to move")
    px, py, _ = (float(v) for v in m.group(2).split(","))
    text = base[:m.start(2)] + f"{px}, {py}, {ground_z}" + base[m.end(2):]
    text = re.sub(r"\npoles:\n(?:  .*\n|\s*#.*\n)*", "\n", text)
    sph = "spheres:\n" + "".join(
        f'  - id: "{s["id"]}"\n    centre_m: [{s["vehicle_m"][0]:.6f}, {s["vehicle_m"][1]:.6f}, '
        f'{s["vehicle_m"][2]:.6f}]\n    radius_m: {RADIUS_M}\n    appear_s: 0\n'
        f'    leave_s: {DWELL}\n' for s in spheres)
    text, n = re.subn(r"\nspheres:\n(?:  .*\n)*", "\n" + sph, text)
    if n != 1:
        die(f"{SCENE}: no spheres section to replace")
    if TS_SIGMA_M is not None:
        text = set_ts_sigma(text, TS_SIGMA_M)
    if RAW:
        text, n = re.subn(r"\ntotal_station:\n", lambda m: m.group(0) + raw_survey_keys(text, procedure),
                          text)
        if n != 1:
            die(f"{SCENE}: no total_station section")
    return text


def set_ts_sigma(text, sigma_m):
    """The scene with the total station's noise set to sigma_m."""
    text, n = re.subn(r"(\ntotal_station:\n(?:  .*\n|\s*#.*\n)*?  sigma_m:) *[0-9.eE+-]+",
                      r"\g<1> %.6g" % sigma_m, text)
    if n != 1:
        die(f"{SCENE}: no total_station sigma_m to set")
    return text


def setup(work, grounds, only, jobs):
    base = open(SCENE).read()
    PROG["vehicle"] = VEH
    veh = open(VEH).read()
    m = re.search(r"\n  feature_sigma_m: *([0-9.eE+-]+)", veh)
    if not m:
        die(f"{VEH}: no feature_sigma_m")
    VEH_FEATURE_SIGMA_M[0] = float(m.group(1))
    # The plan and the solve told the same total station as the scenes have,
    # and the feature point's own sigma if given.
    for key, v in (("ts_sigma_m", TS_SIGMA_M), ("feature_sigma_m", FEATURE_SIGMA_M)):
        if v is None:
            continue
        veh, n = re.subn(r"(\n  %s:) *[0-9.eE+-]+" % key, r"\g<1> %.6g" % v, veh)
        if n != 1:
            die(f"{VEH}: no precision {key} to set")
        PROG["vehicle"] = f"{work}/vehicle.yaml"
    if PROG["vehicle"] != VEH:
        with open(PROG["vehicle"], "w") as f:
            f.write(veh)
    with open(f"{work}/demo.csv", "w") as f:
        f.write(DEMO_CSV)
    with open(f"{work}/spread.csv", "w") as f:
        f.write(SPREAD_CSV)
    todo = []
    for si, gz in enumerate(grounds):
        sname = f"g{gz:+.2f}"
        site = f"{work}/site-{si}.yaml"
        with open(site, "w") as f:
            f.write(f"ground_z_m: {gz}\n")
        names = list(GEOMETRIES) + [f"rec{k}" for k in MORE_COUNTS]
        for gi, g in enumerate(names):
            key = f"{sname}:{g}"
            if only and key not in only and g not in only and sname not in only:
                continue
            if g == "demo":
                args = ["--spheres", f"{work}/demo.csv", "--site", site]
            elif g == "spread":
                args = ["--spheres", f"{work}/spread.csv", "--site", site]
            else:
                args = ["--count", "3" if g == "rec" else g[3:], "--site", site]
            # The index (and so the seeds) of a geometry does not depend on
            # --only or --more-counts.
            index = si * len(GEOMETRIES) + gi if gi < len(GEOMETRIES) else 1000 + 10 * si + int(g[3:])
            todo.append((key, index, gz, args))
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
        plans = list(ex.map(lambda t: plan(work, f"{t[1]}", t[3]), todo))
    cases = []
    for (key, index, gz, _), j in zip(todo, plans):
        for s in j["spheres"]:
            if not s["used"]:
                die(f"{key}: sphere {s['id']} not used by the plan ({s['quality']})")
            if s["height_m"] is None or s["height_m"] < RADIUS_M + 0.05:
                die(f"{key}: sphere {s['id']} {s['height_m']} m above the ground")
        sc = f"{work}/scene-{index}.yaml"
        text = scene_text(base, gz, j["spheres"], j.get("procedure"))
        with open(sc, "w") as f:
            f.write(text)
        # The same scene without range and survey noise: what is left of its
        # error is the chain's bias (beam footprint, frame definitions).
        quiet, n1 = re.subn(r"(\n  sigma_r_m:) *[0-9.eE+-]+", r"\1 0", text)
        if n1 != 1:
            die(f"{SCENE}: no sigma_r_m to set to 0")
        quiet = set_ts_sigma(quiet, 0)
        for k in INSTRUMENT_KEYS if RAW else ():
            quiet, n1 = re.subn(r"(\n  %s:) *[0-9.eE+-]+" % k, r"\1 0", quiet)
            if n1 != 1:
                die(f"scene {index}: no {k} to set to 0")
        with open(sc + ".quiet", "w") as f:
            f.write(quiet)
        cases.append({"key": key, "scene": sc, "plan": j, "index": index})
    return cases


# ---- one calibration -------------------------------------------------------

DAEMON_CFG = ("scanners:\n  - name: rear\n    host: 127.0.0.1\n    port: 2112\n"
              "    side: positive\nsphere:\n  radius_m: 0.075\nresults:\n  dir: {d}/results\n"
              "beep:\n  device: none\n")


def scanner_axes():
    """The scanner's x and z axes (its scan plane) in the vehicle frame:
    p_vehicle = t + R3(gamma) R2(beta) R1(alpha) p_scanner."""
    a, b, g = (math.radians(float(v)) for v in POSE.split(",")[3:])
    def rot(axis, t):
        c, s = math.cos(t), math.sin(t)
        m = {0: [[1, 0, 0], [0, c, -s], [0, s, c]], 1: [[c, 0, s], [0, 1, 0], [-s, 0, c]],
             2: [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
        return m
    def mul(p, q):
        return [[sum(p[i][k] * q[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    r = mul(rot(2, g), mul(rot(1, b), rot(0, a)))
    return [r[k][0] for k in range(3)], [r[k][2] for k in range(3)]


def jittered(text, rng):
    """The scene with every sphere moved in the scan plane by up to
    JITTER_M along the scanner's x and z (S unchanged), so that where the
    beams fall on it, and with that the beam footprint's error of its fix,
    differs from run to run as it does from one placement to the next."""
    ax, az = scanner_axes()
    def move(m):
        c = [float(v) for v in m.group(2).split(",")]
        u, w = rng.uniform(-JITTER_M, JITTER_M), rng.uniform(-JITTER_M, JITTER_M)
        c = [c[k] + u * ax[k] + w * az[k] for k in range(3)]
        return m.group(1) + ", ".join(f"{v:.6f}" for v in c) + m.group(3)
    text, n = re.subn(r"(\n    centre_m: \[)([^\]]*)(\])", move, text)
    if n == 0:
        die("no sphere centres to move")
    return text


def feature_moved(text, rng):
    """The scene with its feature point moved from the nominal place the
    vehicle file gives it by a normal draw of the file's feature_sigma_m
    per axis: where the mark sits on this run's housing, which the
    survey sees and the solve does not."""
    sigma = FEATURE_SIGMA_M if FEATURE_SIGMA_M is not None else VEH_FEATURE_SIGMA_M[0]
    def move(m):
        c = [float(v) + rng.gauss(0.0, sigma) for v in m.group(2).split(",")]
        return m.group(1) + ", ".join(f"{v:.6f}" for v in c) + m.group(3)
    text, n = re.subn(r"(\n  point_scanner_m: \[)([^\]]*)(\])", move, text)
    if n != 1:
        die("no feature point_scanner_m to move")
    return text


def match_by_place(planned, finals):
    """--match TSID=SPHEREID for every fix, to the planned sphere nearest it
    in the scanner frame (the spheres stand tens of cm apart, a fix is off by
    millimetres)."""
    pairs = []
    for f in finals:
        near = min(planned, key=lambda s: math.dist((s["x"], s["y"], s["z"]), (f["x"], f["y"], f["z"])))
        pairs.append(f"{near['id']}={f['id']}")
    return ",".join(pairs)


def chain(work, case, i, seed0, quiet=False):
    """One calibration (run i; quiet: the scene without noise); returns
    (extrinsics dict, None) or (None, reason)."""
    d = f"{work}/run-{case['index']}-{'q' if quiet else i}"
    scene = case["scene"] + (".quiet" if quiet else "")
    os.makedirs(f"{d}/results", exist_ok=True)
    # Independent streams: range noise and survey noise per geometry and run.
    seed = seed0 + 100000 * case["index"] + 2 * i
    try:
        if JITTER_M > 0 and not quiet:
            scene = f"{d}/scene.yaml"
            with open(scene, "w") as f:
                f.write(jittered(open(case["scene"]).read(), random.Random(seed)))
        nspheres = len(case["plan"]["spheres"])
        # The dwell: the spheres stand until the end, where the replay
        # closes their fixes.
        scans = DWELL * FREQ_HZ
        r = run([PROG["lms511-sim"], "--scene", scene, "--capture", f"{d}/c.bin",
                 "--scans", str(scans), "--seed", str(seed)])
        if r.returncode != 0:
            return None, f"capture: {r.stderr.strip()}"
        with open(f"{d}/lmscald.yaml", "w") as f:
            f.write(DAEMON_CFG.format(d=d))
        r = run([PROG["lmscald"], "-c", f"{d}/lmscald.yaml", "-o", f"{d}/results.jsonl",
                 "--replay", f"{d}/c.bin"])
        if r.returncode != 0:
            return None, f"replay: {r.stderr.strip()[-300:]}"
        finals = [json.loads(l) for l in open(f"{d}/results.jsonl") if '"state":"final"' in l]
        # The plan has every sphere lock within the dwell: one fix each.  (A
        # replay is never starved of scans; a fix over fewer scans than the
        # dwell holds, arcs missed in noisy scans, is part of the chain.)
        if len(finals) != nspheres:
            return None, f"{len(finals)} final fixes for {nspheres} spheres"
        if not quiet:
            case["fix_scans"].extend(f.get("scans", 0) for f in finals)
        survey = f"{d}/survey.gsi" if RAW else f"{d}/survey.csv"
        survey_scene = scene
        if FEATURE_DRAW and not quiet:
            survey_scene = f"{d}/survey-scene.yaml"
            with open(survey_scene, "w") as f:
                f.write(feature_moved(open(scene).read(), random.Random(f"feature {seed}")))
        r = run([PROG["lms511-sim"], "--scene", survey_scene, "--survey", survey, "--seed", str(seed + 1)] +
                (["--survey-raw"] if RAW else []))
        if r.returncode != 0:
            return None, f"survey: {r.stderr.strip()}"
        solve = [PROG["lmscal"], "solve", "--vehicle", PROG["vehicle"], "--scanner", "rear", "--survey",
                 survey, "--spheres", f"{d}/results.jsonl", "--json"]
        r = run(solve)
        if r.returncode == 1 and "matching: ambiguous" in r.stderr:
            # A placement nearly symmetric about the scanner (rec4 under a
            # raw survey) fits its mirror image within the matcher's
            # tolerance; in the field the crew knows which sphere stood
            # where, so each fix is named by the planned sphere nearest it.
            r = run(solve + ["--match", match_by_place(case["plan"]["spheres"], finals)])
            case.setdefault("matched", []).append(i)
        if r.returncode not in (0, 3):
            return None, f"solve exit {r.returncode}: {r.stderr.strip()[:300]}"
        return json.loads(r.stdout)["extrinsics"], None
    finally:
        shutil.rmtree(d, ignore_errors=True)


# ---- statistics ------------------------------------------------------------

def wrap(k, e):
    return (e + 180.0) % 360.0 - 180.0 if k in ("alpha", "beta", "gamma") else e


def unit(k, v):
    return (v * 1e3, "mm") if k in ("x", "y", "z") else (v, "deg")


def analyse(cases, truth, level, check):
    G = len(cases)
    # The Bonferroni levels of --check: 6 pooled checks, 6 G per geometry.
    lv_pool = 1 - (1 - check) / 6 if check else None
    lv_geo = 1 - (1 - check) / (6 * G) if check else None
    failures = []
    pooled = {k: [0.0, 0, 0.0, 0] for k in PARAMS}   # (n-1) q^2, n-1; n (rms/sigma)^2, n
    worst = (0.0, None)
    counts = [0, 0, 0]   # ratios; outside their interval; outside the family's
    print(f"per geometry: predicted sigma, measured spread s (std about the mean), s/sigma and "
          f"its {level:.0%} interval" + (f" (--check: {lv_geo:.5f})" if check else "") +
          ", the mean error (in standard errors s/sqrt(n)) and the error of the noiseless chain")
    for c in cases:
        rows = c["solves"]
        n = len(rows)
        print(f"{c['key']}: {n} runs ({c['lost']} lost), spheres " +
              ", ".join(f"{s['id']} {s['range_m']:.2f} m {s['angle_deg']:.0f} deg "
                        f"S {s['s_m'] * 1e3:.0f} mm h {s['height_m']:.2f} m"
                        for s in c["plan"]["spheres"]))
        if c.get("matched"):
            print(f"  {len(c['matched'])} runs matched by place: lmscal's matching found the mirror "
                  f"image fitting too")
        fs = c["fix_scans"]
        if fs:
            print(f"  fixes over {min(fs)}..{max(fs)} scans, mean {sum(fs) / len(fs):.1f} "
                  f"(the plan: {c['plan']['spheres'][0]['scans']})")
        if n < 3:
            failures.append(f"{c['key']}: only {n} runs")
            continue
        lo, hi = ratio_interval(level, n - 1)
        head = f"  param   predicted      s       s/sigma  {level:.0%}: {lo:.2f}..{hi:.2f}"
        if check:
            clo, chi = ratio_interval(lv_geo, n - 1)
            head += f" check: {clo:.2f}..{chi:.2f}"
        print(head + "     mean            noiseless   solve's sigma")
        for k in PARAMS:
            errs = [wrap(k, r[k] - truth[k]) for r in rows]
            mean = sum(errs) / n
            s = math.sqrt(sum((e - mean) ** 2 for e in errs) / (n - 1))
            p = c["plan"]["predicted_sigma"][k]
            q = s / p
            pk = pooled[k]
            pk[0] += (n - 1) * q * q
            pk[1] += n - 1
            pk[2] += sum(e * e for e in errs) / (p * p)
            pk[3] += n
            out = max(q / hi, lo / q)   # beyond its own interval, as a factor
            if out > worst[0]:
                worst = (out, f"{c['key']} {k} (s/sigma {q:.2f}, n {n})")
            flo, fhi = ratio_interval(1 - (1 - level) / (6 * G), n - 1)
            counts[0] += 1
            counts[1] += not lo <= q <= hi
            counts[2] += not flo <= q <= fhi
            mark = "" if lo <= q <= hi else "OUTSIDE"
            if check and not clo <= q <= chi:
                failures.append(f"{c['key']} {k}: s/sigma {q:.3f} outside {clo:.3f}..{chi:.3f}")
                mark += " CHECK"
            pv, u = unit(k, p)
            sv, _ = unit(k, s)
            mv, _ = unit(k, mean)
            se = s / math.sqrt(n)
            bias = "" if c["quiet"] is None else "%+8.4f" % unit(k, wrap(k, c["quiet"][k] - truth[k]))[0]
            # What solve itself reported (its a-priori sigma from the logged
            # fixes), as the root mean square over the runs.
            rep = unit(k, math.sqrt(sum(r["sigma"][k] ** 2 for r in rows) / n))[0]
            print(f"  {k:6s} {pv:8.4f} {u:3s} {sv:8.4f}   {q:5.2f} {mark:13s}"
                  f"{mv:+8.4f} ({mean / se if se > 0 else float('nan'):+5.1f})  {bias:8s}    {rep:8.4f}")
        if c["quiet"] is None:
            print(f"  noiseless chain: {c['quiet_why']}")
    print("pooled over the geometries: sqrt of the (n-1)-weighted mean of (s/sigma)^2 "
          "(chi, N-G degrees of freedom); rms/sigma: the errors about the truth, bias included")
    for k in PARAMS:
        ss, dof, rr, nn = pooled[k]
        if dof < 1:
            continue
        q = math.sqrt(ss / dof)
        lo, hi = ratio_interval(level, dof)
        target = "within 25 %" if abs(q - 1) <= 0.25 else "OUTSIDE 25 %"
        line = (f"  {k:6s} s/sigma {q:5.3f}  ({nn} runs; {level:.0%}: {lo:.3f}..{hi:.3f})  {target}"
                f"   rms/sigma {math.sqrt(rr / nn):5.3f}")
        if check:
            clo, chi = ratio_interval(lv_pool, dof)
            line += f"  check: {clo:.3f}..{chi:.3f}"
            if not clo <= q <= chi:
                failures.append(f"pooled {k}: s/sigma {q:.3f} outside {clo:.3f}..{chi:.3f}")
                line += " FAILED"
        print(line)
    if worst[1]:
        print(f"worst geometry: {worst[1]}: {worst[0]:.2f} of its {level:.0%} interval's bound "
              f"({'inside' if worst[0] <= 1 else 'outside'})")
        print(f"outside their {level:.0%} interval: {counts[1]} of {counts[0]} ratios "
              f"({counts[0] * (1 - level):.1f} expected by chance); outside the Bonferroni "
              f"interval at 1-{1 - level:.2f}/{6 * G} (the {level:.0%} family): {counts[2]}")
    return failures


def rmse_summary(cases, truth):
    """Per geometry the root mean square error about the truth (bias and
    spread) measured and predicted (the plan's sigma, which holds no bias),
    its worst angle, and how much lower that is than the demo's spheres on
    the same scene."""
    print("root mean square error about the truth, measured (the plan's sigma); worst angle")
    demo = {}
    for c in cases:
        rows = c["solves"]
        if not rows:
            continue
        rms = {k: math.sqrt(sum(wrap(k, r[k] - truth[k]) ** 2 for r in rows) / len(rows)) for k in PARAMS}
        p = c["plan"]["predicted_sigma"]
        worst = max(("alpha", "beta", "gamma"), key=lambda k: rms[k])
        pworst = max(p[k] for k in ("alpha", "beta", "gamma"))
        c["rmse_worst"] = (rms[worst], pworst)
        cells = "  ".join(f"{k} {unit(k, rms[k])[0]:.4f} ({unit(k, p[k])[0]:.4f})" for k in PARAMS)
        print(f"  {c['key']}: {cells}  worst {worst} {rms[worst]:.4f} deg (plan {pworst:.4f})")
        if c["key"].endswith(":demo"):
            demo[c["key"].split(":")[0]] = c["rmse_worst"]
    for c in cases:
        sname = c["key"].split(":")[0]
        if "rmse_worst" not in c or c["key"].endswith(":demo") or sname not in demo:
            continue
        (m, p), (dm, dp) = c["rmse_worst"], demo[sname]
        print(f"  {c['key']}: worst angle {100 * (1 - m / dm):+.0f} % against the demo's spheres "
              f"(plan {100 * (1 - p / dp):+.0f} %)")


def main(argv):
    global DWELL, TS_SIGMA_M, FEATURE_SIGMA_M, JITTER_M, FEATURE_DRAW, MORE_COUNTS, RAW
    opts = {"--builddir": os.environ.get("BUILDDIR", "build"), "--lmscal": "", "--runs": "20",
            "--jobs": str(os.cpu_count() or 2), "--grounds": "-1.74,-2.34", "--only": "",
            "--seed": "1", "--dwell": "12", "--check": "", "--workdir": "", "--level": "0.95",
            "--noiseless": "1", "--ts-sigma-mm": "",
            "--feature-sigma-mm": "", "--jitter-mm": "0",
            "--feature-draw": "0", "--more-counts": "", "--raw-survey": ""}
    rest = list(argv[1:])
    while rest:
        a = rest.pop(0)
        if a not in opts or not rest:
            print(__doc__[__doc__.index("usage:"):].split("\n\n")[0], file=sys.stderr)
            return 2
        opts[a] = rest.pop(0)
    b = opts["--builddir"]
    PROG["lms511-sim"] = f"{b}/lms511-sim"
    PROG["lmscald"] = f"{b}/lmscald"
    PROG["lmscal"] = opts["--lmscal"] or f"{b}/lmscal"
    try:
        runs, jobs, DWELL = int(opts["--runs"]), int(opts["--jobs"]), int(opts["--dwell"])
        seed0 = int(opts["--seed"])
        grounds = [float(v) for v in opts["--grounds"].split(",")]
        check = float(opts["--check"]) if opts["--check"] else None
        level = float(opts["--level"])
        if opts["--ts-sigma-mm"]:
            TS_SIGMA_M = float(opts["--ts-sigma-mm"]) / 1000.0
        JITTER_M = float(opts["--jitter-mm"]) / 1000.0
        FEATURE_DRAW = opts["--feature-draw"] == "1"
        if opts["--more-counts"]:
            MORE_COUNTS = tuple(int(v) for v in opts["--more-counts"].split(","))
            if any(k not in (2, 5, 6) for k in MORE_COUNTS) or len(set(MORE_COUNTS)) != len(MORE_COUNTS):
                die("--more-counts K,...: distinct sphere counts 2, 5 or 6 (3 and 4 are rec and rec4)")
        if opts["--feature-sigma-mm"]:
            FEATURE_SIGMA_M = float(opts["--feature-sigma-mm"]) / 1000.0
        if opts["--raw-survey"]:
            RAW = tuple(int(v) for v in opts["--raw-survey"].split(","))
            if len(RAW) != 2 or not 1 <= RAW[0] <= 8 or RAW[1] not in (1, 2):
                die("--raw-survey SETUPS,FACES: 1 to 8 set-ups, 1 or 2 faces")
    except ValueError as e:
        die(f"bad number: {e}")
    if runs < 3 or jobs < 1 or DWELL < 2 or not 0 < level < 1 or (check and not 0 < check < 1):
        die("--runs at least 3, --jobs at least 1, --dwell at least 2 s, levels in (0, 1)")
    only = set(v for v in opts["--only"].split(",") if v)
    for p in PROG.values():
        if not os.access(p, os.X_OK):
            die(f"{p} not built")
    work = opts["--workdir"] or tempfile.mkdtemp(prefix="plan-chains.")
    os.makedirs(work, exist_ok=True)
    try:
        t0 = time.time()
        cases = setup(work, grounds, only, jobs)
        if not cases:
            die(f"--only {opts['--only']}: no such scene or geometry")
        r = run([PROG["lms511-sim"], "--scene", cases[0]["scene"], "--truth"])
        if r.returncode != 0:
            die(f"--truth: {r.stderr.strip()}")
        truth = json.loads(r.stdout)
        for c in cases:
            c["solves"], c["lost"], c["quiet"], c["quiet_why"] = [], 0, None, "not run"
            c["fix_scans"] = []
        broken = []
        jobs_list = [(c, i) for i in range(runs) for c in cases]
        if opts["--noiseless"] == "1":
            jobs_list = [(c, None) for c in cases] + jobs_list
        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
            futs = {ex.submit(chain, work, c, i or 0, seed0, i is None): (c, i) for c, i in jobs_list}
            for f in concurrent.futures.as_completed(futs):
                c, i = futs[f]
                ext, why = f.result()
                if i is None:
                    c["quiet"], c["quiet_why"] = ext, why
                elif ext is None:
                    c["lost"] += 1
                    broken.append(f"{c['key']} run {i}: {why}")
                else:
                    c["solves"].append(ext)
        if RAW:
            inst = cases[0]["plan"]["procedure"]["instrument"]
            ts = (f"raw readings from {RAW[0]} free set-ups in {RAW[1]} face(s), "
                  f"{inst['sigma_hz_arcsec']:g}\" / {inst['sigma_d_mm']:g} mm + {inst['sigma_d_ppm']:g} ppm, "
                  f"centring {inst['centring_mm']:g} mm")
        else:
            ts = 'as the demo' if TS_SIGMA_M is None else '%g mm' % (TS_SIGMA_M * 1e3)
        print(f"plan-chains: {len(cases)} geometries x {runs} runs, dwell {DWELL} s, total station "
              f"{ts}, feature "
              f"sigma {'as the demo' if FEATURE_SIGMA_M is None else '%g mm' % (FEATURE_SIGMA_M * 1e3)}, "
              f"spheres moved by up to {JITTER_M * 1e3:g} mm per run, feature mark "
              f"{'drawn per run' if FEATURE_DRAW else 'exact'}, seeds from "
              f"{seed0}, {jobs} jobs, {time.time() - t0:.1f} s wall")
        for m in broken[:10]:
            print(f"  lost: {m}")
        failures = analyse(cases, truth, level, check)
        rmse_summary(cases, truth)
        if broken:
            failures.append(f"{len(broken)} chains broke")
        for m in failures:
            print(f"FAILED: {m}")
        return 1 if failures and (check or broken) else 0
    finally:
        if not opts["--workdir"]:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
