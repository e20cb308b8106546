#pragma once
// SlipEstimator: measured slip per step (thesis §2.2, docs/science.md §1).
// Inputs (events, in stamp order): wheel states (on_wheels), IMU samples (on_imu), drive
// commands (on_command), and step boundaries (on_step_boundary: the pose of the rover at each
// stereo frame's stamp, from VO or the stream's pose.txt).
// Per step [previous boundary, this boundary]:
//   predicted = the kinematic model's motion from the wheel-angle deltas (Kinematics.hpp; wheel
//               angles interpolated linearly to the boundary stamps),
//   actual    = the pose source's motion, both in the rover frame at the step start,
//   commanded = the integral of the drive command (forward_mps, yaw_rate_rad_s) over the step,
//   slip X = (pred dx - act dx) / cmd forward * 100, slip Y = (pred dy - act dy) / cmd forward * 100,
//   slip Yaw, YawNormalisation::PerForwardDistance (default, the simulator's truth definition):
//              (pred dyaw - act dyaw) / cmd forward * 100  [% of rad per metre commanded], one
//              definition for every step, so the regressors learn one quantity;
//            YawNormalisation::CommandedYaw: (pred dyaw - act dyaw) / cmd dyaw * 100 when
//              |cmd dyaw| >= min_yaw_command_rad, else the per-distance form above.
// Positive slip: the rover made less motion than its wheels turned for (sign of the command).
// Steps with |cmd forward| < min_forward_m are dropped (counted), as are steps without valid
// wheel data at both ends or with stale wheel data. Optional moving average over the last
// average_steps valid steps. Outputs: the record channel measurements() (pop_measurement),
// telemetry. Limits: kQueue measurements in the channel (further ones dropped, counted); no
// allocation at all.
// Wired into a topology (connect()), the estimator takes its inputs from the drivers' topics and
// its step boundaries from frame_boundary() + the pose history, in its own step.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Pose.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/RoverState.hpp"
#include "components/interfaces/Slip.hpp"
#include "components/slip/Kinematics.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

namespace slip_event {
constexpr std::uint8_t kStepDropped = 0x01;  // args: reason (1 no motion, 2 wheels, 3 stale), start_ns, end_ns
constexpr std::uint8_t kBadInput = 0x02;     // args: input (1 wheels, 2 imu, 3 command, 4 pose), stamp_ns
constexpr std::uint8_t kBoundaryDropped = 0x03;  // args: stamp_ns (no pose / wheels for it in time)
}  // namespace slip_event

struct SlipEstimatorConfig {
  RoverModel rover{};
  double min_forward_m = 0.01;          // |commanded forward| per step below this: step dropped
  enum class YawNormalisation : std::uint8_t { PerForwardDistance = 0, CommandedYaw = 1 };
  YawNormalisation yaw_normalisation = YawNormalisation::PerForwardDistance;
  double min_yaw_command_rad = 0.02;    // CommandedYaw: |commanded yaw| per step below this: per distance
  std::int32_t average_steps = 1;       // 1 = no averaging; at most kMaxAverage
  bool use_suspension = true;           // project wheel travel with rocker/bogie angles when present
  std::int64_t max_wheel_age_ns = 200000000;  // boundary more than this after the last wheel state: stale
};

class SlipEstimator final : public Component {
 public:
  static constexpr std::size_t kQueue = 32;
  static constexpr std::int32_t kMaxAverage = 16;

  explicit SlipEstimator(const SlipEstimatorConfig& config) : Component("slip_estimator"), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  Status on_wheels(const WheelState& w);
  Status on_imu(const ImuSample& imu);
  Status on_command(const DriveCommand& cmd);
  // Ends the current step at pose.stamp_ns (and starts the next). Ok: a measurement was queued;
  // Empty: first boundary or the step was dropped; BadData / Stale: bad input (counted, event).
  Status on_step_boundary(const Pose3& pose_world_rover);

  // Wiring (the topology): the drivers' topics and the pose history. A connected estimator does its
  // work in its own step: it feeds itself every new wheel state, IMU sample and command, and ends
  // a step at each frame boundary whose stamp the wheel data already bracket (or that is 1 s old).
  void connect(const Topic<WheelState>& wheels, const Topic<ImuSample>& imu, const Topic<DriveCommand>& command,
               const PoseHistory& poses);
  // A stereo frame was taken at stamp_ns: a step boundary (same thread as step()).
  void frame_boundary(std::int64_t stamp_ns);
  std::uint64_t boundaries_dropped() const { return boundaries_dropped_; }

