#pragma once
// Kinematic models: the planar motion (dx, dy forward/left in the rover frame at the step start,
// dyaw about its z) that the wheel encoders predict over one step, and the motion actually made
// according to a pose source. Pure functions, no state, no allocation.
//
// Wheels are split into a left group [0, n/2) and a right group [n/2, n) (RoverState.hpp order).
// Each wheel's travel is r * (angle_end - angle_start) (unwrapped angles). Differential drive:
// the group means. Six-wheel rocker-bogie: the same averaging per side, and when both wheel
// states carry valid suspension angles each wheel's travel is projected onto the body x axis by
// cos(phi), phi the inclination of the wheel's ground path relative to the body, taken as the
// inclination of the link carrying it (mean of the step's start and end angles):
//   left front phi = rocker, left middle/rear phi = rocker + bogie_left,
//   right front phi = -rocker (the differential mirrors the rockers), right middle/rear
//   phi = -rocker + bogie_right.
// Body motion: forward s = (dL + dR) / 2, yaw change psi = (dR - dL) / track_width, and a
// constant-curvature arc: dx = s sin(psi)/psi, dy = s (1 - cos(psi))/psi.
#include "components/interfaces/Pose.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct PlanarMotion {
  double dx_m = 0.0;    // forward, rover frame at step start
  double dy_m = 0.0;    // left
  double dyaw_rad = 0.0;  // counter-clockwise about z
};

// BadData when the model is inconsistent (wheel count, radius, track) or no wheel is valid in
// both states on one side; the wheels invalid in either state are left out of their side's mean.
Status predict_wheel_motion(const RoverModel& model, const WheelState& start, const WheelState& end,
                            bool use_suspension, PlanarMotion& out);

// The motion from pose `start` to pose `end` (world <- rover), expressed in the rover frame at
// start: dx, dy = first two components of R_start^T (t_end - t_start); dyaw = heading of the
// relative rotation's x axis.
PlanarMotion pose_motion(const Pose3& start, const Pose3& end);

// The wheel state at stamp_ns between samples a and b (a.stamp_ns <= stamp_ns <= b.stamp_ns):
// angles and suspension linear in time, a wheel valid when it is valid in both; b's other fields.
WheelState interpolate_wheels(const WheelState& a, const WheelState& b, std::int64_t stamp_ns);

// Attitude of a world <- rover pose: pitch > 0 nose up, roll > 0 left side up (radians).
void pose_attitude(const Pose3& pose, double& pitch_rad, double& roll_rad);

}  // namespace slipnav
