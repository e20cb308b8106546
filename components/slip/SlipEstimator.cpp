#include "components/slip/SlipEstimator.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {slip_event::kStepDropped, Severity::Warning, "slip.step_dropped", {"reason", "start_ns", "end_ns"}},
    {slip_event::kBadInput, Severity::Warning, "slip.bad_input", {"input", "stamp_ns"}},
    {slip_event::kBoundaryDropped, Severity::Warning, "slip.boundary_dropped", {"stamp_ns"}},
};
}  // namespace

EventTable SlipEstimator::event_table() const { return slipnav::event_table(kEvents); }

Status SlipEstimator::on_init(const InitContext&) {
  const RoverModel& r = config_.rover;
  if (r.wheel_count < 2 || r.wheel_count > kMaxWheels || (r.wheel_count % 2) != 0 || !(r.wheel_radius_m > 0.0) ||
      !(r.track_width_m > 0.0) || !(config_.min_forward_m > 0.0) || !(config_.min_yaw_command_rad > 0.0) ||
      config_.average_steps < 1 || config_.average_steps > kMaxAverage || config_.max_wheel_age_ns <= 0) {
    return Status::InvalidArgument;
  }
  static const char* const kNames[kSlipAxes] = {"slip_x", "slip_y", "slip_yaw"};
  for (int a = 0; a < kSlipAxes; ++a) ch_slip_[a] = add_channel(kNames[a], "%");
  ch_measured_ = add_channel("steps_measured", "count");
  ch_dropped_ = add_channel("steps_dropped", "count");
  ch_bad_ = add_channel("bad_inputs", "count");
  return Status::Ok;
}

void SlipEstimator::connect(const Topic<WheelState>& wheels, const Topic<ImuSample>& imu,
                            const Topic<DriveCommand>& command, const PoseHistory& poses) {
  wheels_in_.subscribe(wheels);
  imu_in_.subscribe(imu);
  command_in_.subscribe(command);
  poses_ = &poses;
}

void SlipEstimator::frame_boundary(std::int64_t stamp_ns) {
  if (boundaries_.full()) {
    ++boundaries_dropped_;
    emit(Severity::Warning, slip_event::kBoundaryDropped, boundaries_[0]);
  }
  boundaries_.push(stamp_ns);
}

void SlipEstimator::on_step(const CycleContext& ctx) {
  // Telemetry first: it reports the estimator as the cycle found it (the previous cycles' steps).
  if (last_.valid) {
    for (int a = 0; a < kSlipAxes; ++a) publish(ch_slip_[a], last_.slip_pct[a]);
  }
  publish(ch_measured_, static_cast<double>(measured_));
  publish(ch_dropped_, static_cast<double>(dropped_no_motion_ + dropped_wheels_));
  publish(ch_bad_, static_cast<double>(bad_inputs_));
  if (poses_ == nullptr) return;  // not wired: fed through on_* by its owner (tests, tools)
  take_inputs();
  end_due_steps(ctx.now_ns);
}

// Every new wheel state, IMU sample and drive command, in that order (refusals are counted).
void SlipEstimator::take_inputs() {
  const WheelState& w = wheels_in_.get();
  if (w.stamp_ns != last_wheel_ns_ && w.stamp_ns > 0) {
    last_wheel_ns_ = w.stamp_ns;
    (void)on_wheels(w);
  }
  const ImuSample& imu = imu_in_.get();
  if (imu.valid && imu.stamp_ns != last_imu_ns_) {
    last_imu_ns_ = imu.stamp_ns;
    (void)on_imu(imu);
  }
  const DriveCommand& cmd = command_in_.get();
  if (cmd.stamp_ns != last_cmd_ns_ && cmd.stamp_ns > 0) {
    last_cmd_ns_ = cmd.stamp_ns;
    (void)on_command(cmd);
  }
}

