#!/bin/sh
# The closed-loop planning experiment of docs/planning.md: `slipnav sitl` on each scenario and test
# seed with the geometric planner, the slip-aware planner (learned models in MODELS) and the oracle
# (slip-aware with the simulator's own curves), then a table (table.md, runs.csv) over the runs.
# Usage: toolchain/sitl-experiment.sh SLIPNAV MODELS OUT [JOBS] [SEEDS] [SCENARIOS] [SITL_ARGS]
#   defaults: 2 jobs, seeds 2..11 (seed 1 of sandy-slope is the one the demo's models learned on),
#   scenarios sandy-slope and dune-crossing. Stereo at 1 Hz, images not stored (--no-images).
#   SITL_ARGS: more `slipnav sitl` options for every run (e.g. --planner-memory).
set -eu
slipnav=$1
models=$2
out=$3
jobs=${4:-2}
seeds=${5:-"2 3 4 5 6 7 8 9 10 11"}
scenarios=${6:-"sandy-slope dune-crossing"}
extra=${7:-}
mkdir -p "$out"
: > "$out/jobs.txt"
for seed in $seeds; do
  for sc in $scenarios; do
    for planner in geometric slip oracle; do
      echo "$sc $seed $planner" >> "$out/jobs.txt"
    done
  done
done
# One job per line: its own folder; a failing run is recorded, not fatal (the table says so).
while read -r sc seed planner; do
  mkdir -p "$out/$sc"
  echo "$sc $seed $planner"
done < "$out/jobs.txt" | xargs -P "$jobs" -L 1 sh -c '
  d="'"$out"'/$0/$2-$1"
  if [ -f "$d/summary.json" ]; then exit 0; fi
  nice "'"$slipnav"'" sitl --scenario "$0" --seed "$1" --planner "$2" --models "'"$models"'" --out "$d" \
    --camera-hz 1 --no-images '"$extra"' > "$d.log" 2>&1 || echo "$0 $1 $2 failed" >> "'"$out"'/failures.txt"'
/usr/bin/python3 "$(dirname "$0")/sitl-table.py" "$out"
