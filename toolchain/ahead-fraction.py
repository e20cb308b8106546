#!/usr/bin/env python3
"""Fraction of the map cells the rover drove over whose terrain was classified while they were
2-6 m ahead, before the rover reached them (issue 17's demo goal).

  ahead-fraction.py STREAM_DIR REPLAY_DIR [--cell-m 0.4]

A cell counts as reached at the first true pose (STREAM_DIR/pose.txt) whose position lies in it,
and as classified ahead when REPLAY_DIR/slip_predictions.csv holds a record of it (the cell's first
prediction in a range band: the SlipPredictionStage logs one as soon as the index has classified
the cell and its slope is known) with range 2 <= r < 6 m stamped before that arrival.
"""
import csv, math, sys

def main():
    args = sys.argv[1:]
    cell_m = 0.4
    if "--cell-m" in args:
        i = args.index("--cell-m"); cell_m = float(args[i + 1]); del args[i:i + 2]
    stream, replay = args
    key = lambda x, y: (math.floor(x / cell_m), math.floor(y / cell_m))
    arrival = {}
    for line in open(f"{stream}/pose.txt"):
        if line.startswith("#") or not line.strip():
            continue
        t, x, y = line.split()[:3]
        k = key(float(x), float(y))
        if k not in arrival:
            arrival[k] = int(round(float(t) * 1e9))
    ahead = set()
    for r in csv.DictReader(open(f"{replay}/slip_predictions.csv")):
        k = key(float(r["cell_x_m"]), float(r["cell_y_m"]))
        rng = float(r["range_m"])
        if k in arrival and 2.0 <= rng < 6.0 and int(r["stamp_ns"]) < arrival[k]:
            ahead.add(k)
    n = len(arrival)
    print(f"cells reached {n}, classified 2-6 m ahead before arrival {len(ahead)}, fraction {len(ahead) / max(1, n):.3f}")

if __name__ == "__main__":
    main()
