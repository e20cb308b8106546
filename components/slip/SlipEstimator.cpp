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
  if (!std::isfinite(imu.pitch_rad) || !std::isfinite(imu.roll_rad) ||
      (!imu_history_.empty() && imu.stamp_ns <= imu_history_.newest().stamp_ns)) {
    bad_input(2, imu.stamp_ns);
    return Status::BadData;
  }
  imu_history_.push(Attitude{imu.stamp_ns, imu.pitch_rad, imu.roll_rad});
  return Status::Ok;
}

void SlipEstimator::commanded_between(std::int64_t from_ns, std::int64_t to_ns, double& forward_m,
                                      double& yaw_rad) const {
  forward_m = yaw_rad = 0.0;
  const std::size_t n = command_history_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const DriveCommand& c = command_history_[i];
    const std::int64_t a = c.stamp_ns > from_ns ? c.stamp_ns : from_ns;
    const std::int64_t next = i + 1 < n ? command_history_[i + 1].stamp_ns : to_ns;
    const std::int64_t b = next < to_ns ? next : to_ns;
    if (b <= a || !c.valid) continue;
    const double dt = static_cast<double>(b - a) * 1e-9;
    forward_m += c.forward_mps * dt;
    yaw_rad += c.yaw_rate_rad_s * dt;
  }
}

bool SlipEstimator::imu_attitude_between(std::int64_t from_ns, std::int64_t to_ns, double& pitch_rad,
                                         double& roll_rad) const {
  double pitch_sum = 0.0, roll_sum = 0.0;
  std::uint32_t count = 0;
  for (std::size_t i = 0; i < imu_history_.size(); ++i) {
    const Attitude& a = imu_history_[i];
    if (a.stamp_ns <= from_ns || a.stamp_ns > to_ns) continue;
    pitch_sum += a.pitch_rad;
    roll_sum += a.roll_rad;
    ++count;
  }
  if (count == 0) return false;
  pitch_rad = pitch_sum / count;
  roll_rad = roll_sum / count;
  return true;
}

Status SlipEstimator::on_command(const DriveCommand& cmd) {
  if (cmd.valid && (!std::isfinite(cmd.forward_mps) || !std::isfinite(cmd.yaw_rate_rad_s))) {
    bad_input(3, cmd.stamp_ns);
    return Status::BadData;
  }
  if (cmd.stamp_ns < last_boundary_ns_ ||
      (!command_history_.empty() && cmd.stamp_ns < command_history_.newest().stamp_ns)) {
    bad_input(3, cmd.stamp_ns);
    return Status::BadData;
  }
  command_history_.push(cmd);
  return Status::Ok;
}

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
    double cmd_forward_m = 0.0, cmd_yaw_rad = 0.0;
    commanded_between(start_pose_.stamp_ns, pose.stamp_ns, cmd_forward_m, cmd_yaw_rad);
    SlipMeasurement m;
    m.start_ns = start_pose_.stamp_ns;
    m.end_ns = pose.stamp_ns;
    m.commanded_forward_m = cmd_forward_m;
    m.x_world_m = pose.t.x();
    m.y_world_m = pose.t.y();
    const double y0 = start_pose_.yaw_rad(), y1 = pose.yaw_rad();
    m.heading_rad = std::atan2(std::sin(y0) + std::sin(y1), std::cos(y0) + std::cos(y1));
    if (!imu_attitude_between(start_pose_.stamp_ns, pose.stamp_ns, m.pitch_rad, m.roll_rad)) {
      pose_attitude(pose, m.pitch_rad, m.roll_rad);
    }
    PlanarMotion predicted;
    if (std::fabs(cmd_forward_m) < config_.min_forward_m) {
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
      const double inv_f = 100.0 / cmd_forward_m;
      m.slip_pct[0] = (predicted.dx_m - actual.dx_m) * inv_f;
      m.slip_pct[1] = (predicted.dy_m - actual.dy_m) * inv_f;
      const double dyaw_err = predicted.dyaw_rad - actual.dyaw_rad;
      if (config_.yaw_normalisation == SlipEstimatorConfig::YawNormalisation::CommandedYaw &&
          std::fabs(cmd_yaw_rad) >= config_.min_yaw_command_rad) {
        m.slip_pct[2] = dyaw_err / cmd_yaw_rad * 100.0;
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
  last_boundary_ns_ = pose.stamp_ns;
  return result;
}

}  // namespace slipnav
