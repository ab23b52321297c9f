#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# deb.sh OUTDIR [DPKG-BUILDPACKAGE-OPTION...] — the Debian packages of this
# checkout (make deb).  Builds in OUTDIR/src/lmscal-VERSION, a copy of the
# files git tracks (as they are in the working tree; every file when this is
# not a git checkout), so that neither the checkout nor its build/ is
# touched and nothing is written beside the checkout, then moves the .deb,
# .buildinfo and .changes files into OUTDIR and removes the copy (KEEP=1
# keeps it).  Files git does not track yet are packaged too, unless ignored.
#
# SOURCE_DATE_EPOCH is the time of the last commit (dpkg would take the
# date of debian/changelog), so two builds of one commit give the same .deb
# files byte for byte.  The options go to dpkg-buildpackage, after
# -us -uc -b: -aarm64 -Pcross,nocheck for a van PC, say.
# Not for a package of the sources: the packages are built from the tree.
set -eu
[ $# -ge 1 ] || { echo "usage: tools/deb.sh OUTDIR [dpkg-buildpackage option...]" >&2; exit 2; }
OUT=$1; shift
command -v dpkg-buildpackage > /dev/null 2>&1 ||
	{ echo "deb: dpkg-buildpackage not found (apt-get install dpkg-dev debhelper)" >&2; exit 1; }
version=$(dpkg-parsechangelog -S Version)
src=$OUT/src/lmscal-$version

if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
	: "${SOURCE_DATE_EPOCH:=$(git log -1 --format=%ct)}"
	changed=$(git status --porcelain | sed 's/^...//' | tr '\n' ' ')
	[ -z "$changed" ] ||
		echo "deb: packaging uncommitted changes of: $changed(not reproducible from the commit)" >&2
	list() { git ls-files -z --cached --others --exclude-standard | grep -zv "^${OUT#./}/" || true; }
else
	list() { find . -path ./.git -prune -o -path "./$OUT" -prune -o -path ./build -prune \
		-o -path './build-*' -prune -o -type f -print0 -o -type l -print0; }
fi
export SOURCE_DATE_EPOCH

rm -rf "$OUT/src"
mkdir -p "$src"
# Tracked files that are deleted in the working tree are left out.
list | xargs -0 sh -c 'for f; do [ -e "$f" ] || [ -L "$f" ] && printf "%s\0" "$f"; done' sh |
	tar --null -T - -cf - | tar -xf - -C "$src"

echo "deb: dpkg-buildpackage -us -uc -b $* in $src (SOURCE_DATE_EPOCH=$SOURCE_DATE_EPOCH)"
(cd "$src" && dpkg-buildpackage -us -uc -b "$@")
for f in "$OUT"/src/*.deb "$OUT"/src/*.buildinfo "$OUT"/src/*.changes; do
	[ -e "$f" ] || continue
	mv -f "$f" "$OUT/"
done
[ -n "${KEEP:-}" ] || rm -rf "$OUT/src"
ls -l "$OUT"/*.deb
