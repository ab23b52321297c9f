#!/usr/bin/env python3
"""gama-xml.py - raw survey <-> GNU GaMa (gama-local), for reference results.

  gama-xml.py xml SURVEY KNOWN.csv [instrument options] > net.xml
      Writes a gama-local input document (3D network) from a raw survey
      in one of our formats: GSI-16 as tools/netsim.py writes it (code
      block WI 41/42/43 starting a set-up, observation blocks 11, 21, 22,
      31, 87, optional 88; angles in gon, unit code 2) or the polar CSV
      setup,id,hz_gon,v_gon,sd_m,hi_m,hr_m.  KNOWN.csv (id,x,y,z, marks)
      gives the datum: those points are fix="xyz", all others adj="xyz".

      --approx GAMA-OUT.xml takes the approximate coordinates from an
      earlier run (not the orientations: an <obs orientation=...> would be
      held fixed by GaMa): gama-local linearises once at its
      approximations unless its linearisation test fails, so a second run
      started at the first one's results gives the design matrix, the
      covariances and the residual analysis at the solution itself.

  gama-xml.py ref SURVEY KNOWN.csv GAMA-OUT.xml [instrument options] > NAME.ref.csv
      Digests gama-local's XML output (--xml) into our reference file.

Instrument options (the a priori model): --sigma-hz-arcsec, --sigma-v-arcsec
(1), --sigma-d-mm (1), --sigma-d-ppm (1.5), --centring-mm (0).

How the survey is put to GaMa:
  * One <obs from=STATION> per set-up holding all its directions, zenith
    angles and slope distances: one orientation unknown per set-up.  GaMa's
    model is direction + orientation = bearing, i.e. Hz = azimuth - omega.
  * GaMa has no faces: a face II reading (V > 200 gon) is given as
    Hz - 200 gon and 400 gon - V.
  * Heights.  gama-local reduces z-angles and slope distances measured
    with from_dh/to_dh to mark-to-mark values and linearises them between
    the marks; the Jacobian is then that of the marks, not of the
    instrument and target centres.  To keep the exact centre-to-centre
    model, the GaMa points are the centres instead: a station's point is
    its mark + (0,0,hi), a target's point its mark + (0,0,hr).  A point
    must therefore have one height above its mark in the whole survey (a
    station that is also a target: hr = hi, forced centring); known
    points are shifted the same way and the results shifted back.
    --dh writes from_dh/to_dh instead (GaMa's own reduction).
  * Weights: a cov-mat per cluster, the readings of one target adjacent
    (each reading: direction, z-angle, s-distance), band = size of the
    largest target group - 1.  Diagonal: sigma_Hz^2, sigma_V^2 in cc^2
    (1" = 1/0.324 cc), (a + b*SD)^2 in mm^2 with SD the observed distance.
    Target centring adds c^2 * A A^T inside a group, A the derivatives of
    the readings with respect to the target centre, evaluated from the
    observed values in the instrument's frame (c^2 I is isotropic, so the
    unknown orientation does not enter).
  * sigma-apr = 1 and sigma-act = apriori: GaMa's weights are the
    inverse covariances as given.

The reference file (all lengths in metres, angles in radians):
  point,ID,X,Y,Z,SX,SY,SZ         marks (GaMa's points shifted back);
                                  fixed points have SX = SY = SZ = 0
  orientation,SETUP_INDEX,ID,OMEGA,S_OMEGA
  obs,SETUP_INDEX,ID,KIND,RESIDUAL,REDUNDANCY,W,GAMA_F,GAMA_W
                                  in the order of the survey file; KIND
                                  hz|v|sd; RESIDUAL = observed - adjusted
                                  of the reading as read (a face II V's
                                  residual is minus that of GaMa's face I
                                  value); REDUNDANCY = (Q_vv P)_ii and
                                  W = (P v)_i / sqrt((P Q_vv P)_ii), from
                                  Q_vv = C - A S A^T (S GaMa's covariance of
                                  the unknowns, A the design matrix at its
                                  adjusted points); GAMA_F, GAMA_W: GaMa's
                                  f [%] and std-residual (signed like the
                                  residual), which with a cov-mat refer to
                                  the whitened observations
  sigma0,VALUE                    a posteriori sigma0 (a priori = 1)
  redundancy,VALUE                degrees of freedom
SETUP_INDEX counts set-ups from 1 in the order of the file.
"""

