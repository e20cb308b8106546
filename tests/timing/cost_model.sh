#!/usr/bin/env bash
# Cost model check (label timing): on the simulated clock a member is charged its fixed cost a
# run + the work units it reports x its ns per unit (components/framework/Scheduler.hpp). This
# replays a short simulated traverse with images under callgrind and fails when any member of the
# flight topology was charged less time (at 1 instruction per ns, the model's ~1 GIPS core) than
# the instructions its on_step() really took, over the whole replay. A member with no mapping
# to its class below fails too, so a new member cannot escape the check.
#   cost_model.sh SLIPNAV OUT_DIR [cascade|texton]
# cascade (default): the classifier make demo flies, with the instruction budgets below; texton:
# the texton model flown alone (`--terrain texton`, the reference replays), admitted on its
# estimate and charged what it counted; its replay must also have no deadline overrun.
set -euo pipefail
slipnav=$1 out=$2 terrain=${3:-cascade}
[[ $terrain == cascade || $terrain == texton ]] || { echo "cost_model: terrain must be cascade or texton" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "cost_model: valgrind missing" >&2; exit 1; }
rm -rf "$out"
mkdir -p "$out/models"
run() { "$@" >"$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; }
run "$slipnav" simulate --scenario mars-yard --seed 5 --duration-s 12 --out "$out/sim"
# The classifier make demo flies: the chapter-5 cascade (its texton stage charged what it counted).
# Trained from inside $out with the relative stream path: the cascade's validation split hashes the
# stream path it is given (SimTerrainTraining's patch groups), so an absolute path made the
# thresholds, and the instructions below, depend on where the checkout is (a clean clone at another
# path failed the texton-stage budget).
cascade_flag=(); [[ $terrain == cascade ]] && cascade_flag=(--cascade)
(cd "$out" && run "$slipnav" train-sim-terrain --streams sim --out models/terrain.model "${cascade_flag[@]}")
valgrind --tool=callgrind --compress-strings=no --compress-pos=no --callgrind-out-file="$out/cg.out" \
  "$slipnav" replay "$out/sim" --out "$out/replay" --models "$out/models" --no-figures --no-progress \
  >"$out/replay.log" 2>"$out/valgrind.log" || { tail -20 "$out/valgrind.log"; echo "FAIL: replay under callgrind"; exit 1; }
python3 - "$out/replay/summary.json" "$out/cg.out" "$(cd "$(dirname "$0")/../../toolchain" && pwd)" "$terrain" <<'PY'
import json, re, sys
sys.path.insert(0, sys.argv[3])
texton = sys.argv[4] == "texton"
from callgrind_costs import inclusive_costs, on_step_costs
summary = json.load(open(sys.argv[1]))
# Inclusive instructions of every function, and of every X::on_step, over the run.
fn_calls, fn_cost = inclusive_costs(sys.argv[2])
cost = {cls: ir for cls, (_, ir) in on_step_costs(fn_calls, fn_cost).items()}
classes = {"can_router": "CanRouter", "wheel_encoders": "WheelEncoderDriver", "imu": "ImuDriver",
           "drive_monitor": "DriveCommandMonitor", "pose_source": "PoseSource", "slip_estimator": "SlipEstimator",
           "slip_learning": "SlipLearning", "can_bus": "CanBusMonitor", "perception": "PerceptionStage",
           "map": "ElevationMap", "patch_index": "MapCellIndex", "slip_prediction": "SlipPredictionStage",
           "slip_regressor": "SlipRegressor", "image_ring": "ImageRing", "health": "HealthMonitor",
           "vo": "VoStage", "planner": "PlannerStage", "path_follower": "PathFollower",
           "drive_command": "DriveCommandPublisher", "pose_propagator": "PosePropagator"}
fails = []
print("| member | runs | measured instructions | charged ns | measured / charged |")
print("|---|---:|---:|---:|---:|")
for m in summary["schedule"]:
    name = m["name"]
    if name not in classes:
        fails.append(f"{name}: no class mapping in cost_model.sh")
        continue
    ir = cost.get(classes[name], 0)
    charged = m["total_ns"]
    ratio = ir / charged if charged > 0 else float("inf") if ir > 0 else 0.0
    print(f"| {name} | {m['runs']} | {ir} | {charged} | {ratio:.2f} |")
    # 5 % allowed (the issue's limit is 1.25x): the index's patch charge is the cascade's own count
    # of the pixels each stage touched, which follows the real instructions to within a few percent
    # but not exactly (1.00x on one cascade split, 1.004x on another).
    if ir > 1.05 * charged:
        fails.append(f"{name}: charged {charged} ns for {ir} instructions ({ratio:.2f}x)")
# Instruction budgets of the flown code at FlightConfig's sizes (320x240 pairs, 48 disparities,
# 900 map cells, the texton model trained above): average instructions per call, [min, max]
# about -25 % / +30 % around the figures measured when they were set (docs/reliability.md), so
# a regression (or work silently skipped) fails. Per stereo frame: the perception member's
# instructions over the frames it completed.
def per_call(pattern):
    hits = [f for f in fn_calls if re.fullmatch(pattern, f)]
    if len(hits) != 1:
        fails.append(f"{pattern}: {len(hits)} functions matched")
        return None
    return fn_cost[hits[0]] / max(1, fn_calls[hits[0]])
frames = summary.get("stereo_frames", 0)
# The budgets are the cascade's (what make demo flies), set on its replay: not checked for texton.
budgets = [] if texton else [
    # Wide below: the mean follows the mix of patch sizes. Since a provisional cell is classified
    # again from every new view at least as large (MapCellIndexConfig::provisional_view_factor
    # 1.0), many more small far patches: 21.1 k a patch (2,650 patches), 31.6 k before (960).
    ("cascade classifier, a patch", per_call(r"slipnav::terrain::CascadeClassifier::classify\(slipnav::ConstImageU8 const&, float, slipnav::ClassDistribution&\)"), 1.5e4, 4.3e4),
    # Wide: which patches reach the texton stage (near and large, or far and small) depends on the
    # cascade's learned thresholds, i.e. on its validation split
    # (0.55 M a patch on one split of the same traverse; the old band was set around ~1.27 M on another). It still catches the stage skipped or run on every pixel twice.
    ("its texton stage, a patch that reached it", per_call(r"slipnav::terrain::TerrainClassifier::classify_band\(slipnav::ConstImageU8 const&, int, slipnav::ClassDistribution&, .*\)"), 0.4e6, 1.65e6),
    ("reprojection, a row", per_call(r"slipnav::Reprojector::reproject_rows\(.*\)"), 7.5e3, 13.2e3),
    ("SlipPredictionStage, a run", per_call(r"slipnav::SlipPredictionStage::on_step\(slipnav::CycleContext const&\)"), 2.35e5, 4.1e5),
    ("PerceptionStage, a stereo frame", cost.get("PerceptionStage", 0) / max(1, frames), 1.05e8, 1.8e8),
    ("FlightSystem::on_stereo_pair, a pair", per_call(r"slipnav::FlightSystem::on_stereo_pair\(.*\)"), 5.0e4, 8.7e4),
    ("flight tick with images (all members + scheduler)", per_call(r"slipnav::Scheduler::run_tick_now\(\)"), 2.4e6, 4.2e6),
]
print("| budget | instructions per call | min | max |")
print("|---|---:|---:|---:|")
for what, v, lo, hi in budgets:
    if v is None:
        continue
    print(f"| {what} | {v:.0f} | {lo:.0f} | {hi:.0f} |")
    if not lo <= v <= hi:
        fails.append(f"{what}: {v:.0f} instructions outside [{lo:.0f}, {hi:.0f}]")
# The index's charge by kind of work, each against the instructions of that work (so that an
# over-charged part cannot hide an under-charged one, as the projection once hid the texton patch:
# 60x over, 4x under, 1.00 together). Each must be charged at least 1/1.25 of what it took (issue
# 13's tolerance: the parts are calibrated on this replay, the member as a whole must still be
# charged all it took, above) and at most twice it.
unit = 2200
def incl(pattern):
    hits = [f for f in fn_cost if re.fullmatch(pattern, f)]
    return sum(fn_cost[f] for f in hits), len(hits)
proj_ir, n1 = incl(r"slipnav::MapCellIndex::projection_step\(slipnav::WorkBudget&\)")
flown = "TerrainClassifier" if texton else "CascadeClassifier"
patch_ir, n2 = incl(r"slipnav::terrain::" + flown + r"::classify\(slipnav::ConstImageU8 const&, float, slipnav::ClassDistribution&\)")
cut_ir, n3 = incl(r"slipnav::MapCellIndex::cut_patch\(.*\)")
scan_ir = incl(r"slipnav::MapCellIndex::nearest_step\(slipnav::WorkBudget&\)")[0] + incl(r"slipnav::MapCellIndex::region_step\(slipnav::WorkBudget&\)")[0]
# what a patch costs besides the classifier and the cut: its re-projection in classify_cell
scan_ir -= patch_ir + cut_ir
parts = [("index projection", proj_ir, summary["index_projection_units"] * unit),
         ("index patches (cut + classifier)", patch_ir + cut_ir, summary["index_patch_units"] * unit),
         ("index scans (cells looked at, re-projection of classified cells)", scan_ir, summary["index_scan_units"] * unit)]
print("| index work | measured instructions | charged ns | measured / charged |")
print("|---|---:|---:|---:|")
for what, ir, charged in parts:
    ratio = ir / charged if charged > 0 else float("inf")
    print(f"| {what} | {ir} | {charged} | {ratio:.2f} |")
    if not 0.5 <= ratio <= 1.25:
        fails.append(f"{what}: {ir} instructions for {charged} ns charged ({ratio:.2f}x, outside [0.5, 1.25])")
if min(n1, n2, n3) != 1:
    fails.append("index functions not found in the profile")
if summary["cycles"] < 500 or summary.get("images_received", 0) < 10:
    fails.append("the replay was too short to measure")
if texton:
    # Charged by its work, the texton model must still fit the schedule (its patches cut to fit a
    # cycle, the free odd ticks): a replay with overruns fails.
    print("texton alone: patches", summary["patches_classified"], "cells", summary["cells_classified"],
          "deadline overruns", summary["deadline_overruns"])
    if summary["deadline_overruns"] != 0:
        fails.append(f"texton alone: {summary['deadline_overruns']} deadline overruns")
if fails:
    print("FAIL:", "; ".join(fails))
    sys.exit(1)
print("cost model: ok")
PY
