#!/bin/sh
# The figures of docs/slip.md §7: learn-auto with each supervision on one scenario, over seed sets.
# Usage: compare_supervision.sh SLIPNAV OUT SCENARIO K_AUTO DURATION_S "TRAIN_SEEDS/TEST_SEEDS ..."
#   e.g. compare_supervision.sh build/host/bin/slipnav out/cmp auto-supervision 3 180 "101,102/201 111,112/211"
# Each seed is its own terrain (make_scenario(name, seed)); test seeds never train. Prints one
# line per (seed set, supervision): held-out replay slip X RMSE, pairs, terrain agreement.
set -eu
SLIPNAV=$1; OUT=$2; SCEN=$3; K=$4; DUR=$5; SETS=$6
mkdir -p "$OUT/streams"
sim() {  # simulate once per seed
  d="$OUT/streams/$SCEN-$1"
  [ -f "$d/stream.yaml" ] || "$SLIPNAV" simulate --scenario "$SCEN" --seed "$1" --duration-s "$DUR" --out "$d" >/dev/null
  echo "$d"
}
for set in $SETS; do
  train_seeds=${set%/*}; test_seeds=${set#*/}
  train=""; test=""
  for s in $(echo "$train_seeds" | tr , ' '); do train="$train${train:+,}$(sim "$s")"; done
  for s in $(echo "$test_seeds" | tr , ' '); do test="$test${test:+,}$(sim "$s")"; done
  for sup in none slip labels; do
    m="$OUT/$SCEN-$(echo "$set" | tr /, _-)-$sup"
    "$SLIPNAV" learn-auto --streams "$train" --test "$test" --out "$m" --components "$K" --supervision "$sup" \
      --seed 1 >"$m.log" 2>&1 || { echo "$set $sup FAILED (see $m.log)"; continue; }
    /usr/bin/python3 -c "import json,sys; j=json.load(open('$m/metrics.json')); print('$SCEN', '$set', '$sup', 'rmse %.2f' % j['slip_x_rmse_pct'], 'pairs', j['slip_pairs'], 'agree %.3f' % j['terrain_agreement'], 'examples %.2f' % j.get('example_slip_x_rmse_pct', -1), 'knn3 %.2f' % j.get('knn3_example_slip_x_rmse_pct', -1), 'iters', j['iterations'])"
  done
done
