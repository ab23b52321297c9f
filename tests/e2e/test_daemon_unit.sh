#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_unit.sh — etc/lmscald.service passes `systemd-analyze verify`
# (with ExecStart pointed at the built binary) and its offline security
# exposure is "OK" or better.  Skipped when systemd-analyze is absent.
set -u
. tests/e2e/lib.sh
need_cmd systemd-analyze
tmp=$T
bin=$(cd "$BUILDDIR" && pwd)/lmscald
need_built "$bin"
sed "s#/usr/local/sbin/lmscald#$bin#g" etc/lmscald.service > "$tmp/lmscald.service"

out=$(timeout 60 systemd-analyze verify "$tmp/lmscald.service" 2>&1); rc=$?
if [ $rc -ne 0 ] || [ -n "$out" ]; then
	echo "FAIL: systemd-analyze verify (rc $rc):"
	printf '%s\n' "$out"
	exit 1
fi
echo "ok: systemd-analyze verify clean"

# It keeps restarting, spaced: no start limit, RestartSec of at least 1 s.
grep -qx 'StartLimitIntervalSec=0' etc/lmscald.service || { echo "FAIL: no StartLimitIntervalSec=0: systemd would stop restarting"; exit 1; }
grep -qx 'Restart=always' etc/lmscald.service || { echo "FAIL: not Restart=always"; exit 1; }
rs=$(sed -n 's/^RestartSec=\([0-9]*\)$/\1/p' etc/lmscald.service)
[ -n "$rs" ] && [ "$rs" -ge 1 ] || { echo "FAIL: RestartSec='$rs', want whole seconds >= 1"; exit 1; }
echo "ok: restarted without a start limit, every ${rs} s at most"

if ! timeout 60 systemd-analyze security --offline=yes "$tmp/lmscald.service" > "$tmp/sec" 2>&1; then
	if grep -q "unrecognized option\|Unknown option" "$tmp/sec"; then
		skip "this systemd-analyze has no --offline"
	fi
fi
line=$(grep "Overall exposure level" "$tmp/sec")
echo "$line"
level=$(printf '%s\n' "$line" | sed -n 's/.*: \([0-9.]*\) \([A-Z]*\).*/\1 \2/p')
score=${level% *}; word=${level#* }
case "$word" in
	OK|SAFE) ;;
	*) echo "FAIL: exposure '$word' ($score), want OK or SAFE"; exit 1 ;;
esac
# OK is exposure < 5.0 (systemd's scale): check the number as well
awk -v s="$score" 'BEGIN { exit !(s + 0 < 5.0) }' || { echo "FAIL: exposure $score >= 5.0"; exit 1; }
echo "ok: exposure $score $word"
# the hardening the contract names is present
for k in DynamicUser=yes ProtectSystem=strict NoNewPrivileges=yes DevicePolicy=closed Type=notify \
         WatchdogSec=10 'CapabilityBoundingSet=$' RestrictAddressFamilies= SupplementaryGroups=lmscald-beep; do
	grep -q "^$k" etc/lmscald.service || { echo "FAIL: etc/lmscald.service lacks $k"; exit 1; }
done
grep -q 'ATTRS{name}=="PC Speaker"' etc/70-lmscald-beeper.rules &&
	grep -q 'GROUP="lmscald-beep"' etc/70-lmscald-beeper.rules ||
	{ echo "FAIL: udev rule does not restrict the beeper to group lmscald-beep"; exit 1; }
echo "PASS"
