#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_packages.sh — the Debian packages as a van and a depot get them:
# make deb's build (tools/deb.sh), its build dependencies against
# tools/deps.sh, lintian without errors or warnings, a second build
# byte-identical, the three packages installed, the installed unit through
# systemd-analyze verify, the demo run by the installed programs, an upgrade
# to a rebuilt higher version while the daemon streams (no record lost, the
# ids count on, an edited configuration kept), remove (results,
# configuration and group kept), purge (configuration and group gone, the
# results named), and what is left on the disk.
#
# Runs as root on a Debian machine where none of the three packages is
# installed, one run at a time on the machine (dpkg is one database).
# Without a running systemd (a container) the package cannot start the
# unit: the test then does what systemctl would, starting the installed
# daemon as the unit's ExecStart does and restarting it by SIGTERM, and says
# so.  LMSCAL_PKG_REPRO=all builds the solver a second time too (by default
# the second build is the quick one of lmscald and lms511-sim, whose
# packages must be the same bytes as the first build's).
#
# The solver's package: its build is minutes of compiler time (Eigen), as
# long as the rest of make test's CPU time together, and its compilation is
# make all's with other flags.  So make test builds the quick profile
# (pkg.lmscal.nosolver: lmscald and lms511-sim) and the demo solves with the
# tree's lmscal; make pkg, LMSCAL_PKG_FULL=1 or LMSCAL_PKG_REPRO=all build,
# lint, install, run and purge lmscal's package too.
set -u
. tests/e2e/lib.sh
[ "$(id -u)" -eq 0 ] || skip "needs root: it installs, upgrades and purges the packages"
command -v dpkg > /dev/null 2>&1 || skip_optional "not a Debian system (no dpkg)"
need_cmd dpkg-buildpackage dh lintian apt-get python3
for p in lmscald lmscal lms511-sim; do
	st=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2> /dev/null)
	case $st in ''|not-installed) ;;
	*) skip "$p is $st here: this test installs and purges the packages; run it where they are not" ;;
	esac
done
STATE=/var/lib/lmscald
PRIVATE=/var/lib/private/lmscald
for d in /etc/lmscald $STATE $PRIVATE; do
	[ -e "$d" ] && skip "$d exists: the test checks what purge leaves; run it where it does not"
done
exec 8> /run/lock/lmscal-test-packages.lock
flock -w 1800 8 || fail "another run of this test holds /run/lock/lmscal-test-packages.lock"

t0=$(date +%s)
phase() { echo "== $* (at $(( $(date +%s) - t0 )) s)"; }
ARCH=$(dpkg --print-architecture)
VERSION=$(dpkg-parsechangelog -S Version)
SYSTEMD=no
[ -d /run/systemd/system ] && SYSTEMD=yes
export DEB_BUILD_OPTIONS="nocheck parallel=$(nproc)"
APT="apt-get -y -qq --no-install-recommends -o DPkg::Lock::Timeout=600"
SOLVER_PKG=no PROFILE=-Ppkg.lmscal.nosolver
if [ "${LMSCAL_PKG_FULL:-}" = 1 ] || [ "${LMSCAL_PKG_REPRO:-}" = all ]; then
	SOLVER_PKG=yes PROFILE=
