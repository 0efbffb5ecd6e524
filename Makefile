# Thin wrapper over CMake presets. `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD_DIR ?= build
PRESET    ?= default
JOBS      ?= $(shell nproc)

.PHONY: all deps configure build demo test bench asan clean

all: build

deps:
	@tools/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) > /dev/null || cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	$(BUILD_DIR)/app/bsvr demo --out out/demo

test: build
	ctest --preset $(PRESET) -j $(JOBS)

bench: build
	bench/run.sh $(BUILD_DIR)

asan:
	$(MAKE) test PRESET=asan BUILD_DIR=build-asan

clean:
	rm -rf build build-asan build-debug out
