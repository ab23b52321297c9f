#!/bin/sh
# SPDX-License-Identifier: BSD-2-Clause
# Installs the Debian build dependencies that pkg-config (or PATH) cannot find.
# Uses sudo when not root.  Does nothing when everything is present.
set -eu
missing=""
need_pc() { pkg-config --exists "$1" 2>/dev/null || missing="$missing $2"; }
need_bin() { command -v "$1" >/dev/null 2>&1 || missing="$missing $2"; }

need_bin pkg-config pkg-config
need_bin cc gcc
need_bin c++ g++
need_bin make make
if command -v pkg-config >/dev/null 2>&1; then
	need_pc yaml-0.1 libyaml-dev
	need_pc cmocka libcmocka-dev
	need_pc eigen3 libeigen3-dev
	need_pc nlohmann_json nlohmann-json3-dev
else
	missing="$missing libyaml-dev libcmocka-dev libeigen3-dev nlohmann-json3-dev"
fi
need_bin clang clang
# The fuzzer and sanitizer runtimes are only a Recommends of clang in Debian 12.
need_fuzz_rt() {
	command -v clang >/dev/null 2>&1 || { missing="$missing $1"; return 0; }
	ls "$(clang -print-resource-dir 2>/dev/null)"/lib/linux/libclang_rt.fuzzer-*.a \
		>/dev/null 2>&1 || missing="$missing $1"
}
need_fuzz_rt libclang-rt-14-dev
need_bin python3 python3
need_bin systemd-analyze systemd
# the test runner (tools/run-tests.sh) and the e2e scripts
need_bin flock util-linux
need_bin xargs findutils
need_bin timeout coreutils
need_bin ps procps
need_bin valgrind valgrind
# Test tools: without them the tests that need them skip with a message, so
# they are installed too, to run what CI runs.
need_bin unshare util-linux
need_bin mkfs.ext4 e2fsprogs
need_bin ip iproute2
need_bin check_urdf liburdfdom-tools
need_bin chromium chromium
# The package tests (tests/pkg/): make deb's build and its lintian check.
need_bin dpkg-buildpackage dpkg-dev
need_bin dh debhelper
need_bin lintian lintian

[ -n "$missing" ] || exit 0
echo "deps: installing$missing" >&2
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing
