#pragma once
// StereoPipeline: one stereo frame as a SlicedJob — rectify (our remap) -> SgmMatcher ->
// Reprojector — over buffers taken from the InitArena at init. Nothing is allocated per frame.
// Inputs: raw left/right grey images (or already rectified ones when no calibration is given) and
//   the gravity direction in the rover frame. Outputs: disparity image, levelled rover-frame
//   StereoPoints (points()), and the rectified left image (for the patch cutter).
// Work units per slice: 1 per rectified row pair, SgmMatcher::units_per_row() per matched row,
//   1 per reprojected row. run_slice() returns true when the frame is done.
// Usage from a 5 Hz component: if (!job.busy() && new frame) job.begin(l, r, g); then each cycle
//   job.run_slice(*ctx.budget); when it returns true hand points() to the elevation map.
#include <cstdint>

#include "components/framework/Scheduler.hpp"
#include "components/stereo/Rectifier.hpp"
#include "components/stereo/Reprojector.hpp"
#include "components/stereo/SgmMatcher.hpp"

namespace slipnav {

struct StereoPipelineConfig {
  SgmConfig sgm{};                 // max_width/max_height are overwritten with the image size
  ReprojectConfig reproject{};
  std::int32_t num_disparities = 48;
  Pose3 camera_to_rover{};         // rectified left camera -> rover frame
  double rectify_alpha = 0.0;
  // Used only without a calibration (input already rectified):
  PinholeCamera camera{};
  double baseline_m = 0.0;
};

class StereoPipeline final : public SlicedJob {
 public:
  enum class Stage : std::uint8_t { Idle, Rectify, Match, Reproject };

  // cal != nullptr: rectify raw images of the calibration's size. cal == nullptr: the inputs are
  // rectified already, of config.camera's size, with config.baseline_m.
  Status init(InitArena& arena, const StereoPipelineConfig& config, const StereoCalibration* cal);
  static std::size_t arena_bytes(const StereoPipelineConfig& config, std::int32_t width, std::int32_t height);

  // Starts a frame (the images must stay valid until the frame is done). BadData / InvalidArgument
  // on bad input (counted); a frame in progress is abandoned and counted.
  Status begin(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3]);
  bool run_slice(WorkBudget& budget) override;
  Status process(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3]);

  bool busy() const { return stage_ != Stage::Idle; }
  Stage stage() const { return stage_; }
  const Reprojector& points() const { return reprojector_; }
  ImageF32 disparity() const { return disparity_; }
  ConstImageU8 rectified_left() const { return rect_[0]; }
  ConstImageU8 rectified_right() const { return rect_[1]; }
  const PinholeCamera& camera() const { return camera_; }
  double baseline_m() const { return baseline_m_; }
  std::uint64_t frames_completed() const { return frames_; }
  std::uint64_t frames_rejected() const { return rejected_; }
  std::uint64_t frames_abandoned() const { return abandoned_; }
  const SgmMatcher& matcher() const { return matcher_; }

 private:
  StereoPipelineConfig config_{};
  Rectifier rectifier_;
  SgmMatcher matcher_;
  Reprojector reprojector_;
  bool rectify_ = false;
  bool initialized_ = false;
  ImageU8 rect_[2]{};
  ImageF32 disparity_{};
  ConstImageU8 in_[2]{};
  PinholeCamera camera_{};
  double baseline_m_ = 0.0;
  Stage stage_ = Stage::Idle;
  std::int32_t row_ = 0;
  std::uint64_t frames_ = 0, rejected_ = 0, abandoned_ = 0;
};

}  // namespace slipnav
