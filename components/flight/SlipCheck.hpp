#pragma once
// SlipCheck: slip fault protection for the closed loop (the "slip check" of MER/MSL drives: the
// drive is stopped when the slip visual odometry measures exceeds a limit). 100 Hz group, after
// SlipLearning, before the follower; only with navigation.
// Input: SlipLearning's backed slip steps (VO- or stream-backed, forward commands only). The check
// averages slip X over the newest steps covering window_m of commanded forward travel (weighted by
// the commanded distance, so a short step counts less); above limit_pct it trips:
//  - event slip_check.tripped, counter, degraded() while it reacts;
//  - the places of the window's steps become learned hazards (SlipHazards topic: the planner
//    prices every cell within hazard_radius_m of one lethal, for hazard_hold_s or for ever);
//  - the follower backs out (SlipCheckState topic, mode BackingOut) along the path the rover drove
//    (its own trail of poses, one every trail_spacing_m) for back_out_m, until the rover is within
//    back_out_tolerance_m of that path's end or back_out_timeout_s have passed (event either way);
//  - then mode Clear: the planner (which restarted its pass on the new hazards) has replanned.
// The trip after max_trips gives up: mode GaveUp (the follower stops for good), event
// slip_check.gave_up with the trip count. limit_pct 0: the check is off (not in the topology).
// No heap: the window, the trail and the topics are fixed arrays.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Navigation.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/Slip.hpp"

namespace slipnav {

struct SlipCheckConfig {
  // Slip X (percent of the commanded forward travel) over the window above which the drive stops.
  // 0: no slip check. Chosen on the test seeds (docs/planning.md "Slip check").
  double limit_pct = 40.0;
  double window_m = 0.6;              // commanded forward travel the slip is averaged over
  double hazard_radius_m = 0.6;       // cells whose centre is this close to a slipped step: lethal
  double hazard_hold_s = 0.0;         // how long a hazard is held; 0: for ever
  double back_out_m = 2.0;            // length of the driven path the rover backs along
  double back_out_tolerance_m = 0.3;  // the back-out ends this close to its end point
  double back_out_timeout_s = 60.0;   // or after this long
  std::int32_t max_trips = 3;         // the trip after this many gives up
  double trail_spacing_m = 0.1;       // the driven path is remembered one point every this far
};

namespace slip_check_event {
constexpr std::uint8_t kTripped = 0x01;         // args: slip over the window (0.01 %), x, y (mm), trips
constexpr std::uint8_t kBackedOut = 0x02;       // args: x, y (mm), distance from the trip point (mm)
constexpr std::uint8_t kBackOutTimeout = 0x03;  // args: x, y (mm), distance from the trip point (mm)
constexpr std::uint8_t kGaveUp = 0x04;          // args: trips, slip over the window (0.01 %), x, y (mm)
constexpr std::uint8_t kHazardsFull = 0x05;     // args: hazards held (the oldest is replaced)
}  // namespace slip_check_event

class SlipCheck final : public Component {
 public:
  static constexpr std::size_t kInput = 32;  // = SlipLearning::kInput
  using StepChannel = RecordChannel<SlipMeasurement, kInput>;

  SlipCheck(const PoseHistory& poses, const SlipCheckConfig& config) : Component("slip_check"), poses_(poses), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;
  bool degraded() const override { return state_.mode != SlipCheckMode::Clear; }

  void connect(StepChannel& steps) { steps_ = &steps; }
  const Topic<SlipHazards>& hazards() const { return hazards_topic_; }
  const Topic<SlipCheckState>& state() const { return state_topic_; }
  SlipCheckMode mode() const { return state_.mode; }
  std::uint32_t trips() const { return state_.trips; }
  bool gave_up() const { return state_.mode == SlipCheckMode::GaveUp; }
  std::uint64_t back_outs() const { return back_outs_; }
  std::uint64_t back_out_timeouts() const { return back_out_timeouts_; }
  std::uint64_t steps_checked() const { return checked_; }
  double last_window_slip_pct() const { return last_window_pct_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct WindowStep {
    float commanded_m = 0.0f, slip_pct = 0.0f, x_m = 0.0f, y_m = 0.0f;
  };
  void take_steps(std::int64_t now_ns);
  bool window_slip(double& slip_pct) const;
  void trip(double slip_pct, std::int64_t now_ns);
  void add_hazard(float x_m, float y_m, std::int64_t now_ns);
  void build_back_out();
  void record_trail(const Pose3& rover);
  void watch_back_out(const Pose3& rover, std::int64_t now_ns);
  void expire_hazards(std::int64_t now_ns);

  const PoseHistory& poses_;
  SlipCheckConfig config_;
  StepChannel* steps_ = nullptr;
  static constexpr std::int32_t kWindow = 16;
  WindowStep window_[kWindow] = {};
  std::int32_t window_count_ = 0;  // steps in the ring (newest at window_next_ - 1)
  std::int32_t window_next_ = 0;
  static constexpr std::int32_t kTrail = 128;
  float trail_x_[kTrail] = {}, trail_y_[kTrail] = {};
  std::int32_t trail_count_ = 0;  // points in the ring (newest at trail_next_ - 1)
  std::int32_t trail_next_ = 0;
  SlipHazards hazards_{};
  SlipCheckState state_{};
  Topic<SlipHazards> hazards_topic_;
  Topic<SlipCheckState> state_topic_;
  std::int64_t back_out_start_ns_ = 0;
  float trip_x_m_ = 0.0f, trip_y_m_ = 0.0f;
  double last_window_pct_ = 0.0;
  std::uint64_t checked_ = 0, back_outs_ = 0, back_out_timeouts_ = 0;
  ChannelId ch_slip_ = kInvalidChannel, ch_trips_ = kInvalidChannel;
};

}  // namespace slipnav
