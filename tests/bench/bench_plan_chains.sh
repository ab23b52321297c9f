# SPDX-License-Identifier: BSD-2-Clause
# bench_plan_chains.sh — `lmscal plan` against simulated calibrations through
# the whole chain, without waiting on real time (tools/plan-chains.py:
# lms511-sim --capture -> lmscald --replay -> lms511-sim --survey -> lmscal
# solve, seeds of its own per run for the range and the survey noise), for
# four geometries (the demo's spheres; plan --count 3 and --count 4
# recommendations; four hand-placed spheres at 1.3-3.2 m on both sides) on
# two scenes, the demo road at -1.74 m and 0.6 m lower at -2.34 m in the
# vehicle frame, with the demo's 12 s dwell, each run's spheres moved by up
# to 6 mm in the scan plane (the footprint's error of a fix varies over
# placements as the fix sigmas assume).  Prints, per geometry and
# parameter, the predicted sigma, the spread s of the solved extrinsics,
# s/sigma with its 95 % chi interval, the mean error, the error of a
# noiseless chain at the planned places (its bias) and the sigma solve
# reported; per parameter the ratio pooled over the eight geometries.
#   1. the demo's survey: coordinates at ts_sigma_m 1 mm,
#      BENCH_PLAN_CHAINS_RUNS (20) runs each;
#   2. a survey ten times finer (0.1 mm, the feature point exact as the
#      simulator has it), where the spheres' fixes make most of the sigmas,
#      BENCH_PLAN_CHAINS_FINE_RUNS (10) runs each.
#   3. the survey as a surveyor takes it: raw readings from two free
#      set-ups in two faces (lms511-sim --survey-raw; 1", 1 mm + 1.5 ppm,
#      0.5 mm centring, the demo vehicle file's instrument block), adjusted
#      by the solve as one network, the feature mark drawn per run by the
#      vehicle file's 1 mm allowance (--feature-draw: the part of the
#      prediction the simulator's exact mark leaves out) and the plan's
#      six-sphere recommendation besides (--more-counts 6: its best under
#      this survey), BENCH_PLAN_CHAINS_RAW_RUNS (20) runs each; its last
#      lines give the root mean square error per geometry and the worst
#      angle against the demo's spheres.
# Targets: every pooled s/sigma within 25 % of 1 (>= 80 runs each), no
# geometry outside its 95 % interval; with the raw survey, the
# recommendation's worst angular RMSE <= 0.03 deg, every translation's
# <= 1 mm, and its worst angle >= 20 % below the demo's (issue 22).  Figures only: exit 1 when a chain
# breaks.  About 10 min on two busy cores.  BENCH_PLAN_CHAINS_SEED (1).
set -u
BUILDDIR=${BUILDDIR:-build}
SEED=${BENCH_PLAN_CHAINS_SEED:-1}
rc=0
echo "bench_plan_chains: 1. the demo's survey"
python3 tools/plan-chains.py --builddir "$BUILDDIR" --runs "${BENCH_PLAN_CHAINS_RUNS:-20}" \
	--seed "$SEED" --jobs 2 --jitter-mm 6 || rc=1
echo "bench_plan_chains: 2. a survey at 0.1 mm"
python3 tools/plan-chains.py --builddir "$BUILDDIR" --runs "${BENCH_PLAN_CHAINS_FINE_RUNS:-10}" \
	--seed "$((SEED + 3000000))" --jobs 2 --jitter-mm 6 --ts-sigma-mm 0.1 --feature-sigma-mm 0.001 || rc=1
echo "bench_plan_chains: 3. a raw survey, two free set-ups in two faces"
python3 tools/plan-chains.py --builddir "$BUILDDIR" --runs "${BENCH_PLAN_CHAINS_RAW_RUNS:-20}" \
	--seed "$((SEED + 6000000))" --jobs 2 --jitter-mm 6 --raw-survey 2,2 --feature-draw 1 \
	--more-counts 6 || rc=1
exit $rc
