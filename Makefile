# uavrhc: the two commands of the README's quick start, and the benchmark.
#   make demo   installs missing packages, builds (Release, build/), runs the default scene
#   make test   the same set-up, then every test (ctest, failing on zero tests)
#   make bench  the same set-up, then the benchmarks (tables on stdout, output/bench/)
BUILD_DIR ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
UAVRHC = $(BUILD_DIR)/app/uavrhc

.PHONY: all deps configure build demo test bench clean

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

clean:
	rm -rf $(BUILD_DIR)
