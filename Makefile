# SPDX-License-Identifier: BSD-2-Clause
# lmscal — top-level build. Plain GNU make, out of tree into $(BUILDDIR).
#
#   make            all binaries            make test     every test tier
#   make unit       the unit tests alone    make e2e      the end-to-end scripts alone
#   make check      tests under ASan/UBSan  make bench    performance figures
#   make check-solver  the same, the solver sanitized too (slow: Eigen)
#   make fuzz       libFuzzer, bounded      make demo     simulator -> daemon -> solver
#   make install    PREFIX, DESTDIR         make deps     Debian build dependencies
#   make check-layers  the include paths enforce the direction of use
#
# Users own CPPFLAGS/CFLAGS/CXXFLAGS/LDFLAGS; our flags live in the ALL_*
# and INC_* variables and come first, so the user's can override them.

BUILDDIR   ?= build
PREFIX     ?= /usr/local
SYSCONFDIR ?= /etc
UNITDIR    ?= $(PREFIX)/lib/systemd/system
UDEVDIR    ?= $(PREFIX)/lib/udev/rules.d
SYSUSERSDIR ?= $(PREFIX)/lib/sysusers.d
MANDIR     ?= $(PREFIX)/share/man
DOCDIR     ?= $(PREFIX)/share/doc/lmscal
DESTDIR    ?=

CC        ?= cc
CXX       ?= c++
CLANG     ?= clang
# The compiler of the solver's unit tests (their own sources; the library
# they test is always $(CXX)'s).  clang++ where it is installed (make deps
# installs clang for the fuzzers): on these Eigen-heavy sources at -O0 it
# takes 30 % less processor time than g++ (66 against 98 s for all of
# them), and its objects link with g++'s (one C++ ABI, one libstdc++).
# The sanitized builds keep $(CXX): the two compilers' sanitizer runtimes
# do not mix.  TEST_CXX=$(CXX) for one compiler throughout.
ifeq ($(origin TEST_CXX),undefined)
TEST_CXX  := $(if $(SANITIZE),$(CXX),$(if $(shell command -v clang++ 2>/dev/null),clang++,$(CXX)))
endif
CFLAGS    ?= -O2 -g
# Line tables for the solver (backtraces, profilers): full debug information
# of its Eigen code takes half again the build time.  To step through it in
# a debugger, build with CXXFLAGS='-O0 -g'.
CXXFLAGS  ?= -O2 -g1
PKG_CONFIG ?= pkg-config
FUZZ_SECONDS ?= 60
VERSION   := $(shell cat VERSION 2>/dev/null || echo 0.0.0)

WARN      := -Wall -Wextra -Wshadow
ifneq ($(WERROR),)
WARN      += -Werror
endif
ifneq ($(SANITIZE),)
SANFLAGS  := -fsanitize=$(SANITIZE) -fno-omit-frame-pointer -fno-sanitize-recover=all
endif

PKGS_C    := yaml-0.1
PKGS_TEST := cmocka
PKGS_CXX  := yaml-0.1 eigen3 nlohmann_json

# Third-party headers are system headers (-isystem): their warnings are not ours
# to fix, and a precompiled header keeps that only when they are marked so.
pc_cflags = $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags $(1) 2>/dev/null))
pc_libs   = $(shell $(PKG_CONFIG) --libs $(1) 2>/dev/null)

ALL_CPPFLAGS := -D_GNU_SOURCE -DLMSCAL_VERSION='"$(VERSION)"'

