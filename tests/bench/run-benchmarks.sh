#!/usr/bin/env bash
# Runs every Google Benchmark binary of a build (bench_* in BUILD/bin) and writes their JSON and
# console output into OUT. Benchmarks compare our code with its reference in the same run.
#   run-benchmarks.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:-build/host} out=${2:-out/bench}
mkdir -p "$out"
shopt -s nullglob
found=0
for b in "$build"/bin/bench_*; do
  [[ -x $b ]] || continue
  found=1
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json | tee "$out/$name.txt"
done
(( found )) || echo "no benchmarks built in $build/bin"
echo "benchmark results in $out/"
