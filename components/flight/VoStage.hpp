#pragma once
// VoStage: the rover's own pose (pose.source vo | wheel), for the PoseSource, from the stereo pairs
// the perception stage gets next.
//   camera side (the flight thread, before the tick): offer() copies a pair into one of two fixed
//     slots (a pair arriving while both are full replaces the waiting one: dropped, counted).
//   flight side (its own rate group, sliced under the work budget, charged the units it spent):
//     grey copy (rectified with the stereo calibration when the images are raw) →
//     vo::VisualOdometry (keyframe → current camera motion) → rover pose in the world: the VO
//     segment's anchor (the rover's pose when the segment began) composed with the camera motion
//     through the camera-to-rover extrinsics; roll and pitch from the IMU's gravity when it is
//     fresh (the VO keeps the heading and the position).
//     When VO fails or refuses the pair (or pose.source is wheel), the pose continues from the
//     last one by the wheel odometry's planar motion (kinematic model) with the IMU's roll/pitch,
//     and its uncertainty grows by dead_reckon_sigma_per_m of the distance driven (a VO pose grows
//     it by vo_sigma_per_m); the next good VO frame starts a new segment anchored there.
//   out: the pose goes into the PoseSource, then the pair and its pose to the PosedPairSink (the
//     image ring and the slip estimator's step boundary).
// A step [a, b] between two frames is VO-backed (PoseBacking) when both poses came from the VO in
// the same segment: slip measured over any other step compares wheels with wheels and must not
// be learned from; step_sigma_m says how well the VO itself thinks it measured that motion (its
// covariance), so that a weak step can be refused by the learner. Limits: kBacking frames
// remembered; images up to the configured size.
// Allocation free after init.
#include <cstdint>

#include "components/flight/PoseSource.hpp"
#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Image.hpp"
#include "components/interfaces/Pose.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/RoverState.hpp"
#include "components/stereo/Rectifier.hpp"
#include "components/vo/VisualOdometry.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

enum class PoseSourceMode : std::uint8_t { Stream = 0, Vo = 1, Wheel = 2 };
const char* to_string(PoseSourceMode m);
bool parse_pose_source(const char* text, PoseSourceMode* out);

// Receives each pair once its pose is known (FlightSystem: ring write + step boundary).
class PosedPairSink {
 public:
  virtual ~PosedPairSink() = default;
  virtual Status on_posed_pair(const Pose3& rover_pose, const ConstImageU8& left, const ConstImageU8& right) = 0;
};

struct VoStageConfig {
  PoseSourceMode mode = PoseSourceMode::Vo;
  vo::VoConfig vo{};                 // camera: the rectified left camera and the baseline
  RoverModel rover{};
  Pose3 rover_from_left{};           // camera-to-rover extrinsics of the rectified left camera
  const StereoCalibration* calibration = nullptr;  // raw images: rectified here for the VO
  std::int32_t width = 320, height = 240, channels = 3;  // the pairs as offered
  double vo_sigma_per_m = 0.01;          // VO: ~1 % of the distance (docs/vo.md)
  double dead_reckon_sigma_per_m = 0.5;  // wheels in sand: slip up to 100 %
  std::int64_t imu_max_age_ns = 200000000;
  std::int64_t wheel_wait_ns = 300000000;  // a pair waits this long for the wheel state at its stamp
};

namespace vo_event {
constexpr std::uint8_t kPairDropped = 0x01;    // args: stamp_ns
constexpr std::uint8_t kVoFailed = 0x02;       // args: stamp_ns, verdict, inliers
constexpr std::uint8_t kVoRejected = 0x03;     // args: stamp_ns, reject kind
constexpr std::uint8_t kDeadReckoned = 0x04;   // args: stamp_ns, sigma_mm
constexpr std::uint8_t kNoWheels = 0x05;       // args: stamp_ns (pose held: no wheel state for it)
}  // namespace vo_event

class VoStage final : public Component, public PoseBacking {
 public:
  static constexpr std::size_t kBacking = 64;
  static constexpr std::size_t kWheelHistory = 64;  // 640 ms at 100 Hz

  VoStage(const Topic<WheelState>& wheels, const Topic<ImuSample>& imu, const VoStageConfig& config)
      : Component("vo"), config_(config) {
    wheels_.subscribe(wheels);
    imu_.subscribe(imu);
  }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  // Every pose the stage makes (VO or dead-reckoned), for the ground writer: a run records them as
  // its pose.txt. Dropped (and counted) when the writer falls kPoseRecords poses behind.
  static constexpr std::size_t kPoseRecords = 256;
  using PoseRecords = RecordChannel<Pose3, kPoseRecords>;
  PoseRecords& pose_records() { return pose_records_; }

