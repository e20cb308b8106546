#!/usr/bin/env bash
# Re-runs give the same answer: the demo's whole pipeline (`slipnav demo`, short traverses) twice
# into the same folder. The second run must not start from anything the first left there (its
# learned models above all): every file of the two runs must be byte-identical (sha256), the
# summary's output_digest included, and the closed-loop drives (checked below, as measured).
#   demo_rerun.sh SLIPNAV OUT_DIR [DURATION_S]
set -euo pipefail
slipnav=$1 out=$2 duration=${3:-16}
rm -rf "$out"
mkdir -p "$out"
manifest() { (cd "$out/demo" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }
for run in 1 2; do
  echo "+ slipnav demo --out $out/demo --duration-s $duration (run $run)"
  "$slipnav" demo --out "$out/demo" --duration-s "$duration" >"$out/run$run.log" 2>&1 || { cat "$out/run$run.log"; exit 1; }
  manifest >"$out/manifest$run.txt"
  grep -o '"output_digest": *"[0-9a-f]*"' "$out/demo/summary.json"
done
[[ $(wc -l <"$out/manifest1.txt") -gt 20 ]] || { echo "FAIL: the demo wrote almost nothing"; exit 1; }
# The traverses must be long enough for the rover to learn: otherwise models left over from the
# first run would change nothing and the check could not fail.
learned=$(sed -nE 's/.*"examples_learned": *([0-9]+).*/\1/p' "$out/demo/train-replay-1/summary.json")
[[ ${learned:-0} -gt 0 ]] || { echo "FAIL: the first learning replay learned nothing (duration $duration s too short)"; exit 1; }
"$(dirname "$0")/demo_closed_loop_check.sh" "$out/demo"
if ! diff "$out/manifest1.txt" "$out/manifest2.txt"; then
  echo "FAIL: the second run into the same folder differs from the first (files above)"
  exit 1
fi
echo "demo re-run: $(wc -l <"$out/manifest1.txt") files identical"
