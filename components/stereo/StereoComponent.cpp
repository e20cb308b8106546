// StereoComponent: the sliced stereo pipeline as a component. See StereoComponent.hpp.
#include "components/stereo/StereoComponent.hpp"

namespace slipnav {

Status StereoComponent::on_init(const InitContext& ctx) {
  if (ctx.arena == nullptr) return Status::InvalidArgument;
  const Status s = pipeline_.init(*ctx.arena, config_, has_cal_ ? &cal_ : nullptr);
  if (!ok(s)) return s;
  if (ctx.events != nullptr) {
    (void)ctx.events->name_code(event_code::kStereoBadFrame, "stereo.bad_frame");
    (void)ctx.events->name_code(event_code::kStereoFrameAbandoned, "stereo.frame_abandoned");
  }
  ch_frames_ = add_channel("frames", "count");
  ch_points_ = add_channel("points", "count");
  ch_rejected_ = add_channel("rejected", "count");
  ch_abandoned_ = add_channel("abandoned", "count");
  ch_density_ = add_channel("density", "fraction");
  return Status::Ok;
}

Status StereoComponent::submit(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3],
                               std::int64_t stamp_ns) {
  const std::uint64_t abandoned = pipeline_.frames_abandoned();
  const Status s = pipeline_.begin(left, right, gravity_dir_rover);
  if (!ok(s)) {
    emit(Severity::Warning, event_code::kStereoBadFrame, static_cast<std::int64_t>(s), left.width, left.height);
    publish(ch_rejected_, static_cast<double>(pipeline_.frames_rejected()));
    return s;
  }
  if (pipeline_.frames_abandoned() != abandoned) {
    emit(Severity::Warning, event_code::kStereoFrameAbandoned, static_cast<std::int64_t>(pipeline_.frames_abandoned()));
    publish(ch_abandoned_, static_cast<double>(pipeline_.frames_abandoned()));
  }
  stamp_ns_ = stamp_ns;
  return Status::Ok;
}

void StereoComponent::on_step(const CycleContext& ctx) {
  if (!pipeline_.busy()) return;
  if (!pipeline_.run_slice(*ctx.budget)) return;
  ready_ = true;
  done_stamp_ns_ = stamp_ns_;
  publish(ch_frames_, static_cast<double>(pipeline_.frames_completed()));
  publish(ch_points_, static_cast<double>(pipeline_.points().size()));
  // Density of the disparity on the reprojection grid: points over sampled pixels.
  const ImageF32 d = pipeline_.disparity();
  const std::int32_t st = config_.reproject.stride;
  const double sampled = static_cast<double>((d.width + st - 1) / st) * static_cast<double>((d.height + st - 1) / st);
  publish(ch_density_, sampled > 0 ? static_cast<double>(pipeline_.points().size()) / sampled : 0.0);
}

}  // namespace slipnav
