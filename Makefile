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

# Under Xvfb when available, so that the window tests (GLFW) run too; OSMesa needs no display.
XVFB := $(shell command -v xvfb-run 2>/dev/null)
test: build
	$(if $(XVFB),xvfb-run -a -s "-screen 0 1280x1024x24") ctest --preset $(PRESET) -j $(JOBS)

bench: build
	bench/run.sh $(BUILD_DIR)

asan:
	$(MAKE) test PRESET=asan BUILD_DIR=build-asan

clean:
	rm -rf build build-asan build-debug out