  RecordChannel<SlipMeasurement, kQueue>& measurements() { return queue_; }
  bool pop_measurement(SlipMeasurement& out) { return queue_.pop(out); }
  const SlipMeasurement& last_measurement() const { return last_; }
  std::uint64_t steps_measured() const { return measured_; }
  std::uint64_t steps_dropped_no_motion() const { return dropped_no_motion_; }
  std::uint64_t steps_dropped_wheels() const { return dropped_wheels_; }
  std::uint64_t bad_inputs() const { return bad_inputs_; }
  std::uint64_t measurements_dropped() const { return queue_.dropped(); }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  bool wheels_at(std::int64_t stamp_ns, WheelState& out) const;
  // The commanded forward distance and yaw over [from, to] from the command history (each command
  // holds until the next one's stamp), and the mean IMU attitude of the samples stamped in
  // (from, to]: by stamp, not by when the boundary is handled, which with VO poses is a varying
  // tick or more after the boundary's stamp (commands and samples after it have arrived by then).
  void commanded_between(std::int64_t from_ns, std::int64_t to_ns, double& forward_m, double& yaw_rad) const;
  bool imu_attitude_between(std::int64_t from_ns, std::int64_t to_ns, double& pitch_rad, double& roll_rad) const;
  void bad_input(std::int64_t what, std::int64_t stamp_ns);
  void take_inputs();
  void end_due_steps(std::int64_t now_ns);

  SlipEstimatorConfig config_;
  // The last wheel samples, for interpolation at a boundary: on the rover a boundary (a pose from
  // VO) is handled a tick or more after its stamp, when newer samples have arrived (kWheelHistory
  // samples = 320 ms at 100 Hz).
  static constexpr std::size_t kWheelHistory = 32;
  RingBuffer<WheelState, kWheelHistory> wheel_history_;
  // Current step.
  bool started_ = false;
  Pose3 start_pose_{};
  WheelState start_wheels_{};
  bool start_wheels_ok_ = false;
  // Commands and IMU samples by stamp, long enough to cover a boundary handled up to 1 s after its
  // stamp (the estimator waits at most that long for wheel data): commands at up to 50 Hz, the
  // IMU at 100 Hz, for the step (<= 1 s at the camera's rate) plus that second.
  static constexpr std::size_t kCommandHistory = 128;
  static constexpr std::size_t kImuHistory = 256;
  struct Attitude {
    std::int64_t stamp_ns = 0;
    double pitch_rad = 0, roll_rad = 0;
  };
  RingBuffer<DriveCommand, kCommandHistory> command_history_;
  RingBuffer<Attitude, kImuHistory> imu_history_;
  std::int64_t last_boundary_ns_ = 0;  // a command stamped before it comes too late (bad input)
  // Outputs.
  RingBuffer<SlipMeasurement, kMaxAverage> recent_;
  RecordChannel<SlipMeasurement, kQueue> queue_;
  // Inputs (connect()).
  static constexpr std::size_t kBoundaries = 16;
  Subscription<WheelState> wheels_in_;
  Subscription<ImuSample> imu_in_;
  Subscription<DriveCommand> command_in_;
  const PoseHistory* poses_ = nullptr;
  RingBuffer<std::int64_t, kBoundaries> boundaries_;
  std::int64_t last_wheel_ns_ = -1, last_imu_ns_ = -1, last_cmd_ns_ = -1;
  std::uint64_t boundaries_dropped_ = 0;
  SlipMeasurement last_{};
  std::uint64_t measured_ = 0, dropped_no_motion_ = 0, dropped_wheels_ = 0, bad_inputs_ = 0;
  ChannelId ch_slip_[kSlipAxes] = {kInvalidChannel, kInvalidChannel, kInvalidChannel};
  ChannelId ch_measured_ = kInvalidChannel, ch_dropped_ = kInvalidChannel, ch_bad_ = kInvalidChannel;
};

}  // namespace slipnav
