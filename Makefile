# Thin wrapper over the CMake presets. Every target that builds first makes sure the Debian
# packages it needs are installed (toolchain/install-deps.sh is idempotent and quick when done).
JOBS ?= $(shell nproc)
DEPS := toolchain/install-deps.sh

.PHONY: deps build test test-host test-asan demo bench fuzz cross-aarch64 cross-armhf cross-s390x-check \
  package-arm64 resources clean format tidy coverage fuzz-long

deps:
	@$(DEPS)

build: deps
	cmake --preset host
	cmake --build --preset host -j $(JOBS)

# Every test: the host release build (unit, integration, noheap, timing, socketcan, slow) and the
# unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
test: build
	ctest --preset host
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan

demo: build
	./build/host/bin/slipnav demo --out out/demo

bench: build
	./tests/bench/run-benchmarks.sh build/host out/bench

fuzz: deps
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS)

# Every fuzz target for FUZZ_SECONDS each (default 600), one after the other, corpus kept in
# out/fuzz/corpus/; execs, coverage and crashes in out/fuzz/summary.json (tests/fuzz/README.md).
FUZZ_SECONDS ?= 600
fuzz-long: fuzz
	tests/fuzz/run-fuzz-long.sh build/fuzz out/fuzz $(FUZZ_SECONDS)

# Line and branch coverage of components/ and platform/ by the unit tests: out/coverage/.
coverage: deps
	toolchain/coverage.sh out/coverage

# Cross builds against a Debian bookworm sysroot (built once per machine, cached), unit tests under
# qemu-user. CROSS_JOBS defaults to JOBS.
CROSS_JOBS ?= $(JOBS)
cross-aarch64:
	toolchain/install-cross-deps.sh arm64
	toolchain/make-sysroot.sh arm64
	cmake --preset cross-aarch64
	cmake --build --preset cross-aarch64 -j $(CROSS_JOBS)
	ctest --preset cross-aarch64

cross-armhf:
	toolchain/install-cross-deps.sh armhf
	toolchain/make-sysroot.sh armhf
	cmake --preset cross-armhf
	cmake --build --preset cross-armhf -j $(CROSS_JOBS)
	ctest --preset cross-armhf

# Big-endian check: the CAN codec and model-file tests built for s390x, run under qemu-s390x.
cross-s390x-check:
	JOBS=$(CROSS_JOBS) toolchain/s390x-check.sh $(S390X_TARGETS)

# The arm64 Debian package (CPack): build/cross-aarch64/slipnav_<version>_arm64.deb.
package-arm64: cross-aarch64
	cd build/cross-aarch64 && cpack -G DEB

# docs/resources.md: static memory, binary sizes per architecture, instructions per cycle.
resources: build
	toolchain/resource-figures.sh

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

tidy: build
	git ls-files 'components/*.cpp' 'platform/*.cpp' | xargs clang-tidy -p build/host --quiet

clean:
	rm -rf build out
