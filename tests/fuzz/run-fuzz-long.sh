#!/usr/bin/env bash
# make fuzz-long: every libFuzzer target of a `fuzz` preset build for SECONDS each (default 600),
# one after the other, on its seeds plus a corpus kept between runs in OUT/corpus/<name>. Writes
# OUT/summary.json: per target the executions, exec/s, coverage (libFuzzer's cov: edges and ft:
# features at the end), corpus size, crashes (artifacts in OUT/crashes/) and the time used.
# Exit 1 if any target crashed.
#   run-fuzz-long.sh BUILD_DIR OUT_DIR [SECONDS]   (FUZZ_TARGETS="a b" runs only those)
set -uo pipefail
bdir=$1 out=$2 secs=${3:-600}
[[ -f $bdir/fuzzers.txt ]] || { echo "no $bdir/fuzzers.txt: build the fuzz preset first (make fuzz)"; exit 1; }
mkdir -p "$out/corpus" "$out/crashes" "$out/logs"
status=0
rows=()
while read -r name seeds; do
  [[ -n $name ]] || continue
  if [[ -n ${FUZZ_TARGETS:-} && " $FUZZ_TARGETS " != *" $name "* ]]; then continue; fi
  corpus="$out/corpus/$name"
  mkdir -p "$corpus"
  dirs=("$corpus")
  [[ $seeds != "-" && -d $seeds ]] && dirs+=("$seeds")
  log="$out/logs/$name.log"
  echo "fuzz-long: $name for ${secs}s"
  start=$(date +%s)
  "$bdir/bin/$name" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$out/crashes/$name-" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  used=$(( $(date +%s) - start ))
  execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)
  rate=$(sed -nE 's/^stat::average_exec_per_sec: *([0-9]+).*/\1/p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+')
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+')
  crashes=$(find "$out/crashes" -name "$name-*" -type f | wc -l)
  corpus_n=$(find "$corpus" -type f | wc -l)
  if [[ $rc -ne 0 ]]; then
    status=1
    tail -30 "$log"
    echo "fuzz-long: $name FAILED (exit $rc), artifacts: $out/crashes/$name-*"
  fi
  echo "  $name: ${execs:-0} execs (${rate:-0}/s), cov ${cov:-0}, ft ${ft:-0}, corpus $corpus_n, crashes $crashes, ${used}s"
  rows+=("$(printf '{"target": "%s", "seconds": %d, "execs": %d, "execs_per_s": %d, "cov_edges": %d, "features": %d, "corpus": %d, "crashes": %d, "exit": %d}' \
    "$name" "$used" "${execs:-0}" "${rate:-0}" "${cov:-0}" "${ft:-0}" "$corpus_n" "$crashes" "$rc")")
done <"$bdir/fuzzers.txt"
{
  printf '{"seconds_per_target": %d, "targets": [\n' "$secs"
  for i in "${!rows[@]}"; do
    sep=","; [[ $i -eq $(( ${#rows[@]} - 1 )) ]] && sep=""
    printf '  %s%s\n' "${rows[$i]}" "$sep"
  done
  printf ']}\n'
} >"$out/summary.json"
echo "fuzz-long: $out/summary.json"
exit $status
