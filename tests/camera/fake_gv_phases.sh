#!/usr/bin/env bash
# Inside `unshare -rn` (see fake_gv_run.sh): loopback up with a second address, two fake GigE
# Vision cameras, and the flight program's phases:
#   refusals  a calibration the cameras cannot deliver (exit 2, key named); Mono8 with 3 channels
#   r0        -r 0 (no packet loss), Mono8, 4 s: rate, stamps, heap, recording
#   r10, r50  -r 10 and -r 50 per thousand GVSP packets lost, 2 s each (BayerRG8 -> BGR on r10)
#   kill      the right camera killed once pairs flow, restarted 2 s later; SIGTERM 3 s after that
#   fake_gv_phases.sh SLIPNAV OUT_DIR
set -euo pipefail
slipnav=$1 out=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
ip link set lo up
ip addr add 127.0.0.2/8 dev lo
mono_ns() { /usr/bin/python3 -c 'import time; print(time.clock_gettime_ns(time.CLOCK_MONOTONIC))'; }
declare -A cam_pid
start_cam() {  # side serial address ratio
  arv-fake-gv-camera-0.8 -i "$3" -s "$2" -r "$4" >"$out/fake-$1.log" 2>&1 &
  cam_pid[$1]=$!
}
stop_cam() {
  if [[ -n ${cam_pid[$1]:-} ]]; then kill "${cam_pid[$1]}" 2>/dev/null || true; wait "${cam_pid[$1]}" 2>/dev/null || true; fi
  cam_pid[$1]=""
}
cameras() {  # ratio: (re)starts both, waits until Aravis discovers both
  stop_cam left; stop_cam right
  start_cam left GV01 127.0.0.1 "$1"
  start_cam right GV02 127.0.0.2 "$1"
  for _ in $(seq 50); do
    list=$(arv-tool-0.8 2>/dev/null || true)
    if grep -q GV01 <<<"$list" && grep -q GV02 <<<"$list"; then return 0; fi
    sleep 0.1
  done
  fail "Aravis does not discover both fake cameras: $list"
}
trap 'stop_cam left; stop_cam right' EXIT

config() {  # name pixel_format channels calibration duration
  cat >"$out/$1.yaml" <<YAML
can:
  interface: can0
camera:
  source: aravis
  left_id: Aravis-Fake-GV01
  right_id: Aravis-Fake-GV02
  pixel_format: $2
  channels: $3
  frame_rate_hz: 10
  pair_tolerance_ms: 20
realtime:
  fifo_priority: 0
  lock_memory: false
record:
  out_dir: $out/rec
  run_name: $1
  telemetry_period_s: 0.5
models:
  dir: $out/models
  terrain: terrain.model
  stereo_calibration: $4
  learn_online: false
duration_s: $5
YAML
  # Its checksum line (the verdict is each phase's business: some are meant to be refused).
  "$slipnav" run --config "$out/$1.yaml" --stamp >/dev/null 2>&1 || true
  grep -q "^# crc32: " "$out/$1.yaml" || fail "config $1: not stamped"
}
run() {  # name: runs the flight program, its log in OUT/NAME.log
  "$slipnav" run --config "$out/$1.yaml" >"$out/$1.log" 2>&1 || { cat "$out/$1.log"; fail "phase $1: slipnav run exited $?"; }
  echo "phase $1: $(tail -1 "$out/$1.log")"
}

cameras 0
arv-tool-0.8 | tee "$out/discovery.txt"

# Refusals at start. A calibration 2056 pixels wide: the fake camera delivers 2048 at most.
sed -e 's/^image_width: .*/image_width: 2056/' -e 's/^image_height: .*/image_height: 120/' \
  "$out/stream/calibration.yaml" >"$out/big-calibration.yaml"
"$slipnav" calibrate-stereo --stamp "$out/big-calibration.yaml" >/dev/null  # edited: its checksum again
config big Mono8 1 "$out/big-calibration.yaml" 1
set +e
"$slipnav" run --config "$out/big.yaml" >"$out/big.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || { cat "$out/big.log"; fail "a calibration the camera cannot deliver: exit $rc, expected 2"; }
grep -q "key 'models.stereo_calibration'" "$out/big.log" || fail "size refusal does not name the key: $(cat "$out/big.log")"
grep -q "outside the camera's" "$out/big.log" || fail "refused, but not for the size: $(cat "$out/big.log")"
echo "refused: $(grep -o "key 'models.stereo_calibration'.*" "$out/big.log")"
config mono3 Mono8 3 "$out/stream/calibration.yaml" 1
set +e
"$slipnav" run --config "$out/mono3.yaml" >"$out/mono3.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "key 'camera.pixel_format'" "$out/mono3.log" || fail "Mono8 into 3 channels: exit $rc: $(cat "$out/mono3.log")"
echo "refused: $(grep -o "key 'camera.pixel_format'.*" "$out/mono3.log")"

config r0 Mono8 1 "$out/stream/calibration.yaml" 4
run r0
cameras 10
config r10 BayerRG8 3 "$out/stream/calibration.yaml" 2
run r10
cameras 50
config r50 Mono8 1 "$out/stream/calibration.yaml" 2
run r50

# Outage: the right camera killed mid-run (once pairs flow) and started again 2 s later; the run
# is stopped by SIGTERM 3 s after the restart.
cameras 0
config kill Mono8 1 "$out/stream/calibration.yaml" 0
"$slipnav" run --config "$out/kill.yaml" >"$out/kill.log" 2>&1 &
run_pid=$!
for _ in $(seq 300); do
  rows=0
  [[ -f $out/rec/kill/images.csv ]] && rows=$(wc -l <"$out/rec/kill/images.csv")
  ((rows > 15)) && break
  sleep 0.1
done
((rows > 15)) || { cat "$out/kill.log"; fail "phase kill: no pairs within 30 s"; }
# The kill instant is taken after the kill, the restart instant before the start (python starts in
# ~0.1 s on a loaded machine): the window the check calls "dead" lies within the real outage, and
# the recovery time it measures is an upper bound.
kill -9 "${cam_pid[right]}"
wait "${cam_pid[right]}" 2>/dev/null || true
cam_pid[right]=""
mono_ns >"$out/kill.killed_ns"
sleep 2
mono_ns >"$out/kill.restarted_ns"
start_cam right GV02 127.0.0.2 0
sleep 3
kill -TERM "$run_pid"
set +e
wait "$run_pid"
rc=$?
set -e
[[ $rc -eq 0 ]] || { cat "$out/kill.log"; fail "phase kill: slipnav run exited $rc"; }
echo "phase kill: $(tail -1 "$out/kill.log")"
# The clocks, for the latency bias: the fake camera stamps frames on CLOCK_REALTIME.
/usr/bin/python3 -c 'import time; print(time.clock_gettime_ns(time.CLOCK_MONOTONIC) - time.time_ns())' >"$out/mono_minus_real_ns"
