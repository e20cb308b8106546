#pragma once
// PosePropagator: the rover's pose now, for the planner and the path follower, between the
// low-rate poses of the PoseSource (VO: one a camera frame, ~0.12 s late; pose.txt: 10 Hz).
//   in: the PoseSource's newest pose (the source), the wheel states and the IMU samples.
//   every 100 Hz step: a new wheel state moves the propagated pose by the wheels' planar motion
//     since the previous state (kinematic model), turned by the IMU's yaw rate when a fresh IMU
//     sample is there (skid steering in sand turns less than the wheels say), else by the wheels'
//     yaw; the motion is applied in the pose's own attitude (on a slope it climbs).
//   a new source pose (its stamp is in the past) resets the propagated pose to it and replays the
//     wheel states remembered since its stamp (kHistory, 1.28 s at 100 Hz), so the next VO pose
//     wipes the wheels' drift.
//   out: latest() (PoseHistory) = the propagated pose, stamped with the newest wheel state used;
//     pose_at() is the source's (a past pose is the measured one). added_sigma_m(): the
//     uncertainty added since the source pose, sigma_per_m of the distance propagated.
// Never fed back: the propagated pose does not enter the PoseSource, so slip steps (SlipEstimator,
// SlipLearning) compare the wheels with source (VO-backed) poses only.
// Bad input: a wheel state the kinematic model refuses moves nothing (counted, event on onset);
// propagation stops after max_span_ns past the source pose (event): the pose's stamp stops
// advancing, so a reader with a pose timeout stops the rover. No heap.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Pose.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

struct PosePropagatorConfig {
  RoverModel rover{};
  double sigma_per_m = 0.5;                // as VoStage's dead reckoning: wheels in sand
  std::int64_t max_span_ns = 3000000000;   // propagate at most this long past the source pose
  std::int64_t imu_max_skew_ns = 50000000; // an IMU sample this close to the wheel state turns it
  bool use_imu_yaw = true;
};

namespace propagator_event {
constexpr std::uint8_t kBadWheels = 0x01;     // args: stamp_ns (onset; the pose is held)
constexpr std::uint8_t kSpanExceeded = 0x02;  // args: source stamp_ns, wheel stamp_ns (onset)
constexpr std::uint8_t kShortHistory = 0x03;  // args: source stamp_ns, oldest wheel stamp_ns
}  // namespace propagator_event

class PosePropagator final : public Component, public PoseHistory {
 public:
  static constexpr std::size_t kHistory = 128;

  PosePropagator(const PoseHistory& source, const Topic<WheelState>& wheels, const Topic<ImuSample>& imu,
                 const PosePropagatorConfig& config = PosePropagatorConfig{})
      : Component("pose_propagator"), source_(source), config_(config) {
    wheels_.subscribe(wheels);
    imu_.subscribe(imu);
  }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  bool has_pose() const override { return have_pose_; }
  const Pose3& latest() const override { return pose_; }
  bool pose_at(std::int64_t stamp_ns, Pose3& out) const override { return source_.pose_at(stamp_ns, out); }

  const Topic<Pose3>& pose_topic() const { return pose_topic_; }
  double added_sigma_m() const { return added_sigma_m_; }
  double propagated_m() const { return path_m_; }
  std::int64_t source_stamp_ns() const { return source_stamp_ns_; }
  std::uint64_t resets() const { return resets_; }
  std::uint64_t steps_propagated() const { return steps_; }
  std::uint64_t steps_imu_yaw() const { return steps_imu_; }
  std::uint64_t bad_wheel_states() const { return bad_wheels_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Entry {
    WheelState wheels{};
    double gyro_z_rad_s = 0.0;
    bool gyro_ok = false;
  };
  bool take_wheels();
  void reset_to_source();
  void advance(const Entry& from, const Entry& to);

  const PoseHistory& source_;
  PosePropagatorConfig config_;
  Subscription<WheelState> wheels_;
  Subscription<ImuSample> imu_;
  RingBuffer<Entry, kHistory> history_;
  std::int64_t last_wheel_ns_ = -1;
  Pose3 pose_{};
  bool have_pose_ = false;
  std::int64_t source_stamp_ns_ = -1;  // the source pose the propagation started from
  bool anchored_ = false;              // last_ is the wheel state at pose_.stamp_ns
  Entry last_{};
  bool bad_active_ = false, span_active_ = false;
  double added_sigma_m_ = 0.0, path_m_ = 0.0;
  Topic<Pose3> pose_topic_;
  std::uint64_t resets_ = 0, steps_ = 0, steps_imu_ = 0, bad_wheels_ = 0;
  ChannelId ch_sigma_ = kInvalidChannel, ch_path_ = kInvalidChannel;
};

}  // namespace slipnav
