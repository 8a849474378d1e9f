# Perfect BVH - build, run and test every lesson.
#   make            build every lesson as build/NN_name
#   make run        build and run every lesson on its default scene (headless)
#   make test       build and run every test suite (LESSON=01 for one lesson's), and
#                   without LESSON the tests of .ci's Embree scripts too
#   make bench      fetch the peers (Embree, real meshes) where it can, build and run the benchmarks
#                   (lessons/NN_name/bench.c); make benches only builds them
#   make scenes     fetch real meshes from Debian's libcgal-demo into scenes/cache
#   make screenshots  redraw the README's pictures (lessons/NN_name/*.png) offscreen
#   make stiff      the stiff cases' table (build/stiff); make fuzz, make valgrind: see below
#   make clean
# Missing libraries are installed on first use (see .ci/deps).

CC      ?= gcc
ifeq ($(origin CC),default)
CC      := gcc
endif
# -O2, not -O3: gcc 12's -O3 made lesson 04's build 52-62% slower (docs/measurements.md, sixth session).
CFLAGS  ?= -O2
LDFLAGS ?=
WARN    := -std=c99 -Wall -Wextra -Wpedantic
# Every float operation rounds as written: the error bounds and exact-zero tests of
# common/ray.c rely on it. gcc in ISO C mode never fuses a multiply and an add into
# an FMA, but clang does by default where the target has FMA: built with clang
# -march=haswell, the watertight test leaked (test_watertight_grid: 40 and 72 rays
# through the grid's shared edges). Set here, not in CFLAGS, so CFLAGS=... keeps it.
FPFLAGS := -ffp-contract=off
# And every float operation rounds to float: a compiler that keeps floats in x87
# registers (32-bit x86, FLT_EVAL_METHOD 2) rounds them twice, which common/vec.h
# refuses to build on. There SSE2 arithmetic is asked for instead.
FLT_EVAL := $(lastword $(shell printf '__FLT_EVAL_METHOD__\n' | $(CC) $(CFLAGS) -std=c99 -E -P - 2>/dev/null))
ifeq ($(FLT_EVAL),2)
FPFLAGS += -msse2 -mfpmath=sse
endif
ifdef WERROR
WARN    += -Werror
endif
ifdef SANITIZE
CFLAGS  += -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,float-divide-by-zero,float-cast-overflow -fno-sanitize-recover=all
LDFLAGS += -fsanitize=address,undefined,float-divide-by-zero,float-cast-overflow
BUILD   := build/sanitize
else
BUILD   := build
endif

# make bench first brings its peers (.ci/bench-peers: Embree, the real meshes), here,
# before config.mk is read, so that the benches are built against what it installed.
# (Once: make reads this file again after it has written config.mk, MAKE_RESTARTS set.)
ifneq ($(filter bench,$(MAKECMDGOALS)),)
ifeq ($(MAKE_RESTARTS),)
BENCH_PEERS := $(shell sh .ci/bench-peers $(BUILD) >&2)
endif
endif

# pkg-config flags, written once the packages are known to be there. The display
# (common/display*.c) takes every OpenGL function from OSMesa or from GLFW's libGL
# at run time, so nothing links libGL itself; gl.pc only gives the headers' flags.
ifeq ($(filter clean help,$(MAKECMDGOALS)),)
-include $(BUILD)/config.mk
endif

CPPFLAGS += -I. -D_POSIX_C_SOURCE=200809L -DPBVH_ROOT='"$(CURDIR)"' $(PKG_CFLAGS)
LDLIBS   += $(PKG_LIBS) -lm -lpthread

COMMON_SRC := $(wildcard common/*.c)
COMMON_OBJ := $(COMMON_SRC:%.c=$(BUILD)/%.o)
LESSON_DIRS := $(sort $(wildcard lessons/[0-9][0-9]_*))
LESSONS     := $(notdir $(LESSON_DIRS))
LESSON_BINS := $(LESSONS:%=$(BUILD)/%)
# A lesson's main.c is its driver and bench.c its benchmark; its other files are the
# idea, which later lessons reuse through their headers. Lesson NN links the ideas of
# lessons 01..NN.
lesson_num   = $(firstword $(subst _, ,$(1)))
lesson_objs  = $(patsubst %.c,$(BUILD)/%.o,$(filter-out %/main.c %/bench.c,$(wildcard lessons/$(1)/*.c)))
lessons_upto = $(foreach l,$(LESSONS),$(if $(shell [ $(call lesson_num,$(l)) -le $(call lesson_num,$(1)) ] && echo y),$(l)))
ideas_upto   = $(foreach l,$(call lessons_upto,$(1)),$(call lesson_objs,$(l)))

BENCH_LESSONS := $(notdir $(patsubst %/bench.c,%,$(wildcard lessons/*/bench.c)))
BENCH_BINS    := $(BENCH_LESSONS:%=$(BUILD)/bench_%)

