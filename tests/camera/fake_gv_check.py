#!/usr/bin/python3
"""Checks the phases of fake_gv_phases.sh and prints the figures (docs/deploy.md quotes them).

Tolerances, and why:
  - pair tolerance 20 ms (the rover.yaml default is 5 ms, for triggered cameras): the fake cameras
    free-run, each stamping a frame when its thread wakes at a multiple of the period on the host
    clock, so the machine's scheduling latency shows in the stamps (skews up to 10 ms seen with 8
    builds on 2 cores), and each camera's stamps on the run clock carry its own minimum-transit
    estimate (1-3 ms apart); 20 ms is still under half a period (50 ms), so a frame can never pair
    with its partner's neighbour.
  - pair rate: the fake cameras stamp frames on the host clock at exact multiples of the 100 ms
    period, so the median interval between pair stamps must be 100 ms within 1 ms; at -r 0 at
    least 90 % of the frame instants in the run's pair span must yield a pair (a frame may still
    arrive incomplete on a loaded 2-core machine: the fake camera drops packets when it is late).
  - latency: a pair waits at most one master tick (10 ms) for the flight thread, plus conversion
    and the partner frame; p95 must stay under one frame period (100 ms), or pairs would pile up.
  - outage: pairs again within 3 s of the camera's restart (reconnection every 250 ms, discovery,
    configuration, the first frame within one period); the silence is reported stale.
"""
import json
import os
import statistics
import struct
import sys

out = sys.argv[1]
PERIOD_NS = 100_000_000
TOL_NS = 20_000_000  # camera.pair_tolerance_ms of the phases (see the header)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def load(name):
    with open(os.path.join(out, "rec", name, "summary.json")) as f:
        return json.load(f)


def pair_stamps(name):
    rows = open(os.path.join(out, "rec", name, "images.csv")).read().split("\n")[1:]
    return [int(r.split(",")[0]) for r in rows if r.strip()]


def events(name):
    return open(os.path.join(out, "rec", name, "events.log")).read().splitlines()


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return struct.unpack(">II", head[16:24])


def common(name, s, stamps):
    check(s["heap_allocations_after_init"] == 0, f"{name}: {s['heap_allocations_after_init']} heap allocations after init")
    check(s["heap_counting_active"] is True, f"{name}: heap counting inactive")
    check(s["camera_source"] == "aravis", f"{name}: camera_source {s['camera_source']}")
    check(all(b > a for a, b in zip(stamps, stamps[1:])), f"{name}: pair stamps do not increase")
    check(s["camera_stamps_not_rising"] == 0, f"{name}: {s['camera_stamps_not_rising']} stamps not rising at the handoff")
    check(s["pairs_delivered"] == s["camera_pairs_published"] == s["camera_pairs_recorded"] == len(stamps),
          f"{name}: delivered {s['pairs_delivered']}, published {s['camera_pairs_published']}, "
          f"recorded {s['camera_pairs_recorded']}, images.csv {len(stamps)}")
    check(s["camera_record_errors"] == 0, f"{name}: record errors")
    check(s["camera_pair_max_skew_ns"] <= TOL_NS, f"{name}: pair skew {s['camera_pair_max_skew_ns']} ns")


def side(s, k):
    return {f: s[f"camera_{k}_{f}"] for f in ("frames", "frames_incomplete", "packets_resent", "packets_missing",
                                             "unpaired", "losses", "connects", "clock_offset_ns")}


def figures(name, s, stamps, duration_s):
    l, r = side(s, "left"), side(s, "right")
    print(f"{name}: {len(stamps)} pairs in {duration_s:g} s ({len(stamps) / duration_s:.2f} pairs/s); "
          f"frames L {l['frames']} R {r['frames']} ({l['frames'] / duration_s:.2f} / {r['frames'] / duration_s:.2f} fps); "
          f"incomplete L {l['frames_incomplete']} R {r['frames_incomplete']}; "
          f"packets resent L {l['packets_resent']} R {r['packets_resent']}, missing L {l['packets_missing']} R {r['packets_missing']}; "
          f"unpaired L {l['unpaired']} R {r['unpaired']}; max skew {s['camera_pair_max_skew_ns'] / 1e6:.2f} ms; "
          f"latency p50 {s['camera_latency_p50_ns'] / 1e6:.1f} p95 {s['camera_latency_p95_ns'] / 1e6:.1f} "
          f"max {s['camera_latency_max_ns'] / 1e6:.1f} ms")