fi
PKGS="lmscald lms511-sim"
[ $SOLVER_PKG = yes ] && PKGS="lmscald lmscal lms511-sim"
SOLVER_BIN=/usr/bin/lmscal
if [ $SOLVER_PKG = no ]; then
	case ${BUILDDIR:-build} in /*) b=$BUILDDIR ;; *) b=$(pwd)/${BUILDDIR:-build} ;; esac
	SOLVER_BIN=${LMSCAL_SOLVER:-$b/lmscal}
	[ -x "$SOLVER_BIN" ] || fail "no solver at $SOLVER_BIN for the demo (make all first, or LMSCAL_PKG_FULL=1)"
fi

# What the test put on the machine goes again, whatever happens.
mine=no
pkg_cleanup() {
	[ -n "${D_PID:-}" ] && kill "$D_PID" 2> /dev/null
	if [ "$mine" = yes ]; then
		[ "$SYSTEMD" = yes ] && systemctl stop lmscald 2> /dev/null
		dpkg --purge lmscald lmscal lms511-sim > /dev/null 2>&1
		rm -rf "$PRIVATE" "$STATE"
	fi
	e2e_cleanup
}
trap pkg_cleanup EXIT

# The files by name, before anything is installed and after the purge.
snapshot() {
	find /etc /usr /var /opt -xdev \( -path /var/tmp -o -path /var/log -o -path /var/cache \
		-o -path /var/lib/apt/lists \) -prune -o \( -name '*lmscal*' -o -name '*lms511*' \) \
		-print 2> /dev/null | sort
}
snapshot > "$T/before"

# ---- build ---------------------------------------------------------------
# Every build is of one copy of the tree, taken now, at the time of the last
# commit now: a checkout that changes meanwhile cannot make two builds differ.
copy_tree() {
	mkdir -p "$1" && git ls-files -z --cached --others --exclude-standard | xargs -0 sh -c \
		'for f; do [ -e "$f" ] || [ -L "$f" ] && printf "%s\0" "$f"; done' sh |
		tar --null -T - -cf - | tar -xf - -C "$1"
}
copy_tree "$T/tree" || fail "copy of the tree"
sde=$(git log -1 --format=%ct)
deb() { (cd "$T/$1" && shift && SOURCE_DATE_EPOCH=$sde nice tools/deb.sh "$@"); }
phase "build: make deb (tools/deb.sh $PROFILE, $DEB_BUILD_OPTIONS; the unit tests are make test's)"
[ $SOLVER_PKG = yes ] || echo "  (lmscal's package: make pkg or LMSCAL_PKG_FULL=1 builds and tests it too)"
SHOW_ON_FAIL=$T/build1.log
deb tree "$T/dist" $PROFILE > "$T/build1.log" 2>&1 || fail "tools/deb.sh $PROFILE"
for p in $PKGS; do
	f=$T/dist/${p}_${VERSION}_$ARCH.deb
	[ -f "$f" ] || fail "no $f"
	echo "  $(basename "$f"): $(stat -c %s "$f") bytes, installed $(dpkg-deb -f "$f" Installed-Size) KiB"
done
ok "$(echo $PKGS | wc -w) packages built: $PKGS"
[ "$VERSION" = "$(cat VERSION)" ] || fail "debian/changelog's version $VERSION is not VERSION's $(cat VERSION)"

# Build-Depends against tools/deps.sh: the same libraries, and pkg-config.
deps=$(sed -n 's/^[[:space:]]*need_pc [^ ]* \([^ ]*\)$/\1/p' tools/deps.sh | sort | tr '\n' ' ')
bdeps=$(sed -n '/^Build-Depends:/,/^[A-Z]/p' debian/control |
	sed 's/^Build-Depends://; /^[A-Z]/d; s/#.*//' | tr ',' '\n' |
	sed 's/[[:space:]]*\([a-z0-9.+-]*\).*/\1/' | grep -v '^$' |
	grep -v -e '^debhelper-compat$' -e '^pkg-config$' | sort | tr '\n' ' ')
[ -n "$deps" ] && [ "$deps" = "$bdeps" ] ||
	fail "Build-Depends ($bdeps) are not what tools/deps.sh installs ($deps)"
grep -q '^Build-Depends:.*' debian/control && grep -q '^ *pkg-config,' debian/control ||
	fail "pkg-config is not a build dependency"
ok "build dependencies are tools/deps.sh's libraries: $deps"

# ---- lintian -------------------------------------------------------------
phase "lintian"
lintian -I --pedantic "$T/dist/lmscal_${VERSION}_$ARCH.changes" 2>&1 |
	grep -v '^running with root privileges' > "$T/lintian"
