#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_resolve.sh — a scanner whose host name never resolves does
# not stall the others.  In private mount and network namespaces the
# resolver is pointed at a name server on 127.0.0.1 that takes every query
# and never answers.  The second scanner is configured by such a name; the
# first, against lms511-sim, must still lock both spheres in the usual
# time, and WATCHDOG=1 must keep coming at least once per WATCHDOG_USEC
# (measured on a datagram socket standing in for $NOTIFY_SOCKET).
# Needs root (unshare, mount) and python3 (the silent name server and the
# notify socket); skipped (exit 77, with the reason) otherwise.
set -u
if [ -z "${LMSCAL_IN_NS:-}" ]; then
	# lib.sh, with its skip(), is sourced only inside the namespaces
	[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for unshare -m -n"; exit 77; }
	command -v python3 >/dev/null 2>&1 || { echo "SKIP: python3 not installed"; exit 77; }
	command -v ip >/dev/null 2>&1 || { echo "SKIP: ip (iproute2) not installed"; exit 77; }
	unshare -m -n true 2>/dev/null || { echo "SKIP: unshare -m -n not permitted here"; exit 77; }
	LMSCAL_IN_NS=1 exec unshare -m -n sh "$0" "$@"
fi
. tests/e2e/daemon_common.sh
ip link set lo up || fail "cannot bring up lo in the new network namespace"
mount --make-rprivate / 2>/dev/null
printf 'nameserver 127.0.0.1\noptions timeout:30 attempts:2\n' > "$T/resolv.conf"
printf 'hosts: files dns\n' > "$T/nsswitch.conf"
mount --bind "$T/resolv.conf" /etc/resolv.conf || fail "cannot bind-mount resolv.conf"
mount --bind "$T/nsswitch.conf" /etc/nsswitch.conf || fail "cannot bind-mount nsswitch.conf"

# A name server that reads every query and answers none.
cat > "$T/silent_dns.py" <<'EOP'
import socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 53))
s.settimeout(0.5)
end = time.time() + float(sys.argv[2])
n = 0
while time.time() < end:
    try:
        s.recv(4096)
        n += 1
        open(sys.argv[1], "w").write("%d\n" % n)
    except socket.timeout:
        pass
EOP
python3 "$T/silent_dns.py" "$T/dns.count" 60 &
PIDS="$PIDS $!"

start_notify 60

write_scene 1000
start_sim
write_config "$T/cfg.yaml" "$SIM_PORT" "  - name: left
    host: scanner-left.lmscal.test
    port: 2112
    side: positive
    connect_timeout_s: 3
    answer_timeout_s: 1"
NOTIFY_SOCKET=$T/notify.sock WATCHDOG_USEC=1000000 start_daemon "$T/cfg.yaml"
wait_for 5 has '^[0-9.]* READY=1' "$T/notify.log" || fail "no READY=1"
t_ready=$(grep -m 1 'READY=1' "$T/notify.log" | cut -d' ' -f1)

# The first scanner locks both spheres in the usual time (the e2e tests
# give a lock 10 s) while the second one's lookups hang.
wait_for 10 at_least 2 '"state":"locked"' "$T/results.jsonl" ||
	fail "the healthy scanner locked $(count '"state":"locked"' "$T/results.jsonl") of 2 spheres in 10 s"
ok "rear locked both spheres while left's name does not resolve"
# The lookup really hung: queries reached the silent server, and the
# daemon ended it after the scanner's connect_timeout_s.
wait_for 10 has 'cannot resolve scanner-left.lmscal.test: no answer within' "$T/daemon.err" ||
	fail "no ended lookup reported (was the name server asked?)"
[ -s "$T/dns.count" ] || fail "the silent name server saw no query"
ok "left: lookup ended at its timeout ($(cat "$T/dns.count") queries unanswered)"
sleep 4
# A lookup process is a fork of the daemon (same command line): stop the
# daemon while one runs; none may outlive it.
wait_for 10 sh -c "pgrep -f -- '[-]c $T/cfg.yaml' | grep -qvx '$D_PID'" || fail "no lookup process while the name hangs"
stop_daemon
[ "$D_RC" -eq 0 ] || fail "exit $D_RC"
wait_for 3 sh -c "! pgrep -f -- '[-]c $T/cfg.yaml'" || fail "a lookup process outlived the daemon"
ok "lookups run in a child process, which ends with the daemon"

# WATCHDOG=1 at half of WATCHDOG_USEC; the gap between pings never
# reaches WATCHDOG_USEC (systemd would kill the daemon).
gaps=$(awk -v t0="$t_ready" '/WATCHDOG=1/ && $1 >= t0 { if (p) { g = $1 - p; if (g > m) m = g; n++ } p = $1 }
	END { printf "%d %.3f\n", n, m }' "$T/notify.log")
n=${gaps% *}; maxgap=${gaps#* }
[ "$n" -ge 10 ] || fail "only $n WATCHDOG=1 intervals seen"
awk -v m="$maxgap" 'BEGIN { exit !(m < 1.0) }' ||
	fail "WATCHDOG=1 came $maxgap s apart, WATCHDOG_USEC is 1 s"
ok "WATCHDOG=1: $n intervals, the longest $maxgap s (limit 1 s)"
echo PASS
