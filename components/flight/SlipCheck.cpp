#include "components/flight/SlipCheck.hpp"

#include <cmath>
#include <limits>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {slip_check_event::kTripped, Severity::Warning, "slip_check.tripped", {"slip_cpct", "x_mm", "y_mm", "trips"}},
    {slip_check_event::kBackedOut, Severity::Info, "slip_check.backed_out", {"x_mm", "y_mm", "from_trip_mm"}},
    {slip_check_event::kBackOutTimeout, Severity::Warning, "slip_check.back_out_timeout", {"x_mm", "y_mm", "from_trip_mm"}},
    {slip_check_event::kGaveUp, Severity::Error, "slip_check.gave_up", {"trips", "slip_cpct", "x_mm", "y_mm"}},
    {slip_check_event::kHazardsFull, Severity::Warning, "slip_check.hazards_full", {"held"}},
};
std::int64_t mm(double m) { return std::isfinite(m) ? static_cast<std::int64_t>(std::llround(m * 1000.0)) : 0; }
std::int64_t cpct(double pct) { return std::isfinite(pct) ? static_cast<std::int64_t>(std::llround(pct * 100.0)) : 0; }
}  // namespace

EventTable SlipCheck::event_table() const { return slipnav::event_table(kEvents); }

Status SlipCheck::on_init(const InitContext&) {
  if (steps_ == nullptr) return Status::NotInitialized;  // connect() was not called
  const SlipCheckConfig& c = config_;
  if (!(c.limit_pct > 0.0) || !(c.window_m > 0.0) || !(c.hazard_radius_m >= 0.0) || !(c.hazard_hold_s >= 0.0) ||
      !(c.back_out_m >= 0.0) || !(c.back_out_tolerance_m > 0.0) || !(c.back_out_timeout_s > 0.0) || c.max_trips < 0 ||
      !(c.trail_spacing_m > 0.0)) {
    return Status::InvalidArgument;
  }
  ch_slip_ = add_channel("window_slip_x", "%");
  ch_trips_ = add_channel("trips", "count");
  return Status::Ok;
}

// Slip X over the newest steps that cover window_m of commanded travel, weighted by each step's
// commanded distance; false while the steps since the last trip cover less.
bool SlipCheck::window_slip(double& slip_pct) const {
  double commanded_m = 0.0, weighted = 0.0;
  for (std::int32_t i = 0; i < window_count_; ++i) {
    const WindowStep& s = window_[(window_next_ - 1 - i + kWindow) % kWindow];
    commanded_m += static_cast<double>(s.commanded_m);
    weighted += static_cast<double>(s.slip_pct) * static_cast<double>(s.commanded_m);
    if (commanded_m >= config_.window_m) {
      slip_pct = weighted / commanded_m;
      return true;
    }
  }
  return false;
}

void SlipCheck::add_hazard(float x_m, float y_m, std::int64_t now_ns) {
  std::int32_t slot = hazards_.count;
  if (slot >= SlipHazards::kMaxHazards) {
    // Full: the oldest goes (the newest trips matter most to the route ahead).
    emit(slip_check_event::kHazardsFull, hazards_.count);
    for (std::int32_t i = 1; i < hazards_.count; ++i) {
      hazards_.x_m[i - 1] = hazards_.x_m[i];
      hazards_.y_m[i - 1] = hazards_.y_m[i];
      hazards_.radius_m[i - 1] = hazards_.radius_m[i];
      hazards_.until_ns[i - 1] = hazards_.until_ns[i];
    }
    slot = hazards_.count - 1;
  } else {
    ++hazards_.count;
  }
  hazards_.x_m[slot] = x_m;
  hazards_.y_m[slot] = y_m;
  hazards_.radius_m[slot] = static_cast<float>(config_.hazard_radius_m);
  hazards_.until_ns[slot] = config_.hazard_hold_s > 0.0
                                ? now_ns + static_cast<std::int64_t>(std::llround(config_.hazard_hold_s * 1e9))
                                : std::numeric_limits<std::int64_t>::max();
}

// The back-out path: the trail from its newest point back along the path driven, back_out_m long
// (or as much as the trail holds); those points leave the trail but its end, where the rover
// will stand.
void SlipCheck::build_back_out() {
  state_.back_count = 0;
  double length_m = 0.0;
  std::int32_t used = 0;
  for (std::int32_t i = 0; i < trail_count_ && state_.back_count < SlipCheckState::kMaxBackPoints; ++i) {
    const std::int32_t k = (trail_next_ - 1 - i + kTrail) % kTrail;
    if (state_.back_count > 0) {
      const std::int32_t prev = state_.back_count - 1;
      length_m += std::hypot(static_cast<double>(trail_x_[k] - state_.back_x_m[prev]),
                             static_cast<double>(trail_y_[k] - state_.back_y_m[prev]));
    }
    state_.back_x_m[state_.back_count] = trail_x_[k];
    state_.back_y_m[state_.back_count] = trail_y_[k];
    ++state_.back_count;
    used = i;
    if (length_m >= config_.back_out_m) break;
  }
  trail_count_ -= used;
  trail_next_ = (trail_next_ - used + kTrail) % kTrail;
}

