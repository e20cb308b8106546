// StereoPipeline: rectify -> match -> reproject, sliced. See StereoPipeline.hpp.
#include "components/stereo/StereoPipeline.hpp"

namespace slipnav {

std::size_t StereoPipeline::arena_bytes(const StereoPipelineConfig& config, std::int32_t width, std::int32_t height) {
  SgmConfig sgm = config.sgm;
  sgm.max_width = width;
  sgm.max_height = height;
  sgm.max_disparities = config.num_disparities;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  return SgmMatcher::arena_bytes(sgm) + Rectifier::arena_bytes(width, height) + 2 * (n + 64) +
         (n * sizeof(float) + 64) + config.reproject.capacity * sizeof(StereoPoint) + 64;
}

Status StereoPipeline::init(InitArena& arena, const StereoPipelineConfig& config, const StereoCalibration* cal) {
  if (initialized_) return Status::AlreadyInitialized;
  config_ = config;
  if (cal != nullptr) {
    const Status s = rectifier_.init(arena, *cal, config.rectify_alpha);
    if (!ok(s)) return s;
    camera_ = rectifier_.camera();
    baseline_m_ = rectifier_.baseline_m();
    rectify_ = true;
  } else {
    camera_ = config.camera;
    baseline_m_ = config.baseline_m;
    rectify_ = false;
  }
  if (camera_.width <= 0 || camera_.height <= 0) return Status::InvalidArgument;
  SgmConfig sgm = config.sgm;
  sgm.max_width = camera_.width;
  sgm.max_height = camera_.height;
  sgm.max_disparities = config.num_disparities;
  Status s = matcher_.init(arena, sgm);
  if (!ok(s)) return s;
  s = reprojector_.init(arena, config.reproject);
  if (!ok(s)) return s;
  s = reprojector_.set_geometry(camera_, baseline_m_, config.camera_to_rover);
  if (!ok(s)) return s;
  const std::size_t n = static_cast<std::size_t>(camera_.width) * static_cast<std::size_t>(camera_.height);
  for (int c = 0; c < 2; ++c) {
    rect_[c].data = arena.take<std::uint8_t>(n);
    rect_[c].width = camera_.width;
    rect_[c].height = camera_.height;
    rect_[c].stride = camera_.width;
    rect_[c].channels = 1;
    if (rect_[c].data == nullptr) return Status::CapacityExceeded;
  }
  disparity_.data = arena.take<float>(n);
  disparity_.width = camera_.width;
  disparity_.height = camera_.height;
  disparity_.stride_floats = camera_.width;
  if (disparity_.data == nullptr) return Status::CapacityExceeded;
  initialized_ = true;
  return Status::Ok;
}

Status StereoPipeline::begin(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3]) {
  if (!initialized_) return Status::NotInitialized;
  const std::int32_t w = rectify_ ? rectifier_.source_width() : camera_.width;
  const std::int32_t h = rectify_ ? rectifier_.source_height() : camera_.height;
  if (!left.valid() || !right.valid() || left.channels != 1 || right.channels != 1 || left.width != w ||
      left.height != h || right.width != w || right.height != h || gravity_dir_rover == nullptr) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  const Status g = reprojector_.begin_frame(gravity_dir_rover);
  if (!ok(g)) {
    ++rejected_;
    return g;
  }
  if (busy()) ++abandoned_;
  in_[0] = left;
  in_[1] = right;
  row_ = 0;
  if (rectify_) {
    stage_ = Stage::Rectify;
  } else {
    const Status s = matcher_.begin(left, right, config_.num_disparities, disparity_);
    if (!ok(s)) {
      ++rejected_;
      stage_ = Stage::Idle;
      return s;
    }
    stage_ = Stage::Match;
  }
  return Status::Ok;
}

bool StereoPipeline::run_slice(WorkBudget& budget) {
  const std::int32_t h = camera_.height;
  if (stage_ == Stage::Rectify) {
    while (row_ < h) {
      if (!budget.take(1)) return false;
      // The arguments were validated at begin(): these cannot fail.
      if (!ok(rectifier_.rectify_rows(0, in_[0], rect_[0], row_, row_ + 1)) ||
          !ok(rectifier_.rectify_rows(1, in_[1], rect_[1], row_, row_ + 1))) {
        stage_ = Stage::Idle;
        ++rejected_;
        return true;
      }
      ++row_;
    }
    if (!ok(matcher_.begin(rect_[0], rect_[1], config_.num_disparities, disparity_))) {
      stage_ = Stage::Idle;
      ++rejected_;
      return true;
    }
    stage_ = Stage::Match;
  }
  if (stage_ == Stage::Match) {
    if (!matcher_.run_slice(budget)) return false;
    stage_ = Stage::Reproject;
    row_ = 0;
  }
  if (stage_ == Stage::Reproject) {
    const std::int32_t step = config_.reproject.stride;
    while (row_ < h) {
      if (!budget.take(1)) return false;
      const std::int32_t end = row_ + step < h ? row_ + step : h;
      if (!ok(reprojector_.reproject_rows(disparity_, row_, end))) {
        stage_ = Stage::Idle;
        ++rejected_;
        return true;
      }
      row_ = end;
    }
    stage_ = Stage::Idle;
    ++frames_;
  }
  return true;
}

Status StereoPipeline::process(ConstImageU8 left, ConstImageU8 right, const double gravity_dir_rover[3]) {
  const Status s = begin(left, right, gravity_dir_rover);
  if (!ok(s)) return s;
  WorkBudget unlimited(0);
  while (!run_slice(unlimited)) {
  }
  return Status::Ok;
}

}  // namespace slipnav