# Include paths per directory: each module sees only what it may use, so an
# include against the direction of use does not compile (make check-layers).
#   proto/      the protocol, nothing of ours beyond itself
#   common/     the YAML schema walker, nothing of ours beyond itself
#   fixmodel/   the model of a sphere fix both the daemon and the solver
#               apply (circle fits, lock criterion, grading, the plan's
#               prediction): the protocol's device table and itself
#   daemon/     the protocol, common, fixmodel and itself
#   sim/        the protocol, common and itself (it plays the device, not the daemon)
#   solver/     in layers, each using only those before it:
#     core/     mathematics on structs: no I/O, no formatting (and fixmodel,
#               which every solver layer may use)
#     io/       bytes in, structs out (files, the store, recordings via proto)
#               and the store's JSON back out
#     report/   text, JSON and HTML from result structs, never from paths
#     cmd/      the subcommands, their option parser and exit codes
#   tests/      what they test: C tests the daemon with the simulator as its
#               counterpart, C++ tests the solver; both the fix model
INC_PROTO  := -Iproto
INC_COMMON := -Icommon
INC_FIXMODEL := -Iproto -Ifixmodel
INC_DAEMON := -Iproto -Icommon -Ifixmodel -Idaemon
INC_SIM    := -Iproto -Icommon -Isim
INC_SOLVER_CORE   := -Ifixmodel -Isolver/core
INC_SOLVER_IO     := -Ifixmodel -Isolver/core -Isolver/io -Iproto
INC_SOLVER_REPORT := -Ifixmodel -Isolver/core -Isolver/io -Isolver/report -Iproto
INC_SOLVER_CMD    := -Ifixmodel -Isolver/core -Isolver/io -Isolver/report -Isolver/cmd -Iproto
INC_TEST_C := -Iproto -Icommon -Ifixmodel -Idaemon -Isim -Itests/support
INC_TEST_CXX := $(INC_SOLVER_CMD)
ALL_CFLAGS   := -std=c11 $(WARN) -Wmissing-prototypes $(SANFLAGS) $(call pc_cflags,$(PKGS_C) $(PKGS_TEST)) $(CFLAGS)
ALL_CXXFLAGS := -std=c++17 $(WARN) $(SANFLAGS) $(call pc_cflags,$(PKGS_CXX) $(PKGS_TEST)) $(CXXFLAGS)
C_LIBS       := $(call pc_libs,$(PKGS_C)) -lm
TEST_LIBS    := $(call pc_libs,$(PKGS_TEST))
CXX_LIBS     := $(call pc_libs,$(PKGS_CXX)) -lm
ALL_LDFLAGS  := $(SANFLAGS) $(LDFLAGS)

# Sources by component.  Adding a module is adding a file: nothing here changes.
PROTO_SRC  := $(wildcard proto/*.c)
COMMON_SRC := $(wildcard common/*.c)
FIXMODEL_SRC := $(wildcard fixmodel/*.c)
DAEMON_SRC := $(filter-out daemon/main.c,$(wildcard daemon/*.c))
SIM_SRC    := $(filter-out sim/main.c,$(wildcard sim/*.c))
# Test harnesses that drive daemon modules with simulated data (scoring,
# research fitters): linked into C tests and benches, never into a program.
SUPPORT_SRC := $(wildcard tests/support/*.c)
SOLVER_SRC := $(filter-out solver/cmd/main.cpp,$(wildcard solver/*/*.cpp))
UNIT_C     := $(wildcard tests/unit/test_*.c)
UNIT_CXX   := $(wildcard tests/unit/test_*.cpp)
BENCH_C    := $(wildcard tests/bench/bench_*.c)
BENCH_CXX  := $(wildcard tests/bench/bench_*.cpp)
FUZZ_SRC   := $(wildcard tests/fuzz/fuzz_*.c)

obj = $(patsubst %.c,$(BUILDDIR)/obj/%.o,$(patsubst %.cpp,$(BUILDDIR)/obj/%.o,$(1)))

LIBPROTO  := $(BUILDDIR)/lib/libproto.a
LIBCOMMON := $(BUILDDIR)/lib/libcommon.a
LIBFIXMODEL := $(BUILDDIR)/lib/libfixmodel.a
LIBDAEMON := $(BUILDDIR)/lib/libdaemon.a
LIBSIM    := $(BUILDDIR)/lib/libsim.a
LIBSUPPORT := $(BUILDDIR)/lib/libsupport.a
LIBSOLVER := $(BUILDDIR)/lib/libsolver.a