// Ends the steps whose boundary the wheel data already bracket (bounded by the ring's size); a
// boundary without a pose for it is dropped (event).
void SlipEstimator::end_due_steps(std::int64_t now_ns) {
  for (std::size_t i = 0; i < kBoundaries && !boundaries_.empty(); ++i) {
    const std::int64_t stamp = boundaries_[0];
    if (stamp > last_wheel_ns_ && now_ns - stamp < 1000000000LL) break;  // wait for wheel data
    std::int64_t popped = 0;
    (void)boundaries_.pop(popped);
    Pose3 pose;
    if (!poses_->pose_at(stamp, pose)) {
      ++boundaries_dropped_;
      emit(Severity::Warning, slip_event::kBoundaryDropped, stamp);
      continue;
    }
    (void)on_step_boundary(pose);  // Empty/dropped steps are counted
  }
}

void SlipEstimator::bad_input(std::int64_t what, std::int64_t stamp_ns) {
  ++bad_inputs_;
  emit(Severity::Warning, slip_event::kBadInput, what, stamp_ns);
}

Status SlipEstimator::on_wheels(const WheelState& w) {
  if (!wheel_history_.empty() && w.stamp_ns <= wheel_history_.newest().stamp_ns) {
    bad_input(1, w.stamp_ns);
    return Status::BadData;
  }
  for (int i = 0; i < kMaxWheels; ++i) {
    if (w.valid[i] && !std::isfinite(w.angle_rad[i])) {
      bad_input(1, w.stamp_ns);
      return Status::BadData;
    }
  }
  wheel_history_.push(w);
  return Status::Ok;
}

Status SlipEstimator::on_imu(const ImuSample& imu) {
  if (!imu.valid) return Status::Ok;  // the driver says so; nothing to average
  if (!std::isfinite(imu.pitch_rad) || !std::isfinite(imu.roll_rad)) {
    bad_input(2, imu.stamp_ns);
    return Status::BadData;
  }
  if (started_) {
    imu_pitch_sum_ += imu.pitch_rad;
    imu_roll_sum_ += imu.roll_rad;
    ++imu_count_;
  }
  return Status::Ok;
}

void SlipEstimator::integrate_command_to(std::int64_t stamp_ns) {
  if (!started_) return;
  const std::int64_t from = command_since_ns_ > start_pose_.stamp_ns ? command_since_ns_ : start_pose_.stamp_ns;
  if (stamp_ns > from && command_.valid) {
    const double dt = static_cast<double>(stamp_ns - from) * 1e-9;
    cmd_forward_m_ += command_.forward_mps * dt;
    cmd_yaw_rad_ += command_.yaw_rate_rad_s * dt;
  }
  if (stamp_ns > command_since_ns_) command_since_ns_ = stamp_ns;
}

Status SlipEstimator::on_command(const DriveCommand& cmd) {
  if (cmd.valid && (!std::isfinite(cmd.forward_mps) || !std::isfinite(cmd.yaw_rate_rad_s))) {
    bad_input(3, cmd.stamp_ns);
    return Status::BadData;
  }
  if (cmd.stamp_ns < command_since_ns_) {
    bad_input(3, cmd.stamp_ns);
    return Status::BadData;
  }
  integrate_command_to(cmd.stamp_ns);
  command_ = cmd;
  command_since_ns_ = cmd.stamp_ns;
  return Status::Ok;
}

// Wheel angles at stamp: interpolated between the two kept samples that bracket it, the newest
// sample when the stamp is after it (within max_wheel_age_ns), else false (older than the history,
// or a gap longer than max_wheel_age_ns around it).
bool SlipEstimator::wheels_at(std::int64_t stamp_ns, WheelState& out) const {
  const std::size_t n = wheel_history_.size();
  if (n == 0) return false;
  const WheelState& newest = wheel_history_.newest();
  if (stamp_ns >= newest.stamp_ns) {
    if (stamp_ns - newest.stamp_ns > config_.max_wheel_age_ns) return false;
    out = newest;
    out.stamp_ns = stamp_ns;
    return true;
  }
  std::size_t i = n - 1;  // wheel_history_[i] is after stamp_ns; find the sample at or before it
  while (i > 0 && wheel_history_[i - 1].stamp_ns > stamp_ns) --i;
  if (i == 0) return false;
  const WheelState& a = wheel_history_[i - 1];
  const WheelState& b = wheel_history_[i];
  if (b.stamp_ns - a.stamp_ns > config_.max_wheel_age_ns) return false;
  out = interpolate_wheels(a, b, stamp_ns);
  return true;
}

