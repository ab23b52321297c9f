#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# run-tests.sh BUILDDIR UNIT-BINARY... — runs every test tier and prints the
# totals CI reads: the unit binaries (cmocka) and the end-to-end scripts of
# tests/e2e/, side by side.  Exits non-zero when anything failed.
#
# Parallel and bounded: at most TEST_JOBS tests at once, by default
# TEST_JOBS_PER_CORE (2) per processor it is given (make's -jN, else nproc):
# most tests spend their time waiting on simulators that stream in real time
# (a whole run used about a quarter of a processor per running test), so two
# per processor keep the processors busy without crowding them.  make check
# asks for one per processor: sanitized code needs several times the CPU.
# Each test runs under
# timeout(1) with its output in a file of its own, printed in one piece when
# it ends, so the outputs of tests running together never mix.  The longest
# tests of the previous run (BUILDDIR/test-times) start first; on a first run
# the e2e scripts, which mostly wait on real-time simulators, go first.
#
# Test scripts may run together: each uses a temporary directory of its own
# and port 0 for every listening socket.
UNIT_TIMEOUT_S=600
E2E_TIMEOUT_S=300

# One test: run-tests.sh --one RESULTDIR KIND PATH (called through xargs,
# BUILDDIR and LMSCAL_CAPTURES in the environment).
if [ "${1:-}" = --one ]; then
	R=$2 kind=$3 t=$4
	name=$(basename "$t")
	log=$R/$name.log
	t0=$(date +%s)
	if [ "$kind" = unit ]; then
		timeout -k 10 "$UNIT_TIMEOUT_S" "$t" > "$log" 2>&1; rc=$?
	else
		timeout -k 10 "$E2E_TIMEOUT_S" sh "$t" > "$log" 2>&1; rc=$?
	fi
	s=$(( $(date +%s) - t0 ))
	[ $rc -eq 124 ] && echo "killed after the time limit of this kind of test" >> "$log"
	if [ "$kind" = unit ]; then
		p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END {print s+0}')
		f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END {print s+0}')
		# a crash or a time-out counts as one failed test when cmocka said nothing
		if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
	else
		p=0; f=0
		if [ $rc -eq 0 ]; then p=1; else f=1; fi
	fi
	echo "$kind $name $rc $p $f $s" > "$R/$name.res"
	[ $rc -eq 0 ] && verdict=PASS || verdict="FAIL (exit $rc)"
	{
		flock 9
		echo "=== $kind: $t"
		cat "$log"
		echo "=== $kind $verdict: $t ($s s)"
	} 9>> "$R/.lock"
	exit 0
fi

BUILDDIR=$1; shift
export BUILDDIR

# The real device recordings: the repository's unmodified copy (checked
# against the checksums of their README) unless the caller points elsewhere.
if [ -z "${LMSCAL_CAPTURES:-}" ]; then
	LMSCAL_CAPTURES=$(pwd)/tests/data/captures
fi
export LMSCAL_CAPTURES
sums=$(pwd)/tests/data/captures/SHA256SUMS
if ! (cd "$LMSCAL_CAPTURES" && sha256sum --quiet -c "$sums"); then
	echo "FAILED: the recordings in $LMSCAL_CAPTURES do not match $sums"
	exit 1
fi

cores=""
for w in ${MAKEFLAGS:-}; do
	case $w in
	-j[0-9]*) cores=${w#-j} ;;
	--jobs=[0-9]*) cores=${w#--jobs=} ;;
	esac
done
case $cores in ''|*[!0-9]*|0) cores=$(nproc 2>/dev/null || echo 2) ;; esac
per_core=${TEST_JOBS_PER_CORE:-2}
case $per_core in ''|*[!0-9]*|0) per_core=2 ;; esac
jobs=${TEST_JOBS:-$((per_core * cores))}
case $jobs in ''|*[!0-9]*|0) jobs=$((per_core * cores)) ;; esac

R=$(mktemp -d /tmp/lmscal-tests.XXXXXX) || exit 1
trap 'rm -rf "$R"' EXIT
trap 'exit 1' INT TERM
times=$BUILDDIR/test-times

# "SECONDS KIND NAME PATH", longest first.  A test without a recorded time
# is taken as long; among those the order is by name, backwards, which mixes
# unit binaries and scripts (the slow ones, test_system_*, test_sim_* and
# test_track, then come early rather than last).
for t in "$@"; do echo "unit $t"; done > "$R/list"
for s in tests/e2e/test_*.sh; do [ -e "$s" ] && echo "e2e $s"; done >> "$R/list"
while read -r kind t; do
	name=$(basename "$t")
	s=$(awk -v n="$name" '$1 == n { print $2 }' "$times" 2>/dev/null | tail -n 1)
	echo "${s:-100000} $kind $name $t"
done < "$R/list" | sort -k1,1nr -k3,3r | cut -d' ' -f1,2,4 > "$R/order"

n=$(wc -l < "$R/order")
echo "run-tests: $n tests, $jobs at a time"
t0=$(date +%s)
cut -d' ' -f2- "$R/order" | xargs -P "$jobs" -L 1 sh "$0" --one "$R"
wall=$(( $(date +%s) - t0 ))

pass=0; fail=0; e2e_pass=0; e2e_fail=0; failed=""
: > "$R/times"
while read -r s kind t; do
	name=$(basename "$t")
	if [ ! -f "$R/$name.res" ]; then
		failed="$failed $name"
		[ "$kind" = unit ] && fail=$((fail + 1)) || e2e_fail=$((e2e_fail + 1))
		continue
	fi
	read -r kind name rc p f secs < "$R/$name.res"
	echo "$name $secs" >> "$R/times"
	if [ "$kind" = unit ]; then
		pass=$((pass + p)); fail=$((fail + f))
	else
		e2e_pass=$((e2e_pass + p)); e2e_fail=$((e2e_fail + f))
	fi
	[ "$rc" -eq 0 ] || failed="$failed $name"
done < "$R/order"
cp "$R/times" "$times" 2>/dev/null

echo "run-tests: $wall s wall for $n tests, $jobs at a time"
echo "unit tests: $pass passed, $fail failed; e2e scripts: $e2e_pass passed, $e2e_fail failed"
if [ -n "$failed" ]; then
	echo "FAILED:$failed"
	exit 1
fi
