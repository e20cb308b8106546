#!/bin/sh
# The figures of docs/slip.md §7: learn-auto with each supervision (and method) on one scenario, over seed sets.
# Usage: compare_supervision.sh SLIPNAV OUT SCENARIO K_AUTO DURATION_S "TRAIN_SEEDS/TEST_SEEDS ..." ["gmm mfa"] ["LEARN_AUTO_ARGS"]
#   e.g. compare_supervision.sh build/host/bin/slipnav out/cmp auto-supervision 3 180 "101,102/201 111,112/211" "gmm mfa"
# Each seed is its own terrain (make_scenario(name, seed)); test seeds never train. Prints one
# line per (seed set, method, supervision): held-out replay slip X RMSE, pairs, terrain agreement,
# per-example RMSE and the k-NN / LWPR baselines on the same examples. A figure that is null in
# metrics.json (no scored pair, no held-out example) prints as "null". LEARN_AUTO_ARGS (e.g.
# "--no-replay") go to every learn-auto run.
set -eu
SLIPNAV=$1; OUT=$2; SCEN=$3; K=$4; DUR=$5; SETS=$6; METHODS=${7:-gmm}; EXTRA=${8:-}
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
  for method in $METHODS; do
    for sup in none slip labels; do
      m="$OUT/$SCEN-$(echo "$set" | tr /, _-)-$method-$sup"
      "$SLIPNAV" learn-auto --streams "$train" --test "$test" --out "$m" --components "$K" --supervision "$sup" \
        --method "$method" --seed 1 $EXTRA >"$m.log" 2>&1 || { echo "$SCEN $set $method $sup FAILED (see $m.log)"; continue; }
      /usr/bin/python3 - "$m/metrics.json" "$SCEN" "$set" "$method" "$sup" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
f = lambda k, p=2: 'null' if j.get(k) is None else ('%.*f' % (p, j[k]))
print(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], 'rmse', f('slip_x_rmse_pct'), 'pairs', j['slip_pairs'],
      'agree', f('terrain_agreement', 3), 'examples', f('example_slip_x_rmse_pct'), 'knn3', f('knn3_example_slip_x_rmse_pct'),
      'lwpr', f('lwpr_example_slip_x_rmse_pct'), 'lwpr_answers', j.get('lwpr_example_answers'), 'test_examples',
      j['test_examples'], 'iters', j['iterations'], 'converged', j['converged'])
PY
    done
  done
done
