#!/bin/sh
# Runs every test tier and prints the totals CI reads:
#   unit tests (cmocka binaries), then end-to-end scripts in tests/e2e/.
# Exits non-zero when anything failed.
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
pass=0; fail=0; failed=""
for t in "$@"; do
	out=$(timeout 600 "$t" 2>&1); rc=$?
	printf '%s\n' "$out"
	p=$(printf '%s\n' "$out" | sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' | awk '{s+=$1} END {print s+0}')
	f=$(printf '%s\n' "$out" | sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' | awk '{s+=$1} END {print s+0}')
	pass=$((pass + p)); fail=$((fail + f))
	if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then fail=$((fail + 1)); fi
	[ $rc -eq 0 ] || failed="$failed $(basename "$t")"
done
e2e_pass=0; e2e_fail=0
for s in tests/e2e/test_*.sh; do
	[ -e "$s" ] || continue
	echo "=== e2e: $s"
	t0=$(date +%s)
	if timeout 300 sh "$s"; then
		e2e_pass=$((e2e_pass + 1)); echo "=== e2e PASS: $s ($(( $(date +%s) - t0 )) s)"
	else
		e2e_fail=$((e2e_fail + 1)); failed="$failed $(basename "$s")"
		echo "=== e2e FAIL: $s ($(( $(date +%s) - t0 )) s)"
	fi
done
echo "unit tests: $pass passed, $fail failed; e2e scripts: $e2e_pass passed, $e2e_fail failed"
if [ -n "$failed" ]; then
	echo "FAILED:$failed"
	exit 1
fi
