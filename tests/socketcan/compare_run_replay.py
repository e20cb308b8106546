#!/usr/bin/env python3
"""Compares an onboard run (`slipnav run` on SocketCAN) with `slipnav replay` of the same stream.

Usage: compare_run_replay.py STREAM_DIR REPLAY_OUT RUN_RECORD_DIR

No frame lost: every CAN frame of the stream's can.log was received and recorded (no kernel or
socket drops), every image was published, delivered, recorded. Agreement: predictions are keyed by
(cell, range band) -- each cell's first prediction in each band, as both write them. The run's
timing differs from the replay's by the bus latency and the scheduler phase (the replay delivers
CAN at the log stamps on a simulated clock), so a cell may be first predicted one 5 Hz cycle
earlier or later, from a map that fused one more or one fewer stereo frame. Tolerances (stated in
docs/deploy.md): at least 80 % of the replay's keys also predicted by the run; of the keys both made
a slip prediction for, the median |difference| in predicted slip X <= 1.0 pp and 90 % within 5 pp;
the most likely class the same for >= 90 % of common keys; median |pitch difference| <= 0.5 deg.
Slip measured onboard: >= 95 % of the replay's steps found (same boundaries), median |difference|
<= 1.0 pp, 95th percentile <= 6 pp.
"""
import csv
import json
import statistics
import sys


def band(r):
    return 0 if r < 2 else 1 if r < 3 else 2 if r < 4 else 3 if r < 5 else 4


def load(path):
    rows = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            key = (row["cell_x_m"], row["cell_y_m"], band(float(row["range_m"])))
            rows.setdefault(key, row)
    return rows


def read_tum(path):
    """TUM lines "t tx ty tz qx qy qz qw" as (t_ns, x, y)."""
    out = []
    for line in open(path):
        f = line.split()
        if f and not f[0].startswith("#"):
            sec, _, frac = f[0].partition(".")
            out.append((int(sec) * 10**9 + int((frac + "000000000")[:9]), float(f[1]), float(f[2])))
    return out


def first_image_ns(d):
    with open(d + "/images.csv") as f:
        next(f)
        return int(next(f).split(",")[0])