Status SlipEstimator::on_step_boundary(const Pose3& pose) {
  const bool finite = pose.t.allFinite() && pose.q.coeffs().allFinite() && std::fabs(pose.q.norm() - 1.0) < 1e-3;
  if (!finite || (started_ && pose.stamp_ns <= start_pose_.stamp_ns)) {
    bad_input(4, pose.stamp_ns);
    return Status::BadData;
  }
  WheelState wheels_end{};
  const bool wheels_ok = wheels_at(pose.stamp_ns, wheels_end);
  Status result = Status::Empty;
  if (started_) {
    integrate_command_to(pose.stamp_ns);
    SlipMeasurement m;
    m.start_ns = start_pose_.stamp_ns;
    m.end_ns = pose.stamp_ns;
    m.commanded_forward_m = cmd_forward_m_;
    m.x_world_m = pose.t.x();
    m.y_world_m = pose.t.y();
    if (imu_count_ > 0) {
      m.pitch_rad = imu_pitch_sum_ / imu_count_;
      m.roll_rad = imu_roll_sum_ / imu_count_;
    } else {
      pose_attitude(pose, m.pitch_rad, m.roll_rad);
    }
    PlanarMotion predicted;
    if (std::fabs(cmd_forward_m_) < config_.min_forward_m) {
      ++dropped_no_motion_;
      emit(Severity::Debug, slip_event::kStepDropped, 1, m.start_ns, m.end_ns);
    } else if (!start_wheels_ok_ || !wheels_ok) {
      ++dropped_wheels_;
      emit(Severity::Warning, slip_event::kStepDropped, 3, m.start_ns, m.end_ns);
      result = Status::Stale;
    } else if (!ok(predict_wheel_motion(config_.rover, start_wheels_, wheels_end, config_.use_suspension, predicted))) {
      ++dropped_wheels_;
      emit(Severity::Warning, slip_event::kStepDropped, 2, m.start_ns, m.end_ns);
      result = Status::BadData;
    } else {
      const PlanarMotion actual = pose_motion(start_pose_, pose);
      const double inv_f = 100.0 / cmd_forward_m_;
      m.slip_pct[0] = (predicted.dx_m - actual.dx_m) * inv_f;
      m.slip_pct[1] = (predicted.dy_m - actual.dy_m) * inv_f;
      const double dyaw_err = predicted.dyaw_rad - actual.dyaw_rad;
      if (config_.yaw_normalisation == SlipEstimatorConfig::YawNormalisation::CommandedYaw &&
          std::fabs(cmd_yaw_rad_) >= config_.min_yaw_command_rad) {
        m.slip_pct[2] = dyaw_err / cmd_yaw_rad_ * 100.0;
      } else {
        m.slip_pct[2] = dyaw_err * inv_f;
      }
      m.valid = true;
      recent_.push(m);
      const std::size_t n = recent_.size() < static_cast<std::size_t>(config_.average_steps)
                                ? recent_.size()
                                : static_cast<std::size_t>(config_.average_steps);
      if (n > 1) {
        for (int a = 0; a < kSlipAxes; ++a) {
          double s = 0.0;
          for (std::size_t i = recent_.size() - n; i < recent_.size(); ++i) s += recent_[i].slip_pct[a];
          m.slip_pct[a] = s / static_cast<double>(n);
        }
      }
      last_ = m;
      (void)queue_.publish(m);  // a full channel counts the drop (measurements_dropped)
      ++measured_;
      result = Status::Ok;
    }
  }
  // Start the next step here.
  started_ = true;
  start_pose_ = pose;
  start_wheels_ = wheels_end;
  start_wheels_ok_ = wheels_ok;
  cmd_forward_m_ = 0.0;
  cmd_yaw_rad_ = 0.0;
  if (command_since_ns_ < pose.stamp_ns) command_since_ns_ = pose.stamp_ns;
  imu_pitch_sum_ = imu_roll_sum_ = 0.0;
  imu_count_ = 0;
  return result;
}

}  // namespace slipnav
