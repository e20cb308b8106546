#!/usr/bin/env bash
# End-to-end: simulate a training and a held-out traverse, train the terrain classifier from the
# training stream, learn slip by replaying it, then replay the held-out stream twice with the
# models frozen. Asserts: zero heap allocations after init on the flight thread, no deadline
# overruns, byte-identical slip_predictions.csv across the two replays, the figures written, and
# the summary's figures above floors (terrain accuracy, scored predictions, slip error); then a
# minute on the sandy-slope scenario is learned from and the slip-aware planner must not get stuck
# where the geometric one does.
#   replay_e2e.sh SLIPNAV OUT_DIR
set -euo pipefail
slipnav=$1 out=$2
rm -rf "$out"
pids=()
mkdir -p "$out/models"
run() { echo "+ $*"; "$@" > "$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; tail -3 "$out/last.log"; }
run "$slipnav" simulate --scenario mars-yard --seed 21 --out "$out/train" --duration-s 40
run "$slipnav" simulate --scenario mars-yard --seed 22 --out "$out/test" --duration-s 25
run "$slipnav" train-sim-terrain --streams "$out/train" --out "$out/models/terrain.model"
run "$slipnav" replay "$out/train" --out "$out/learn" --models "$out/models" --save-models "$out/models" --no-figures --no-progress
run "$slipnav" replay "$out/train" --out "$out/insample" --models "$out/models" --freeze --no-progress --no-figures
run "$slipnav" replay "$out/test" --out "$out/a" --models "$out/models" --freeze --no-progress
run "$slipnav" replay "$out/test" --out "$out/b" --models "$out/models" --freeze --no-progress --no-figures
cmp "$out/a/slip_predictions.csv" "$out/b/slip_predictions.csv" || { echo "FAIL: replays differ"; exit 1; }
for f in slip_map.png terrain_overlay.png slip_vs_truth.png error_by_range.png events.log telemetry.csv; do
  [[ -s "$out/a/$f" ]] || { echo "FAIL: $f missing"; exit 1; }
done
# Every event has a name from its component's event table (docs/architecture.md, "Events").
for run in learn a; do
  if grep -m3 ' unnamed ' "$out/$run/events.log"; then echo "FAIL: unnamed events in $run/events.log"; exit 1; fi
done
python3 - "$out/a/summary.json" "$out/b/summary.json" "$out/learn/summary.json" "$out/insample/summary.json" <<'PY'
import json, sys
a, b, learn, insample = (json.load(open(p)) for p in sys.argv[1:5])
fails = []
def need(cond, what):
    if not cond: fails.append(what)
for s in (a, learn):
    need(s["heap_allocations_after_init"] == 0, "heap allocations after init")
    need(s["heap_counting_active"] is True, "counting allocator active")
    need(s["deadline_overruns"] == 0, "deadline overruns")
    need(s["cycles"] > 1000, "cycles")
need(a["output_digest"] == b["output_digest"], "output digest differs between replays")
need(learn["examples_learned"] >= 10, "online learning made examples (%s)" % learn["examples_learned"])
need(a["images_received"] >= 20, "images received")
need(0 < a["images_processed"] <= a["images_received"], "images processed")
need(a["cells_classified"] >= 30, "cells classified (%s)" % a["cells_classified"])
need(a["terrain_accuracy"] is not None and a["terrain_accuracy"] >= 0.75, "terrain accuracy %s" % a["terrain_accuracy"])
near = a["slope_pitch_abs_error_deg_by_range"]["<2m"]
need(near is not None and near <= 5.0, "slope error within 2 m %s deg" % near)
need(a["height_abs_error_m_by_range"]["2-3m"] is not None and a["height_abs_error_m_by_range"]["2-3m"] <= 0.15,
     "height error 2-3 m %s" % a["height_abs_error_m_by_range"]["2-3m"])
# The learned model, frozen, predicts the slip of the traverse it learned from: predictions made
# from afar are scored against the slip on arrival (a 40 s traverse is too short to cover the
# held-out traverse's terrain and slopes; make demo scores a held-out traverse).
need(insample["predictions_scored"] >= 10, "in-sample predictions scored (%s)" % insample["predictions_scored"])
need(insample["slip_x_rmse_pct"] is not None and insample["slip_x_rmse_pct"] <= 20.0,
     "in-sample slip X RMSE %s" % insample["slip_x_rmse_pct"])
for s in (a, learn, insample):
    if s["predictions_scored"] > 0:
        need(s["slip_x_rmse_pct"] is not None and s["slip_x_rmse_pct"] <= 35.0, "slip X RMSE %s" % s["slip_x_rmse_pct"])
print("summary:", {k: a[k] for k in ("cycles", "images_received", "images_processed", "cells_classified",
      "terrain_accuracy", "predictions_scored", "slip_x_rmse_pct", "output_digest")}, "learn:", {k: learn[k] for k in ("examples_learned", "predictions_scored", "slip_x_rmse_pct")},
      "in-sample:", {k: insample[k] for k in ("predictions_scored", "slip_x_rmse_pct")})
if fails:
    print("FAIL:", "; ".join(fails)); sys.exit(1)
PY
# Held-out floor. The 25 s held-out traverse above scores no prediction: its rover drives over soil
# and slopes the 40 s training traverse (sand) never taught (tried: held-out seeds 23, 25, 26 and a
# second, soil, learning traverse: still 0). So the floor runs the chain make demo runs with the
# stream's true poses: seeds 11 and 12 (60 s) to train the terrain cascade and learn slip from, 13
# held out with the models frozen (about 4 minutes more, the three simulations in parallel).
for s in 11 12 13; do
  "$slipnav" simulate --scenario mars-yard --seed $s --out "$out/demo-$s" --duration-s 60 >"$out/sim-$s.log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || { cat "$out"/sim-*.log; echo "FAIL: simulate"; exit 1; }; done
mkdir -p "$out/demo-models"
run "$slipnav" train-sim-terrain --streams "$out/demo-11,$out/demo-12" --out "$out/demo-models/terrain.model" --cascade
for s in 11 12; do
  run "$slipnav" replay "$out/demo-$s" --out "$out/demo-learn-$s" --models "$out/demo-models" --save-models "$out/demo-models" --no-figures --no-progress
done
run "$slipnav" replay "$out/demo-13" --out "$out/demo-held" --models "$out/demo-models" --freeze --no-figures --no-progress
python3 - "$out/demo-held/summary.json" <<'PY'
import json, sys
h = json.load(open(sys.argv[1]))
print("held-out (demo chain, stream poses):", {k: h[k] for k in ("predictions_scored", "slip_x_rmse_pct",
      "predictions_scored_driven_heading", "slip_x_rmse_driven_heading_pct", "terrain_accuracy",
      "patches_classified", "deadline_overruns")})
fails = []
# Measured: 25 predictions scored at 6.0 % slip X RMSE (docs/reliability.md). Floor 15: the RMSE of
# fewer predictions decides nothing (the README's VO figure moved from 16.6 % to 98.2 % over 1-29
# of them), and losing 40 % of them means cells are classified too late to predict from afar (the
# failure of the honest-charging tries, docs/reliability.md). RMSE 12 %: twice the measured figure,
# still well under the 35 % the replays above allow and under the 17.3 % mean true slip X of the
# traverse (predicting zero slip everywhere would score at least that).
if h["predictions_scored"] < 15:
    fails.append("held-out predictions scored %s < 15" % h["predictions_scored"])
if h["slip_x_rmse_pct"] is None or h["slip_x_rmse_pct"] > 12.0:
    fails.append("held-out slip X RMSE %s > 12 %%" % h["slip_x_rmse_pct"])
# The same predictions asked at the heading each cell was then driven on (the planner's question;
# measured in make demo's stream chain: 30 at 3.4 %, docs/planning.md): the same floors.
if h["predictions_scored_driven_heading"] < 15:
    fails.append("held-out predictions scored at the heading driven %s < 15" % h["predictions_scored_driven_heading"])
if h["slip_x_rmse_driven_heading_pct"] is None or h["slip_x_rmse_driven_heading_pct"] > 12.0:
    fails.append("held-out slip X RMSE at the heading driven %s > 12 %%" % h["slip_x_rmse_driven_heading_pct"])
if h["deadline_overruns"] != 0 or h["heap_allocations_after_init"] != 0:
    fails.append("held-out overruns %s, heap %s" % (h["deadline_overruns"], h["heap_allocations_after_init"]))
if fails:
    print("FAIL:", "; ".join(fails)); sys.exit(1)
PY
# Learning from experience pays off in planning (thesis Fig. 2.25): a minute on the sandy slope,
# learned from, and the slip-aware planner goes around the sand where geometry alone gets stuck
# (both paths driven in the simulator's truth).
run "$slipnav" simulate --scenario sandy-slope --seed 1 --out "$out/slope" --duration-s 60
run "$slipnav" replay "$out/slope" --out "$out/slope-learn" --models "$out/models" --save-models "$out/models-slope" --no-figures --no-progress
cp "$out/models/terrain.model" "$out/models-slope/"
run "$slipnav" plan-eval --models "$out/models-slope" --out "$out/plan"
python3 - "$out/plan/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
g, s = m["geometric_only"], m["slip_aware"]
# "no path" is a result plan-eval reports (no length, slip or time then), but not the one expected here.
for name, v in (("geometric", g), ("slip-aware", s)):
    if v["no_path"]:
        print("FAIL: plan-eval found no %s path" % name); sys.exit(1)
print("planning: geometric", {k: g[k] for k in ("length_m", "mean_true_slip_pct", "stuck")},
      "slip-aware (learned after the slope)", {k: s[k] for k in ("length_m", "mean_true_slip_pct", "stuck")})
fails = []
if not g["stuck"]: fails.append("the geometric path was expected to get stuck on this scenario")
if s["stuck"]: fails.append("the slip-aware path with the learned model got stuck")
if not s["mean_true_slip_pct"] <= 0.5 * g["mean_true_slip_pct"]: fails.append("slip-aware mean slip not below half the geometric")
# No-answer uphill moves are priced by the flight rule (at least the answer at a gentler pitch,
# TraversalCost.hpp kNoAnswerBoundFactors), not 2.0 flat: some are bounded (9.3 % with the demo's models).
if not m.get("unknown_slip_bounded_fraction", 0) > 0: fails.append("no no-answer move bounded by the flight rule")
if fails:
    print("FAIL:", "; ".join(fails)); sys.exit(1)
PY
echo "replay end-to-end: ok"