  // Wiring: where poses and posed pairs go.
  void connect(PoseSource& poses, PosedPairSink& sink);
  // The rover's pose at the start (the site frame's origin otherwise).
  void set_start_pose(const Pose3& pose) {
    start_ = pose;
    have_start_ = true;
  }
  // Camera side: a pair at stamp_ns (right.data == nullptr: the right image was dropped).
  void offer(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right);

  // The VO's own 1-sigma translation uncertainty of the motion between two backed frames (from
  // each frame's covariance against its keyframe and the keyframe links between them); < 0 when
  // the step is not backed.
  double step_sigma_m(std::int64_t start_ns, std::int64_t end_ns) const override;

  const vo::VisualOdometry& engine() const { return vo_; }
  std::uint64_t pairs_offered() const { return offered_; }
  std::uint64_t pairs_dropped() const { return dropped_; }
  std::uint64_t poses_vo() const { return poses_vo_; }
  std::uint64_t poses_dead_reckoned() const { return poses_dr_; }
  std::uint64_t pairs_bad() const { return bad_; }
  double sigma_m() const { return sigma_m_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Slot {
    std::uint8_t* left = nullptr;
    std::uint8_t* right = nullptr;
    std::int64_t stamp_ns = 0;
    bool has_right = false, ready = false;
    std::uint64_t order = 0;
  };
  struct Frame {
    std::int64_t stamp_ns = 0;
    bool vo = false;
    std::uint32_t segment = 0;
    double own_var_m2 = 0.0;    // VO translation variance of this frame against its keyframe
    double chain_var_m2 = 0.0;  // variance of the keyframe links from the segment's start to it
  };
  void take_inputs();
  bool start_next(WorkBudget& budget);
  bool wheels_at(std::int64_t stamp_ns, WheelState& out) const;
  void finish(WorkBudget& budget);
  Pose3 dead_reckon(const WheelState& wheels, bool have_wheels) const;
  void level_with_imu(Pose3& pose) const;
  void place_in_chain(const vo::VoOutput& out, Frame& f);
  bool find_backed(std::int64_t start_ns, std::int64_t end_ns, const Frame** a, const Frame** b) const;
  ConstImageU8 view(const std::uint8_t* px, bool right) const;

  VoStageConfig config_;
  Subscription<WheelState> wheels_;
  Subscription<ImuSample> imu_;
  PoseSource* poses_ = nullptr;
  PosedPairSink* sink_ = nullptr;
  PoseRecords pose_records_;
  vo::VisualOdometry vo_;
  Rectifier rectifier_;
  Slot slots_[2];
  std::uint8_t* grey_[2] = {nullptr, nullptr};
  std::uint8_t* rect_[2] = {nullptr, nullptr};
  std::uint64_t order_ = 0;
  int current_ = -1;          // slot in work
  bool vo_running_ = false;   // the engine is slicing the current slot's frame
  bool vo_done_ = false;      // the engine has its answer for it
  RingBuffer<WheelState, kWheelHistory> wheel_history_;
  std::int64_t last_wheel_ns_ = -1;
  RingBuffer<Frame, kBacking> frames_;
  Pose3 start_{};
  bool have_start_ = false;
  bool have_last_ = false;
  Pose3 last_pose_{};
  WheelState last_wheels_{};
  bool last_wheels_ok_ = false;
  std::uint32_t segment_ = 0;
  bool have_segment_ = false;
  double chain_var_m2_ = 0.0;  // the current segment's keyframe links so far
  Pose3 anchor_rover_{};                 // world <- rover at the segment's first frame
  Eigen::Matrix3d anchor_r_cam_ = Eigen::Matrix3d::Identity();  // VO world <- camera there
  Eigen::Vector3d anchor_t_cam_ = Eigen::Vector3d::Zero();
  double sigma_m_ = 0.0;
  std::uint64_t offered_ = 0, dropped_ = 0, poses_vo_ = 0, poses_dr_ = 0, bad_ = 0;
  ChannelId ch_sigma_ = kInvalidChannel, ch_vo_ = kInvalidChannel, ch_dr_ = kInvalidChannel;
};

}  // namespace slipnav
