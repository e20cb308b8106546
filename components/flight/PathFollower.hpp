#pragma once
// PathFollower: turns the planner's path into drive commands (pure pursuit with a speed limit).
// Every command_divider ticks it takes the newest PlannedPath and pose and publishes a
// DriveCommand on commands() (DriveCommandPublisher sends it as DRIVE_CMD on the bus):
//  - lookahead point: the first path point at least lookahead_m from the rover, searched from
//    the path point nearest the rover (the last point when none is that far);
//  - heading error α to it; |α| > turn_in_place_rad: turn in place at max_yaw_rate; else
//    curvature κ = 2 sin α / L, speed = max_speed · max(min_speed_fraction, cos α) (slower near
//    the goal), yaw rate = speed · κ bounded by max_yaw_rate.
// STOP (a DriveCommand with valid = false: the publisher sends mode STOP) when the plan says
// NoPath / GoalReached / NoGoal, when the path or the pose is older than its timeout (a planner
// or a pose stream that stops), or before the first path; each reason raises one event when it
// starts. No heap.
// Slip check (SlipCheck's state topic, when connected): while it says BackingOut the follower
// ignores the plan and drives backward through the back-out path (the path driven, nearest point
// first) by the same pursuit with the rover's rear as its heading (forward speed negative, slower
// near the end); GaveUp: STOP for good (reason SlipCheckGaveUp).
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Navigation.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/RoverState.hpp"

namespace slipnav {

struct PathFollowerConfig {
  double lookahead_m = 1.0;
  double max_speed_mps = 0.2;
  double max_yaw_rate_rad_s = 0.25;
  double min_speed_fraction = 0.3;
  double turn_in_place_rad = 1.0;
  double slow_down_m = 1.0;  // within this of the goal the speed falls linearly (to the minimum fraction)
  std::uint32_t command_divider = 5;  // 20 Hz at a 100 Hz tick
  std::int64_t path_timeout_ns = 3000000000;
  std::int64_t pose_timeout_ns = 500000000;
};

namespace follower_event {
constexpr std::uint8_t kStop = 0x01;  // args: reason (StopReason), plan id
}  // namespace follower_event

enum class StopReason : std::uint8_t {
  None = 0, NoPlanYet, NoGoal, NoPath, GoalReached, StalePath, StalePose, SlipCheckGaveUp
};

class PathFollower final : public Component {
 public:
  PathFollower(const PoseHistory& poses, const PathFollowerConfig& config = PathFollowerConfig{})
      : Component("path_follower"), poses_(poses), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  void connect(const Topic<PlannedPath>& path) { path_in_.subscribe(path); }
  void connect_slip_check(const Topic<SlipCheckState>& state) { check_in_.subscribe(state); }
  bool backing_out() const { return check_.mode == SlipCheckMode::BackingOut; }
  const Topic<DriveCommand>& commands() const { return commands_; }
  StopReason stop_reason() const { return stop_; }
  std::uint64_t commands_sent() const { return sent_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  // The points pursued: the plan's path, or backing out the slip check's back-out path.
  struct Track {
    const float* x_m;
    const float* y_m;
    std::int32_t count;
    bool slow_at_end;  // slow down near the last point (the goal, the back-out's end)
    bool reverse;      // drive backward: the rover's rear leads
  };
  StopReason check(std::int64_t now_ns) const;
  DriveCommand pursue(const Track& track, const Pose3& rover, std::int64_t now_ns);

  const PoseHistory& poses_;
  PathFollowerConfig config_;
  Subscription<PlannedPath> path_in_;
  Subscription<SlipCheckState> check_in_;
  SlipCheckState check_{};
  std::int32_t back_nearest_ = 0;
  PlannedPath path_;
  bool have_path_ = false;
  std::int32_t nearest_ = 0;
  std::uint32_t plan_seen_ = 0;
  Topic<DriveCommand> commands_;
  StopReason stop_ = StopReason::None;
  std::uint64_t sent_ = 0;
  ChannelId ch_speed_ = kInvalidChannel, ch_yaw_rate_ = kInvalidChannel;
};

}  // namespace slipnav
