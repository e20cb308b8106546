#!/usr/bin/env bash
# `slipnav run` on real SocketCAN against `slipnav replay` of the same stream (label socketcan).
# Host side: simulate a traverse, train the terrain model on it, learn slip by replaying it, replay
# it again with the model frozen (the reference); both replays take their poses from the VO. Guest side (user-mode-linux, vcan0): the onboard
# program flies the same frozen models, its CAN played by canplayer from the stream's can.log and
# its images from the stream's directory (camera.source image_dir, sync first_can_frame) and its
# poses from its own VO (pose.source vo: of pose.txt only the start pose).
# Asserts: no CAN frame lost (received = recorded = frames in the log, no kernel drops), every
# image delivered and recorded, zero heap allocations after init, and slip predictions that agree
# with the replay's (tolerances in compare_run_replay.py).
#   run_vs_replay.sh SLIPNAV OUT_DIR UML_SCRIPT
set -euo pipefail
slipnav=$1 out=$2 uml=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out/models" "$out/guest"
out=$(cd "$out" && pwd)
# The guest must not run a binary the build may replace meanwhile.
cp "$slipnav" "$out/slipnav"
slipnav=$out/slipnav
step() { echo "+ $*"; "$@" >"$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; tail -2 "$out/last.log"; }
step "$slipnav" simulate --scenario mars-yard --seed 21 --out "$out/stream" --duration-s 40
step "$slipnav" train-sim-terrain --streams "$out/stream" --out "$out/models/terrain.model"
# Both sides fly the rover's own poses: stereo VO (wheels + IMU where it fails), told only where it starts.
step "$slipnav" replay "$out/stream" --out "$out/learn" --models "$out/models" --save-models "$out/models" --no-figures --no-progress --pose-source vo
step "$slipnav" replay "$out/stream" --out "$out/replay" --models "$out/models" --freeze --no-figures --no-progress --pose-source vo
cat >"$out/rover.yaml" <<YAML
can:
  interface: vcan0
pose:
  source: vo                 # the replays above fly the VO too; pose.txt gives only the start pose
camera:
  source: image_dir
  image_dir: $out/stream
  sync: first_can_frame
realtime:
  fifo_priority: 50
  lock_memory: false
record:
  out_dir: $out/guest
  run_name: run
models:
  dir: $out/models
  terrain: terrain.model
  slip: slip.model
  stereo_calibration: $out/stream/calibration.yaml
  learn_online: false
YAML
"$slipnav" run --config "$out/rover.yaml" --stamp  # its checksum line, then the --check verdict
set +e
bash "$uml" "$out/uml" 240 bash "$here/run_guest.sh" "$slipnav" "$out/rover.yaml" "$out/stream" "$out/guest"
rc=$?
set -e
[[ $rc -eq 77 ]] && exit 77
[[ $rc -eq 0 ]] || { echo "FAIL: slipnav run in user-mode-linux exited $rc"; exit 1; }
python3 "$here/compare_run_replay.py" "$out/stream" "$out/replay" "$out/guest/run"
# The run's record directory is a stream: it replays on the ground without a single fault.
# Its pose.txt holds the run's own VO poses (checked above); it is replayed with the VO too, from
# the first of them, and must measure about as many steps as the replay of the stream did.
"$slipnav" replay "$out/guest/run" --out "$out/replay-of-run" --models "$out/models" --freeze --no-figures \
  --no-progress --pose-source vo >"$out/replay-of-run.log" 2>&1 || { cat "$out/replay-of-run.log"; echo "FAIL: the recording does not replay"; exit 1; }
python3 - "$out/replay/summary.json" "$out/replay-of-run/summary.json" <<'PY' || exit 1
import json, sys
ref, rec = (json.load(open(p)) for p in sys.argv[1:3])
if rec["images_processed"] == 0 or rec["steps_measured"] < 0.9 * ref["steps_measured"]:
    sys.exit("FAIL: the recording replays with %s images processed and %s steps measured (stream replay: %s, %s)"
             % (rec["images_processed"], rec["steps_measured"], ref["images_processed"], ref["steps_measured"]))
PY
if grep -q "slipnav: replay:" "$out/replay-of-run.log"; then
  cat "$out/replay-of-run.log"; echo "FAIL: the recording replays with faults"; exit 1
fi
tail -2 "$out/replay-of-run.log"
echo "run vs replay, recording replayed: ok"
