# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# Whole system under a stalling stream: the simulated scanner stops sending
# 3 s into every connection.  The scan watchdog must reconnect each time,
# the fixes still come together, and the solver must give the answer of a
# clean run within the tolerance of the simulated noise.  (Frame-level
# faults and a dropped connection: test_system_faults.sh.)
. tests/e2e/system_lib.sh

sys_sim rear "$SYS/rear.yaml" --speed 4 --seed 5 --faults stall=3
sys_config "$T/stall.yaml"
sys_daemon "$T/stall.yaml" "$T/stall.jsonl"
wait_for 60 at_least 2 '"event":"connected"' "$T/stall.jsonl" ||
	fail "the scan watchdog did not reconnect after a stall"
wait_for 40 has '"state":"final".*"x":2\.2' "$T/stall.jsonl" || fail "stall: the third sphere was never finished"
sys_stop_daemon
sys_log_valid "$T/stall.jsonl"
ok "stall: $(grep -c '"event":"connected"' "$T/stall.jsonl") connections"
sys_solve rear "$SYS/rear.yaml" "$T/stall.jsonl"