sed 's/^/  /' "$T/lintian"
grep -q '^[EW]: ' "$T/lintian" && fail "lintian: errors or warnings above"
for o in debian/*lintian-overrides debian/source/lintian-overrides; do
	[ -f "$o" ] || continue
	# every override carries its reason in the comment line above it
	awk '/^#/ { c = 1; next } /^[^[:space:]]/ && !c { print FILENAME ": " $0 ": no reason"; bad = 1 }
		{ c = 0 } END { exit bad }' "$o" || fail "an override without its reason"
done
ok "lintian: no errors, no warnings ($(grep -c '^[IPX]: ' "$T/lintian") info or pedantic tags)"

# ---- reproducible --------------------------------------------------------
phase "reproducible: a second build of the same tree"
SHOW_ON_FAIL=$T/build2.log
if [ "${LMSCAL_PKG_REPRO:-}" = all ]; then
	deb tree "$T/dist2" > "$T/build2.log" 2>&1 || fail "second tools/deb.sh"
	same="lmscald lmscal lms511-sim"
else
	deb tree "$T/dist2" -Ppkg.lmscal.nosolver > "$T/build2.log" 2>&1 ||
		fail "second tools/deb.sh (-Ppkg.lmscal.nosolver)"
	same="lmscald lms511-sim"
	echo "  (lmscal's package is compared by LMSCAL_PKG_REPRO=all)"
fi
for p in $same; do
	for f in "${p}_${VERSION}_$ARCH.deb" "${p}-dbgsym_${VERSION}_$ARCH.deb"; do
		cmp "$T/dist/$f" "$T/dist2/$f" || fail "$f differs between two builds"
		echo "  $f: $(sha256sum < "$T/dist/$f" | cut -c1-16) in both"
	done
done
ok "two builds give the same bytes"

# The upgrade: the same tree at a higher version (the daemon and the
# simulator: what a van gets), built now so that the streaming waits on nothing.
phase "build: version $VERSION+pkgtest1"
SHOW_ON_FAIL=$T/build3.log
cp -a "$T/tree" "$T/v2" || fail "copy of the tree"
V2=$VERSION+pkgtest1
{ printf 'lmscal (%s) bookworm; urgency=medium\n\n  * Upgrade test.\n\n -- %s  %s\n\n' "$V2" \
	"$(dpkg-parsechangelog -S Maintainer)" "$(dpkg-parsechangelog -S Date)"
  cat debian/changelog; } > "$T/v2/debian/changelog"
echo "$V2" > "$T/v2/VERSION"
deb v2 "$T/dist3" -Ppkg.lmscal.nosolver > "$T/build3.log" 2>&1 || fail "the $V2 build"
ok "built $V2"

# ---- install -------------------------------------------------------------
phase "install"
SHOW_ON_FAIL=$T/install.log
mine=yes
$APT install $(for p in $PKGS; do echo "$T/dist/${p}_${VERSION}_$ARCH.deb"; done) \
	> "$T/install.log" 2>&1 || fail "apt-get install"
progs="/usr/sbin/lmscald /usr/bin/lms511-sim"
mans="man8/lmscald.8 man5/lmscald.yaml.5 man1/lms511-sim.1"
[ $SOLVER_PKG = yes ] && progs="$progs /usr/bin/lmscal" mans="$mans man1/lmscal.1"
for c in $progs; do
	[ -x "$c" ] || fail "$c not installed"
done
[ "$(command -v lms511-sim)" = /usr/bin/lms511-sim ] || fail "lms511-sim is not the PATH's"
for m in $mans; do
	[ -f "/usr/share/man/$m.gz" ] || fail "/usr/share/man/$m.gz not installed"
done
if command -v man > /dev/null 2>&1; then
	for m in $mans; do
		m=${m#*/}; m=${m%.*}
		man -w "$m" > /dev/null 2>&1 || fail "man does not find $m"
	done
fi
zcat /usr/share/man/man8/lmscald.8.gz | grep -q /usr/share/doc/lmscal/cola-b.md ||
	fail "lmscald(8) does not name /usr/share/doc/lmscal/cola-b.md"
