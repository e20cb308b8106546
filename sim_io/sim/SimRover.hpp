#pragma once
// SimRover: the simulated rover on its terrain, one 100 Hz physics tick at a time. It holds the
// true state (position, attitude settled on the height field), turns the drive command in effect
// into motion with per-class slip (SlipModel.hpp: pitch along the heading, roll across it, plus
// slowly varying noise), and produces what the rover's sensors put on the CAN bus (wheel encoders
// and IMU, through the rover codecs) and the truth of each slip step (truth/steps.csv rows).
// `slipnav simulate` drives it with its waypoint controller; `slipnav sitl` with the flight
// software's DRIVE_CMD frames. Deterministic: same scenario, rover and seed, same commands ->
// same frames. Ground tool: heap allowed.
#include <cstdint>
#include <cstdio>

#include "components/interfaces/Pose.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/can/CanFrame.hpp"
#include "sim_io/sim/Prng.hpp"
#include "sim_io/sim/Terrain.hpp"

namespace slipnav::sim {

struct RoverTruthState {
  double x = 0, y = 0, yaw = 0;
  double pitch = 0, roll = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

class SimRover {
 public:
  static constexpr std::int64_t kTickNs = 10000000;  // 100 Hz physics, encoders and IMU
  static constexpr int kMaxFrames = kMaxWheels + 3;  // sensor frames of one tick

  // rover.wheel_count must match its kind (6 rocker-bogie, 2 differential drive).
  SimRover(const Scenario& scenario, const RoverModel& rover, std::uint64_t seed);

  // The command the motors follow from now on (as decoded from the bus).
  void set_command(double forward_mps, double yaw_rate_rad_s) {
    v_cmd_ = forward_mps;
    w_cmd_ = yaw_rate_rad_s;
  }
  // Wheel encoder and IMU frames of tick k (state at t_ns), in bus order; returns their count.
  int sensor_frames(std::int64_t k, std::int64_t t_ns, CanFrame* out);
  // A stereo pair at t_ns ends the open slip step (its truth row goes to `steps`, when not null)
  // and opens the next.
  void image_boundary(std::int64_t t_ns, std::FILE* steps);
  // Physics: t -> t + 10 ms with the command in effect. vo_drift_pct > 0 adds a VO-like random
  // walk to drifted_pose().
  void advance(double vo_drift_pct);

  const RoverTruthState& state() const { return st_; }
  Pose3 true_pose(std::int64_t stamp_ns) const;
  Pose3 drifted_pose(std::int64_t stamp_ns) const;
  // The waypoint controller's give-up rule: commanded vs achieved distance over ~5 s.
  bool making_no_progress() const { return stuck_cmd_ > 0.5 && stuck_act_ < 0.15 * stuck_cmd_; }
  void reset_progress() { stuck_cmd_ = stuck_act_ = 0; }
  // The last tick: slip X (percent, with noise, bounded as applied) and commanded distance.
  double last_slip_x_pct() const { return last_slip_x_pct_; }
  double last_commanded_m() const { return last_cmd_m_; }
  double distance_m() const { return distance_m_; }
  double mean_slip_x_pct() const { return slip_n_ > 0 ? slip_sum_ / static_cast<double>(slip_n_) : 0; }
  double max_slip_x_pct() const { return max_slip_; }
  std::size_t steps() const { return step_index_; }
  std::size_t encode_errors() const { return enc_errors_; }

 private:
  struct StepStart {
    std::int64_t stamp_ns = 0;
    RoverTruthState state;
    double cmd_forward_m = 0;                    // cumulative at the start
    double pred_x = 0, pred_y = 0, pred_yaw = 0;  // step-local encoder odometry
    double w_sum = 0, sx_sum = 0, sy_sum = 0, syaw_sum = 0;
    int cls = 0;
  };
  bool is_left(int w) const { return wheels_ == 2 ? w == 0 : w < 3; }
  std::int64_t ticks_of(double angle) const;

  const Scenario& sc_;
  RoverModel rover_;
  int wheels_;
  Rng rng_;
  double accel_bias_[3] = {}, gyro_bias_[3] = {};
  RoverTruthState st_;
  Eigen::Matrix3d R_prev_;
  double wheel_angle_[kMaxWheels] = {};
  std::int64_t ticks_prev_[kMaxWheels] = {};
  std::uint8_t enc_counter_[kMaxWheels] = {};
  std::uint8_t imu_counter_ = 0;
  double tick_rad_;
  double v_cmd_ = 0, w_cmd_ = 0;
  double cmd_cum_ = 0;
  double stuck_cmd_ = 0, stuck_act_ = 0;
  double noise_x_ = 0, noise_y_ = 0, noise_yaw_ = 0;
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
  std::size_t step_index_ = 0;
  StepStart step_;
  bool step_open_ = false;
  double slip_sum_ = 0, max_slip_ = 0;
  std::size_t slip_n_ = 0;
  double distance_m_ = 0;
  double last_slip_x_pct_ = 0, last_cmd_m_ = 0;
  std::size_t enc_errors_ = 0;
};

}  // namespace slipnav::sim
