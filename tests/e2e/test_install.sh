#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# needs: lmscal
# make install / make uninstall into a staging directory: binaries, the unit
# with the prefix substituted, the udev rule, the default configuration and
# vehicle file, the man pages, the documents the man pages name (under the
# path they name); a second install keeps an edited configuration;
# uninstall removes what install put there and leaves the configuration.
. tests/e2e/lib.sh
# make check runs the scripts with a sanitized daemon and simulator and the
# regular build's solver: its build directory has no solver to install.
[ "$LMSCAL" = "$BUILDDIR/lmscal" ] || skip_optional "the solver is not built in $BUILDDIR (make check): make test installs"
D=$T/stage
mkdir "$D" || fail "no staging directory"
M="make --no-print-directory BUILDDIR=$BUILDDIR DESTDIR=$D PREFIX=/opt/lmscal SYSCONFDIR=/opt/lmscal/etc"

$M install > "$T/err" 2>&1 || fail "make install"
P=$D/opt/lmscal
for f in sbin/lmscald bin/lmscal bin/lms511-sim; do
	[ -x "$P/$f" ] || fail "$f not installed"
done
for f in lib/systemd/system/lmscald.service lib/udev/rules.d/70-lmscald-beeper.rules \
	lib/sysusers.d/lmscald.conf \
	etc/lmscald/lmscald.yaml etc/lmscald/vehicle.yaml share/man/man8/lmscald.8 \
	share/man/man5/lmscald.yaml.5 share/man/man1/lmscal.1 share/man/man1/lms511-sim.1; do
	[ -f "$P/$f" ] || fail "$f not installed"
done
# the documents the man pages name are installed, under the names they use
for f in method.md cola-b.md results-log.md store.md cloud.md LICENSE; do
	[ -f "$P/share/doc/lmscal/$f" ] || fail "share/doc/lmscal/$f not installed"
done
for m in "$P"/share/man/man*/*; do
	for d in $(grep -o '/opt/lmscal/share/doc/lmscal/[a-z.-]*' "$m" | sort -u); do
		[ -f "$D$d" ] || fail "$(basename "$m") names $d, which is not installed"
	done
	grep -q /usr/local/share/doc "$m" && fail "$(basename "$m") still names /usr/local/share/doc"
done
grep -q '/opt/lmscal/share/doc/lmscal/method.md' "$P/share/man/man1/lmscal.1" ||
	fail "lmscal.1 does not name the installed method.md"
grep -q "ExecStart=/opt/lmscal/sbin/lmscald -c /opt/lmscal/etc/lmscald/lmscald.yaml" \
	"$P/lib/systemd/system/lmscald.service" || fail "the unit does not name the installed paths"
"$P/sbin/lmscald" -n -c "$P/etc/lmscald/lmscald.yaml" || fail "installed default configuration is invalid"
"$P/bin/lmscal" --version > /dev/null || fail "installed lmscal does not run"

echo "# edited by the operator" >> "$P/etc/lmscald/lmscald.yaml"
$M install > /dev/null 2>&1 || fail "second make install"
grep -q "edited by the operator" "$P/etc/lmscald/lmscald.yaml" || fail "install overwrote the configuration"

$M uninstall > /dev/null 2>&1 || fail "make uninstall"
left=$(cd "$P" && find . -type f | sort | tr '\n' ' ')
[ "$left" = "./etc/lmscald/lmscald.yaml ./etc/lmscald/vehicle.yaml " ] ||
	fail "uninstall left: $left"
echo "ok: install, reinstall keeping the configuration, uninstall"