BINS := $(BUILDDIR)/lmscald $(BUILDDIR)/lms511-sim $(BUILDDIR)/lmscal
UNIT_C_BINS   := $(patsubst tests/unit/%.c,$(BUILDDIR)/tests/%,$(UNIT_C))
UNIT_CXX_BINS := $(patsubst tests/unit/%.cpp,$(BUILDDIR)/tests/%,$(UNIT_CXX))
UNIT_BINS     := $(UNIT_C_BINS) $(UNIT_CXX_BINS)
BENCH_BINS := $(patsubst tests/bench/%.c,$(BUILDDIR)/bench/%,$(BENCH_C)) \
              $(patsubst tests/bench/%.cpp,$(BUILDDIR)/bench/%,$(BENCH_CXX))
FUZZ_BINS  := $(patsubst tests/fuzz/%.c,$(BUILDDIR)/fuzz/%,$(FUZZ_SRC))

.PHONY: all deps test test-run unit unit-run e2e e2e-run pkg check check-c-run check-solver check-layers bench bench-run fuzz demo demo-run \
        install uninstall deb clean
all: $(BINS)

# INC is set per object below; an object outside every listed directory
# gets none and can include only its own directory's headers.
$(BUILDDIR)/obj/proto/%.o:     INC = $(INC_PROTO)
$(BUILDDIR)/obj/common/%.o:    INC = $(INC_COMMON)
$(BUILDDIR)/obj/fixmodel/%.o:  INC = $(INC_FIXMODEL)
$(BUILDDIR)/obj/daemon/%.o:    INC = $(INC_DAEMON)
$(BUILDDIR)/obj/sim/%.o:       INC = $(INC_SIM)
$(BUILDDIR)/obj/solver/core/%.o:   INC = $(INC_SOLVER_CORE)
$(BUILDDIR)/obj/solver/io/%.o:     INC = $(INC_SOLVER_IO)
$(BUILDDIR)/obj/solver/report/%.o: INC = $(INC_SOLVER_REPORT)
$(BUILDDIR)/obj/solver/cmd/%.o:    INC = $(INC_SOLVER_CMD)
$(call obj,$(UNIT_C) $(BENCH_C) $(SUPPORT_SRC)):     INC = $(INC_TEST_C)
$(call obj,$(UNIT_CXX) $(BENCH_CXX)): INC = $(INC_TEST_CXX)

