#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# run-tests.sh BUILDDIR [--scripts SET] UNIT-BINARY... — runs the given unit
# binaries (cmocka) and the end-to-end scripts of tests/e2e/ side by side and
# prints their totals.  Exits non-zero when anything failed.
#   run-tests.sh --summary BUILDDIR SET...  — the totals of earlier runs.
#
# A skip is counted apart, never as a pass: a test that cannot run here
# exits 77 (automake's code) after a line "SKIP: reason" (tests/e2e/lib.sh:
# skip, skip_part for a part of a script, whose pass then counts as a
# skip; skip_optional, "SKIP (optional): ", for one that does not apply by
# design), and cmocka's skipped cases count likewise.  Each is listed as
# "SKIP name: reason" after the tests, and the totals read "N passed, M
# skipped, K failed".  Skips alone do not fail the run; with
# LMSCAL_REQUIRE_ALL=1 (CI, as root, runs everything) a skip that is not
# optional is a failure.
#
# SET chooses the scripts: all (the default), without-solver, with-solver,
# none (the unit binaries alone), sanitized (all but those whose source has
# a line "# sanitized: no — reason": the ones that test statistics of a
# chain whose code other scripts run sanitized, listed with their reason;
# make check) or pkg (the package scripts of tests/pkg/,
# which build, install and purge the Debian packages; make test runs them
# last, alone, with a time limit of their own).  A script that runs lmscal says so in a
# line of its own, "# needs: lmscal".  make test runs the scripts without the
# solver (and the C unit tests) as soon as the daemon and the simulator are
# built, while the solver still compiles, and the others once lmscal is
# built: the scripts mostly wait on simulators streaming in real time, so
# they fill the build's time rather than adding to it.  In the
# without-solver set lmscal is not there to run: a script that uses it
# unmarked fails naming the marker.
#
# TEST_UNIT_NICE: the niceness of the unit binaries.  make test sets it for
# the set that runs beside the solver's build: most of those binaries are
# bound by processor time, not by the clock, and the build they would slow
# is what the rest waits for.  The scripts, which stream in real time, keep
# their priority, and so does a unit test whose source says "Runs against
# the clock" (a niced, sanitized test_sim_tcp beside a sanitized build got
# 29 of its 100 scans before its simulator's scene ended).
#
# Parallel and bounded: at most TEST_JOBS tests at once, by default
# TEST_JOBS_PER_CORE (2) per processor (nproc; make's -j counts compiler
# jobs, and the two sets may run beside each other):
# most tests spend their time waiting on simulators that stream in real time
# (a whole run used about a quarter of a processor per running test), so two
# per processor keep the processors busy without crowding them.  make check
# asks for one per processor: sanitized code needs several times the CPU.
# Each test runs under
# timeout(1) with its output in a file of its own, printed in one piece when
# it ends (under a lock in BUILDDIR shared by the two sets), so the outputs
# of tests running together never mix.  The longest tests of the previous
# run (BUILDDIR/test-times.SET) start first; on a first run (a fresh clone)
# the times in tests/test-times, of a run on a 2-core machine, order them,
# and tests in neither go first.
#
# Test scripts may run together: each uses a temporary directory of its own
# and port 0 for every listening socket.
# TEST_UNIT_TIMEOUT_S: the limit of one unit binary (emulated runs, whose
# code is ten times slower, need more).
UNIT_TIMEOUT_S=${TEST_UNIT_TIMEOUT_S:-600}
case $UNIT_TIMEOUT_S in ''|*[!0-9]*|0) UNIT_TIMEOUT_S=600 ;; esac
E2E_TIMEOUT_S=300
PKG_TIMEOUT_S=1800

