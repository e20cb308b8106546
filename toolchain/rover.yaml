%YAML:1.0
---
# slipnav onboard configuration (installed as /etc/slipnav/rover.yaml). Read once at start by
# `slipnav-flight --config FILE`; check a file without starting with `slipnav-flight --config FILE --check`.
# Every key is optional: the value shown is the default. Unknown keys are refused (a typo must not
# silently become a default). Booleans: true/false (or 1/0). Documented in docs/deploy.md.
config_version: 1            # format of this file; must be 1
tick_hz: 100                 # scheduler master tick (Hz), 1..1000, dividing 1 s into whole ns
duration_s: 0                # stop after this many seconds; 0 = run until SIGINT/SIGTERM
arena_bytes: 67108864        # init arena reserved once for all components (4 KiB .. 2 GiB)
health_max_silence_s: 0.5    # a component that has not stepped for this long is reported stale

rover:
  kind: rocker_bogie6        # rocker_bogie6 | differential_drive
  wheel_count: 6             # 6 (rocker-bogie); 2 or 4 (differential drive)
  wheel_radius_m: 0.10       # wheel radius (m)
  track_width_m: 0.50        # left-right wheel spacing (m)
  wheelbase_m: 0.60          # front-rear axle spacing (m)
  ticks_per_rev: 4096        # encoder ticks per wheel revolution

can:
  backend: socketcan         # socketcan | log (replay a candump -l file) | loopback
  interface: can0            # SocketCAN interface (backend socketcan), at most 15 characters
  log_path: ""               # candump -l log (backend log)

camera:
  source: none               # none | image_dir (a recorded stream's images) | aravis (GigE Vision) | v4l2 (refused)
  image_dir: ""              # a recorded stream directory, images + pose.txt (source image_dir)
  device: /dev/video0        # V4L2 capture device (source v4l2)
  rate_hz: 2.0               # expected frame rate, (0, 100]
  channels: 3                # 1 (grey) or 3 (BGR); the image size comes from the calibration
  sync: first_can_frame      # image_dir playback clock, first_can_frame (aligned at the first CAN frame) or none
  left_id: ""                # source aravis: the left camera's Aravis id, serial or address (arv-tool-0.8 lists them)
  right_id: ""               # source aravis: the right camera
  pixel_format: Mono8        # source aravis: Mono8 (channels 1) | BayerRG8 | RGB8
  frame_rate_hz: 10.0        # source aravis: the cameras' AcquisitionFrameRate, (0, 100]
  pair_tolerance_ms: 5.0     # source aravis: left/right stamps further apart never pair (< half a frame period)

realtime:
  fifo_priority: 50          # SCHED_FIFO priority of the flight thread, 1..99; 0 = normal scheduling
  lock_memory: true          # mlockall(MCL_CURRENT | MCL_FUTURE)
  cpu: -1                    # pin the flight thread to this CPU; -1 = no affinity

record:
  enabled: true              # write telemetry.csv, events.log and summary.json (+ the stream)
  out_dir: /var/lib/slipnav/record   # each run writes out_dir/run_name/
  run_name: ""               # empty = run-<monotonic seconds since boot>
  telemetry_period_s: 1.0    # telemetry snapshot and event-log flush period (s)

models:
  dir: /usr/share/slipnav/models     # relative model file names are looked up here
  terrain: ""                # terrain classifier model file; empty = not used
  slip: ""                   # slip regressor model file; empty = not used
  stereo_calibration: ""     # stereo calibration file; empty = not used
  learn_online: true         # learn slip online from measured slip; false = frozen regressors

pose:
  source: vo                 # vo (stereo VO; wheels + IMU where it fails) | wheel (wheels + IMU) | stream (image_dir's pose.txt)

navigation:
  enabled: false             # true: the onboard planner drives to the goal (DRIVE_CMD on the bus); false: the drive controller does
  # goal_x_m: 10.0           # the goal, world frame (m); both required when enabled
  # goal_y_m: 0.0
  max_speed_mps: 0.2         # the path follower's top speed, (0, 5] m/s
  slip_check_pct: 40         # stop, back out and replan when slip over 0.6 m exceeds this; 0 = no slip check
# crc32: c57cfa62
