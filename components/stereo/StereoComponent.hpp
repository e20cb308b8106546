#pragma once
// StereoComponent: the StereoPipeline as a flight component (5 Hz perception group or faster,
// sliced). The owner submits a frame (non-owning views into ImageRing slots that stay valid until
// the frame completes, plus the IMU gravity direction in the rover frame); each step() spends the
// member's work budget on it; when a frame completes, points() hold its levelled rover-frame
// points until the next frame completes (poll frame_ready()/take_frame()).
// Telemetry: stereo.frames, stereo.points, stereo.rejected, stereo.abandoned, stereo.density.
// Events: kStereoBadFrame (a rejected submission: status), kStereoFrameAbandoned (a frame replaced
// before it finished).
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/stereo/StereoPipeline.hpp"

namespace slipnav {

namespace event_code {
constexpr std::uint16_t kStereoBadFrame = 0x0C01;        // args: status, width, height
constexpr std::uint16_t kStereoFrameAbandoned = 0x0C02;  // args: frames abandoned so far
}  // namespace event_code

class StereoComponent final : public Component {
 public:
  // cal == nullptr: input already rectified (config.camera, config.baseline_m).
  StereoComponent(const StereoPipelineConfig& config, const StereoCalibration* cal)
      : Component("stereo"), config_(config), has_cal_(cal != nullptr) {
    if (cal != nullptr) cal_ = *cal;
  }
  std::size_t object_bytes() const override { return sizeof(*this); }

  // Starts a new frame (replacing one in progress, counted). The views must stay valid until the
  // frame completes. Bad input: Status returned, counted, event raised; the last points stay.
  Status submit(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3], std::int64_t stamp_ns);
  bool busy() const { return pipeline_.busy(); }
  // True once after each completed frame.
  bool take_frame() {
    const bool r = ready_;
    ready_ = false;
    return r;
  }
  const Reprojector& points() const { return pipeline_.points(); }
  ImageF32 disparity() const { return pipeline_.disparity(); }
  ConstImageU8 rectified_left() const { return pipeline_.rectified_left(); }
  std::int64_t frame_stamp_ns() const { return done_stamp_ns_; }
  const StereoPipeline& pipeline() const { return pipeline_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  StereoPipelineConfig config_;
  StereoCalibration cal_{};
  bool has_cal_ = false;
  StereoPipeline pipeline_;
  bool ready_ = false;
  std::int64_t stamp_ns_ = 0, done_stamp_ns_ = -1;
  ChannelId ch_frames_ = kInvalidChannel, ch_points_ = kInvalidChannel, ch_rejected_ = kInvalidChannel;
  ChannelId ch_abandoned_ = kInvalidChannel, ch_density_ = kInvalidChannel;
};

}  // namespace slipnav
