%YAML:1.0
---
# The onboard planner drives: navigation on with a goal, its speed and its slip check.
config_version: 1
can:
  interface: vcan0
pose:
  source: vo
navigation:
  enabled: true
  goal_x_m: 12.5             # world frame (m)
  goal_y_m: -3.0
  max_speed_mps: 0.15
  slip_check_pct: 40
# crc32: f21914b0