import argparse
import csv
import math
import sys
import xml.etree.ElementTree as ET
from decimal import Decimal

R2CC = 200.0 / math.pi * 1e4          # centigon-seconds (cc) per radian
GON_U = 100000                        # file units (0.00001 gon) per gon
FULL = 400 * GON_U


def fail(msg):
    sys.stderr.write("gama-xml: " + msg + "\n")
    sys.exit(2)


class Reading:
    pass


def gsi_words(line):
    for w in line.lstrip("*").split():
        if len(w) >= 23 and w[-17] in "+-":
            yield w[:-21], w[-21:-17], w[-17], w[-16:]
        elif len(w) >= 15 and w[-9] in "+-":
            yield w[:-13], w[-13:-9], w[-9], w[-8:]


def gsi_len(info, sign, data, where):
    code = info[-1]
    scale = {"0": 1000, "6": 10000, "8": 100000}.get(code)
    if scale is None:
        fail("%s: length unit code %s not read here" % (where, code))
    v = int(data)
    return (-v if sign == "-" else v) / scale


def read_gsi(path):
    out = []
    setup = None
    n = 0
    with open(path) as f:
        for ln, line in enumerate(f, 1):
            if not line.strip():
                continue
            where = "%s:%d" % (path, ln)
            w = {wi: (info, sign, data) for wi, info, sign, data in gsi_words(line)}
            if "41" in w:
                n += 1
                hi = gsi_len(*w["43"], where) if "43" in w else 0.0
                setup = (n, w["42"][2].lstrip("0") or "0", hi)
                continue
            if "11" not in w:
                continue
            if setup is None:
                fail("%s: observation before the first set-up" % where)
            r = Reading()
            r.setup_index, r.setup, r.hi = setup
            if "88" in w:
                r.hi = gsi_len(*w["88"], where)
            r.id = w["11"][2].lstrip("0") or "0"
            for key, wi in (("hz_u", "21"), ("v_u", "22")):
                info, sign, data = w[wi]
                if info[-1] != "2":
                    fail("%s: WI %s: only gon (unit 2) is read here" % (where, wi))
                setattr(r, key, int(data))
            r.sd = gsi_len(*w["31"], where)
            r.hr = gsi_len(*w["87"], where) if "87" in w else 0.0
            r.where = where
            out.append(r)
    return out


def read_csv(path):
    out = []
    index = {}
    with open(path, newline="") as f:
        for ln, row in enumerate(csv.DictReader(f), 2):
            r = Reading()
            r.setup = row["setup"]
            if not out or out[-1].setup != r.setup:
                index[r.setup] = len(index) + 1     # a new set-up
            r.setup_index = index[r.setup]
            r.id = row["id"]
            r.hz_u = int(Decimal(row["hz_gon"]) * GON_U)
            r.v_u = int(Decimal(row["v_gon"]) * GON_U)
            r.sd = float(row["sd_m"])
            r.hi = float(row["hi_m"])
            r.hr = float(row["hr_m"])
            r.where = "%s:%d" % (path, ln)
            out.append(r)
    return out


def read_survey(path):
    with open(path) as f:
        first = f.read(1)
    rs = read_gsi(path) if first == "*" else read_csv(path)
    for r in rs:
        r.face = 2 if r.v_u > 200 * GON_U else 1
        if r.face == 2:
            r.hz1 = (r.hz_u - 200 * GON_U) % FULL
            r.v1 = FULL - r.v_u
        else:
            r.hz1, r.v1 = r.hz_u, r.v_u
    return rs


