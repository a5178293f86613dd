# rpk: the two commands of the README, plus bench and sanitizer builds.
#   make demo   install dependencies, build, run the demo on built-in data
#   make test   install dependencies, build, run every test
#   make bench  build benchmarks (with PCL / OpenCV peers) and write bench/BENCHMARK.md tables
BUILD      ?= build
JOBS       ?= 2
BUILD_TYPE ?= Release
WERROR     ?= $(if $(CI),ON,OFF)
CMAKE_ARGS ?=

.PHONY: all deps configure build test demo bench test-asan clean

all: build

deps:
	bash scripts/install-deps.sh

configure:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DRPK_BUILD_TESTS=ON -DRPK_WERROR=$(WERROR) $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: deps build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS) --timeout 600

demo: deps build
	bash scripts/demo.sh $(BUILD)

bench: deps
	$(MAKE) build BUILD=build-bench CMAKE_ARGS="-DRPK_BUILD_BENCH=ON -DRPK_WITH_PEERS=ON -DRPK_BUILD_TESTS=OFF"
	bash bench/run_all.sh build-bench

test-asan: deps
	$(MAKE) build BUILD=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_ARGS="-DRPK_ASAN=ON"
	ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-asan --output-on-failure -j$(JOBS) --timeout 1200

clean:
	rm -rf build build-bench build-asan
