# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# Whole system, three scanners in one daemon: the rear scanner (spheres on
# the +y side) and two roof-side scanners (spheres on the negative side),
# each a simulated LMS511 on loopback.  Every scanner's three spheres must be
# logged as final fixes and each solve must recover that scanner's true
# extrinsics within the tolerance of the simulated noise.
. tests/e2e/system_lib.sh
for s in rear left right; do sys_sim "$s" "$SYS/$s.yaml" --speed 4 --seed 3; done
sys_config "$T/lmscald.yaml"
sys_daemon "$T/lmscald.yaml" "$T/results.jsonl"
for s in rear left right; do
	sys_wait_finals "$T/results.jsonl" "$s" 3 40 || fail "$s: fewer than 3 final fixes"
done
sys_stop_daemon
sys_log_valid "$T/results.jsonl"
for s in rear left right; do
	n=$(sys_finals "$T/results.jsonl" "$s")
	ok "$s: $n final fixes"
	sys_solve "$s" "$SYS/$s.yaml" "$T/results.jsonl"
done
# The roof scanners' fixes are on the negative side of their scan planes.
grep '"scanner":"left"' "$T/results.jsonl" | grep '"state":"final"' | grep -q '"y":-0\.0' ||
	fail "left: final fixes are not on the negative side"
ok "three scanners in one daemon"
