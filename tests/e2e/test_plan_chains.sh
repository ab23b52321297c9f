#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# sanitized: no — the statistics of 40 chains; the capture and replay they run go through make check sanitized in test_daemon_replay.sh, test_sim_cli.sh and test_daemon_device.sh
# test_plan_chains.sh — `lmscal plan`'s predicted sigmas against the spread
# of simulated calibrations through the whole chain (tools/plan-chains.py:
# lms511-sim --capture, lmscald --replay, lms511-sim --survey, lmscal solve),
# 10 runs for each of four geometries: the demo's spheres and the plan's
# --count 3 recommendation on the demo road (-1.74 m), the --count 4
# recommendation and four hand-placed spheres on a road 0.6 m lower, with a
# 6 s dwell.  Each run has seeds of its own (fixed, so a result repeats) and
# moves the spheres by up to 6 mm in the scan plane (about a beam spacing):
# the beam footprint's error of a fix depends on where the beams fall, and
# the fix sigmas (lmscald's and the plan's) hold it as a random term over
# placements, which one fixed placement would not show in the spread.  The
# survey of each run sees the feature mark off its nominal place by a draw
# of the vehicle file's allowance (--feature-draw), which the plan and the
# solve count and the simulator would otherwise leave out.
# Fails when a chain breaks, when a sphere the plan has locking gives no
# single fix, or when a ratio s/sigma leaves its chi interval: per parameter
# pooled over the four geometries (36 degrees of freedom) at 1 - 0.001/6,
# per geometry and parameter (9) at 1 - 0.001/24, so that the 30 checks
# together fail by chance with probability at most 0.1 % when the
# predictions hold.  A parameter whose sigma the plan gives 1.5x too small
# fails its pooled check one time in two, one 1.6x too large one time in
# three (tools/plan-chains.py --runs and --check trade that against the
# time: 10 runs keep the script near a minute beside make test's others).
# Measured: a plan told a 2 mm total station (the scenes have 1 mm) fails all
# six pooled checks; one told 1.5 mm passes them.
set -u
. tests/e2e/lib.sh
need_built "$LMSCAL" "$LMSCALD" "$SIM"
need_cmd python3
SHOW_ON_FAIL=$T/out

start=$(date +%s)
python3 tools/plan-chains.py --builddir "$BUILDDIR" --lmscal "$LMSCAL" --runs 10 --jobs 2 \
	--dwell 6 --jitter-mm 6 --feature-draw 1 --seed 7001 --noiseless 0 --check 0.999 --workdir "$T/w" \
	--only g-1.74:demo,g-1.74:rec,g-2.34:rec4,g-2.34:spread > "$T/out" 2>&1
rc=$?
sed -n '/^pooled/,$p' "$T/out"
[ $rc -eq 0 ] || fail "plan and chains disagree (exit $rc)"
[ "$(grep -c '^g-[0-9.+-]*:[a-z0-9]*: 10 runs (0 lost)' "$T/out")" -eq 4 ] || fail "not 10 runs for each of the four geometries"
[ "$(grep -c ' s/sigma .*within\| s/sigma .*OUTSIDE' "$T/out")" -eq 6 ] || fail "not six pooled ratios"
ok "plan against 40 chains: every pooled and per-geometry ratio inside its interval ($(($(date +%s) - start)) s)"
echo PASS
