# uavrhc: the two commands of the README's quick start, and the benchmark.
#   make demo   installs missing packages, builds (Release, build/), runs the default scene
#   make test   the same set-up, then every test (ctest, failing on zero tests)
#   make bench  the same set-up, then the benchmarks (tables on stdout, output/bench/)
#   make sweep-bench  the sweep scaling bench (issue 14): 1 vs 2 cores on the street tiles
#                     (PAIRS=20 pairs per tile: 360 runs a core count, about 35 min on 2 idle cores; PAIRS=5: 9 min), then the side-by-side table
#   make sanitize  the whole test suite under ASan + UBSan (clang, build-asan/), then the
#                  thread test under TSan (build-tsan/)
#   make fuzz   each libFuzzer harness for FUZZ_RUNS executions or FUZZ_SECONDS (build-asan/, seeds in
#               tests/fuzz/corpus/, new inputs in build-asan/fuzz/)
SHELL := /bin/bash
BUILD_DIR ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
UAVRHC = $(BUILD_DIR)/app/uavrhc

ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
FUZZ_RUNS ?= 100000
FUZZ_SECONDS ?= 900
FUZZ_SEED ?= 0
SMOKE_SEED ?= 1
FUZZ_HARNESSES = scene gltf trajectory assimp sweep_spec collect patch viewer ompl_args
SAN_CMAKE = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
            -DCMAKE_CXX_COMPILER=clang++-14 -DUAVRHC_BUILD_BENCH=OFF
# Leaks are reported (detect_leaks; tests/lsan.supp: justified third-party leaks); UBSan stops
# at the first report.
export ASAN_OPTIONS ?= detect_leaks=1:abort_on_error=0:strict_string_checks=1
export LSAN_OPTIONS ?= suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS ?= print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS ?= halt_on_error=1:second_deadlock_stack=1

.PHONY: all deps configure build demo test bench sweep-bench clean sanitize asan-build asan tsan fuzz fuzz-smoke

all: build

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

demo: build
	$(UAVRHC) compare scenes/paper_scene_one.json --out output/paper_scene_one

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure --no-tests=error -j$(JOBS)

bench: build
	$(BUILD_DIR)/bench/load_bench
	$(BUILD_DIR)/bench/cover_bench
	$(BUILD_DIR)/bench/verify_bench
	$(BUILD_DIR)/bench/render_bench
	$(BUILD_DIR)/bench/viewer_bench --out output/bench/viewer
	$(BUILD_DIR)/bench/planner_bench --out output/bench

sweep-bench: build
	bash bench/sweep_bench.sh $(BUILD_DIR) output/bench/sweep

asan-build: deps
	cmake -S . -B $(ASAN_DIR) $(SAN_CMAKE) -DUAVRHC_SANITIZE=address,undefined -DUAVRHC_FUZZ=ON
	cmake --build $(ASAN_DIR) -j$(JOBS)

# The whole suite but the install test (a consumer project built without the sanitizer
# runtime cannot link the instrumented libraries).
ASAN_EXCLUDE ?= install_consumer
asan: asan-build
	cd $(ASAN_DIR) && ctest --output-on-failure --no-tests=error -j$(JOBS) -E "$(ASAN_EXCLUDE)"

tsan: deps
	cmake -S . -B $(TSAN_DIR) $(SAN_CMAKE) -DUAVRHC_SANITIZE=thread
	cmake --build $(TSAN_DIR) -j$(JOBS) --target thread_test
	cd $(TSAN_DIR) && ctest --output-on-failure --no-tests=error -R thread_test

sanitize: asan tsan

# FUZZ_RUNS executions per harness (or FUZZ_SECONDS, whichever comes first: assimp_fuzz
# writes a file and builds an assimp importer per input); a crash, leak or input slower than
# 1 s fails.
fuzz: asan-build
	@for h in $(FUZZ_HARNESSES); do \
	  mkdir -p $(ASAN_DIR)/fuzz/$$h && \
	  echo "fuzz: $$h, $(FUZZ_RUNS) runs" && \
	  $(ASAN_DIR)/tests/fuzz/$${h}_fuzz $(ASAN_DIR)/fuzz/$$h tests/fuzz/corpus/$$h \
	    -runs=$(FUZZ_RUNS) -max_total_time=$(FUZZ_SECONDS) -seed=$(FUZZ_SEED) -timeout=1 -rss_limit_mb=2048 -max_len=65536 \
	    -artifact_prefix=$(ASAN_DIR)/fuzz/$$h- -print_final_stats=1 2>&1 | \
	    grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ +DONE)|ERROR|SUMMARY|Test unit written" ; \
	  test $${PIPESTATUS[0]} -eq 0 || exit 1; \
	done

# The smoke's seed is fixed (SMOKE_SEED: a CI run is repeatable); `make fuzz` draws one
# (FUZZ_SEED=0) unless given.
fuzz-smoke:
	$(MAKE) fuzz FUZZ_RUNS=3000 FUZZ_SECONDS=30 FUZZ_SEED=$(SMOKE_SEED)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) $(TSAN_DIR)
