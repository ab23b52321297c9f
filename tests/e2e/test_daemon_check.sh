#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_daemon_check.sh — `lmscald -n`: exit 0 on valid configurations,
# 1 with FILE:LINE:COL lines on stderr for invalid ones.
set -u
. tests/e2e/daemon_common.sh

# -o: the configurations name /var/lib/lmscald, which -n checks too
for f in etc/lmscald.yaml tests/data/config/good-minimal.yaml tests/data/config/good-three.yaml; do
	timeout 10 "$LMSCALD" -n -c "$f" -o "$T/ok.jsonl" 2> "$T/err"; rc=$?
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
	"tests/data/config/bad-unknown-key.yaml:5:5: scanners[0]: unknown key 'baud' (allowed: name, host, port, side, scan_config, frequency_hz, resolution_deg, echo, connect_timeout_s, answer_timeout_s, boot_timeout_s, watchdog_scans, login_level, password_hash, record, range_noise_m)"
check_bad tests/data/config/bad-range.yaml \
	"tests/data/config/bad-range.yaml:4:11: scanners[0].port: 99999 out of range [1, 65535]"
check_bad tests/data/config/bad-range.yaml \
	"tests/data/config/bad-range.yaml:7:13: sphere.radius_m: -1 out of range [0.005, 1]"
# a pair the device would refuse at every connection: refused here, with the pairs it takes
check_bad tests/data/config/bad-scan-mode.yaml \
	"tests/data/config/bad-scan-mode.yaml:6:21: scanners[0]: 50 Hz at 0.25° is not a scan configuration of the LMS5xx (it accepts 25 Hz: 0.1667 0.25 0.5 1°; 35 Hz: 0.25 0.5°; 50 Hz: 0.3333 0.5 1°; 75 Hz: 0.5 1°; 100 Hz: 0.6667 1°)"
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

# The results place: where the start refuses, -n refuses, with the reason;
# where -n accepts, nothing is created by it.
: > "$T/plain"
results_cfg() { # FILE DIR
	sed "s|^  dir: .*|  dir: $2|" tests/data/config/good-minimal.yaml > "$1"
}
refused_both() { # CONFIG WHY
	timeout 10 "$LMSCALD" -n -c "$1" 2> "$T/err"; rc=$?
	[ $rc -eq 1 ] || fail "-n with $2: exit $rc, want 1"
	grep -q '^lmscald: results log: ' "$T/err" || { cat "$T/err"; fail "-n with $2: no reason given"; }
	timeout 10 "$LMSCALD" -c "$1" 2> "$T/err2"; rc=$?
	[ $rc -eq 1 ] || fail "start with $2: exit $rc, want 1 (so -n must refuse it too)"
}
results_cfg "$T/c1.yaml" "$T/plain/sub"
refused_both "$T/c1.yaml" "a results dir under a regular file"
grep -qi 'not a directory' "$T/err" || { cat "$T/err"; fail "-n: 'not a directory' expected"; }
results_cfg "$T/c2.yaml" "$T/new/results"
timeout 10 "$LMSCALD" -n -c "$T/c2.yaml" 2> "$T/err" || { cat "$T/err"; fail "-n refused a creatable results dir"; }
[ -e "$T/new" ] && fail "-n created the results dir"
timeout 10 "$LMSCALD" -n -c "$T/c2.yaml" -o "$T/plain/x.jsonl" 2> "$T/err" && fail "-n accepted -o under a regular file"
ok "-n checks the results place as the start does"
# A read-only results dir (root only: a read-only bind mount in a private
# mount namespace; root passes every permission check but that one).
if [ "$(id -u)" -eq 0 ] && unshare -m true 2>/dev/null; then
	mkdir -p "$T/ro"
	results_cfg "$T/c3.yaml" "$T/ro"
	unshare -m sh -c "
		if ! mount --bind '$T/ro' '$T/ro' || ! mount -o remount,bind,ro '$T/ro'; then
			echo skip > '$T/rc'; exit 0
		fi
		timeout 10 '$LMSCALD' -n -c '$T/c3.yaml' 2> '$T/err'; echo \$? > '$T/rc'
		timeout 10 '$LMSCALD' -c '$T/c3.yaml' 2> '$T/err2'; echo \$? >> '$T/rc'"
	if [ "$(cat "$T/rc")" = skip ]; then
		skip_part "read-only results dir (no read-only bind mount here)"
	else
		[ "$(tr '\n' ' ' < "$T/rc")" = "1 1 " ] || { cat "$T/err" "$T/err2"; fail "read-only results dir: exits $(tr '\n' ' ' < "$T/rc"), want 1 1"; }
		grep -q 'Read-only file system' "$T/err" || { cat "$T/err"; fail "-n: EROFS not named"; }
		ok "-n refuses a read-only results dir, as the start does"
	fi
else
	skip_part "read-only results dir (needs root and unshare -m)"
fi
echo PASS
