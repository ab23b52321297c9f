#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# check-layers.sh — proves that the per-directory include paths of the
# Makefile enforce the direction of use.  For every module context it
# preprocesses a one-line file that includes one header of each module: a
# header the context may use must be found with everything it includes, any
# other must fail with "not found", as a compiler of that context fails.
# Preprocessing is where an include is resolved; it answers the question in
# a tenth of the time a full parse of Eigen and nlohmann-json takes.
# A failure of the wrong kind (the header is found but cannot be read) is
# reported too, so the check cannot pass by accident.  Whether each header
# compiles is the build's question: every one is included by a source.
#
#   check-layers.sh 'CONTEXT|ALLOWED-DIRS|COMPILER AND FLAGS' ...
#
# e.g. 'daemon|proto daemon|cc -Iproto -Idaemon -std=c11'.  The probe file
# is placed in a temporary directory, so the including file's own directory
# gives nothing away.
set -u
T=$(mktemp -d /tmp/lmscal-layers.XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
modules="proto common fixmodel daemon sim solver/core solver/io solver/report solver/cmd"
bad=0
checks=0
for spec in "$@"; do
	ctx=${spec%%|*}; rest=${spec#*|}
	allowed=${rest%%|*}; cc=${rest#*|}
	for m in $modules; do
		h=$(ls "$m"/*.h "$m"/*.hpp 2>/dev/null | head -n 1)
		[ -n "$h" ] || continue
		h=${h##*/}
		case "$cc" in *++*) ext=cpp ;; *) ext=c ;; esac
		printf '#include "%s"\n' "$h" > "$T/probe.$ext"
		# shellcheck disable=SC2086
		$cc -E -o /dev/null "$T/probe.$ext" > "$T/err" 2>&1; rc=$?
		checks=$((checks + 1))
		case " $allowed " in
		*" $m "*)
			if [ $rc -ne 0 ]; then
				echo "check-layers: $ctx may use $m, but \"$h\" cannot be included there:"
				sed 's/^/    /' "$T/err" | head -n 5; bad=$((bad + 1))
			fi ;;
		*)
			if [ $rc -eq 0 ]; then
				echo "check-layers: $ctx must not use $m, but \"$h\" compiles there"
				bad=$((bad + 1))
			elif ! grep -q "$h.*No such file\|No such file.*$h\|'$h' file not found" "$T/err"; then
				echo "check-layers: $ctx including \"$h\" failed, but not because it was not found:"
				sed 's/^/    /' "$T/err" | head -n 5; bad=$((bad + 1))
			fi ;;
		esac
	done
done
if [ $bad -ne 0 ]; then
	echo "check-layers: $bad of $checks include checks wrong"
	exit 1
fi
echo "check-layers: $checks include checks as the layers allow"
