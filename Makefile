# Thin wrapper over the CMake presets. Every target that builds first makes sure the Debian
# packages it needs are installed (toolchain/install-deps.sh is idempotent and quick when done).
JOBS ?= $(shell nproc)
DEPS := toolchain/install-deps.sh

.PHONY: deps build test test-host test-asan demo bench fuzz cross-aarch64 cross-armhf clean format tidy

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

cross-aarch64: deps
	toolchain/make-sysroot.sh arm64
	cmake --preset cross-aarch64
	cmake --build --preset cross-aarch64 -j $(JOBS)
	ctest --preset cross-aarch64

cross-armhf: deps
	toolchain/make-sysroot.sh armhf
	cmake --preset cross-armhf
	cmake --build --preset cross-armhf -j $(JOBS)
	ctest --preset cross-armhf

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

tidy: build
	git ls-files 'components/*.cpp' 'platform/*.cpp' | xargs clang-tidy -p build/host --quiet

clean:
	rm -rf build out
