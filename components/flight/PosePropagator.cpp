#include "components/flight/PosePropagator.hpp"

#include <cmath>

#include "components/slip/Kinematics.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {propagator_event::kBadWheels, Severity::Warning, "pose_propagator.bad_wheels", {"stamp_ns"}},
    {propagator_event::kSpanExceeded, Severity::Warning, "pose_propagator.span_exceeded",
     {"source_stamp_ns", "wheel_stamp_ns"}},
    {propagator_event::kShortHistory, Severity::Warning, "pose_propagator.short_history",
     {"source_stamp_ns", "oldest_wheel_ns"}},
};
// A wheel on each side valid: the state can start an interval (the first states, before every
// wheel's frame was heard, cannot; that is start-up, not bad data).
bool both_sides_valid(const RoverModel& rover, const WheelState& w) {
  const int n = rover.wheel_count > 0 && rover.wheel_count <= kMaxWheels ? rover.wheel_count : 0;
  bool left = false, right = false;
  for (int i = 0; i < n; ++i) {
    if (!w.valid[i]) continue;
    if (i < n / 2) left = true;
    else right = true;
  }
  return left && right;
}
}  // namespace

EventTable PosePropagator::event_table() const { return slipnav::event_table(kEvents); }

Status PosePropagator::on_init(const InitContext&) {
  if (!(config_.sigma_per_m >= 0.0) || config_.max_span_ns <= 0 || config_.imu_max_skew_ns < 0) {
    return Status::InvalidArgument;
  }
  ch_sigma_ = add_channel("added_sigma_m", "m");
  ch_path_ = add_channel("propagated_m", "m");
  return Status::Ok;
}

// A new wheel state goes into the history with the IMU's yaw rate beside it (when fresh).
bool PosePropagator::take_wheels() {
  WheelState w;
  if (!wheels_.update(w) || w.stamp_ns <= last_wheel_ns_) return false;
  last_wheel_ns_ = w.stamp_ns;
  Entry e;
  e.wheels = w;
  const ImuSample& imu = imu_.get();
  const std::int64_t skew = imu.stamp_ns > w.stamp_ns ? imu.stamp_ns - w.stamp_ns : w.stamp_ns - imu.stamp_ns;
  e.gyro_ok = config_.use_imu_yaw && imu.valid && std::isfinite(imu.gyro_rad_s[2]) && skew <= config_.imu_max_skew_ns;
  e.gyro_z_rad_s = e.gyro_ok ? imu.gyro_rad_s[2] : 0.0;
  history_.push(e);
  return true;
}

// The propagated pose restarts at the source pose and replays the wheel states after its stamp.
// A source pose newer than every wheel state waits (anchored_ false) for the next one.
void PosePropagator::reset_to_source() {
  const Pose3& src = source_.latest();
  if (src.stamp_ns != source_stamp_ns_) {
    ++resets_;
    pose_ = src;
    source_stamp_ns_ = src.stamp_ns;
    have_pose_ = true;
    added_sigma_m_ = 0.0;
    path_m_ = 0.0;
    span_active_ = false;
    anchored_ = false;
  }
  const std::size_t n = history_.size();
  if (n == 0 || history_.newest().wheels.stamp_ns < src.stamp_ns) return;
  // First remembered state at or after the source stamp (bounded by kHistory).
  std::size_t i = 0;
  while (i < n && history_[i].wheels.stamp_ns < src.stamp_ns) ++i;
  if (history_[i].wheels.stamp_ns == src.stamp_ns) {
    last_ = history_[i];
    ++i;
  } else if (i == 0) {
    // The source pose is older than the history: the motion before the oldest state is lost.
    emit(propagator_event::kShortHistory, src.stamp_ns, history_[0].wheels.stamp_ns);
    last_ = history_[0];
    ++i;
  } else {
    last_ = history_[i];
    last_.wheels = interpolate_wheels(history_[i - 1].wheels, history_[i].wheels, src.stamp_ns);
  }
  anchored_ = true;
  for (; i < n; ++i) advance(last_, history_[i]);
}

// One wheel-state interval: the wheels' travel along the chord of the turn, the turn from the
// IMU's yaw rate when it is fresh (else the wheels'), in the pose's attitude (about world z).
void PosePropagator::advance(const Entry& from, const Entry& to) {
  const Entry next = to;  // `from` may alias last_
  if (next.wheels.stamp_ns - source_stamp_ns_ > config_.max_span_ns) {
    if (!span_active_) emit(propagator_event::kSpanExceeded, source_stamp_ns_, next.wheels.stamp_ns);
    span_active_ = true;
    last_ = next;
    return;
  }
  PlanarMotion m;
  if (predict_wheel_motion(config_.rover, from.wheels, next.wheels, true, m) != Status::Ok) {
    if (steps_ == 0 && !both_sides_valid(config_.rover, from.wheels)) {
      last_ = next;  // start-up: not every wheel heard yet
      return;
    }
    ++bad_wheels_;
    if (!bad_active_) emit(propagator_event::kBadWheels, next.wheels.stamp_ns);
    bad_active_ = true;
    last_ = next;
    return;  // held: the stamp does not advance, so the pose goes stale for its readers
  }
  bad_active_ = false;
  double dyaw = m.dyaw_rad;
  if (next.gyro_ok) {
    dyaw = next.gyro_z_rad_s * static_cast<double>(next.wheels.stamp_ns - from.wheels.stamp_ns) * 1e-9;
    ++steps_imu_;
  }
  const double travel = std::copysign(std::hypot(m.dx_m, m.dy_m), m.dx_m);
  const Eigen::Vector3d chord(travel * std::cos(0.5 * dyaw), travel * std::sin(0.5 * dyaw), 0.0);
  pose_.t += pose_.q * chord;
  pose_.q = (Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()) * pose_.q).normalized();
  pose_.stamp_ns = next.wheels.stamp_ns;
  path_m_ += std::fabs(travel);
  added_sigma_m_ = config_.sigma_per_m * path_m_;
  ++steps_;
  last_ = next;
}

void PosePropagator::on_step(const CycleContext&) {
  const bool new_wheels = take_wheels();
  if (source_.has_pose() && (source_.latest().stamp_ns != source_stamp_ns_ || (!anchored_ && new_wheels))) {
    reset_to_source();
  } else if (new_wheels && anchored_) {
    advance(last_, history_.newest());
  }
  if (have_pose_ && pose_.stamp_ns != pose_topic_.stamp_ns()) pose_topic_.publish(pose_, pose_.stamp_ns);
  publish(ch_sigma_, added_sigma_m_);
  publish(ch_path_, path_m_);
}

}  // namespace slipnav
