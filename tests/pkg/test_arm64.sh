#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_arm64.sh — the packages of a van's arm64 PC, cross-built as the README
# says (make deb DEB_OPTIONS='-aarm64 -Pcross,pkg.lmscal.nosolver'):
# lmscald and lms511-sim for arm64, lintian without errors or warnings,
# AArch64 programs, and the C unit tests of that build run under qemu-user.
#
# Skipped (optional: CI has no cross toolchain, tools/deps.sh does not
# install one) unless the arm64 build dependencies are installed; the unit
# tests are skipped, with a line, without qemu-user.  Under qemu the unit
# tests take about ten times their native time (test_track 4 min on a busy
# machine).  Not beside the other package test: one build at a time.
set -u
. tests/e2e/lib.sh
command -v dpkg > /dev/null 2>&1 || skip_optional "not a Debian system (no dpkg)"
need_cmd dpkg-buildpackage dh lintian readelf
PROFILES=cross,pkg.lmscal.nosolver
if ! command -v aarch64-linux-gnu-gcc > /dev/null 2>&1 ||
	! dpkg-checkbuilddeps -aarm64 -P"$PROFILES" > "$T/bd" 2>&1; then
	skip_optional "no arm64 cross toolchain and build dependencies here" \
		"($(sed 's/^dpkg-checkbuilddeps: error: //' "$T/bd" 2> /dev/null | head -c 200)); README, Install from packages"
fi
QEMU=$(command -v qemu-aarch64-static || command -v qemu-aarch64 || true)
exec 8> /run/lock/lmscal-test-packages.lock 2> /dev/null || exec 8> "$T/lock"
flock -w 1800 8 || fail "the other package test held the lock for 30 min"

VERSION=$(dpkg-parsechangelog -S Version)
export DEB_BUILD_OPTIONS="parallel=$(nproc)"
if [ -z "$QEMU" ]; then
	DEB_BUILD_OPTIONS="$DEB_BUILD_OPTIONS nocheck"
	echo "SKIP (optional): the arm64 C unit tests: no qemu-aarch64 here (apt-get install qemu-user-static)"
fi
SHOW_ON_FAIL=$T/build.log
t0=$(date +%s)
nice tools/deb.sh "$T/dist" -aarm64 -P"$PROFILES" > "$T/build.log" 2>&1 || fail "the arm64 build"
echo "  built in $(( $(date +%s) - t0 )) s ($DEB_BUILD_OPTIONS)"
if [ -n "$QEMU" ]; then
	sed -n '/^run-tests (none): [0-9]* s wall/,/^unit tests: /p' "$T/build.log" | sed 's/^/  /'
	grep -q '^unit tests: [1-9][0-9]* passed, 0 skipped, 0 failed' "$T/build.log" ||
		fail "the arm64 C unit tests under $QEMU"
	sed -n 's/^SKIP: \(test_sim_tcp under .*\)/SKIP (optional): \1/p' "$T/build.log"
	ok "the arm64 C unit tests pass under $QEMU"
fi
for p in lmscald lms511-sim; do
	f=$T/dist/${p}_${VERSION}_arm64.deb
	[ -f "$f" ] || fail "no $(basename "$f")"
	[ "$(dpkg-deb -f "$f" Architecture)" = arm64 ] || fail "$(basename "$f") is not arm64"
	echo "  $(basename "$f"): $(stat -c %s "$f") bytes; Depends: $(dpkg-deb -f "$f" Depends)"
done
dpkg-deb -x "$T/dist/lmscald_${VERSION}_arm64.deb" "$T/x"
dpkg-deb -x "$T/dist/lms511-sim_${VERSION}_arm64.deb" "$T/x"
for b in usr/sbin/lmscald usr/bin/lms511-sim; do
	readelf -h "$T/x/$b" | grep -q 'Machine:.*AArch64' || fail "$b is not an AArch64 program"
done
if [ -n "$QEMU" ]; then
	"$QEMU" "$T/x/usr/sbin/lmscald" -n -c etc/lmscald.yaml > "$T/err" 2>&1 ||
		fail "the arm64 lmscald -n under $QEMU"
fi
ok "lmscald and lms511-sim for arm64: AArch64 programs"

lintian -I --pedantic "$T/dist/lmscal_${VERSION}_arm64.changes" 2>&1 |
	grep -v '^running with root privileges' > "$T/lintian"
sed 's/^/  /' "$T/lintian"
grep -q '^[EW]: ' "$T/lintian" && fail "lintian: errors or warnings above"
ok "lintian of the arm64 packages: no errors, no warnings"
