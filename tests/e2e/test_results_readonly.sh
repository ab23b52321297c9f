#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# test_results_readonly.sh — the file system of the results directory
# turns read-only under the running daemon, then the daemon is killed with
# SIGKILL.  The results directory is on an ext4 image mounted
# errors=remount-ro, and an ext4 error is raised through sysfs: the kernel
# then refuses every write, as after a real I/O error (a plain
# `mount -o remount,ro` is refused while the daemon holds its file open).
# Locks made afterwards are reported not saved (crit line, not-saved tone)
# and kept; after kill -9 the image is checked and mounted again, and every
# lock that was heard is in a file under the directory.
DUR_EXT4=1
. tests/e2e/durable_lib.sh
write_cycle_scene 30 4
start_sim
dur_config "$T/cfg.yaml" "$SIM_PORT"
dur_start "$T/cfg.yaml"
wait_for 15 at_least 2 'locked: saved in' "$T/daemon.err" || fail "no locks saved"

dev=$(basename "$(findmnt -n -o SOURCE "$MNT")")
[ -w "/sys/fs/ext4/$dev/trigger_fs_error" ] || skip "no ext4 trigger_fs_error in this kernel"
echo "lmscal test: read-only from here" > "/sys/fs/ext4/$dev/trigger_fs_error"
n0=$(n_saved)
wait_for 30 has 'locked but NOT SAVED' "$T/daemon.err" || fail "a lock on a read-only disk was not reported"
has '<2>results: \[rear\] sphere [0-9]* locked but NOT SAVED (.*\(Read-only file system\|Input/output error\))' "$T/daemon.err" ||
	fail "the not-saved line is not crit or names neither EROFS nor EIO"
wait_for 5 has '^<6>beep: not-saved' "$T/daemon.err" || fail "no not-saved tone"
held=$(sed -n 's/.*sphere \([0-9]*\) locked but NOT SAVED.*/\1/p' "$T/daemon.err" | head -n 1)
ok "read-only: sphere $held not saved, crit line and tone"
sleep 2
dur_kill9
[ "$(n_saved)" -ge "$n0" ] || fail "saved count went back"

umount "$MNT" || fail "cannot unmount the image"
e2fsck -fy "$IMG" >/dev/null 2>&1
mount -o loop "$IMG" "$MNT" || fail "the image does not mount again"
dur_check_heard
dur_log_valid
echo PASS
