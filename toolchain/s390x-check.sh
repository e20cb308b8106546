#!/usr/bin/env bash
# Big-endian check: builds the given GoogleTest targets for s390x (big-endian) and runs each under
# qemu-s390x. Rover avionics are not always little-endian; the CAN codecs and the model-file
# readers/writers must give the same results on both byte orders.
#   toolchain/s390x-check.sh [TARGET...]      (make cross-s390x-check)
# Default targets: the framework and allocator tests, the CAN codec tests and the model-file tests.
# A target that does not exist (yet) is skipped with a message; the script fails if a test fails,
# if nothing at all could be built, or if the binaries are not big-endian.
# Build dir: $SLIPNAV_S390X_BUILD (default build/cross-s390x). Exit 0 only when all ran and passed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SLIPNAV_S390X_BUILD:-$root/build/cross-s390x}
jobs=${JOBS:-2}
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(test_framework test_counting_alloc test_os test_can test_rover_can test_rover_dbc
    test_lwpr test_terrain test_slip_regressor)
fi
start=$(date +%s)
"$root/toolchain/install-cross-deps.sh" s390x
sysroot=$("$root/toolchain/make-sysroot.sh" s390x | tail -n 1)
cmake -S "$root" -B "$build" -DCMAKE_TOOLCHAIN_FILE="$root/toolchain/s390x-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DSLIPNAV_BUILD_BENCH=OFF -DSLIPNAV_UNIT_TESTS_ONLY=ON >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; echo "s390x-check: configure failed" >&2; exit 1; }
mapfile -t known < <(cmake --build "$build" --target help | sed -n 's/^\.\.\. \([^ ]*\).*/\1/p')
present=()
for t in "${targets[@]}"; do
  if printf '%s\n' "${known[@]}" | grep -qx "$t"; then
    present+=("$t")
  else
    echo "s390x-check: skipping $t: no such target in this tree"
  fi
done
if ((${#present[@]} == 0)); then
  echo "s390x-check: none of the targets exist" >&2
  exit 1
fi
cmake --build "$build" --target "${present[@]}" -j "$jobs"
built=$(date +%s)

qemu=$(command -v qemu-s390x)
shim=()
if [[ -f $sysroot/usr/lib/slipnav/qemu-exec-shim.so ]]; then
  shim=(-E LD_PRELOAD=/usr/lib/slipnav/qemu-exec-shim.so)
fi
passed=0
failed=0
for t in "${present[@]}"; do
  bin=$build/bin/$t
  if ! file -b "$bin" | grep -q "MSB"; then
    echo "s390x-check: $bin is not a big-endian binary: $(file -b "$bin")" >&2
    exit 1
  fi
  echo "s390x-check: running $t under qemu-s390x"
  if (cd "$build" && timeout --kill-after=10 "${SLIPNAV_QEMU_TIMEOUT_S:-300}" \
    env SLIPNAV_QEMU="$qemu" SLIPNAV_QEMU_LD_PREFIX="$sysroot" \
    "$qemu" -L "$sysroot" "${shim[@]}" "$bin" --gtest_brief=1); then
    passed=$((passed + 1))
  else
    echo "s390x-check: FAILED: $t"
    failed=$((failed + 1))
  fi
done
echo "s390x-check: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
echo "s390x-check: $passed passed, $failed failed"
((failed == 0))
