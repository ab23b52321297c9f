# SPDX-License-Identifier: BSD-2-Clause
# durable_lib.sh — helpers for the results-log fault tests
# (tests/e2e/test_results_*.sh): a private mount namespace with a small
# tmpfs for the results directory, a scene whose spheres come and go one
# after another (a lock every few seconds), and the check that every lock
# the operator heard has its record in a file under the directory.
#
# What the operator hears is observable with `beep: device: stderr`: each
# tone prints "<6>beep: NAME", and the results log prints
# "[SCANNER] sphere ID locked: saved ..." right before it queues the lock
# tone.  So the set of heard locks is a subset of the "saved" lines, and
# the check is that every "saved" id is in a file as a locked record.
#
# Sourced after setting DUR_TMPFS_SIZE (e.g. 512k).  Needs root; skips
# (exit 77, with the reason) otherwise.
set -u
if [ -z "${LMSCAL_IN_NS:-}" ]; then
	# lib.sh, with its skip(), is sourced only inside the namespace
	[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for unshare -m and tmpfs"; exit 77; }
	unshare -m true 2>/dev/null || { echo "SKIP: unshare -m not permitted here"; exit 77; }
	LMSCAL_IN_NS=1 exec unshare -m sh "$0" "$@"
fi
. tests/e2e/daemon_common.sh
mount --make-rprivate / 2>/dev/null
MNT=$T/mnt
RDIR=$MNT/results
mkdir -p "$MNT"
if [ -n "${DUR_EXT4:-}" ]; then
	# An ext4 image on a loop device, errors=remount-ro: the kernel turns
	# it read-only under the daemon's open file on the first error.
	need_cmd mkfs.ext4
	IMG=$T/ext4.img
	truncate -s 16M "$IMG" && mkfs.ext4 -q -F "$IMG" || fail "cannot make an ext4 image"
	mount -o loop,errors=remount-ro "$IMG" "$MNT" 2>/dev/null ||
		skip "cannot mount a loop device here"
else
	mount -t tmpfs -o "size=${DUR_TMPFS_SIZE:-1m},mode=0755" tmpfs "$MNT" ||
		skip "cannot mount a tmpfs"
fi
# Unmounted before the temp dir is removed (the EXIT trap of
# daemon_common.sh removes it; the namespace ends with this shell anyway).
dur_cleanup() { e2e_cleanup; }
trap 'for p in $PIDS; do kill -9 "$p" 2>/dev/null; done; sleep 0.2; umount -l "$MNT" 2>/dev/null; dur_cleanup' EXIT

# write_cycle_scene N PERIOD_S: sphere k appears at k·PERIOD and stays
# 0.8·PERIOD, cycling over three places so that a new sphere is never
# taken for the one that just left.
write_cycle_scene() {
	awk -v n="$1" -v p="$2" 'BEGIN {
		print "scanner:\n  name: rear\n  pose: [0, 0, 0, 0, 0, 0]\n  frequency_hz: 25\n  resolution_deg: 0.1667\nspheres:"
		split("1.5 -1.5 0.0", xs, " "); split("-2.0 -2.0 -2.2", zs, " ")
		for (k = 0; k < n; k++) {
			i = k % 3 + 1
			printf "  - {id: S%d, centre_m: [%s, 0.03, %s], radius_m: 0.075, appear_s: %.2f, leave_s: %.2f}\n",
				k, xs[i], zs[i], k * p, k * p + 0.8 * p
		}
	}' > "$T/scene.yaml"
}

# dur_config FILE PORT: the daemon writes per-day files under $RDIR.
dur_config() { write_config "$1" "$2" "" "$RDIR"; }

# dur_start CONFIG: lmscald, its diagnostics appended to $T/daemon.err.
dur_start() {
	"$LMSCALD" -c "$1" >> "$T/daemon.out" 2>> "$T/daemon.err" &
	D_PID=$!
	PIDS="$PIDS $D_PID"
}

dur_kill9() {
	kill -9 "$D_PID" 2>/dev/null
	wait_for 5 dead "$D_PID" || fail "lmscald survived SIGKILL"
	wait "$D_PID" 2>/dev/null
}

# Ids the results log reported durable before queuing their lock tone.
saved_ids() {
	sed -n 's/.*\] sphere \([0-9]*\) locked: saved .*/\1/p' "$T/daemon.err" | sort -n
}
n_saved() { saved_ids | wc -l; }
n_heard() { grep -c '^<6>beep: locked-' "$T/daemon.err" 2>/dev/null || true; }

# dur_check_heard: every lock heard is a locked record in a file under
# $RDIR, and no more lock tones played than records were saved.
dur_check_heard() {
	heard=$(n_heard); saved=$(n_saved)
	[ "$heard" -le "$saved" ] || fail "$heard lock tones but only $saved records saved"
	for id in $(saved_ids); do
		cat "$RDIR"/*.jsonl 2>/dev/null | grep -q "\"id\":$id,\"state\":\"locked\"" ||
			fail "sphere $id was heard as locked but is in no file under $RDIR"
	done
	ok "$heard lock tones, $saved saved locks, every one in $RDIR: $(saved_ids | tr '\n' ' ')"
}

# Every complete line of every file is a JSON object (torn lines fenced).
dur_log_valid() {
	command -v python3 >/dev/null 2>&1 || return 0
	python3 - "$RDIR" <<'PY' || fail "a results file has a line that is not JSON"
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/*.jsonl"):
    lines = open(f, encoding="utf-8").read().split("\n")
    for i, line in enumerate(lines[:-1], 1):
        if line and not line.endswith("}"):
            continue
        if line:
            try:
                json.loads(line)
            except ValueError as e:
                sys.exit("%s:%d: %s" % (f, i, e))
PY
}

# fill_disk: takes every free block of the tmpfs.
fill_disk() {
	dd if=/dev/zero of="$MNT/fill" bs=4096 2>/dev/null
	[ "$(df --output=avail "$MNT" | tail -n 1 | tr -d ' ')" -le 4 ] || fail "tmpfs not full"
}
