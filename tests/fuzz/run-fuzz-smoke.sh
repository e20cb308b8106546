#!/usr/bin/env bash
# Fuzz smoke run (CTest fuzz.smoke): builds every libFuzzer target with clang in its own build
# folder and runs each for SECONDS. Exit 77 (CTest skip) when clang or libFuzzer is unavailable.
#   run-fuzz-smoke.sh SOURCE_DIR BUILD_DIR [SECONDS]
set -uo pipefail
src=$1 bdir=$2 secs=${3:-10}
if ! command -v clang++ >/dev/null || ! command -v clang >/dev/null; then
  echo "SKIP: clang/clang++ not installed (toolchain/install-deps.sh installs clang and libclang-rt-14-dev)"
  exit 77
fi
mkdir -p "$bdir"
probe="$bdir/probe.cpp"
printf '#include <cstddef>\n#include <cstdint>\nextern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n' >"$probe"
if ! clang++ -fsanitize=fuzzer,address "$probe" -o "$bdir/probe" 2>"$bdir/probe.log"; then
  echo "SKIP: clang++ cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?)"; cat "$bdir/probe.log"
  exit 77
fi
echo "fuzz: configuring $bdir"
if ! cmake -S "$src" -B "$bdir" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLIPNAV_FUZZ=ON -DSLIPNAV_BUILD_BENCH=OFF \
    -DSLIPNAV_UNIT_TESTS_ONLY=ON -DSLIPNAV_BUILD_TESTS=OFF >"$bdir/configure.log" 2>&1; then
  tail -40 "$bdir/configure.log"; echo "FAIL: configure"; exit 1
fi
if ! cmake --build "$bdir" --target slipnav_fuzzers -j 2 >"$bdir/build.log" 2>&1; then
  tail -60 "$bdir/build.log"; echo "FAIL: build"; exit 1
fi
status=0
while read -r name seeds; do
  [[ -n $name ]] || continue
  corpus="$bdir/corpus/$name"
  mkdir -p "$corpus"
  dirs=("$corpus")
  [[ $seeds != "-" && -d $seeds ]] && dirs+=("$seeds")
  echo "fuzz: $name for ${secs}s (corpus ${dirs[*]})"
  # A fixed seed: every run explores a prefix of the same mutation sequence (how far depends on
  # the machine's speed), so a crash CI finds can be found again here (make fuzz-long explores).
  if "$bdir/bin/$name" -seed=1 -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$bdir/crash-$name-" "${dirs[@]}" >"$bdir/$name.log" 2>&1; then
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$bdir/$name.log" | sed "s/^/  $name /"
  else
    tail -60 "$bdir/$name.log"; echo "FAIL: $name found a crash (artifacts: $bdir/crash-$name-*)"
    status=1
  fi
done <"$bdir/fuzzers.txt"
exit $status
