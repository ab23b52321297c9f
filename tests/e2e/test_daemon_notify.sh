#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_notify.sh — the systemd side of lmscald without systemd: a
# datagram socket stands in for $NOTIFY_SOCKET and collects READY=1, the
# STATUS= lines (per scanner: state, scans/s, spheres) and WATCHDOG=1 at
# half of WATCHDOG_USEC, then STOPPING=1 on SIGTERM.  The same run records
# the raw stream (record:), and replaying the recording gives the scans
# the live run counted.  Skipped without python3 (the socket end).
set -u
. tests/e2e/daemon_common.sh
need_cmd python3

start_notify 30

write_scene 1000
start_sim
write_config "$T/cfg.yaml" "$SIM_PORT" "    record: $T/rec.bin"
NOTIFY_SOCKET=$T/notify.sock WATCHDOG_USEC=1000000 start_daemon "$T/cfg.yaml"
wait_for 5 has '^[0-9.]* READY=1' "$T/notify.log" || fail "no READY=1"
wait_for 10 has 'STATUS=rear: streaming [0-9.]* scans/s, [0-9]* spheres ([0-9]* locked)' "$T/notify.log" ||
	fail "no streaming STATUS= line"
wait_for 10 has 'STATUS=rear: streaming 2[0-9].[0-9] scans/s, 2 spheres (2 locked)' "$T/notify.log" ||
	{ grep STATUS "$T/notify.log" | tail -n 3; fail "STATUS does not show ~25 scans/s and the locked sphere"; }
ok "READY=1 and STATUS=: $(grep STATUS= "$T/notify.log" | tail -n 1 | cut -d' ' -f2-)"
wait_line 5 'WATCHDOG=1' "$T/notify.log" || fail "no WATCHDOG=1"
t0=$(grep -m 1 'WATCHDOG=1' "$T/notify.log" | cut -d' ' -f1)
# the 3 s window is complete once a ping after it has come
wait_for 10 awk -v t0="$t0" '/WATCHDOG=1/ && $1 > t0 + 3.0 { f = 1 } END { exit !f }' "$T/notify.log" ||
	fail "WATCHDOG=1 pings stopped within 3 s of the first"
# pings every 0.5 s: 6 or 7 within the 3 s after the first one
n=$(awk -v t0="$t0" '/WATCHDOG=1/ && $1 <= t0 + 3.0 { n++ } END { print n + 0 }' "$T/notify.log")
[ "$n" -ge 6 ] && [ "$n" -le 8 ] || fail "$n WATCHDOG=1 pings in the 3 s after the first, want 6..7 (every 0.5 s)"
ok "WATCHDOG=1: $n pings in 3 s"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC"
has 'STOPPING=1' "$T/notify.log" || fail "no STOPPING=1"
ok "STOPPING=1 on SIGTERM"

# the recording replays: its scans are what the live run received
[ -s "$T/rec.bin" ] || fail "nothing recorded"
s=$(timeout 60 "$LMSCALD" -c "$T/cfg.yaml" -o "$T/replay.jsonl" --replay "$T/rec.bin" 2>/dev/null) ||
	fail "replay of the recording failed"
case "$s" in
	*'"bad_frames":0,'*'"gaps":0,'*) ;;
	*) fail "recording replay: $s" ;;
esac
scans=$(printf '%s' "$s" | sed -n 's/.*"scans":\([0-9]*\).*/\1/p')
[ "$scans" -gt 50 ] || fail "recording holds only $scans scans"
fixes=$(printf '%s' "$s" | sed -n 's/.*"fixes":\([0-9]*\).*/\1/p')
[ "$fixes" -eq 2 ] || fail "recording replay: $fixes fixes, want the two spheres"
ok "recorded stream replays: $s"
echo PASS