def read_known(path):
    with open(path, newline="") as f:
        return {r["id"]: (float(r["x"]), float(r["y"]), float(r["z"]))
                for r in csv.DictReader(f)}


def heights(rs, use_dh):
    """Height of each GaMa point above its mark."""
    off = {}
    if use_dh:
        return off
    for r in rs:
        for pid, h in ((r.setup, r.hi), (r.id, r.hr)):
            if pid in off and abs(off[pid] - h) > 1e-9:
                fail("%s: point %s has heights %.3f and %.3f above its mark; "
                     "use --dh" % (r.where, pid, off[pid], h))
            off[pid] = h
    return off


def clusters(rs):
    """Set-ups in file order, each a list of target groups of readings."""
    sets = {}
    for r in rs:
        groups = sets.setdefault(r.setup_index, {})
        groups.setdefault(r.id, []).append(r)
    return sets


def jac_rows(r):
    """Derivatives of (direction cc, z-angle cc, distance mm) w.r.t. the
    target centre (metres), in the instrument's frame."""
    hz = r.hz1 / GON_U * math.pi / 200.0
    v = r.v1 / GON_U * math.pi / 200.0
    s = r.sd
    h = s * math.sin(v)
    ch, sh, cv, sv = math.cos(hz), math.sin(hz), math.cos(v), math.sin(v)
    return [(-sh / h * R2CC, ch / h * R2CC, 0.0),
            (cv * ch / s * R2CC, cv * sh / s * R2CC, -sv / s * R2CC),
            (sv * ch * 1000, sv * sh * 1000, cv * 1000)]