# One test: run-tests.sh --one RESULTDIR KIND PATH (called through xargs,
# BUILDDIR and LMSCAL_CAPTURES in the environment).
if [ "${1:-}" = --one ]; then
	R=$2 kind=$3 t=$4
	name=$(basename "$t")
	log=$R/$name.log
	t0=$(date +%s)
	# The processor time of the test and of what it started and waited for
	# (a daemon left to the kernel to reap is not counted), where GNU
	# time(1) is installed: CI's time follows the processor seconds more
	# than the wall seconds.
	cpu_file=$R/$name.cpu
	meter=""
	[ -x /usr/bin/time ] && meter="/usr/bin/time -q -f %U+%S -o $cpu_file"
	if [ "$kind" = unit ]; then
		niceness=${TEST_UNIT_NICE:-0}
		grep -q 'Runs against the clock' "tests/unit/$name.c" 2>/dev/null && niceness=0
		$meter nice -n "$niceness" timeout -k 10 "$UNIT_TIMEOUT_S" "$t" > "$log" 2>&1; rc=$?
	else
		limit=$E2E_TIMEOUT_S
		case $t in tests/pkg/*) limit=$PKG_TIMEOUT_S ;; esac
		$meter timeout -k 10 "$limit" sh "$t" > "$log" 2>&1; rc=$?
	fi
	s=$(( $(date +%s) - t0 ))
	cpu=$(tail -n 1 "$cpu_file" 2>/dev/null | awk -F+ 'NF == 2 { printf "%.0f", $1 + $2 }')
	[ -n "$cpu" ] || cpu=-
	[ $rc -eq 124 ] && echo "killed after the time limit of this kind of test" >> "$log"
	# The reasons of its skips, one "SKIP name: reason" line each; "(optional)"
	# after SKIP marks the ones LMSCAL_REQUIRE_ALL=1 accepts.
	sed -n "s/^SKIP\( (optional)\)\{0,1\}: \(.*\)/SKIP\1 $name: \2/p" "$log" > "$R/$name.skip"
	sed -n "s/^\[  SKIPPED \] \([a-zA-Z_][a-zA-Z0-9_]*\)\$/SKIP $name: \1 (skipped by the test)/p" "$log" |
		sort -u >> "$R/$name.skip"
	sk=0
	if [ "$kind" = unit ]; then
		p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END {print s+0}')
		f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END {print s+0}')
		sk=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END {print s+0}')
		if [ $rc -eq 77 ] && [ "$f" -eq 0 ]; then
			# the whole binary: it could not run its cases here
			p=0; [ "$sk" -gt 0 ] || sk=1
		elif [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then
			# a crash or a time-out counts as one failed test when cmocka said nothing
			f=1
		fi
	else
		p=0; f=0
		if [ $rc -eq 77 ]; then sk=1
		elif [ $rc -ne 0 ]; then f=1
		elif [ -s "$R/$name.skip" ]; then
			# passed, but a part of it did not run
			sk=1; sed -i 's/$/ (the rest passed)/' "$R/$name.skip"
		else p=1; fi
	fi
	if [ "$sk" -gt 0 ] && [ ! -s "$R/$name.skip" ]; then
		echo "SKIP $name: exit $rc, no reason given" > "$R/$name.skip"
	fi
	verdict=PASS
	if [ "$f" -gt 0 ]; then
		verdict="FAIL (exit $rc)"
	elif [ "$sk" -gt 0 ]; then
		verdict=SKIP
		if [ "${LMSCAL_REQUIRE_ALL:-}" = 1 ] && grep -qv '^SKIP (optional) ' "$R/$name.skip"; then
			verdict="FAIL (a skip, and LMSCAL_REQUIRE_ALL=1 requires it to run)"
			f=$sk; sk=0
			sed -i '/^SKIP (optional) /!s/^SKIP \([^:]*\): /FAIL \1: skipped, under LMSCAL_REQUIRE_ALL=1: /' "$R/$name.skip"
		fi
	fi
	echo "$kind $name $rc $p $f $sk $s $cpu" > "$R/$name.res"
	{
		flock 9
		echo "=== $kind: $t"
		cat "$log"
		echo "=== $kind $verdict: $t ($s s, $cpu CPU-s)"
		sed 's/^/    /' "$R/$name.skip"
	} 9>> "$BUILDDIR/test-output.lock"
	exit 0
fi

if [ "${1:-}" = --summary ]; then
	B=$2; shift 2
	bad=0; p=0; f=0; ep=0; ef=0; k=0; ek=0
	for s in "$@"; do
		if [ -r "$B/test-totals.$s" ] && read -r a b c d w x y < "$B/test-totals.$s"; then
			p=$((p + a)); f=$((f + b)); ep=$((ep + c)); ef=$((ef + d))
			k=$((k + ${x:-0})); ek=$((ek + ${y:-0}))
			cat "$B/test-skips.$s" 2>/dev/null
		else
			echo "run-tests: no totals of the $s set"; bad=1
		fi
	done
	echo "unit tests: $p passed, $k skipped, $f failed; e2e scripts: $ep passed, $ek skipped, $ef failed (sets: $*)"
	[ $bad -eq 0 ] && [ $f -eq 0 ] && [ $ef -eq 0 ]
	exit $?
fi

BUILDDIR=$1; shift
export BUILDDIR
set_name=all
if [ "${1:-}" = --scripts ]; then
	set_name=$2; shift 2
fi
case $set_name in
all|with-solver|none|pkg|sanitized) ;;
without-solver)
	LMSCAL_SOLVER="$BUILDDIR/lmscal (not run in this set: mark the script \"# needs: lmscal\")"
	export LMSCAL_SOLVER ;;
*) echo "run-tests: --scripts $set_name: want all, without-solver, with-solver, none, pkg or sanitized"; exit 2 ;;
esac
rm -f "$BUILDDIR/test-totals.$set_name" "$BUILDDIR/test-skips.$set_name"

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

cores=$(nproc 2>/dev/null || echo 2)
case $cores in ''|*[!0-9]*|0) cores=2 ;; esac
per_core=${TEST_JOBS_PER_CORE:-2}
case $per_core in ''|*[!0-9]*|0) per_core=2 ;; esac
jobs=${TEST_JOBS:-$((per_core * cores))}
case $jobs in ''|*[!0-9]*|0) jobs=$((per_core * cores)) ;; esac

R=$(mktemp -d /tmp/lmscal-tests.XXXXXX) || exit 1
trap 'rm -rf "$R"' EXIT
trap 'exit 1' INT TERM
times=$BUILDDIR/test-times.$set_name

# "SECONDS KIND NAME PATH", longest first.  A test without a recorded time
# is taken as long; among those the order is by name, backwards, which mixes
# unit binaries and scripts (the slow ones, test_system_*, test_sim_* and
# test_track, then come early rather than last).
for t in "$@"; do echo "unit $t"; done > "$R/list"
scripts=tests/e2e/test_*.sh
[ "$set_name" = pkg ] && scripts=tests/pkg/test_*.sh
for s in $scripts; do
	[ -e "$s" ] || continue
	if grep -q '^# needs: lmscal$' "$s"; then solver=yes; else solver=no; fi
	if [ "$set_name" = sanitized ] && grep -q '^# sanitized: no' "$s"; then
		echo "$(basename "$s"): $(sed -n 's/^# sanitized: no[ —-]*//p' "$s" | head -n 1)" >> "$R/not-sanitized"
		continue
	fi
	case $set_name/$solver in
	pkg/*|sanitized/*) ;;
	none/*|without-solver/yes|with-solver/no) continue ;;
	esac
	echo "e2e $s"
done >> "$R/list"
while read -r kind t; do
	name=$(basename "$t")
	s=$(awk -v n="$name" '$1 == n { print $2 }' "$times" 2>/dev/null | tail -n 1)
	# Never run here yet (a fresh clone): the time of a run on a 2-core
	# machine, committed, so that the longest still start first.
	[ -n "$s" ] || s=$(awk -v n="$name" '$1 == n { print $2 }' tests/test-times 2>/dev/null | tail -n 1)
	echo "${s:-100000} $kind $name $t"
done < "$R/list" | sort -k1,1nr -k3,3r | cut -d' ' -f1,2,4 > "$R/order"

n=$(wc -l < "$R/order")
echo "run-tests ($set_name): $n tests, $jobs at a time"
if [ -s "$R/not-sanitized" ]; then
	echo "run-tests ($set_name): not in this set, each run by make test unsanitized:"
	sed 's/^/  /' "$R/not-sanitized"
fi
t0=$(date +%s)
cut -d' ' -f2- "$R/order" | xargs -P "$jobs" -L 1 sh "$0" --one "$R"
wall=$(( $(date +%s) - t0 ))

cpu_total=0; pass=0; fail=0; skip=0; e2e_pass=0; e2e_fail=0; e2e_skip=0; failed=""
: > "$R/times"
: > "$R/skips"
while read -r s kind t; do
	name=$(basename "$t")
	if [ ! -f "$R/$name.res" ]; then
		failed="$failed $name"
		[ "$kind" = unit ] && fail=$((fail + 1)) || e2e_fail=$((e2e_fail + 1))
		continue
	fi
	read -r kind name rc p f k secs cpu < "$R/$name.res"
	echo "$name $secs $cpu" >> "$R/times"
	case $cpu in ''|*[!0-9]*) ;; *) cpu_total=$((cpu_total + cpu)) ;; esac
	if [ "$kind" = unit ]; then
		pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + k))
	else
		e2e_pass=$((e2e_pass + p)); e2e_fail=$((e2e_fail + f)); e2e_skip=$((e2e_skip + k))
	fi
	[ "$f" -eq 0 ] || failed="$failed $name"
	if [ "$k" -ne 0 ] || grep -q '^FAIL ' "$R/$name.skip" 2>/dev/null; then
		cat "$R/$name.skip" >> "$R/skips"
	fi
done < "$R/order"
cp "$R/times" "$times" 2>/dev/null
cp "$R/skips" "$BUILDDIR/test-skips.$set_name" 2>/dev/null

cpu_note=""
[ -x /usr/bin/time ] && cpu_note=", $cpu_total CPU-s"
echo "run-tests ($set_name): $wall s wall$cpu_note for $n tests, $jobs at a time"
cat "$R/skips"
echo "unit tests: $pass passed, $skip skipped, $fail failed; e2e scripts: $e2e_pass passed, $e2e_skip skipped, $e2e_fail failed"
echo "$pass $fail $e2e_pass $e2e_fail $wall $skip $e2e_skip" > "$BUILDDIR/test-totals.$set_name"
if [ -n "$failed" ]; then
	echo "FAILED:$failed"
	exit 1
fi