void SlipCheck::trip(double slip_pct, std::int64_t now_ns) {
  const Pose3& rover = poses_.latest();
  ++state_.trips;
  trip_x_m_ = static_cast<float>(rover.t.x());
  trip_y_m_ = static_cast<float>(rover.t.y());
  emit(slip_check_event::kTripped, cpct(slip_pct), mm(rover.t.x()), mm(rover.t.y()), state_.trips);
  // Where it slipped: the places of the window's steps (each step's end).
  double commanded_m = 0.0;
  for (std::int32_t i = 0; i < window_count_ && commanded_m < config_.window_m; ++i) {
    const WindowStep& s = window_[(window_next_ - 1 - i + kWindow) % kWindow];
    add_hazard(s.x_m, s.y_m, now_ns);
    commanded_m += static_cast<double>(s.commanded_m);
  }
  window_count_ = 0;
  hazards_topic_.publish(hazards_, now_ns);
  if (state_.trips > static_cast<std::uint32_t>(config_.max_trips)) {
    state_.mode = SlipCheckMode::GaveUp;
    state_.back_count = 0;
    emit(slip_check_event::kGaveUp, state_.trips, cpct(slip_pct), mm(rover.t.x()), mm(rover.t.y()));
  } else {
    build_back_out();
    state_.mode = state_.back_count >= 2 ? SlipCheckMode::BackingOut : SlipCheckMode::Clear;
    back_out_start_ns_ = now_ns;
  }
  state_topic_.publish(state_, now_ns);
}

// Steps measured since the last run: forward ones enter the window (only while the rover follows
// its paths: backing out, the window starts afresh); a trip reacts to the first window over the limit.
void SlipCheck::take_steps(std::int64_t now_ns) {
  SlipMeasurement m;
  for (std::size_t i = 0; i < kInput && steps_->pop(m); ++i) {
    if (state_.mode != SlipCheckMode::Clear || !m.valid || !(m.commanded_forward_m > 0.0) ||
        !std::isfinite(m.slip_pct[0])) {
      continue;
    }
    ++checked_;
    WindowStep& s = window_[window_next_];
    s.commanded_m = static_cast<float>(m.commanded_forward_m);
    s.slip_pct = static_cast<float>(m.slip_pct[0]);
    s.x_m = static_cast<float>(m.x_world_m);
    s.y_m = static_cast<float>(m.y_world_m);
    window_next_ = (window_next_ + 1) % kWindow;
    if (window_count_ < kWindow) ++window_count_;
    double slip_pct = 0.0;
    if (!window_slip(slip_pct)) continue;
    last_window_pct_ = slip_pct;
    publish(ch_slip_, slip_pct);
    if (slip_pct > config_.limit_pct) trip(slip_pct, now_ns);
  }
}

void SlipCheck::record_trail(const Pose3& rover) {
  const auto x = static_cast<float>(rover.t.x());
  const auto y = static_cast<float>(rover.t.y());
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  if (trail_count_ > 0) {
    const std::int32_t newest = (trail_next_ - 1 + kTrail) % kTrail;
    const double d = std::hypot(static_cast<double>(x - trail_x_[newest]), static_cast<double>(y - trail_y_[newest]));
    if (d < config_.trail_spacing_m) return;
  }
  trail_x_[trail_next_] = x;
  trail_y_[trail_next_] = y;
  trail_next_ = (trail_next_ + 1) % kTrail;
  if (trail_count_ < kTrail) ++trail_count_;
}

void SlipCheck::watch_back_out(const Pose3& rover, std::int64_t now_ns) {
  const std::int32_t end = state_.back_count - 1;
  const double to_end = std::hypot(rover.t.x() - static_cast<double>(state_.back_x_m[end]),
                                   rover.t.y() - static_cast<double>(state_.back_y_m[end]));
  const double from_trip = std::hypot(rover.t.x() - static_cast<double>(trip_x_m_), rover.t.y() - static_cast<double>(trip_y_m_));
  const bool done = to_end <= config_.back_out_tolerance_m;
  const bool late = static_cast<double>(now_ns - back_out_start_ns_) >= config_.back_out_timeout_s * 1e9;
  if (!done && !late) return;
  if (done) {
    ++back_outs_;
    emit(slip_check_event::kBackedOut, mm(rover.t.x()), mm(rover.t.y()), mm(from_trip));
  } else {
    ++back_out_timeouts_;
    emit(slip_check_event::kBackOutTimeout, mm(rover.t.x()), mm(rover.t.y()), mm(from_trip));
  }
  state_.mode = SlipCheckMode::Clear;
  state_.back_count = 0;
  state_topic_.publish(state_, now_ns);
}

void SlipCheck::expire_hazards(std::int64_t now_ns) {
  std::int32_t kept = 0;
  for (std::int32_t i = 0; i < hazards_.count; ++i) {
    if (hazards_.until_ns[i] <= now_ns) continue;
    hazards_.x_m[kept] = hazards_.x_m[i];
    hazards_.y_m[kept] = hazards_.y_m[i];
    hazards_.radius_m[kept] = hazards_.radius_m[i];
    hazards_.until_ns[kept] = hazards_.until_ns[i];
    ++kept;
  }
  if (kept == hazards_.count) return;
  hazards_.count = kept;
  hazards_topic_.publish(hazards_, now_ns);
}

void SlipCheck::on_step(const CycleContext& ctx) {
  if (state_topic_.sequence() == 0) state_topic_.publish(state_, ctx.now_ns);
  if (state_.mode == SlipCheckMode::GaveUp) return;
  expire_hazards(ctx.now_ns);
  const bool posed = poses_.has_pose();
  if (posed && state_.mode == SlipCheckMode::Clear) record_trail(poses_.latest());
  if (posed) take_steps(ctx.now_ns);
  if (posed && state_.mode == SlipCheckMode::BackingOut) watch_back_out(poses_.latest(), ctx.now_ns);
  publish(ch_trips_, static_cast<double>(state_.trips));
}

}  // namespace slipnav