def fmt_gon(u):
    return "%d.%05d" % (u // GON_U, u % GON_U)


def write_xml(args, rs, known, out):
    off = heights(rs, args.dh)
    sets = clusters(rs)
    s_hz = args.sigma_hz_arcsec / 0.324
    s_v = args.sigma_v_arcsec / 0.324
    c = args.centring_mm / 1000.0
    w = out.write
    w('<?xml version="1.0" ?>\n')
    w('<gama-local xmlns="http://www.gnu.org/software/gama/gama-local">\n')
    w('<network axes-xy="ne" angles="left-handed">\n')
    w('<description>%s</description>\n' % args.survey)
    w('<parameters sigma-apr="1" conf-pr="0.95" sigma-act="apriori" '
      'cov-band="-1" />\n')
    w('<points-observations>\n')
    ids = []
    for r in rs:
        for pid in (r.setup, r.id):
            if pid not in ids:
                ids.append(pid)
    for k in known:
        if k not in ids:
            fail("known point %s is not in the survey" % k)
    approx = {}
    if args.approx:
        root = strip_ns(ET.parse(args.approx).getroot())
        coords = root.find("coordinates")
        for p in coords.find("adjusted").findall("point"):
            approx[p.find("id").text] = [p.find(t).text for t in ("x", "y", "z")]
    for pid in ids:
        if pid in known:
            x, y, z = known[pid]
            w('<point id="%s" x="%.6f" y="%.6f" z="%.6f" fix="xyz" />\n'
              % (pid, x, y, z + off.get(pid, 0.0)))
        elif pid in approx:
            w('<point id="%s" x="%s" y="%s" z="%s" adj="xyz" />\n'
              % ((pid,) + tuple(approx[pid])))
        else:
            w('<point id="%s" adj="xyz" />\n' % pid)
    for si in sorted(sets):
        groups = sets[si]
        first = next(iter(groups.values()))[0]
        att = ' from_dh="%.3f"' % first.hi if args.dh else ""
        w('\n<obs from="%s"%s>\n' % (first.setup, att))
        diag, blocks = [], []
        for pid, grp in groups.items():
            rows = []
            for r in grp:
                dh = ' to_dh="%.3f"' % r.hr if args.dh else ""
                w('<direction to="%s" val="%s" />\n' % (pid, fmt_gon(r.hz1)))
                w('<z-angle to="%s" val="%s"%s />\n' % (pid, fmt_gon(r.v1), dh))
                w('<s-distance to="%s" val="%.5f"%s />\n' % (pid, r.sd, dh))
                sd = args.sigma_d_mm + args.sigma_d_ppm * r.sd / 1000.0
                diag += [s_hz ** 2, s_v ** 2, sd ** 2]
                rows += jac_rows(r)
            blocks.append(rows)
        n = len(diag)
        band = max(len(b) for b in blocks) - 1 if c > 0 else 0
        cov = [[0.0] * (band + 1) for _ in range(n)]
        i0 = 0
        for rows in blocks:
            for i, ai in enumerate(rows):
                for j in range(i, len(rows)):
                    aj = rows[j]
                    v = c * c * (ai[0] * aj[0] + ai[1] * aj[1] + ai[2] * aj[2]) \
                        if c > 0 else 0.0
                    if j == i:
                        v += diag[i0 + i]
                    if j - i <= band:
                        cov[i0 + i][j - i] = v
            i0 += len(rows)
        w('<cov-mat dim="%d" band="%d">\n' % (n, band))
        for i in range(n):
            w(" ".join("%.12g" % cov[i][k] for k in range(min(band + 1, n - i)))
              + "\n")
        w('</cov-mat>\n</obs>\n')
    w('\n</points-observations>\n</network>\n</gama-local>\n')


def strip_ns(root):
    for e in root.iter():
        if "}" in e.tag:
            e.tag = e.tag.split("}", 1)[1]
    return root


def inverse(m):
    """Inverse of a small symmetric positive definite matrix (lists)."""
    n = len(m)
    a = [list(r) + [1.0 if i == j else 0.0 for j in range(n)]
         for i, r in enumerate(m)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(a[r][c]))
        a[c], a[piv] = a[piv], a[c]
        d = a[c][c]
        a[c] = [v / d for v in a[c]]
        for r in range(n):
            if r != c and a[r][c] != 0.0:
                f = a[r][c]
                a[r] = [x - f * y for x, y in zip(a[r], a[c])]
    return [r[n:] for r in a]


def obs_rows(p_from, p_to, ku_from, ku_to, k_omega):
    """Design rows (direction cc, z-angle cc, s-distance mm) of one reading
    between two GaMa points, as {unknown index: coefficient} with the
    coordinates in mm and the orientation in cc."""
    dx = p_to[0] - p_from[0]
    dy = p_to[1] - p_from[1]
    dz = p_to[2] - p_from[2]
    h2 = dx * dx + dy * dy
    h = math.sqrt(h2)
    s2 = h2 + dz * dz
    s = math.sqrt(s2)
    g = [(-dy / h2 * R2CC / 1000, dx / h2 * R2CC / 1000, 0.0),
         (dx * dz / (h * s2) * R2CC / 1000, dy * dz / (h * s2) * R2CC / 1000,
          -h / s2 * R2CC / 1000),
         (dx / s, dy / s, dz / s)]
    rows = []
    for kind, gk in enumerate(g):
        row = {}
        for ku, sign in ((ku_to, 1.0), (ku_from, -1.0)):
            if ku is not None:
                for axis in range(3):
                    row[ku + axis] = row.get(ku + axis, 0.0) + sign * gk[axis]
        if kind == 0:
            row[k_omega] = -1.0
        rows.append(row)
    return rows


def write_ref(args, rs, known, out):
    off = heights(rs, args.dh)
    root = strip_ns(ET.parse(args.gama_out).getroot())
    coords = root.find("coordinates")
    # the cov-mat's rows are the unknowns in the order they are listed:
    # x, y, z of each adjusted point, then the orientations
    cm = coords.find("cov-mat")
    dim = int(cm.find("dim").text)
    band = int(cm.find("band").text)
    flt = iter(float(e.text) for e in cm.findall("flt"))
    cov = [[0.0] * dim for _ in range(dim)]
    for i in range(dim):
        for j in range(i, min(dim, i + band + 1)):
            cov[i][j] = cov[j][i] = next(flt)
    adjusted = {}
    first_unknown = {}
    k = 0
    for p in coords.find("adjusted").findall("point"):
        pid = p.find("id").text
        adjusted[pid] = [float(p.find(t).text) for t in ("x", "y", "z")]
        first_unknown[pid] = k
        k += 3
    orients = []
    for o in coords.find("orientation-shifts").findall("orientation"):
        orients.append((o.find("id").text, float(o.find("adj").text), k))
        k += 1
    if k != dim:
        fail("GaMa's covariance has %d rows for %d unknowns" % (dim, k))
    gama_xyz = {}
    for pid in adjusted:
        gama_xyz[pid] = adjusted[pid]
    for pid in known:
        x, y, z = known[pid]
        gama_xyz[pid] = [x, y, z + off.get(pid, 0.0)]

    w = out.write
    ver = root.find("network-general-parameters").get("gama-local-version")
    w("# reference: gama-local %s; %s with datum %s\n"
      % (ver, args.survey.split("/")[-1], args.known.split("/")[-1]))
    ids = []
    for r in rs:
        for pid in (r.setup, r.id):
            if pid not in ids:
                ids.append(pid)
    for pid in ids:
        h = off.get(pid, 0.0)
        x, y, z = gama_xyz[pid]
        if pid in adjusted:
            k0 = first_unknown[pid]
            sx, sy, sz = (math.sqrt(cov[k0 + a][k0 + a]) / 1000 for a in range(3))
        else:
            sx = sy = sz = 0.0
        w("point,%s,%.9f,%.9f,%.9f,%.6e,%.6e,%.6e\n"
          % (pid, x, y, z - h, sx, sy, sz))
    sets = clusters(rs)
    if len(orients) != len(sets):
        fail("GaMa has %d orientations for %d set-ups" % (len(orients), len(sets)))
    for si, (sid, om, ko) in zip(sorted(sets), orients):
        w("orientation,%d,%s,%.10f,%.6e\n"
          % (si, sid, om * math.pi / 200.0, math.sqrt(cov[ko][ko]) / R2CC))

    # GaMa lists the observations cluster by cluster in input order: per
    # set-up, per target group, per reading: direction, z-angle, s-distance.
    # Residual analysis: Q_vv = C - A S Aᵀ (S GaMa's covariance of the
    # unknowns, A the design rows at GaMa's adjusted points), per target
    # group: redundancy (Q_vv P)_ii, w = (P v)_i / sqrt((P Q_vv P)_ii).
    obs = list(root.find("observations"))
    s_hz = args.sigma_hz_arcsec / 0.324
    s_v = args.sigma_v_arcsec / 0.324
    c = args.centring_mm / 1000.0
    res = {}
    k = 0
    for si, (sid, om, ko) in zip(sorted(sets), orients):
        for pid, grp in sets[si].items():
            v, crow, arow, gama = [], [], [], []
            for r in grp:
                arow += obs_rows(gama_xyz[r.setup], gama_xyz[pid],
                                 first_unknown.get(r.setup),
                                 first_unknown.get(pid), ko)
                sd = args.sigma_d_mm + args.sigma_d_ppm * r.sd / 1000.0
                crow += [s_hz ** 2, s_v ** 2, sd ** 2]
                for kind, tag in (("hz", "direction"), ("v", "zenith-angle"),
                                  ("sd", "slope-distance")):
                    e = obs[k]
                    k += 1
                    if e.tag != tag or e.find("to").text != pid \
                            or e.find("from").text != r.setup:
                        fail("GaMa's observation %d is %s to %s, expected %s "
                             "to %s" % (k, e.tag, e.find("to").text, tag, pid))
                    o = float(e.find("obs").text)
                    a = float(e.find("adj").text)
                    if kind == "sd":
                        v.append((o - a) * 1000)                 # mm
                    else:
                        v.append(((o - a + 200.0) % 400.0 - 200.0) * 1e4)  # cc
                    f = e.find("f")
                    sr = e.find("std-residual")
                    gama.append((float(f.text) if f is not None else float("nan"),
                                 float(sr.text) if sr is not None else float("nan")))
            n = len(v)
            jac = [jac_rows(r) for r in grp]
            jac = [row for rows in jac for row in rows]
            C = [[(c * c * sum(x * y for x, y in zip(jac[i], jac[j]))
                   if c > 0 else 0.0) + (crow[i] if i == j else 0.0)
                  for j in range(n)] for i in range(n)]
            P = inverse(C)
            Q = [[C[i][j] - sum(ai * cov[p][q] * aj
                                for p, ai in arow[i].items()
                                for q, aj in arow[j].items())
                  for j in range(n)] for i in range(n)]
            Pv = [sum(P[i][j] * v[j] for j in range(n)) for i in range(n)]
            for i in range(n):
                red = sum(Q[i][j] * P[j][i] for j in range(n))
                PQP = sum(P[i][a] * Q[a][b] * P[b][i]
                          for a in range(n) for b in range(n))
                wi = Pv[i] / math.sqrt(PQP) if PQP > 0 else float("nan")
                r = grp[i // 3]
                kind = ("hz", "v", "sd")[i % 3]
                vi = v[i] / 1000 if kind == "sd" else v[i] / R2CC
                gw = math.copysign(gama[i][1], v[i])
                if kind == "v" and r.face == 2:
                    vi, wi, gw = -vi, -wi, -gw
                res[(id(r), kind)] = (vi, red, wi, gama[i][0], gw)
    if k != len(obs):
        fail("GaMa lists %d observations, the survey has %d" % (len(obs), k))
    for r in rs:
        for kind in ("hz", "v", "sd"):
            w("obs,%d,%s,%s,%.6e,%.6f,%.4f,%.3f,%.3f\n"
              % ((r.setup_index, r.id, kind) + res[(id(r), kind)]))
    summ = root.find("network-processing-summary")
    sd = summ.find("standard-deviation")
    w("sigma0,%.6f\n" % float(sd.find("aposteriori").text))
    w("redundancy,%d\n" % int(summ.find("project-equations")
                                .find("degrees-of-freedom").text))


def main(argv=None):
    ap = argparse.ArgumentParser(description="Raw survey to GNU GaMa and back "
                                 "(see the header of this file).")
    ap.add_argument("mode", choices=("xml", "ref"))
    ap.add_argument("survey")
    ap.add_argument("known")
    ap.add_argument("gama_out", nargs="?")
    ap.add_argument("--sigma-hz-arcsec", type=float, default=1.0)
    ap.add_argument("--sigma-v-arcsec", type=float, default=1.0)
    ap.add_argument("--sigma-d-mm", type=float, default=1.0)
    ap.add_argument("--sigma-d-ppm", type=float, default=1.5)
    ap.add_argument("--centring-mm", type=float, default=0.0)
    ap.add_argument("--approx", metavar="GAMA-OUT.xml",
                    help="xml: approximate values from an earlier run's "
                         "adjusted coordinates and orientations")
    ap.add_argument("--dh", action="store_true",
                    help="instrument/reflector heights as GaMa's from_dh/to_dh")
    args = ap.parse_args(argv)
    rs = read_survey(args.survey)
    if not rs:
        fail("%s: no observations" % args.survey)
    known = read_known(args.known)
    if args.mode == "xml":
        write_xml(args, rs, known, sys.stdout)
    else:
        if not args.gama_out:
            fail("ref needs GaMa's XML output")
        write_ref(args, rs, known, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
