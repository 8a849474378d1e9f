# tests/fuzz/fuzz.mk - `make fuzz`: the libFuzzer harnesses of the loaders (issue 6),
# included by the Makefile. One binary per format, from tests/fuzz/fuzz_loader.c and
# the loaders' sources, built by clang with -fsanitize=fuzzer,address,undefined;
# each runs FUZZ_RUNS inputs (default 1,000,000) with a 2 s timeout per input, from
# the seeds in tests/fuzz/corpus/FORMAT/ (what it learns goes to build/fuzz/corpus/,
# a crashing input to build/fuzz/artifacts/). Copy a crashing input into
# tests/fuzz/regressions/FORMAT/ and test_stiff loads it on every `make test`.
#   make fuzz                         all five, 1M runs each
#   make fuzz FUZZ_FORMATS=obj FUZZ_RUNS=10000
FUZZ_FORMATS ?= obj off tri scene ply
FUZZ_RUNS    ?= 1000000
FUZZ_CC      ?= clang
FUZZ_CFLAGS  := -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_SRC     := common/mesh.c common/mesh_load.c common/mesh_load_ply.c common/scene.c common/gen.c
fuzz_id       = $(if $(filter obj,$(1)),0,$(if $(filter off,$(1)),1,$(if $(filter tri,$(1)),2,$(if $(filter ply,$(1)),4,3))))

.PHONY: fuzz fuzz-deps
# Debian's clang, and libclang-rt-dev for libFuzzer's runtime (only recommended by clang).
fuzz-deps:
	@sh .ci/deps clang libclang-rt-dev

build/fuzz/fuzz_%: tests/fuzz/fuzz_loader.c $(FUZZ_SRC) $(wildcard common/*.h) | fuzz-deps
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(WARN) $(FPFLAGS) -I. -D_POSIX_C_SOURCE=200809L -DFUZZ_FORMAT=$(call fuzz_id,$*) \
	    tests/fuzz/fuzz_loader.c $(FUZZ_SRC) -lm -o $@

fuzz: $(FUZZ_FORMATS:%=build/fuzz/fuzz_%)
	@for f in $(FUZZ_FORMATS); do \
	    mkdir -p build/fuzz/corpus/$$f build/fuzz/artifacts; \
	    echo "== fuzz $$f: $(FUZZ_RUNS) runs (log: build/fuzz/$$f.log)"; \
	    start=$$(date +%s); \
	    build/fuzz/fuzz_$$f -runs=$(FUZZ_RUNS) -timeout=2 -max_len=4096 -print_final_stats=1 \
	        -artifact_prefix=build/fuzz/artifacts/$$f- build/fuzz/corpus/$$f tests/fuzz/corpus/$$f \
	        > build/fuzz/$$f.log 2>&1; rc=$$?; \
	    grep -E "^(#[0-9]+ +DONE|Done [0-9]+ runs|stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY|.*deadly signal|.*Test unit written)" build/fuzz/$$f.log; \
	    echo "fuzz $$f: exit $$rc after $$(( $$(date +%s) - start )) s"; \
	    [ $$rc -eq 0 ] || { echo "fuzz $$f: FAILED; the input is in build/fuzz/artifacts/"; exit 1; }; \
	done
