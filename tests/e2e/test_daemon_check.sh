#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_check.sh — `lmscald -n`: exit 0 on valid configurations,
# 1 with FILE:LINE:COL lines on stderr for invalid ones.
set -u
. tests/e2e/daemon_common.sh

for f in etc/lmscald.yaml tests/data/config/good-minimal.yaml tests/data/config/good-three.yaml; do
	timeout 10 "$LMSCALD" -n -c "$f" 2> "$T/err"; rc=$?
	[ $rc -eq 0 ] || { cat "$T/err"; fail "-n on $f: exit $rc, want 0"; }
	[ -s "$T/err" ] && fail "-n on valid $f printed: $(cat "$T/err")"
done
ok "valid configurations accepted"

check_bad() { # FILE EXPECTED-LINE
	timeout 10 "$LMSCALD" -n -c "$1" 2> "$T/err"; rc=$?
	[ $rc -eq 1 ] || fail "-n on $1: exit $rc, want 1"
	grep -qxF "$2" "$T/err" || { cat "$T/err"; fail "-n on $1: no line '$2'"; }
	# every line has the FILE:LINE:COL: form
	if grep -v "^$1:[0-9]*:[0-9]*: " "$T/err" | grep -q .; then
		cat "$T/err"; fail "-n on $1: a line without FILE:LINE:COL"
	fi
}
check_bad tests/data/config/bad-duplicate-name.yaml \
	"tests/data/config/bad-duplicate-name.yaml:5:11: scanners[1].name: duplicate scanner name 'rear' (first at line 2)"
check_bad tests/data/config/bad-unknown-key.yaml \
	"tests/data/config/bad-unknown-key.yaml:5:5: scanners[0]: unknown key 'baud'"
check_bad tests/data/config/bad-range.yaml \
	"tests/data/config/bad-range.yaml:4:11: scanners[0].port: 99999 out of range [1, 65535]"
check_bad tests/data/config/bad-range.yaml \
	"tests/data/config/bad-range.yaml:7:13: sphere.radius_m: -1 out of range [0.005, 1]"
check_bad "$T/missing.yaml" "$T/missing.yaml:0:0: cannot open: No such file or directory"
ok "invalid configurations rejected with positions"

# the daemon itself refuses to start on an invalid file, exit 1
timeout 10 "$LMSCALD" -c tests/data/config/bad-range.yaml -o "$T/r.jsonl" 2> "$T/err"; rc=$?
[ $rc -eq 1 ] || fail "start with an invalid config: exit $rc, want 1"
grep -q '^<3>config: tests/data/config/bad-range.yaml:4:11: ' "$T/err" || fail "no <3> prefixed error"
[ -e "$T/r.jsonl" ] && fail "results log created despite the invalid config"
# usage errors
timeout 10 "$LMSCALD" --bogus 2>/dev/null; [ $? -eq 2 ] || fail "unknown option: want exit 2"
timeout 10 "$LMSCALD" -c etc/lmscald.yaml --scanner rear 2>/dev/null; [ $? -eq 2 ] || fail "--scanner without --replay"
ok "start-up refusals"
echo PASS