if [ $SOLVER_PKG = yes ]; then
	[ "$(command -v lmscal)" = /usr/bin/lmscal ] || fail "lmscal is not the PATH's"
	for d in method.md cola-b.md results-log.md store.md examples/vehicle.yaml; do
		[ -f "/usr/share/doc/lmscal/$d" ] || fail "/usr/share/doc/lmscal/$d not installed"
	done
	[ "$(lmscal --version)" = "lmscal $VERSION" ] || fail "lmscal --version: $(lmscal --version)"
fi
dpkg-query -W -f='${Conffiles}\n' lmscald | grep -q '^ /etc/lmscald/lmscald.yaml ' ||
	fail "/etc/lmscald/lmscald.yaml is not a conffile"
getent group lmscald-beep > /dev/null || fail "no group lmscald-beep after installation"
[ -f /lib/udev/rules.d/70-lmscald-beeper.rules ] || fail "no udev rule"
[ "$(readlink /etc/systemd/system/multi-user.target.wants/lmscald.service)" = \
	/lib/systemd/system/lmscald.service ] || fail "lmscald.service is not enabled"
/usr/sbin/lmscald -n -c /etc/lmscald/lmscald.yaml > "$T/err" 2>&1 ||
	fail "the installed configuration does not pass lmscald -n"
ok "installed $PKGS: programs, man pages, $([ $SOLVER_PKG = yes ] && echo "documents, ")conffile, group, udev rule, unit enabled"

out=$(timeout 60 systemd-analyze verify /lib/systemd/system/lmscald.service 2>&1) ||
	fail "systemd-analyze verify: $out"
[ -z "$out" ] || fail "systemd-analyze verify: $out"
grep -q '^ExecStart=/usr/sbin/lmscald -c /etc/lmscald/lmscald.yaml$' /lib/systemd/system/lmscald.service ||
	fail "the installed unit does not run /usr/sbin/lmscald"
ok "systemd-analyze verify of the installed unit: clean"

if [ "$SYSTEMD" = yes ]; then
	# started by the package, trying its scanner (192.168.0.1 by default)
	wait_for 15 sh -c 'systemctl show -p StatusText --value lmscald | grep -q .' ||
		fail "lmscald.service gives no status: $(systemctl status lmscald 2>&1 | tail -n 5)"
	systemctl is-active -q lmscald || fail "lmscald.service is not running"
	echo "  $(systemctl show -p StatusText --value lmscald)"
	ok "lmscald.service started by the package, trying to reach its scanner"
else
	echo "SKIP (optional): no running systemd here (a container): the unit is not started by" \
		"the package; the test starts /usr/sbin/lmscald as ExecStart does and restarts it by" \
		"SIGTERM as systemctl restart would"
fi

# ---- the demo from the installed programs --------------------------------
phase "demo: lms511-sim -> lmscald -> lmscal solve, installed ($SOLVER_BIN)"
SHOW_ON_FAIL=$T/demo.log
for f in scene.yaml lmscald.yaml vehicle.yaml; do
	cmp -s "$T/tree/etc/demo/$f" "/usr/share/lms511-sim/demo/$f" || fail "/usr/share/lms511-sim/demo/$f is not etc/demo/$f"
done
mkdir -p "$T/inst"
ln -s /usr/sbin/lmscald "$SOLVER_BIN" /usr/bin/lms511-sim "$T/inst/"
tools/demo.sh "$T/inst" > "$T/demo.log" 2>&1 || fail "the demo with the installed programs"
grep -q '^demo: OK$' "$T/demo.log" || fail "the demo did not end with OK"
ok "demo from the installed programs: $(grep -c '"state":"final"' "$T/inst/demo/results.jsonl") final fixes, extrinsics within tolerance"

# ---- upgrade while streaming ---------------------------------------------
phase "upgrade to $V2 while lmscald streams"
SHOW_ON_FAIL="$T/daemon.err $T/upgrade.log"
# Spheres S1 and S3 stay in view for the whole run: at the restart their
# fixes end (final, shutdown) and lock again under new ids.
scene "$T/scene.yaml" -S2 -planes
spawn /usr/bin/lms511-sim --scene "$T/scene.yaml" --bind 127.0.0.1 --port 0 --duration 300 \
	> "$T/sim.out" 2> "$T/sim.err"