$(BUILDDIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(INC) $(ALL_CPPFLAGS) $(CPPFLAGS) $(ALL_CFLAGS) -MMD -MP -c $< -o $@
$(BUILDDIR)/obj/%.o: %.cpp
	@mkdir -p $(@D)
	$(OBJ_CXX) $(INC) $(if $(PCH_HDR),-include $(PCH_HDR)) $(ALL_CPPFLAGS) $(CPPFLAGS) $(ALL_CXXFLAGS) $(OPT_LAST) -MMD -MP -c $< -o $@

# The solver's unit tests are compiled without optimisation (OPT_LAST comes
# after the user's flags): they exercise the library, which is compiled as
# shipped, and their own code is set-up and checks, which optimising only
# makes slower to build (half the build time of the tests).  make
# TEST_CXX_OPT= compiles them with the user's flags too.
TEST_CXX_OPT ?= -O0
$(call obj,$(UNIT_CXX)): OPT_LAST = $(TEST_CXX_OPT)
OBJ_CXX = $(CXX)
$(call obj,$(UNIT_CXX)): OBJ_CXX = $(TEST_CXX)

# Precompiled headers for the solver: Eigen and nlohmann-json take two to
# three seconds to parse in every translation unit, more than most of our
# files take to compile, and the solver has sixty of them.  Built once per
# set of flags (a precompiled header is only used with the flags it was made
# with): one without the JSON library, one with it, and one with it for the
# unit tests.  make PCH= builds without them: every source includes what it
# uses, the precompiled header only saves the parsing.  -Winvalid-pch says
# so when one is made but cannot be used.
PCH ?= yes
ifneq ($(PCH),)
PCH_CORE := $(BUILDDIR)/pch/lib/precompiled-core.hpp
PCH_ALL  := $(BUILDDIR)/pch/lib/precompiled.hpp
PCH_TEST := $(BUILDDIR)/pch/test/precompiled.hpp
# The one with the JSON library loads in four times the time of the other
# (0.8 s), so a source gets it only when it includes nlohmann-json, itself
# or through one of our headers; every other source of the solver (and every
# source of core, which must not use it) gets the smaller one.
JSON_SRC := $(shell h=$$(grep -l 'nlohmann/json\.hpp' solver/*/*.hpp | xargs -n 1 basename | paste -s -d '|'); \
	grep -lE "nlohmann/json\.hpp|\"($$h)\"" solver/*/*.cpp)
$(BUILDDIR)/obj/solver/%.o: PCH_HDR = $(PCH_CORE)
$(call obj,$(filter-out solver/core/%,$(JSON_SRC)) $(BENCH_CXX)): PCH_HDR = $(PCH_ALL)
# (g++'s precompiled headers are g++'s: the unit tests get theirs only when
# g++ compiles them.)
ifeq ($(TEST_CXX),$(CXX))
$(call obj,$(UNIT_CXX)): PCH_HDR = $(PCH_TEST)
$(call obj,$(UNIT_CXX)): $(PCH_TEST).gch
else
$(call obj,$(UNIT_CXX)): PCH_HDR =
endif
$(call obj,$(SOLVER_SRC) solver/cmd/main.cpp): $(PCH_CORE).gch
$(call obj,$(filter-out solver/core/%,$(JSON_SRC)) $(BENCH_CXX)): $(PCH_ALL).gch
$(BUILDDIR)/pch/test/%: OPT_LAST = $(TEST_CXX_OPT)
ALL_CXXFLAGS += -Winvalid-pch
endif
$(BUILDDIR)/pch/lib/%.hpp: solver/%.hpp
	@mkdir -p $(@D)
	cp $< $@
$(BUILDDIR)/pch/test/%.hpp: solver/%.hpp
	@mkdir -p $(@D)
	cp $< $@
# The copies are kept: deleted as intermediate files, they would be made
# again on the next run, newer than their precompiled headers.
.PRECIOUS: $(BUILDDIR)/pch/lib/%.hpp $(BUILDDIR)/pch/test/%.hpp
$(BUILDDIR)/pch/lib/precompiled.hpp.gch: $(BUILDDIR)/pch/lib/precompiled-core.hpp
$(BUILDDIR)/pch/test/precompiled.hpp.gch: $(BUILDDIR)/pch/test/precompiled-core.hpp
$(BUILDDIR)/pch/%.hpp.gch: $(BUILDDIR)/pch/%.hpp
	$(CXX) $(ALL_CPPFLAGS) $(CPPFLAGS) $(ALL_CXXFLAGS) $(OPT_LAST) -MMD -MP -x c++-header $< -o $@

$(LIBPROTO): $(call obj,$(PROTO_SRC))
$(LIBCOMMON): $(call obj,$(COMMON_SRC))
$(LIBFIXMODEL): $(call obj,$(FIXMODEL_SRC))
$(LIBDAEMON): $(call obj,$(DAEMON_SRC))
$(LIBSIM): $(call obj,$(SIM_SRC))
$(LIBSUPPORT): $(call obj,$(SUPPORT_SRC))
$(LIBSOLVER): $(call obj,$(SOLVER_SRC))
$(LIBPROTO) $(LIBCOMMON) $(LIBFIXMODEL) $(LIBDAEMON) $(LIBSIM) $(LIBSUPPORT) $(LIBSOLVER):
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

$(BUILDDIR)/lmscald: $(call obj,daemon/main.c) $(LIBDAEMON) $(LIBFIXMODEL) $(LIBCOMMON) $(LIBPROTO)
	$(CC) $(ALL_LDFLAGS) $^ $(C_LIBS) -o $@
$(BUILDDIR)/lms511-sim: $(call obj,sim/main.c) $(LIBSIM) $(LIBCOMMON) $(LIBPROTO)
	$(CC) $(ALL_LDFLAGS) $^ $(C_LIBS) -o $@
$(BUILDDIR)/lmscal: $(call obj,solver/cmd/main.cpp) $(LIBSOLVER) $(LIBFIXMODEL) $(LIBPROTO)
	$(CXX) $(ALL_LDFLAGS) $^ $(CXX_LIBS) -o $@

# Unit tests: C tests may use proto, daemon and simulator modules; C++ tests the solver.
$(BUILDDIR)/tests/%: $(BUILDDIR)/obj/tests/unit/%.o $(LIBSUPPORT) $(LIBSIM) $(LIBDAEMON) $(LIBFIXMODEL) $(LIBCOMMON) $(LIBPROTO)
	@mkdir -p $(@D)
	$(CC) $(ALL_LDFLAGS) $^ $(C_LIBS) $(TEST_LIBS) -o $@
$(patsubst tests/unit/%.cpp,$(BUILDDIR)/tests/%,$(UNIT_CXX)): $(BUILDDIR)/tests/%: \
		$(BUILDDIR)/obj/tests/unit/%.o $(LIBSOLVER) $(LIBFIXMODEL) $(LIBPROTO)
	@mkdir -p $(@D)
	$(CXX) $(ALL_LDFLAGS) $^ $(CXX_LIBS) $(TEST_LIBS) -o $@
$(BUILDDIR)/bench/%: $(BUILDDIR)/obj/tests/bench/%.o $(LIBSUPPORT) $(LIBSIM) $(LIBDAEMON) $(LIBFIXMODEL) $(LIBCOMMON) $(LIBPROTO)
	@mkdir -p $(@D)
	$(CC) $(ALL_LDFLAGS) $^ $(C_LIBS) -o $@
$(patsubst tests/bench/%.cpp,$(BUILDDIR)/bench/%,$(BENCH_CXX)): $(BUILDDIR)/bench/%: \
		$(BUILDDIR)/obj/tests/bench/%.o $(LIBSOLVER) $(LIBFIXMODEL) $(LIBPROTO)
	@mkdir -p $(@D)
	$(CXX) $(ALL_LDFLAGS) $^ $(CXX_LIBS) -o $@

# Fuzzers are built with clang and libFuzzer from the protocol sources alone.
$(BUILDDIR)/fuzz/%: tests/fuzz/%.c $(PROTO_SRC)
	@mkdir -p $(@D)
	$(CLANG) -g -O1 $(INC_PROTO) -D_GNU_SOURCE $(CPPFLAGS) -fsanitize=fuzzer,address,undefined $^ -o $@

# ---- top-level jobs: install what is missing first, then re-enter make so that
# ---- pkg-config sees the freshly installed packages.  They build on every
# ---- processor unless make was given a -j of its own: the solver's build is
# ---- minutes of compiler time.
JOBS = $(if $(filter -j% --jobs% --jobserver%,$(MAKEFLAGS)),,-j$(shell nproc 2>/dev/null || echo 2))
deps:
	@tools/deps.sh

# make test in three sets that overlap the build (tools/run-tests.sh), each
# started in the background as soon as what it runs is built: the C unit
# tests and the scripts without the solver once the daemon and the
# simulator are linked, the scripts that run lmscal once it is linked, the
# solver's unit tests once they are.  The scripts mostly wait on real-time
# simulators, so they fill the build's time rather than adding to it.  (As
# prerequisites of one target the first set would wait for the whole build:
# make starts the jobs of the next prerequisite before the recipe of a
# finished one.)  Each sub-make stops the chain on a build error; the sets
# already running are waited for, so their output is complete.
# Then, alone, the package tests (tests/pkg/): they take both processors
# for minutes and install system-wide, so nothing of make test runs beside
# them (.ci/run runs make check beside the whole of make test; not in
# the sanitized make check-solver: the packages are built with their flags).
TEST_C_BINS := $(BUILDDIR)/lmscald $(BUILDDIR)/lms511-sim $(UNIT_C_BINS) $(BUILDDIR)/bench/bench_inject
PKG_SET := $(if $(SANITIZE),,pkg)
# make -n runs a recipe line that names $(MAKE); this one then only says
# what it would run.  (The short flags are MAKEFLAGS' first word.)
DRY_RUN = $(findstring n,$(filter-out -%,$(firstword $(MAKEFLAGS))))
test: deps
	@$(MAKE) --no-print-directory $(JOBS) test-run
test-run:
	@$(MAKE) --no-print-directory $(TEST_C_BINS)
	@if [ -n "$(DRY_RUN)" ]; then \
		echo "tools/run-tests.sh: the sets without-solver, with-solver and none beside the build"; exit 0; fi; \
	TEST_UNIT_NICE=$${TEST_UNIT_NICE:-10} tools/run-tests.sh $(BUILDDIR) --scripts without-solver $(UNIT_C_BINS) & \
	c=$$!; s=0; u=0; \
	if $(MAKE) --no-print-directory all check-layers; then \
		tools/run-tests.sh $(BUILDDIR) --scripts with-solver & s=$$!; \
		$(MAKE) --no-print-directory $(UNIT_CXX_BINS) && \
		tools/run-tests.sh $(BUILDDIR) --scripts none $(UNIT_CXX_BINS); u=$$?; \
	else u=1; fi; \
	wait $$c; c=$$?; if [ $$s -ne 0 ]; then wait $$s; s=$$?; fi; \
	k=0; if [ -n "$(PKG_SET)" ]; then k=1; \
		[ $$u -ne 0 ] || { tools/run-tests.sh $(BUILDDIR) --scripts pkg; k=$$?; }; fi; \
	tools/run-tests.sh --summary $(BUILDDIR) without-solver with-solver none $(PKG_SET) && \
		[ $$c -eq 0 ] && [ $$s -eq 0 ] && [ $$u -eq 0 ] && [ $$k -eq 0 ]

# One tier alone, with the same runner (and so the same SKIP lines and
# totals): the C and C++ unit tests, every end-to-end script, or the
# package tests of tests/pkg/ (make test runs them last, alone: they build
# the packages twice and install them; as root, on Debian, skipped otherwise).
# make pkg includes the solver's package (LMSCAL_PKG_FULL=1); make test's
# package tier packages lmscald and lms511-sim alone, the solver's package
# being a second compilation of make all's solver with the packages' flags.
unit: deps
	@$(MAKE) --no-print-directory $(JOBS) unit-run
unit-run: $(UNIT_BINS)
	@tools/run-tests.sh $(BUILDDIR) --scripts none $(UNIT_BINS)
e2e: deps
	@$(MAKE) --no-print-directory $(JOBS) e2e-run
e2e-run: all $(BUILDDIR)/bench/bench_inject
	@tools/run-tests.sh $(BUILDDIR) --scripts all
pkg: deps
	@mkdir -p $(BUILDDIR) && LMSCAL_PKG_FULL=1 tools/run-tests.sh $(BUILDDIR) --scripts pkg

# Each context against one header of every module: CONTEXT|MAY-USE|COMPILER.
LAYER_C   := $(CC) -D_GNU_SOURCE $(CPPFLAGS) -std=c11 $(call pc_cflags,$(PKGS_C) $(PKGS_TEST))
LAYER_CXX := $(CXX) $(CPPFLAGS) -std=c++17 $(call pc_cflags,$(PKGS_CXX) $(PKGS_TEST))
check-layers:
	@tools/check-layers.sh \
		'proto|proto|$(LAYER_C) $(INC_PROTO)' \
		'common|common|$(LAYER_C) $(INC_COMMON)' \
		'fixmodel|proto fixmodel|$(LAYER_C) $(INC_FIXMODEL)' \
		'daemon|proto common fixmodel daemon|$(LAYER_C) $(INC_DAEMON)' \
		'sim|proto common sim|$(LAYER_C) $(INC_SIM)' \
		'solver/core|fixmodel solver/core|$(LAYER_CXX) $(INC_SOLVER_CORE)' \
		'solver/io|fixmodel solver/core solver/io proto|$(LAYER_CXX) $(INC_SOLVER_IO)' \
		'solver/report|fixmodel solver/core solver/io solver/report proto|$(LAYER_CXX) $(INC_SOLVER_REPORT)' \
		'solver/cmd|fixmodel solver/core solver/io solver/report solver/cmd proto|$(LAYER_CXX) $(INC_SOLVER_CMD)' \
		'C tests|proto common fixmodel daemon sim|$(LAYER_C) $(INC_TEST_C)' \
		'C++ tests|fixmodel solver/core solver/io solver/report solver/cmd proto|$(LAYER_CXX) $(INC_TEST_CXX)'

# The sanitizer pass.  make check: the C programs (daemon, simulator, the
# protocol: what faces the network and runs unattended) and their unit tests
# under ASan+UBSan, every end-to-end script against them, with the solver of
# the regular build; then the fuzzers.  make check-solver: the same with the
# solver and its tests sanitized too.  Eigen code compiles about three times
# slower under the sanitizers (49 s instead of 13 s for core/solve.cpp), which
# is why the solver's pass is separate and not part of CI.  Line tables
# (-g1) are all a sanitizer report needs; full debug information makes the
# sanitized Eigen code several times slower still.
# $(MAKE) itself stays on the recipe lines: only there does make see the
# recursion and hand the sub-make its -j.
SAN_ARGS := --no-print-directory BUILDDIR=$(BUILDDIR)/san SANITIZE=address,undefined
check: deps
	@$(MAKE) --no-print-directory $(JOBS) $(BUILDDIR)/lmscal
	@TEST_JOBS_PER_CORE=1 LMSCAL_SOLVER=$(abspath $(BUILDDIR)/lmscal) $(MAKE) $(JOBS) $(SAN_ARGS) CFLAGS="-O1 -g1" check-c-run
	@if command -v $(CLANG) >/dev/null 2>&1 && [ -n "$(FUZZ_SRC)" ]; then \
		$(MAKE) --no-print-directory FUZZ_SECONDS=10 fuzz-run; fi
check-c-run: $(TEST_C_BINS)
	@tools/run-tests.sh $(BUILDDIR) --scripts sanitized $(UNIT_C_BINS)
check-solver: deps
	@TEST_JOBS_PER_CORE=1 $(MAKE) $(JOBS) $(SAN_ARGS) CFLAGS="-O1 -g1" CXXFLAGS="-O1 -g1" test-run

bench: deps
	@$(MAKE) --no-print-directory $(JOBS) bench-run
bench-run: all $(BENCH_BINS)
	@tools/run-bench.sh $(BUILDDIR) $(BENCH_BINS)

fuzz: deps
	@$(MAKE) --no-print-directory $(JOBS) fuzz-run
fuzz-run: $(FUZZ_BINS)
	@set -e; for f in $(FUZZ_BINS); do \
		n=$$(basename $$f); mkdir -p $(BUILDDIR)/fuzz/corpus-$$n; \
		echo "fuzz: $$n for $(FUZZ_SECONDS) s"; \
		rc=0; $$f -max_total_time=$(FUZZ_SECONDS) -max_len=70000 -print_final_stats=1 \
			$(BUILDDIR)/fuzz/corpus-$$n tests/fuzz/seeds > $(BUILDDIR)/fuzz/$$n.log 2>&1 || rc=$$?; \
		tail -n 12 $(BUILDDIR)/fuzz/$$n.log; \
		if [ $$rc -ne 0 ]; then echo "fuzz: $$n FAILED (exit $$rc), see $(BUILDDIR)/fuzz/$$n.log"; exit 1; fi; \
	done

demo: deps
	@$(MAKE) --no-print-directory $(JOBS) demo-run
demo-run: all
	@tools/demo.sh $(BUILDDIR)

# ---- installation ----------------------------------------------------------
MANPAGES := $(wildcard docs/*.1 docs/*.5 docs/*.8)
# The man pages name the documents by their default installed path; the
# installed copies name where they really went.
DOCS     := $(wildcard docs/*.md) LICENSE
INSTALL  ?= install

# lms511-sim is installed on purpose: it is the demo, and a stand-in device with which
# an integrator checks a van's network, configuration and solver chain without a scanner.
install: all
	$(INSTALL) -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/sbin
	$(INSTALL) -m 0755 $(BUILDDIR)/lmscald $(DESTDIR)$(PREFIX)/sbin/lmscald
	$(INSTALL) -m 0755 $(BUILDDIR)/lmscal $(DESTDIR)$(PREFIX)/bin/lmscal
	$(INSTALL) -m 0755 $(BUILDDIR)/lms511-sim $(DESTDIR)$(PREFIX)/bin/lms511-sim
	$(INSTALL) -d $(DESTDIR)$(UNITDIR) $(DESTDIR)$(UDEVDIR)
	sed 's|/usr/local/sbin/lmscald|$(PREFIX)/sbin/lmscald|; s|/etc/lmscald/|$(SYSCONFDIR)/lmscald/|' \
		etc/lmscald.service > $(DESTDIR)$(UNITDIR)/lmscald.service
	chmod 0644 $(DESTDIR)$(UNITDIR)/lmscald.service
	$(INSTALL) -m 0644 etc/70-lmscald-beeper.rules $(DESTDIR)$(UDEVDIR)/70-lmscald-beeper.rules
	$(INSTALL) -d $(DESTDIR)$(SYSUSERSDIR)
	$(INSTALL) -m 0644 etc/lmscald.sysusers $(DESTDIR)$(SYSUSERSDIR)/lmscald.conf
	$(INSTALL) -d $(DESTDIR)$(SYSCONFDIR)/lmscald
	@# never overwrite a configuration the operator has edited
	[ -e $(DESTDIR)$(SYSCONFDIR)/lmscald/lmscald.yaml ] || \
		$(INSTALL) -m 0644 etc/lmscald.yaml $(DESTDIR)$(SYSCONFDIR)/lmscald/lmscald.yaml
	[ -e $(DESTDIR)$(SYSCONFDIR)/lmscald/vehicle.yaml ] || \
		$(INSTALL) -m 0644 etc/vehicle.yaml $(DESTDIR)$(SYSCONFDIR)/lmscald/vehicle.yaml
	@set -e; for m in $(MANPAGES); do \
		sec=$${m##*.}; $(INSTALL) -d $(DESTDIR)$(MANDIR)/man$$sec; \
		sed 's|/usr/local/share/doc/lmscal|$(DOCDIR)|g' $$m > $(DESTDIR)$(MANDIR)/man$$sec/$${m##*/}; \
		chmod 0644 $(DESTDIR)$(MANDIR)/man$$sec/$${m##*/}; \
	done
	$(INSTALL) -d $(DESTDIR)$(DOCDIR)
	$(INSTALL) -m 0644 $(DOCS) $(DESTDIR)$(DOCDIR)/

# Configuration files under SYSCONFDIR are left in place: they are the operator's.
uninstall:
	rm -f $(DESTDIR)$(PREFIX)/sbin/lmscald $(DESTDIR)$(PREFIX)/bin/lmscal \
		$(DESTDIR)$(PREFIX)/bin/lms511-sim $(DESTDIR)$(UNITDIR)/lmscald.service \
		$(DESTDIR)$(UDEVDIR)/70-lmscald-beeper.rules $(DESTDIR)$(SYSUSERSDIR)/lmscald.conf
	@for m in $(MANPAGES); do sec=$${m##*.}; \
		rm -f $(DESTDIR)$(MANDIR)/man$$sec/$$(basename $$m); done
	@for d in $(DOCS); do rm -f $(DESTDIR)$(DOCDIR)/$$(basename $$d); done
	@rmdir $(DESTDIR)$(DOCDIR) 2>/dev/null || true

# ---- Debian packages (debian/, tools/deb.sh) --------------------------------
# lmscald, lmscal and lms511-sim into $(DEBDIR), built from a copy of the
# tree with dpkg-buildpackage -us -uc -b $(DEB_OPTIONS) (never into build/).
# For a van PC: make deb DEB_OPTIONS='-aarm64 -Pcross,nocheck'.
DEBDIR ?= dist
DEB_OPTIONS ?=
deb:
	@tools/deb.sh $(DEBDIR) $(DEB_OPTIONS)

clean:
	rm -rf $(BUILDDIR)

-include $(shell find $(BUILDDIR)/obj $(BUILDDIR)/pch -name '*.d' 2>/dev/null)