# --- r0: no packet loss ---
s = load("r0")
st = pair_stamps("r0")
common("r0", s, st)
check(len(st) >= 20, f"r0: only {len(st)} pairs in 4 s")
if len(st) >= 3:
    gaps = [b - a for a, b in zip(st, st[1:])]
    med = statistics.median(gaps)
    check(abs(med - PERIOD_NS) <= 1_000_000, f"r0: median pair interval {med / 1e6:.3f} ms, expected 100 ms")
    instants = round((st[-1] - st[0]) / PERIOD_NS) + 1
    check(len(st) >= 0.9 * instants, f"r0: {len(st)} pairs for {instants} frame instants (< 90 %)")
    # A pair needs one complete frame of each camera, so there can be no more pairs than either
    # camera's frames. (Not the frame instants of the pair span: the first stamps carry a clock
    # offset estimate that is still converging, late by up to the first transits, so the span of
    # 41 pairs of 41 frames can round to 40 instants on a loaded machine: seen in CI.)
    fewest = min(s["camera_left_frames"], s["camera_right_frames"])
    check(len(st) <= fewest, f"r0: {len(st)} pairs from {s['camera_left_frames']} left and "
          f"{s['camera_right_frames']} right frames (more pairs than frames)")
    print(f"r0: median pair interval {med / 1e6:.3f} ms; {len(st)} pairs of {instants} frame instants "
          f"({100.0 * len(st) / instants:.1f} %)")
check(s["camera_latency_p95_ns"] < PERIOD_NS, f"r0: latency p95 {s['camera_latency_p95_ns']} ns >= one period")
check(s["camera_stale_events"] == 0, f"r0: {s['camera_stale_events']} stale events without a fault")
check(s["camera_left_losses"] == 0 and s["camera_right_losses"] == 0, "r0: a camera was lost without a fault")
w, h = png_size(os.path.join(out, "rec", "r0", "images", "left", "000000.png"))
check((w, h) == (320, 240), f"r0: recorded image {w}x{h}, expected the calibration's 320x240")
figures("r0", s, st, 4.0)
mono_minus_real = int(open(os.path.join(out, "mono_minus_real_ns")).read())
for k in ("left", "right"):
    bias = s[f"camera_{k}_clock_offset_ns"] - mono_minus_real
    print(f"r0: {k} camera clock offset estimate late by {bias / 1e6:.3f} ms (the minimum transit: true "
          f"end-to-end latency = the figure above + this)")
    check(0 <= bias < 20_000_000, f"r0: {k} clock offset bias {bias} ns outside [0, 20 ms)")

# --- packet loss ---
for name, ratio in (("r10", 10), ("r50", 50)):
    s = load(name)
    st = pair_stamps(name)
    common(name, s, st)
    if ratio == 10:
        check(len(st) > 0, f"{name}: no pair at -r {ratio}")
    figures(name, s, st, 2.0)
    missing = s["camera_left_packets_missing"] + s["camera_right_packets_missing"]
    incomplete = s["camera_left_frames_incomplete"] + s["camera_right_frames_incomplete"]
    check(missing > 0 and incomplete > 0, f"{name}: -r {ratio} but no packet counted missing / frame incomplete")
    # A lossy camera is still alive: counted, never torn down.
    check(s["camera_left_losses"] == 0 and s["camera_right_losses"] == 0, f"{name}: a lossy camera was declared lost")
s10 = load("r10")
check(s10["camera_left_format_mismatches"] == 0 and s10["camera_right_format_mismatches"] == 0, "r10: BayerRG8 frames refused")

# --- kill / restart ---
s = load("kill")
st = pair_stamps("kill")
common("kill", s, st)
killed = int(open(os.path.join(out, "kill.killed_ns")).read())
restarted = int(open(os.path.join(out, "kill.restarted_ns")).read())
ev = events("kill")
check(s["camera_right_losses"] >= 1, f"kill: right losses {s['camera_right_losses']}")
check(s["camera_right_connects"] >= 2, f"kill: right connects {s['camera_right_connects']}")
check(s["camera_left_losses"] == 0, f"kill: the left camera was lost too ({s['camera_left_losses']})")
check(any("camera.lost" in e and e.split()[5] == "1" for e in ev), "kill: no camera.lost event for the right camera")
check(any("camera.pairs_stale" in e for e in ev), "kill: no camera.pairs_stale event")
check(any("camera.pairs_recovered" in e for e in ev), "kill: no camera.pairs_recovered event")
during = [t for t in st if killed + TOL_NS < t < restarted]
check(not during, f"kill: {len(during)} pairs stamped while the right camera was dead")
after = [t for t in st if t > restarted]
check(len(after) >= 10, f"kill: only {len(after)} pairs after the restart")
if after:
    recovery_s = (after[0] - restarted) / 1e9
    check(recovery_s < 3.0, f"kill: first pair {recovery_s:.2f} s after the restart (bound 3 s)")
    stale_t = [int(e.split()[0]) for e in ev if "camera.pairs_stale" in e]
    stale_after_kill = [(t - killed) / 1e9 for t in stale_t if t > killed]
    print(f"kill: last pair before the kill {(max([t for t in st if t <= killed + TOL_NS], default=killed) - killed) / 1e9:+.2f} s, "
          f"stale reported {stale_after_kill[0] if stale_after_kill else float('nan'):.2f} s after the kill, "
          f"first pair {recovery_s:.2f} s after the restart; longest outage {s['camera_longest_outage_ns'] / 1e9:.2f} s; "
          f"right camera lost {s['camera_right_losses']}x, connected {s['camera_right_connects']}x; "
          f"{len(st)} pairs, {s['cycles']} cycles")
figures("kill", s, st, s["cycles"] / 100.0)

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("fake GigE Vision checks: ok")