def pose_error(own, truth):
    """Distance of the last own pose from the truth at its stamp (linear in between), and the
    distance the truth travelled up to it."""
    if not own or len(truth) < 2:
        return float("inf"), 0.0
    t, x, y = own[-1]
    dist = 0.0
    for a, b in zip(truth, truth[1:]):
        if b[0] >= t:
            w = (t - a[0]) / max(1, b[0] - a[0])
            tx, ty = a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])
            dist += ((tx - a[1]) ** 2 + (ty - a[2]) ** 2) ** 0.5
            return ((x - tx) ** 2 + (y - ty) ** 2) ** 0.5, dist
        dist += ((b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2) ** 0.5
    return float("inf"), dist


def main():
    stream, replay_dir, run_dir = sys.argv[1:4]
    fails = []

    def need(cond, what):
        if not cond:
            fails.append(what)

    run = json.load(open(run_dir + "/summary.json"))
    replay = json.load(open(replay_dir + "/summary.json"))
    log_frames = sum(1 for line in open(stream + "/can.log") if line.strip())
    rec_frames = sum(1 for line in open(run_dir + "/can.log") if line.strip())
    images = sum(1 for _ in open(stream + "/images.csv")) - 1
    rec_images = sum(1 for _ in open(run_dir + "/images.csv")) - 1
    need(run["stop_reason"] == "SIGTERM", "stop reason %s" % run["stop_reason"])
    need(run["heap_allocations_after_init"] == 0, "heap allocations after init %s" % run["heap_allocations_after_init"])
    need(run["heap_counting_active"] is True, "counting allocator inactive")
    need(run["can_rx_frames"] == log_frames, "CAN frames received %s of %s" % (run["can_rx_frames"], log_frames))
    need(run["can_rx_dropped"] == 0 and run["can_kernel_drops"] == 0, "CAN frames dropped %s" % run["can_rx_dropped"])
    need(rec_frames == log_frames and run["can_frames_record_lost"] == 0,
         "CAN frames recorded %s of %s" % (rec_frames, log_frames))
    need(run["camera_anchored"] is True, "camera never anchored to the first CAN frame")
    need(run["camera_pairs_published"] == images and run["camera_pairs_dropped"] == 0 and run["camera_decode_errors"] == 0,
         "images published %s of %s" % (run["camera_pairs_published"], images))
    need(run["pairs_delivered"] == images, "pairs delivered %s of %s" % (run["pairs_delivered"], images))
    need(rec_images == images, "images recorded %s of %s" % (rec_images, images))
    # The rover makes its own poses (pose.source vo): not one pose of pose.txt was handed to it, the
    # VO posed the pairs, and both sides used the same source.
    need(run["pose_source"] == replay["pose_source"] == "vo",
         "pose sources: run %s, replay %s (both must be vo)" % (run["pose_source"], replay["pose_source"]))
    need(run["camera_poses_published"] == 0, "%s poses of pose.txt published to the VO run" % run["camera_poses_published"])
    need(run["vo_poses"] >= 0.9 * images, "VO posed %s of %s pairs" % (run["vo_poses"], images))
    # The recording's pose.txt is the rover's own poses: one line for every pose the VO stage made
    # (VO or dead-reckoned), none dropped, stamps increasing, and near the simulator's truth.
    own = read_tum(run_dir + "/pose.txt")
    made = run["vo_poses"] + run["vo_poses_dead_reckoned"]
    need(len(own) == made == run["vo_poses_recorded"] and run["vo_pose_records_dropped"] == 0
         and run["vo_pose_write_errors"] == 0,
         "pose.txt of the run: %d poses, VO stage made %d, summary says %s recorded, %s dropped, %s write errors"
         % (len(own), made, run["vo_poses_recorded"], run["vo_pose_records_dropped"], run["vo_pose_write_errors"]))
    need(all(b[0] > a[0] for a, b in zip(own, own[1:])), "pose.txt of the run: stamps not increasing")
    # The run stamps on its own clock (the camera anchored to the first CAN frame): the images
    # recorded against the stream's give the offset back to the truth's clock.
    offset_ns = first_image_ns(run_dir) - first_image_ns(stream)
    err_m, dist_m = pose_error([(t - offset_ns, x, y) for t, x, y in own], read_tum(stream + "/pose.txt"))
    need(own and err_m <= 0.05 * max(dist_m, 1.0),
         "recorded VO poses end %.2f m from the truth over %.1f m (more than 5 %%)" % (err_m, dist_m))
    print("recorded VO poses: %d, last %.3f m from the truth after %.1f m" % (len(own), err_m, dist_m))
    # The replay stops at the stream's last stamp; the run drains, so it may finish one more frame.
    need(run["stereo_frames"] >= replay["stereo_frames"],
         "stereo frames %s (replay %s)" % (run["stereo_frames"], replay["stereo_frames"]))

    a = load(replay_dir + "/slip_predictions.csv")
    b = load(run_dir + "/slip_predictions.csv")
    common = [k for k in a if k in b]
    coverage = len(common) / max(1, len(a))
    known = [k for k in common if a[k]["known"] == "1" and b[k]["known"] == "1"]
    dslip = sorted(abs(float(a[k]["pred_slip_x_pct"]) - float(b[k]["pred_slip_x_pct"])) for k in known)
    dpitch = sorted(abs(float(a[k]["pitch_deg"]) - float(b[k]["pitch_deg"])) for k in common)
    same_class = sum(1 for k in common if a[k]["best_class"] == b[k]["best_class"]) / max(1, len(common))
    known_a = sum(1 for k in a if a[k]["known"] == "1")
    known_b = sum(1 for k in b if b[k]["known"] == "1")
    med = statistics.median(dslip) if dslip else float("nan")
    within5 = sum(1 for d in dslip if d <= 5.0) / max(1, len(dslip))
    print("CAN: %d frames in the log, %d received, %d recorded, %d dropped; images: %d, %d delivered, %d recorded"
          % (log_frames, run["can_rx_frames"], rec_frames, run["can_rx_dropped"], images, run["pairs_delivered"], rec_images))
    print("predictions: replay %d keys (%d with slip), run %d keys (%d with slip), common %d (%.1f %% of the replay's)"
          % (len(a), known_a, len(b), known_b, len(common), 100 * coverage))
    if dslip:
        print("slip X |run - replay| over %d common predictions: median %.3f pp, p90 %.3f pp, max %.3f pp, %.1f %% within 5 pp"
              % (len(dslip), med, dslip[int(0.9 * (len(dslip) - 1))], dslip[-1], 100 * within5))
    print("same most likely class: %.1f %%; pitch |difference| median %.3f deg"
          % (100 * same_class, statistics.median(dpitch) if dpitch else float("nan")))
    print("run: %s cycles, %s overruns (max tick %.1f ms), %s drain ticks after SIGTERM"
          % (run["cycles"], run["deadline_overruns"], run["max_tick_ns"] / 1e6, run["drain_ticks"]))
    # Slip measured onboard (wheel encoders over the real bus against the poses), step by step: the
    # run's step stamps are the stream's shifted by the camera offset.
    off = run["camera_offset_ns"]
    sa = {int(r["end_ns"]): r for r in csv.DictReader(open(replay_dir + "/measured_steps.csv"))}
    sb = {int(r["end_ns"]) - off: r for r in csv.DictReader(open(run_dir + "/measured_steps.csv"))}
    steps = [k for k in sa if k in sb]
    dstep = sorted(abs(float(sa[k]["slip_x_pct"]) - float(sb[k]["slip_x_pct"])) for k in steps)
    step_med = statistics.median(dstep) if dstep else float("nan")
    step_p95 = dstep[int(0.95 * (len(dstep) - 1))] if dstep else float("nan")
    print("measured steps: replay %d, run %d, same boundaries %d; slip X |run - replay| median %.3f pp, p95 %.3f pp, "
          "max %.3f pp" % (len(sa), len(sb), len(steps), step_med, step_p95, dstep[-1] if dstep else float("nan")))
    need(len(steps) >= 0.95 * len(sa), "only %d of %d measured steps have the replay's boundaries" % (len(steps), len(sa)))
    need(dstep and step_med <= 1.0, "measured slip median difference %.3f pp > 1.0" % step_med)
    # One step can be off by more when a tick overran and a burst of encoder frames was stamped late
    # (UML on a loaded machine); the 95th percentile is what the bus timing must keep.
    need(dstep and step_p95 <= 6.0, "measured slip p95 difference %.3f pp > 6" % step_p95)
    # Overruns under SCHED_FIFO: the replay of the same topology has 0 on the cost model, but inside
    # UML every system call costs ~0.4 ms of wall time and the guest has one CPU shared with the
    # camera thread, so the count follows the host's load: 19-480 of ~4,400 cycles (0.4-11 %) on a
    # quiet 2-core host (docs/deploy.md), 7,902 of 11,955 (66 %) in CI on 2026-12-22 at a load of
    # ~20 on 2 cores. The bound, 80 % of the cycles, holds at that load and still fails a loop that
    # overruns (nearly) every tick: a flight thread that blocks, spins or runs without SCHED_FIFO
    # behind the camera thread. It cannot see one slow 5 Hz member (5 % of the ticks): the
    # deterministic checks do (timing.cost_model, the replays' deadline_overruns == 0).
    need(run["sched_fifo"] is True, "the run did not get SCHED_FIFO")
    need(run["deadline_overruns"] <= 0.8 * run["cycles"],
         "overruns %s of %s cycles > 80 %%" % (run["deadline_overruns"], run["cycles"]))
    need(coverage >= 0.8, "coverage %.2f < 0.8" % coverage)
    need(len(dslip) >= 5, "only %d common slip predictions" % len(dslip))
    need(dslip and med <= 1.0, "median slip difference %.3f pp > 1.0" % med)
    need(within5 >= 0.9, "only %.1f %% of slip predictions within 5 pp" % (100 * within5))
    need(same_class >= 0.9, "same class for only %.1f %%" % (100 * same_class))
    need(dpitch and statistics.median(dpitch) <= 0.5, "median pitch difference")
    if fails:
        print("FAIL: " + "; ".join(fails))
        sys.exit(1)
    print("run vs replay: ok")


main()
