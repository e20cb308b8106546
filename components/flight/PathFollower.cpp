#include "components/flight/PathFollower.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {follower_event::kStop, Severity::Info, "path_follower.stop", {"reason", "plan_id"}},
};
constexpr double kPi = 3.14159265358979323846;
double wrap_pi(double a) {
  // Bounded: one step brings any finite |a| <= 3π into [-π, π] (headings and their differences).
  if (a > kPi) a -= 2.0 * kPi;
  if (a < -kPi) a += 2.0 * kPi;
  return a;
}
double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

EventTable PathFollower::event_table() const { return slipnav::event_table(kEvents); }

Status PathFollower::on_init(const InitContext&) {
  if (!(config_.lookahead_m > 0.0) || !(config_.max_speed_mps > 0.0) || !(config_.max_yaw_rate_rad_s > 0.0) ||
      config_.command_divider == 0 || config_.path_timeout_ns <= 0 || config_.pose_timeout_ns <= 0 ||
      !(config_.min_speed_fraction >= 0.0 && config_.min_speed_fraction <= 1.0)) {
    return Status::InvalidArgument;
  }
  ch_speed_ = add_channel("forward", "m/s");
  ch_yaw_rate_ = add_channel("yaw_rate", "rad/s");
  return Status::Ok;
}

StopReason PathFollower::check(std::int64_t now_ns) const {
  if (check_.mode == SlipCheckMode::GaveUp) return StopReason::SlipCheckGaveUp;
  if (check_.mode == SlipCheckMode::BackingOut) {
    // The back-out needs only a fresh pose (the plan may be stale or say NoPath meanwhile).
    if (check_.back_count < 2) return StopReason::StalePath;
    if (!poses_.has_pose() || now_ns - poses_.latest().stamp_ns > config_.pose_timeout_ns) return StopReason::StalePose;
    return StopReason::None;
  }
  if (!have_path_) return StopReason::NoPlanYet;
  switch (path_.state) {
    case PlanState::NoGoal: return StopReason::NoGoal;
    case PlanState::NoPath: return StopReason::NoPath;
    case PlanState::GoalReached: return StopReason::GoalReached;
    case PlanState::Planning: return StopReason::NoPlanYet;
    case PlanState::Following: break;
  }
  if (path_.count < 2 || now_ns - path_.stamp_ns > config_.path_timeout_ns) return StopReason::StalePath;
  if (!poses_.has_pose()) return StopReason::StalePose;
  if (now_ns - poses_.latest().stamp_ns > config_.pose_timeout_ns) return StopReason::StalePose;
  return StopReason::None;
}

DriveCommand PathFollower::pursue(const Track& track, const Pose3& rover, std::int64_t now_ns) {
  const double x = rover.t.x();
  const double y = rover.t.y();
  // Nearest point, searched forward from the last one (progress along the path is monotonic).
  std::int32_t& last = track.reverse ? back_nearest_ : nearest_;
  double best = 1e300;
  std::int32_t nearest = last < track.count ? last : 0;
  for (std::int32_t i = nearest; i < track.count; ++i) {
    const double d = std::hypot(track.x_m[i] - x, track.y_m[i] - y);
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  last = nearest;
  std::int32_t target = track.count - 1;
  for (std::int32_t i = nearest; i < track.count; ++i) {
    if (std::hypot(track.x_m[i] - x, track.y_m[i] - y) >= config_.lookahead_m) {
      target = i;
      break;
    }
  }
  const double dx = track.x_m[target] - x;
  const double dy = track.y_m[target] - y;
  const double distance = std::hypot(dx, dy);
  // Backing out, the rear leads: the heading error is measured from the yaw turned by pi, and the
  // same curvature turns the rear toward the target with the same yaw rate sign.
  const double lead_yaw = track.reverse ? rover.yaw_rad() + kPi : rover.yaw_rad();
  const double alpha = wrap_pi(std::atan2(dy, dx) - lead_yaw);
  DriveCommand cmd;
  cmd.stamp_ns = now_ns;
  cmd.valid = true;
  if (std::fabs(alpha) > config_.turn_in_place_rad) {
    cmd.forward_mps = 0.0;
    cmd.yaw_rate_rad_s = alpha > 0 ? config_.max_yaw_rate_rad_s : -config_.max_yaw_rate_rad_s;
    return cmd;
  }
  double speed = config_.max_speed_mps * clamp(std::cos(alpha), config_.min_speed_fraction, 1.0);
  if (track.slow_at_end && config_.slow_down_m > 0.0) {
    const double end = std::hypot(track.x_m[track.count - 1] - x, track.y_m[track.count - 1] - y);
    speed *= clamp(end / config_.slow_down_m, config_.min_speed_fraction, 1.0);
  }
  const double lookahead = distance > 1e-3 ? distance : config_.lookahead_m;
  const double curvature = 2.0 * std::sin(alpha) / lookahead;
  cmd.forward_mps = track.reverse ? -speed : speed;
  cmd.yaw_rate_rad_s = clamp(speed * curvature, -config_.max_yaw_rate_rad_s, config_.max_yaw_rate_rad_s);
  return cmd;
}

void PathFollower::on_step(const CycleContext& ctx) {
  if (path_in_.update(path_)) {
    if (path_.plan_id != plan_seen_) nearest_ = 0;  // a new plan: search it from its start
    plan_seen_ = path_.plan_id;
    have_path_ = true;
  }
  if (check_in_.update(check_)) back_nearest_ = 0;
  if (ctx.tick % config_.command_divider != 0) return;
  const StopReason reason = check(ctx.now_ns);
  DriveCommand cmd;
  cmd.stamp_ns = ctx.now_ns;
  if (reason == StopReason::None && backing_out()) {
    cmd = pursue(Track{check_.back_x_m, check_.back_y_m, check_.back_count, true, true}, poses_.latest(), ctx.now_ns);
    nearest_ = 0;  // back on the plan afterwards: searched from its start
  } else if (reason == StopReason::None) {
    cmd = pursue(Track{path_.x_m, path_.y_m, path_.count, path_.reaches_goal, false}, poses_.latest(), ctx.now_ns);
  } else if (reason != stop_) {
    emit(follower_event::kStop, static_cast<std::int64_t>(reason), path_.plan_id);
  }
  stop_ = reason;
  commands_.publish(cmd, ctx.now_ns);  // valid = false: STOP
  ++sent_;
  publish(ch_speed_, cmd.forward_mps);
  publish(ch_yaw_rate_, cmd.yaw_rate_rad_s);
}

}  // namespace slipnav
