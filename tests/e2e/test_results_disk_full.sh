#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_results_disk_full.sh — the results directory on a tmpfs that fills
# up under the running daemon.  A lock made while the disk is full is not
# heard as locked: it gets the "not saved" tone and a crit line, stays
# queued, and once space returns the queue is written in order and the
# lock tone plays.  The disk is filled again and the daemon killed with
# SIGKILL: every lock that was heard is in the log afterwards.
DUR_TMPFS_SIZE=512k
. tests/e2e/durable_lib.sh
need_cmd python3
# STATUS= lines, to see the held records named there.
start_notify 120
write_cycle_scene 30 4
start_sim
dur_config "$T/cfg.yaml" "$SIM_PORT"
NOTIFY_SOCKET=$T/notify.sock dur_start "$T/cfg.yaml"
wait_for 15 at_least 1 'locked: saved in' "$T/daemon.err" || fail "no lock saved on a free disk"
ok "first lock saved and heard"

fill_disk
wait_for 40 has 'locked but NOT SAVED' "$T/daemon.err" || fail "a lock on a full disk was not reported"
has '<2>results: \[rear\] sphere [0-9]* locked but NOT SAVED (.*No space left on device)' "$T/daemon.err" ||
	fail "the not-saved line is not crit or does not name ENOSPC"
wait_for 5 has '^<6>beep: not-saved' "$T/daemon.err" || fail "no not-saved tone"
held=$(sed -n 's/.*sphere \([0-9]*\) locked but NOT SAVED.*/\1/p' "$T/daemon.err" | head -n 1)
cat "$RDIR"/*.jsonl | grep -q "\"id\":$held,\"state\":\"locked\"" && fail "sphere $held is in the log yet was reported not saved"
wait_for 5 has 'STATUS=.*; results: [0-9]* records\{0,1\} not saved yet' "$T/notify.log" ||
	fail "STATUS= does not say that records wait"
ok "disk full: sphere $held not saved, crit line, tone, STATUS= says so"

rm -f "$MNT/fill"
wait_for 10 has "sphere $held locked: saved [0-9.]* s late" "$T/daemon.err" ||
	fail "sphere $held not written once space returned"
cat "$RDIR"/*.jsonl | grep -q "\"id\":$held,\"state\":\"locked\"" || fail "sphere $held not in the log"
# In order: ids of the sphere records never go back within the file,
# except for updates and finals of an earlier sphere written after a later lock.
python3 - "$RDIR" <<'PY' || fail "records flushed out of order"
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/*.jsonl"):
    t = []
    for line in open(f):
        if line.endswith("}\n"):
            j = json.loads(line)
            t.append(j["time"])
    if t != sorted(t):
        sys.exit("%s: times go back" % f)
PY
ok "space back: the queue written in order, sphere $held heard late"

fill_disk
n0=$(grep -c 'locked but NOT SAVED' "$T/daemon.err")
wait_for 40 sh -c "[ \$(grep -c 'locked but NOT SAVED' '$T/daemon.err') -gt $n0 ]" ||
	fail "no second not-saved lock"
sleep 1
dur_kill9
rm -f "$MNT/fill"
dur_check_heard
dur_log_valid
echo PASS