TEST_SUITES := common $(LESSONS) stiff
TEST_BINS   := $(TEST_SUITES:%=$(BUILD)/test_%)
test_objs    = $(patsubst %.c,$(BUILD)/%.o,$(wildcard tests/test_$(1).c tests/test_$(1)_*.c)) $(BUILD)/tests/test_util.o

.PHONY: all run test bench benches benches-without-embree scenes screenshots deps clean help stiff
all: $(LESSON_BINS)

help:
	@sed -n '2,11p' Makefile

deps: $(BUILD)/config.mk

$(BUILD)/config.mk: .ci/deps .ci/embree-flags
	@mkdir -p $(@D)
	@sh .ci/deps
	@{ echo "PKG_CFLAGS := $$(pkg-config --cflags libpng glfw3 osmesa gl)"; \
	   echo "PKG_LIBS := $$(pkg-config --libs libpng glfw3 osmesa)"; \
	   echo "CHECK_CFLAGS := $$(pkg-config --cflags check)"; \
	   echo "CHECK_LIBS := $$(pkg-config --libs check)"; \
	   sh .ci/embree-flags "$(CC)" $(@D); } > $@

$(BUILD)/%.o: %.c $(BUILD)/config.mk
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(WARN) $(FPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/tests/%.o: tests/%.c $(BUILD)/config.mk
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CHECK_CFLAGS) $(WARN) $(FPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

# Objects that only pattern rules name (the benches', the test suites') are
# intermediate to make, which deleted them after a fresh build and compiled them
# again the next time: keep every file built.
.SECONDARY:
.SECONDEXPANSION:
$(LESSON_BINS): $(BUILD)/%: $$(call ideas_upto,%) $(BUILD)/lessons/%/main.o $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

# Benchmarks may use Intel Embree as a peer when libembree-dev is installed; lessons never do.
$(BUILD)/bench_%: $$(call ideas_upto,%) $(BUILD)/lessons/%/bench.o $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(EMBREE_LIBS) $(LDLIBS) -o $@

$(BUILD)/lessons/%/bench.o: lessons/%/bench.c $(BUILD)/config.mk
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(EMBREE_CFLAGS) $(WARN) $(FPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/test_common: $$(call test_objs,common) $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(CHECK_LIBS) $(LDLIBS) -o $@

$(BUILD)/test_%: $$(call test_objs,%) $$(call ideas_upto,%) $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(CHECK_LIBS) $(LDLIBS) -o $@

# make test [LESSON=NN]: run the suites; CK_VERBOSITY=verbose prints every test.
SELECTED_TESTS := $(if $(LESSON),$(filter $(BUILD)/test_$(LESSON)%,$(TEST_BINS)),$(TEST_BINS))
# tests/test_bench_04.sh runs lesson 04's bench on tiny scenes (what it prints, never
# how fast): not for one lesson, and not under the sanitizers, since the bench links Embree.
BENCH_CHECKED := $(if $(LESSON)$(SANITIZE),,$(BUILD)/bench_04_binning)
test: $(SELECTED_TESTS) $(BENCH_CHECKED)
	@test -n "$(SELECTED_TESTS)" || { echo "no test suite matches LESSON=$(LESSON)"; exit 2; }
	@fail=0; for t in $(SELECTED_TESTS); do \
	    echo "== $$t"; CK_VERBOSITY=$${CK_VERBOSITY:-verbose} ./$$t || fail=1; \
	done; \
	if [ -z "$(LESSON)" ]; then echo "== tests/test_ci_scripts.sh"; sh tests/test_ci_scripts.sh || fail=1; \
	    echo "== tests/test_build_guards.sh"; CC="$(CC)" FPFLAGS="$(FPFLAGS)" CFLAGS="$(CFLAGS)" sh tests/test_build_guards.sh || fail=1; fi; \
	if [ -n "$(BENCH_CHECKED)" ]; then echo "== tests/test_bench_04.sh"; sh tests/test_bench_04.sh $(BENCH_CHECKED) || fail=1; fi; \
	exit $$fail

# The stiff cases (issue 6, tests/stiff*.c) run every lesson's builders, so they
# link the ideas of all lessons: test_stiff is the check suite, stiff the table.
STIFF_OBJ := $(BUILD)/tests/stiff_cases.o $(foreach l,$(LESSONS),$(call lesson_objs,$(l)))
$(BUILD)/test_stiff: $(BUILD)/tests/test_stiff.o $(BUILD)/tests/test_util.o $(STIFF_OBJ) $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(CHECK_LIBS) $(LDLIBS) -o $@

$(BUILD)/stiff: $(BUILD)/tests/stiff_main.o $(STIFF_OBJ) $(COMMON_OBJ)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

stiff: $(BUILD)/stiff
	./$(BUILD)/stiff

# Build the benchmarks without running them (CI compiles them with -Werror).
benches: $(BENCH_BINS)

# The benches as a machine without Embree compiles them (make benches used Embree
# where it is installed): a syntax check with the build's flags, for CI's -Werror.
benches-without-embree: $(BUILD)/config.mk
	@for b in lessons/*/bench.c; do $(CC) -fsyntax-only $(CPPFLAGS) $(WARN) $(FPFLAGS) $(CFLAGS) $$b || exit 1; done

# make bench: the peers came first (above); then build and run every bench.
bench: $(BENCH_BINS)
	@test -n "$(BENCH_BINS)" || { echo "no benchmarks yet"; exit 0; }
	@grep -q HAVE_EMBREE $(BUILD)/config.mk || echo "bench: built without Embree: its columns say so"
	@for b in $(BENCH_BINS); do echo "== $$b"; ./$$b || exit 1; done

run: $(LESSON_BINS) $(BUILD)/stiff
	@for l in $(LESSONS); do \
	    echo "== $$l (default scene)"; ./$(BUILD)/$$l || exit 1; \
	done
	@echo "== stiff (the stiff cases' table)"; ./$(BUILD)/stiff
	@sh scenes/run_real.sh $(BUILD) $(LESSONS)

scenes:
	@sh scenes/fetch_meshes.sh

# The pictures the README shows, two per lesson, of the bunny (scenes/bunny.scene)
# drawn offscreen as the lesson draws them: boxes.png, each builder's boxes at depth
# 3 over its picture, and heat.png, the builders' heat maps of nodes visited on one
# scale. Small (384x288 a builder) so that they stay under 300 KB each.
SHOT_OPTS := --reps 1 --warmup 0 --width 384 --height 288
screenshots: $(LESSON_BINS)
	@sh scenes/fetch_meshes.sh >/dev/null || { echo "screenshots: the bunny is needed: run 'make scenes'"; exit 1; }
	@for l in $(LESSONS); do \
	    out=$(BUILD)/screenshots/$$l; mkdir -p $$out; \
	    ./$(BUILD)/$$l scenes/bunny.scene $(SHOT_OPTS) --out $$out >$$out.log 2>&1 || \
	        { cat $$out.log; echo "screenshots: $$l failed"; exit 1; }; \
	    cp $$out/$${l}_boxes.png lessons/$$l/boxes.png && cp $$out/$${l}_heat.png lessons/$$l/heat.png || exit 1; \
	    echo "wrote lessons/$$l/boxes.png and lessons/$$l/heat.png"; \
	done

# make valgrind: every test suite under valgrind's memcheck, unforked (CK_FORK=no) so
# that memcheck watches the tests themselves: any error, or a definite or indirect
# leak, fails. tests/valgrind.supp says what it suppresses (the GL libraries' own).
VALGRIND := valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
            --suppressions=tests/valgrind.supp
.PHONY: valgrind
valgrind: $(TEST_BINS)
	@sh .ci/deps valgrind
	@fail=0; for t in $(TEST_BINS); do \
	    echo "== valgrind $$t"; CK_FORK=no CK_VERBOSITY=normal $(VALGRIND) ./$$t || fail=1; \
	done; exit $$fail

# make fuzz: libFuzzer harnesses of the loaders (tests/fuzz/fuzz.mk).
include tests/fuzz/fuzz.mk

clean:
	rm -rf build out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
