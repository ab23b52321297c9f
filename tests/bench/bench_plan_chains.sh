# SPDX-License-Identifier: BSD-2-Clause
# bench_plan_chains.sh — `lmscal plan` against simulated calibrations through
# the whole chain, without waiting on real time (tools/plan-chains.py:
# lms511-sim --capture -> lmscald --replay -> lms511-sim --survey -> lmscal
# solve, seeds of its own per run for the range and the survey noise), for
# four geometries (the demo's spheres; plan --count 3 and --count 4
# recommendations; four hand-placed spheres at 1.3-3.2 m on both sides) on
# two scenes, the demo road at -1.74 m and 0.6 m lower at -2.34 m in the
# vehicle frame, with the demo's 12 s dwell and a coordinate survey at
# ts_sigma_m (the simulator writes no raw readings).  Prints, per geometry
# and parameter, the predicted sigma, the spread s of the solved extrinsics,
# s/sigma with its 95 % chi interval, the mean error and the error of a
# noiseless chain (its bias); per parameter the ratio pooled over the eight.
# Targets: every pooled s/sigma within 25 % of 1 (>= 80 runs each), no
# geometry outside its 95 % interval.  Figures only: exit 1 when a chain
# breaks.  BENCH_PLAN_CHAINS_RUNS (default 20 per geometry: 160 per pooled
# figure, ~3 min on two busy cores), BENCH_PLAN_CHAINS_SEED (default 1).
set -u
BUILDDIR=${BUILDDIR:-build}
exec python3 tools/plan-chains.py --builddir "$BUILDDIR" --runs "${BENCH_PLAN_CHAINS_RUNS:-20}" \
	--seed "${BENCH_PLAN_CHAINS_SEED:-1}" --jobs 2
