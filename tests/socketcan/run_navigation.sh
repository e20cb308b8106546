#!/usr/bin/env bash
# `slipnav run` with rover.yaml's navigation on, on real SocketCAN (label socketcan): the flight
# program plans to the goal and sends its own DRIVE_CMD (0x100) frames on the bus; with navigation
# off it sends none. Host side: simulate a short traverse and train the terrain model on it. Guest
# side (user-mode-linux, vcan0): canplayer plays the stream's can.log without its DRIVE_CMD frames
# (the recorded drive controller's commands: the rover's own are the only ones left), images from
# the stream's directory (camera.source image_dir, sync first_can_frame), poses from its pose.txt;
# once with navigation on (goal: the recorded drive's last pose), once off. The run's can.log
# records every frame sent and received.
# Asserts (deterministic only): on: DRIVE_CMD frames in can.log, some commanding forward motion,
# the planner replanned, commands sent with no send failure, zero heap allocations after init;
# off: no DRIVE_CMD frame in can.log.
#   run_navigation.sh SLIPNAV OUT_DIR UML_SCRIPT
set -euo pipefail
slipnav=$1 out=$2 uml=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out/models" "$out/guest-on" "$out/guest-off"
out=$(cd "$out" && pwd)
cp "$slipnav" "$out/slipnav"  # the guest must not run a binary the build may replace meanwhile
slipnav=$out/slipnav
fail() { echo "FAIL: $*" >&2; exit 1; }
step() { echo "+ $*"; "$@" >"$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; }
step "$slipnav" simulate --scenario mars-yard --seed 21 --out "$out/stream" --duration-s 8
step "$slipnav" train-sim-terrain --streams "$out/stream" --out "$out/models/terrain.model"
# The recorded drive controller's DRIVE_CMD frames out (candump -L: "(t) iface 100#...").
awk '$3 !~ /^100#/' "$out/stream/can.log" >"$out/can-no-drive-cmd.log"
grep -q ' 100#' "$out/stream/can.log" || fail "the stream has no DRIVE_CMD to take out (has the DBC moved?)"
goal=$(awk '!/^#/ {x = $2; y = $3} END {print x, y}' "$out/stream/pose.txt")
read -r goal_x goal_y <<<"$goal"
for mode in on off; do
  enabled=true
  [[ $mode == off ]] && enabled=false
  cat >"$out/rover-$mode.yaml" <<YAML
can:
  interface: vcan0
pose:
  source: stream
camera:
  source: image_dir
  image_dir: $out/stream
  sync: first_can_frame
realtime:
  fifo_priority: 0
  lock_memory: false
record:
  out_dir: $out/guest-$mode
  run_name: run
models:
  dir: $out/models
  terrain: terrain.model
  stereo_calibration: $out/stream/calibration.yaml
  learn_online: false
navigation:
  enabled: $enabled
  goal_x_m: $goal_x
  goal_y_m: $goal_y
YAML
  "$slipnav" run --config "$out/rover-$mode.yaml" --stamp >"$out/check-$mode.log" || { cat "$out/check-$mode.log"; fail "rover-$mode.yaml refused"; }
done
grep -q "navigation on: goal" "$out/check-on.log" || fail "--check does not say navigation is on: $(cat "$out/check-on.log")"
grep -q "navigation off" "$out/check-off.log" || fail "--check does not say navigation is off: $(cat "$out/check-off.log")"
set +e
bash "$uml" "$out/uml" 240 bash -c "bash '$here/run_guest.sh' '$slipnav' '$out/rover-on.yaml' '$out/stream' '$out/guest-on' '$out/can-no-drive-cmd.log' && \
  bash '$here/run_guest.sh' '$slipnav' '$out/rover-off.yaml' '$out/stream' '$out/guest-off' '$out/can-no-drive-cmd.log'"
rc=$?
set -e
[[ $rc -eq 77 ]] && exit 77
[[ $rc -eq 0 ]] || { cat "$out"/guest-*/run.log 2>/dev/null; fail "slipnav run in user-mode-linux exited $rc"; }
# DRIVE_CMD frames in a run's can.log, and those commanding forward motion (FORWARD_VELOCITY: bits
# 0..15, Intel, signed, 0.0005 m/s).
drive_frames() { awk '$3 ~ /^100#/' "$1" | wc -l; }
forward_frames() {
  python3 -c '
import sys
n = 0
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) == 3 and f[2].startswith("100#") and len(f[2]) >= 8:
        v = int.from_bytes(bytes.fromhex(f[2][4:8]), "little", signed=True)
        n += v > 0
print(n)' "$1"
}
on=$out/guest-on/run off=$out/guest-off/run
[[ -f $on/can.log && -f $off/can.log ]] || fail "no can.log recorded"
n_on=$(drive_frames "$on/can.log") fwd_on=$(forward_frames "$on/can.log") n_off=$(drive_frames "$off/can.log")
rx_off=$(wc -l <"$off/can.log")
echo "navigation on: $n_on DRIVE_CMD frames on the bus ($fwd_on commanding forward motion); off: $n_off ($rx_off frames recorded)"
((n_on > 0)) || fail "navigation on: no DRIVE_CMD frame on the bus"
((fwd_on > 0)) || fail "navigation on: no DRIVE_CMD commands forward motion (the planner never planned?)"
((n_off == 0)) || fail "navigation off: $n_off DRIVE_CMD frames on the bus"
((rx_off > 0)) || fail "navigation off: nothing recorded (the played CAN never arrived)"
python3 - "$on/summary.json" "$off/summary.json" <<'PY' || exit 1
import json, sys
on, off = (json.load(open(p)) for p in sys.argv[1:3])
problems = []
if on.get("navigation") is not True: problems.append("on: summary says navigation %r" % on.get("navigation"))
if on.get("planner_replans", 0) < 1: problems.append("on: the planner never replanned")
if on.get("drive_commands_sent", 0) < 1: problems.append("on: no drive command sent")
if on.get("drive_send_failures", -1) != 0: problems.append("on: %s send failures" % on.get("drive_send_failures"))
if off.get("navigation") is not False: problems.append("off: summary says navigation %r" % off.get("navigation"))
for name, s in (("on", on), ("off", off)):
    if s.get("heap_allocations_after_init") != 0: problems.append("%s: heap after init" % name)
if problems: sys.exit("FAIL: " + "; ".join(problems))
print("planner replans %d (no path %d), drive commands sent %d, timeouts %d" % (on["planner_replans"],
      on["planner_no_path_plans"], on["drive_commands_sent"], on["drive_timeouts"]))
PY
echo "run with navigation: ok"
