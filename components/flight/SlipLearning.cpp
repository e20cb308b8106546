#include "components/flight/SlipLearning.hpp"

namespace slipnav {

namespace event_code {
constexpr std::uint16_t kBoundaryDropped = 0x0E11;  // args: stamp_ns (no pose / wheels for it in time)
}

Status SlipLearning::on_init(const InitContext& ctx) {
  const Status s = associator_.init(associator_config_, *ctx.arena);
  if (s != Status::Ok) return s;
  ch_learned_ = add_channel("examples_learned", "count");
  return Status::Ok;
}

void SlipLearning::frame_boundary(std::int64_t stamp_ns) {
  if (boundaries_.full()) {
    ++boundaries_dropped_;
    emit(Severity::Warning, event_code::kBoundaryDropped, boundaries_[0]);
  }
  boundaries_.push(stamp_ns);
}

void SlipLearning::on_step(const CycleContext& ctx) {
  const WheelState& w = wheels_.state();
  if (w.stamp_ns != last_wheel_ns_ && w.stamp_ns > 0) {
    last_wheel_ns_ = w.stamp_ns;
    (void)estimator_.on_wheels(w);  // refusals are counted by the estimator
  }
  const ImuSample& imu = imu_.sample();
  if (imu.valid && imu.stamp_ns != last_imu_ns_) {
    last_imu_ns_ = imu.stamp_ns;
    (void)estimator_.on_imu(imu);
  }
  const DriveCommand& cmd = drive_.command();
  if (cmd.stamp_ns != last_cmd_ns_ && cmd.stamp_ns > 0) {
    last_cmd_ns_ = cmd.stamp_ns;
    (void)estimator_.on_command(cmd);
  }
  // End steps whose boundary the wheel data already brackets (bounded by the ring's size).
  for (std::size_t i = 0; i < kBoundaries && !boundaries_.empty(); ++i) {
    const std::int64_t stamp = boundaries_[0];
    if (stamp > last_wheel_ns_ && ctx.now_ns - stamp < 1000000000LL) break;  // wait for wheel data
    std::int64_t popped = 0;
    (void)boundaries_.pop(popped);
    Pose3 pose;
    if (!poses_.pose_at(stamp, pose)) {
      ++boundaries_dropped_;
      emit(Severity::Warning, event_code::kBoundaryDropped, stamp);
      continue;
    }
    (void)estimator_.on_step_boundary(pose);  // Empty/dropped steps are counted by the estimator
  }
  SlipMeasurement m;
  for (std::size_t i = 0; i < SlipEstimator::kQueue && estimator_.pop_measurement(m); ++i) {
    ++measured_;
    MeasuredStep out;
    out.measurement = m;
    if (associator_.associate(m, out.example) == Status::Ok) {
      out.paired = true;
      ++paired_;
      if (learning_ && model_ != nullptr && model_->learn(out.example) == Status::Ok) {
        out.learned = true;
        ++learned_;
      }
    }
    output_.push(out);
  }
  publish(ch_learned_, static_cast<double>(learned_));
}

}  // namespace slipnav