wait_line 5 '^port [0-9][0-9]*$' "$T/sim.out" || fail "simulator printed no port"
port=$(sed -n 's/^port \([0-9][0-9]*\)$/\1/p' "$T/sim.out" | head -n 1)
# The operator's configuration: this van's scanner; an upgrade must keep it.
sed -i "s|host: 192.168.0.1 |host: 127.0.0.1   |; s|port: 2112 |port: $port |" /etc/lmscald/lmscald.yaml
echo "# edited by the operator" >> /etc/lmscald/lmscald.yaml
grep -q "port: $port " /etc/lmscald/lmscald.yaml || fail "could not point the configuration at the simulator"
cp /etc/lmscald/lmscald.yaml "$T/edited.yaml"

if [ "$SYSTEMD" = yes ]; then
	systemctl restart lmscald || fail "systemctl restart lmscald"
	pid1=$(systemctl show -p MainPID --value lmscald)
else
	# the unit's StateDirectory= with DynamicUser=yes, as systemd makes it
	mkdir -p -m 0700 /var/lib/private && mkdir -m 0750 "$PRIVATE" && ln -s private/lmscald "$STATE" ||
		fail "could not make $STATE"
	/usr/sbin/lmscald -n -c /etc/lmscald/lmscald.yaml || fail "ExecStartPre"
	spawn /usr/sbin/lmscald -c /etc/lmscald/lmscald.yaml 2> "$T/daemon.err"
	D_PID=$BG_PID; pid1=$D_PID
fi
log() { cat "$STATE"/lmscald-*.jsonl 2> /dev/null; }
locked() { [ "$(log | grep -c '"state":"locked"')" -ge "$1" ]; }
wait_for 30 locked 2 || fail "two spheres not locked within 30 s"
ok "streaming: $(log | grep -c '"state":"locked"') spheres locked, the daemon pid $pid1"

$APT install "$T/dist3/lmscald_${V2}_$ARCH.deb" "$T/dist3/lms511-sim_${V2}_$ARCH.deb" \
	> "$T/upgrade.log" 2>&1 || fail "apt-get install of $V2"
[ "$(dpkg-query -W -f='${Version}' lmscald)" = "$V2" ] || fail "lmscald is not at $V2"
if [ "$SYSTEMD" = yes ]; then
	wait_for 20 sh -c "[ \"\$(systemctl show -p MainPID --value lmscald)\" != $pid1 ]" ||
		fail "the upgrade did not restart lmscald.service"
	pid2=$(systemctl show -p MainPID --value lmscald)
else
	alive "$pid1" || fail "lmscald stopped during the upgrade (it is restarted after it)"
	kill -TERM "$pid1"
	wait_dead 10 "$pid1" || fail "lmscald did not stop within 10 s of SIGTERM"
	wait "$pid1"; rc=$?
	[ $rc -eq 0 ] || fail "lmscald exited $rc after SIGTERM"
	spawn /usr/sbin/lmscald -c /etc/lmscald/lmscald.yaml 2> "$T/daemon2.err"
	D_PID=$BG_PID; pid2=$D_PID
fi
cmp -s /etc/lmscald/lmscald.yaml "$T/edited.yaml" || fail "the upgrade changed the edited configuration"
started() {
	if [ "$SYSTEMD" = yes ]; then journalctl -q -u lmscald; else cat "$T/daemon2.err"; fi |
		grep -q "lmscald: lmscald $V2 started"
}
wait_for 10 started || fail "the restarted daemon is not lmscald $V2"
ok "upgraded to $V2, the edited configuration kept, lmscald restarted (pid $pid2)"

# Before the restart: ids 1..N; after it the same spheres under N+1, N+2.
wait_for 30 locked 4 || fail "the spheres not locked again after the restart"
if [ "$SYSTEMD" = yes ]; then
	systemctl stop lmscald
else
	kill -TERM "$D_PID"; wait_dead 10 "$D_PID" || fail "the new lmscald did not stop"
	wait "$D_PID"; rc=$?; D_PID=
	[ $rc -eq 0 ] || fail "the new lmscald exited $rc after SIGTERM"
