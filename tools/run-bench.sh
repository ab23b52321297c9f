#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# Runs the benchmark programs and scripts; each prints its own figures against its target.
BUILDDIR=$1; shift
export BUILDDIR
: "${LMSCAL_CAPTURES:=$(pwd)/tests/data/captures}"
export LMSCAL_CAPTURES
rc=0
for b in "$@"; do
	echo "=== bench: $(basename "$b")"
	"$b" || rc=1
done
for s in tests/bench/bench_*.sh; do
	[ -e "$s" ] || continue
	echo "=== bench: $s"
	sh "$s" || rc=1
done
exit $rc
