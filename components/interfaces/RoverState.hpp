#pragma once
// Rover state exchanged between the CAN drivers and the flight components.
#include <cstdint>

#include "platform/rover_can/RoverKind.hpp"

namespace slipnav {

constexpr int kMaxWheels = 6;

// Vehicle kinematic model and geometry (from stream.yaml / rover.yaml).
struct RoverModel {
  using Kind = RoverKind;
  Kind kind = Kind::RockerBogie6;
  std::int32_t wheel_count = 6;          // 2 (or 4, paired) for differential drive, 6 for rocker-bogie
  double wheel_radius_m = 0.10;
  double track_width_m = 0.50;           // left-right wheel spacing
  double wheelbase_m = 0.60;             // front-rear axle spacing (rocker-bogie)
  std::uint32_t ticks_per_rev = 4096;    // encoder ticks per wheel revolution
  // Wheel order: 0 left-front, 1 left-middle, 2 left-rear, 3 right-front, 4 right-middle,
  // 5 right-rear (rocker-bogie); 0 left, 1 right (differential drive).
};

// Latest wheel state from the wheel-encoder driver. Angles are unwrapped (continuous) radians.
struct WheelState {
  std::int64_t stamp_ns = 0;
  double angle_rad[kMaxWheels] = {};
  double rate_rad_s[kMaxWheels] = {};
  bool valid[kMaxWheels] = {};     // false: stale or never received; never silently reused
  double rocker_rad = 0, bogie_left_rad = 0, bogie_right_rad = 0;  // when reported (rocker-bogie)
  bool suspension_valid = false;
};

// One IMU sample, in the rover frame (x forward, y left, z up).
struct ImuSample {
  std::int64_t stamp_ns = 0;
  double accel_mps2[3] = {};
  double gyro_rad_s[3] = {};
  double gravity_dir[3] = {0, 0, -1};  // unit vector of gravity in the rover frame
  double roll_rad = 0, pitch_rad = 0;  // attitude from the gravity direction (pitch > 0 nose up)
  double temperature_c = 0;
  bool valid = false;
};

// The commanded motion (slip is normalised by it).
struct DriveCommand {
  std::int64_t stamp_ns = 0;
  double forward_mps = 0;
  double yaw_rate_rad_s = 0;
  bool valid = false;
};

}  // namespace slipnav