fi
log > "$T/all.jsonl"
python3 - "$T/all.jsonl" <<'EOP' || fail "records lost across the upgrade (above)"
import json, sys
starts, ids, last, bad = 0, [], {}, []
for n, line in enumerate(open(sys.argv[1]), 1):
    r = json.loads(line)          # every line whole: nothing torn by the restart
    if r["event"] == "start":
        starts += 1
    if r["event"] == "sphere":
        if r["state"] == "locked":
            ids.append((starts, r["id"]))
        last[r["id"]] = r
old = [i for s, i in ids if s == 1]
new = [i for s, i in ids if s == 2]
if starts != 2 or len(old) < 2 or len(new) < 2:
    bad.append("want 2 starts and 2 locks in each: %d starts, locks %s, %s" % (starts, old, new))
elif min(new) <= max(old):
    bad.append("ids did not count on: %s then %s" % (old, new))
for i in old + new:
    if last[i]["state"] != "final":
        bad.append("sphere %d has no final record" % i)
for i in old:
    if last[i].get("end") != "shutdown":
        bad.append("sphere %d did not end shutdown at the restart: %s" % (i, last[i].get("end")))
for b in bad:
    print("FAIL:", b)
print("  locked before the restart %s, after it %s; every fix final" % (old, new))
sys.exit(1 if bad else 0)
EOP
grep -h 'NOT SAVED\|not in the log' "$T"/daemon*.err 2> /dev/null && fail "a record was not saved"
ok "no record lost: every fix final, the old ones ended by SIGTERM, the ids count on"

# ---- remove and purge ----------------------------------------------------
phase "remove"
SHOW_ON_FAIL=$T/remove.log
nlog=$(ls "$STATE"/lmscald-*.jsonl | wc -l)
$APT remove lmscald lmscal lms511-sim > "$T/remove.log" 2>&1 || fail "apt-get remove"
for c in /usr/sbin/lmscald /usr/bin/lmscal /usr/bin/lms511-sim /lib/systemd/system/lmscald.service; do
	[ -e "$c" ] && fail "$c left after remove"
done
cmp -s /etc/lmscald/lmscald.yaml "$T/edited.yaml" || fail "remove did not keep the configuration"
getent group lmscald-beep > /dev/null || fail "remove deleted the group"
[ "$(ls "$STATE"/lmscald-*.jsonl | wc -l)" -eq "$nlog" ] || fail "remove touched the results log"
ok "removed: the programs gone, configuration, group and the results log ($nlog files) kept"

phase "purge"
SHOW_ON_FAIL=$T/purge.log
dpkg --purge lmscald lmscal lms511-sim > "$T/purge.log" 2>&1 || fail "dpkg --purge"
sed -n 's/^lmscald: /  lmscald: /p' "$T/purge.log"
grep -q "^lmscald: the results log is kept: $STATE ($nlog .jsonl files" "$T/purge.log" ||
	fail "purge did not say where the results are"
[ -e /etc/lmscald ] && fail "/etc/lmscald left after purge"
getent group lmscald-beep > /dev/null && fail "the group lmscald-beep left after purge"
[ -e /etc/systemd/system/multi-user.target.wants/lmscald.service ] && fail "the unit still enabled after purge"
[ "$(ls "$STATE"/lmscald-*.jsonl | wc -l)" -eq "$nlog" ] || fail "purge touched the results log"
ok "purged: configuration and group gone, the results log kept and named"

phase "left on the disk"
snapshot > "$T/after"
comm -13 "$T/before" "$T/after" > "$T/left"
sed 's/^/  /' "$T/left"
grep -v -e "^$STATE\$" -e "^$PRIVATE\$" -e "^$PRIVATE/lmscald-[0-9-]*\.jsonl\$" "$T/left" > "$T/stray"
[ -s "$T/stray" ] && fail "purge left more than the results directory: $(tr '\n' ' ' < "$T/stray")"
rm -rf "$PRIVATE" "$STATE"
mine=no
ok "only the results directory is left (removed now by the test)"
phase "done"
