#!/usr/bin/python3
"""Tabulates the runs of toolchain/sitl-experiment.sh: OUT/<scenario>/<planner>-<seed>/summary.json
-> OUT/runs.csv (one line a run) and OUT/table.md (per scenario and planner: success rate, stuck,
time and distance of the successful runs, mean slip; slip-aware time over the oracle's on the seeds
both reached)."""
import json
import os
import sys

out = sys.argv[1]
planners = ["geometric", "slip", "oracle"]
runs = []
for sc in sorted(os.listdir(out)):
    d = os.path.join(out, sc)
    if not os.path.isdir(d):
        continue
    for run in sorted(os.listdir(d)):
        p = os.path.join(d, run, "summary.json")
        if not os.path.isfile(p):
            continue
        with open(p) as f:
            s = json.load(f)
        runs.append(s)

with open(os.path.join(out, "runs.csv"), "w") as f:
    f.write("scenario,seed,planner,reached_goal,stuck,end_reason,time_s,distance_m,mean_slip_x_pct,max_slip_x_pct,"
            "replans,deadline_overruns,heap_allocations_after_init\n")
    for s in sorted(runs, key=lambda s: (s["scenario"], s["planner"], s["seed"])):
        f.write("%s,%d,%s,%s,%s,%s,%.1f,%.2f,%.2f,%.2f,%d,%d,%d\n" % (
            s["scenario"], s["seed"], s["planner"], s["reached_goal"], s["stuck"], s["end_reason"].replace(",", ";"),
            s["time_s"], s["distance_m"], s["mean_slip_x_pct"], s["max_slip_x_pct"], s["replans"],
            s["deadline_overruns"], s["heap_allocations_after_init"]))


def mean(v):
    return sum(v) / len(v) if v else float("nan")


lines = ["| scenario | planner | runs | reached | stuck | time to goal, s (reached) | distance, m (reached) |"
         " mean slip X, % (all) | max slip X, % (mean) | deadline overruns | heap after init |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
ratios = []
for sc in sorted({s["scenario"] for s in runs}):
    by = {p: [s for s in runs if s["scenario"] == sc and s["planner"] == p] for p in planners}
    for p in planners:
        r = by[p]
        if not r:
            continue
        ok = [s for s in r if s["reached_goal"]]
        lines.append("| %s | %s | %d | %d (%.0f %%) | %d | %.0f | %.1f | %.1f | %.0f | %d | %d |" % (
            sc, p, len(r), len(ok), 100.0 * len(ok) / len(r), sum(1 for s in r if s["stuck"]),
            mean([s["time_s"] for s in ok]), mean([s["distance_m"] for s in ok]),
            mean([s["mean_slip_x_pct"] for s in r]), mean([s["max_slip_x_pct"] for s in r]),
            sum(s["deadline_overruns"] for s in r), sum(s["heap_allocations_after_init"] for s in r)))
    slip = {s["seed"]: s for s in by["slip"] if s["reached_goal"]}
    orc = {s["seed"]: s for s in by["oracle"] if s["reached_goal"]}
    both = sorted(set(slip) & set(orc))
    if both:
        ratio = mean([slip[k]["time_s"] / orc[k]["time_s"] for k in both])
        ratios.append("%s: slip-aware / oracle time on the %d seeds both reached: %.2fx" % (sc, len(both), ratio))
with open(os.path.join(out, "table.md"), "w") as f:
    f.write("\n".join(lines) + "\n\n" + "\n".join("- " + r for r in ratios) + "\n")
print("\n".join(lines))
print("\n".join(ratios))
