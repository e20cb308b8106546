#include "components/vo/VisualOdometry.hpp"

#include <cmath>

namespace slipnav::vo {

namespace {

// Grey-level statistics of an image on a 4x4 subsample (enough to tell black, saturated, flat).
void image_stats(const ConstImageU8& im, double* mean, double* std_dev) {
  double s = 0, s2 = 0;
  std::uint64_t n = 0;
  for (std::int32_t y = 0; y < im.height; y += 4) {
    const std::uint8_t* r = im.row(y);
    for (std::int32_t x = 0; x < im.width; x += 4) {
      s += r[x];
      s2 += static_cast<double>(r[x]) * r[x];
      ++n;
    }
  }
  *mean = n > 0 ? s / static_cast<double>(n) : 0.0;
  const double var = n > 0 ? s2 / static_cast<double>(n) - (*mean) * (*mean) : 0.0;
  *std_dev = var > 0 ? std::sqrt(var) : 0.0;
}

// FNV-1a over every pixel: a repeated frame (a stuck camera, a re-sent buffer) hashes alike; two
// real frames never do (sensor noise).
std::uint64_t image_hash(const ConstImageU8& im) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::int32_t y = 0; y < im.height; ++y) {
    const std::uint8_t* r = im.row(y);
    for (std::int32_t x = 0; x < im.width; ++x) {
      h ^= r[x];
      h *= 1099511628211ULL;
    }
  }
  return h;
}

}  // namespace

const char* to_string(Reject r) {
  switch (r) {
    case Reject::None: return "none";
    case Reject::SizeMismatch: return "size_mismatch";
    case Reject::OutOfOrder: return "out_of_order";
    case Reject::MissingRight: return "missing_right";
    case Reject::Black: return "black";
    case Reject::Saturated: return "saturated";
    case Reject::NoTexture: return "no_texture";
    case Reject::Repeated: return "repeated";
    case Reject::Busy: return "busy";
  }
  return "?";
}

Status VisualOdometry::init(InitArena& arena, const VoConfig& config) {
  if (initialized_) return Status::AlreadyInitialized;
  config_ = config;
  StereoCamera& cam = config_.camera;
  if (!(cam.fx > 0) || !(cam.fy > 0) || !(cam.baseline_m > 0) || cam.width < 64 || cam.height < 48 ||
      config_.max_features < config_.motion.min_inliers || !(config_.min_depth_m > 0)) {
    return Status::InvalidArgument;
  }
  if (config_.pyramid_levels <= 0) {
    int levels = 1;
    for (std::int32_t w = cam.width; w >= 160 && levels < kMaxLevels; w /= 2) ++levels;
    // A wide, short image (e.g. 2056x120) would give a top level under the pyramid's 8 rows: fewer
    // levels instead of refusing the camera.
    while (levels > 1 && (cam.height >> (levels - 1)) < 8) --levels;
    config_.pyramid_levels = levels;
  }
  if (config_.corners.cell_px <= 0) config_.corners.cell_px = cam.width / 10;
  const std::int32_t cells = ((cam.width + config_.corners.cell_px - 1) / config_.corners.cell_px) *
                             ((cam.height + config_.corners.cell_px - 1) / config_.corners.cell_px);
  std::int32_t per_cell = (config_.max_features + cells - 1) / cells;
  config_.corners.per_cell = per_cell > CornerDetector::kCandidates ? CornerDetector::kCandidates : per_cell;
  if (config_.stereo.max_disparity <= 0) {
    const double d = cam.fx * cam.baseline_m / config_.min_depth_m;
    const double cap = cam.width / 4.0;
    config_.stereo.max_disparity = static_cast<std::int32_t>(std::ceil(d < cap ? d : cap));
  }
  if (!pyr_[0].init(arena, cam.width, cam.height, config_.pyramid_levels) ||
      !pyr_[1].init(arena, cam.width, cam.height, config_.pyramid_levels) ||
      !right_.init(arena, cam.width, cam.height, 1) ||
      !detector_.init(arena, cam.width, cam.height, config_.corners) ||
      !coarse_.init(arena, cam.width >> (config_.pyramid_levels - 1), cam.height >> (config_.pyramid_levels - 1),
                    config_.coarse)) {
    return Status::CapacityExceeded;
  }
  const std::size_t n = static_cast<std::size_t>(config_.max_features);
  corr_ = arena.take<Correspondence>(n);
  prev_ = arena.take<Prev>(n);
  corners_ = arena.take<Corner>(n);
  if (corr_ == nullptr || prev_ == nullptr || corners_ == nullptr) return Status::CapacityExceeded;
  initialized_ = true;
  return Status::Ok;
}

Reject VisualOdometry::check_input(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns) {
  const StereoCamera& cam = config_.camera;
  if (left.data == nullptr || left.channels != 1 || left.width != cam.width || left.height != cam.height ||
      !left.valid()) {
    return Reject::SizeMismatch;
  }
  if (right.data == nullptr) return Reject::MissingRight;
  if (right.channels != 1 || right.width != cam.width || right.height != cam.height || !right.valid()) {
    return Reject::SizeMismatch;
  }
  if (have_stamp_ && stamp_ns <= last_stamp_ns_) return Reject::OutOfOrder;
  for (int side = 0; side < 2; ++side) {
    double mean = 0, sd = 0;
    image_stats(side == 0 ? left : right, &mean, &sd);
    if (sd < config_.min_texture_std) {
      if (mean < 16.0) return Reject::Black;
      if (mean > 239.0) return Reject::Saturated;
      return Reject::NoTexture;
    }
  }
  return Reject::None;
}

FrameStatus VisualOdometry::reject(Reject why, std::int64_t stamp_ns) {
  ++counters_.rejected;
  ++counters_.reject_by_kind[static_cast<int>(why)];
  out_ = VoOutput{};
  out_.status = FrameStatus::Rejected;
  out_.reject = why;
  out_.stamp_ns = stamp_ns;
  out_.segment = segment_;
  return out_.status;
}

FrameStatus VisualOdometry::begin(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns) {
  if (!initialized_) return reject(Reject::SizeMismatch, stamp_ns);
  if (busy()) return reject(Reject::Busy, stamp_ns);
  ++counters_.frames;
  const Reject why = check_input(left, right, stamp_ns);
  if (why != Reject::None) return reject(why, stamp_ns);
  const std::uint64_t hash = image_hash(left);
  if (have_prev_ && hash == last_hash_) return reject(Reject::Repeated, stamp_ns);
  last_hash_ = hash;
  last_stamp_ns_ = stamp_ns;
  have_stamp_ = true;
  cur_ ^= 1;
  if (!pyr_[cur_].set_base(left) || !right_.set_base(right)) return reject(Reject::SizeMismatch, stamp_ns);
  ++frame_index_;
  out_ = VoOutput{};
  out_.stamp_ns = stamp_ns;
  stage_ = Stage::Pyramid;
  pyr_level_ = 1;
  pyr_row_ = 0;
  // The input checks read every pixel (~8 instructions each), charged with the first slice.
  pending_units_ = static_cast<std::uint32_t>(static_cast<std::uint64_t>(left.width) * left.height * 8u / 1000u);
  return FrameStatus::Ok;
}

bool VisualOdometry::spend(WorkBudget& budget, std::uint32_t units) {
  if (budget.take(units)) {
    counters_.units += units;
    return true;
  }
  // An item larger than a whole cycle's budget runs alone in a fresh cycle, charged in full.
  if (budget.used() == 0) {
    counters_.units += units;
    budget.charge(units);
    return true;
  }
  return false;
}

bool VisualOdometry::slice_pyramid(WorkBudget& budget) {
  const std::int32_t w = config_.camera.width;
  const std::uint32_t row_units = static_cast<std::uint32_t>(w) * 6u / 1000u + 1u;
  // Bounded: at most levels x height rows.
  while (pyr_level_ < pyr_[cur_].levels()) {
    const std::int32_t rows = pyr_[cur_].level(pyr_level_).height;
    if (pyr_row_ >= rows) {
      ++pyr_level_;
      pyr_row_ = 0;
      continue;
    }
    if (!spend(budget, row_units)) return false;
    const std::int32_t chunk = 8;
    pyr_[cur_].build_rows(pyr_level_, pyr_row_, pyr_row_ + chunk);
    pyr_row_ += chunk;
  }
  return true;
}

void VisualOdometry::predict_guess(const Correspondence& c, float* gx, float* gy) const {
  double u = 0, v = 0, ur = 0;
  const Eigen::Vector3d p = r_pred_ * c.x_kf + t_pred_;
  const double w = config_.camera.width, h = config_.camera.height;
  if (project(config_.camera, p, &u, &v, &ur) && u >= 0 && v >= 0 && u < w && v < h) {
    *gx = static_cast<float>(u);
    *gy = static_cast<float>(v);
  }
}

void VisualOdometry::charge(WorkBudget& budget, std::uint32_t units) {
  counters_.units += units;
  budget.charge(units);
}

bool VisualOdometry::track_checked(WorkBudget& budget, std::uint32_t prepaid, float u, float v, float gx, float gy,
                                   float* x, float* y) {
  const Pyramid& prev = pyr_[cur_ ^ 1];
  const Pyramid& cur = pyr_[cur_];
  std::int32_t iterations = 0;
  int calls = 1;
  float bx = 0, by = 0;
  bool ok = track_lk(prev, cur, u, v, gx, gy, config_.lk, x, y, &iterations);
  if (ok) {
    ++calls;
    ok = track_lk(cur, prev, *x, *y, u, v, config_.lk, &bx, &by, &iterations) &&
         (bx - u) * (bx - u) + (by - v) * (by - v) <= config_.forward_backward_px * config_.forward_backward_px;
  }
  const std::uint32_t run = lk_run_cost_units(calls, prev.levels(), iterations, config_.lk);
  if (run > prepaid) charge(budget, run - prepaid);
  return ok;
}

bool VisualOdometry::slice_track(WorkBudget& budget) {
  const std::uint32_t units = 2u * lk_cost_units(pyr_[cur_].levels(), config_.lk);
  for (; next_ < n_; ++next_) {
    if (!spend(budget, units)) return false;
    Correspondence& c = corr_[next_];
    Prev& p = prev_[next_];
    float gx = p.u, gy = p.v, x = 0, y = 0;
    predict_guess(c, &gx, &gy);
    c.cur_stereo = false;
    c.inlier = track_checked(budget, units, p.u, p.v, gx, gy, &x, &y);
    // The motion changed (a turn reversing): the constant-velocity guess can be further off than
    // the pyramid reaches, so a lost track is tried once more from where the point was.
    if (!c.inlier && std::fabs(gx - p.u) + std::fabs(gy - p.v) > 2.0f) {
      c.inlier = track_checked(budget, 0, p.u, p.v, p.u, p.v, &x, &y);
    }
    c.u = x;
    c.v = y;
  }
  return true;
}

bool VisualOdometry::needs_recovery() const {
  if (n_ < config_.motion.min_inliers) return false;
  std::int32_t kept = 0;
  for (std::int32_t i = 0; i < n_; ++i) kept += corr_[i].inlier ? 1 : 0;
  return static_cast<double>(kept) < config_.recover_below_fraction * n_;
}

bool VisualOdometry::slice_shift(WorkBudget& budget) {
  const int top = pyr_[cur_].levels() - 1;
  const ConstImageU8 from = pyr_[cur_ ^ 1].level(top), to = pyr_[cur_].level(top);
  if (!spend(budget, coarse_.cost_units(from.width, from.height))) return false;
  ++counters_.coarse_searches;
  float dx = 0, dy = 0;
  if (!coarse_.estimate(from, to, &dx, &dy)) {
    dx = 0;
    dy = 0;
  }
  const auto scale = static_cast<float>(1 << top);
  shift_u_ = dx * scale;
  shift_v_ = dy * scale;
  return true;
}

bool VisualOdometry::slice_retrack(WorkBudget& budget) {
  const std::uint32_t units = 2u * lk_cost_units(pyr_[cur_].levels(), config_.lk);
  const float w = static_cast<float>(config_.camera.width), h = static_cast<float>(config_.camera.height);
  for (; next_ < n_; ++next_) {
    Correspondence& c = corr_[next_];
    if (c.inlier) continue;
    const Prev& p = prev_[next_];
    const float gx = p.u + shift_u_, gy = p.v + shift_v_;
    if (gx < 0 || gy < 0 || gx >= w || gy >= h) continue;  // turned out of view
    if (!spend(budget, units)) return false;
    float x = 0, y = 0;
    c.inlier = track_checked(budget, units, p.u, p.v, gx, gy, &x, &y);
    if (c.inlier) {
      c.u = x;
      c.v = y;
    }
  }
  return true;
}

bool VisualOdometry::slice_stereo(WorkBudget& budget) {
  const std::uint32_t units = stereo_cost_units(config_.stereo);
  const ConstImageU8 l = pyr_[cur_].level(0), r = right_.level(0);
  for (; next_ < n_; ++next_) {
    Correspondence& c = corr_[next_];
    if (!c.inlier) continue;  // lost in tracking
    if (!spend(budget, units)) return false;
    float d = 0;
    c.cur_stereo = match_stereo(l, r, c.u, c.v, config_.stereo, &d);
    if (c.cur_stereo) {
      c.ur = c.u - d;
      c.x_cur = triangulate(config_.camera, c.u, c.v, d);
    }
  }
  return true;
}

void VisualOdometry::compact() {
  std::int32_t k = 0;
  for (std::int32_t i = 0; i < n_; ++i) {
    if (!corr_[i].inlier) continue;
    corr_[k] = corr_[i];
    prev_[k] = prev_[i];
    ++k;
  }
  n_ = k;
}

void VisualOdometry::start_motion() {
  estimator_.begin(config_.camera, config_.motion, corr_, n_, r_pred_, t_pred_, frame_index_);
}

void VisualOdometry::fail(MotionVerdict why) {
  ++counters_.failures;
  ++counters_.fail_by_verdict[static_cast<int>(why)];
  ++counters_.resets;
  ++segment_;
  // The chain (inside the engine only) continues with the last frame-to-frame motion.
  const Eigen::Matrix3d r_prev_world = r_cur_kf_ * r_world_kf_.transpose();
  const Eigen::Vector3d t_world_prev = r_world_kf_ * (-(r_cur_kf_.transpose() * t_cur_kf_)) + t_world_kf_;
  const Eigen::Matrix3d r_world_prev = r_prev_world.transpose();
  r_world_kf_ = r_world_prev * r_vel_.transpose();
  t_world_kf_ = r_world_prev * (-(r_vel_.transpose() * t_vel_)) + t_world_prev;
  r_cur_kf_.setIdentity();
  t_cur_kf_.setZero();
  have_keyframe_ = false;
  n_ = 0;
  out_.verdict = why;
}

void VisualOdometry::finish_motion() {
  motion_ = estimator_.finish();
  out_.tracked = n_;
  out_.inliers = motion_.inliers;
  out_.rms_px = motion_.rms_px;
  if (motion_.verdict != MotionVerdict::Ok) {
    fail(motion_.verdict);
    return;
  }
  // Frame-to-frame motion for the next prediction: T_cur_prev = T_cur_kf * T_prev_kf^-1.
  r_vel_ = motion_.r_cur_kf * r_cur_kf_.transpose();
  t_vel_ = motion_.t_cur_kf - r_vel_ * t_cur_kf_;
  r_cur_kf_ = motion_.r_cur_kf;
  t_cur_kf_ = motion_.t_cur_kf;
  out_.covariance = motion_.covariance;
  std::int32_t k = 0;  // outliers are bad tracks: dropped
  for (std::int32_t i = 0; i < n_; ++i) {
    if (!corr_[i].inlier) continue;
    corr_[k] = corr_[i];
    prev_[k] = Prev{corr_[i].u, corr_[i].v};
    ++k;
  }
  n_ = k;
}

void VisualOdometry::make_keyframe() {
  // World pose of the current frame becomes the keyframe's.
  const Eigen::Matrix3d r_world_cur = r_world_kf_ * r_cur_kf_.transpose();
  t_world_kf_ = r_world_kf_ * (-(r_cur_kf_.transpose() * t_cur_kf_)) + t_world_kf_;
  r_world_kf_ = r_world_cur;
  r_cur_kf_.setIdentity();
  t_cur_kf_.setZero();
  std::int32_t k = 0;  // tracks with a stereo point now carry over
  for (std::int32_t i = 0; i < n_; ++i) {
    Correspondence c = corr_[i];
    if (!c.cur_stereo) continue;
    c.kf_u = c.u;
    c.kf_v = c.v;
    c.kf_ur = c.ur;
    c.x_kf = c.x_cur;
    corr_[k] = c;
    prev_[k] = Prev{c.u, c.v};
    ++k;
  }
  n_ = k;
  ++counters_.keyframes;
  out_.keyframe = true;
  (void)detector_.begin(pyr_[cur_].level(0));
  for (std::int32_t i = 0; i < n_; ++i) detector_.occupy(corr_[i].u, corr_[i].v);
  stage_ = Stage::Detect;
}

std::uint32_t VisualOdometry::select_units() const {
  return static_cast<std::uint32_t>(config_.camera.width) * static_cast<std::uint32_t>(config_.camera.height) * 10u /
         1000u;
}

bool VisualOdometry::slice_detect(WorkBudget& budget) {
  const std::uint32_t units = detector_.row_cost_units() * 8u;
  for (int guard = 0; guard < 100000 && !detector_.rows_done(); ++guard) {
    if (!spend(budget, units)) return false;
    if (detector_.run_rows(8)) break;
  }
  if (!spend(budget, select_units())) return false;  // the selection: its own item
  n_corners_ = detector_.select(corners_, config_.max_features - n_);
  relaxed_ = false;
  next_ = 0;
  return true;
}

// Returns false when the budget is spent before the relaxed selection could run (call again).
bool VisualOdometry::relax_detection(WorkBudget& budget, bool* relaxed) {
  *relaxed = false;
  if (relaxed_ || n_ >= config_.min_keyframe_features || n_ >= config_.max_features) return true;
  if (!spend(budget, select_units())) return false;
  relaxed_ = true;
  *relaxed = true;
  ++counters_.relaxed_detections;
  n_corners_ = detector_.select(corners_, config_.max_features - n_, true);
  next_ = 0;
  return true;
}

bool VisualOdometry::slice_detect_stereo(WorkBudget& budget) {
  const std::uint32_t units = stereo_cost_units(config_.stereo);
  const ConstImageU8 l = pyr_[cur_].level(0), r = right_.level(0);
  for (; next_ < n_corners_ && n_ < config_.max_features; ++next_) {
    if (!spend(budget, units)) return false;
    const Corner& k = corners_[next_];
    float d = 0;
    if (!match_stereo(l, r, k.x, k.y, config_.stereo, &d)) continue;
    Correspondence c;
    c.kf_u = c.u = k.x;
    c.kf_v = c.v = k.y;
    c.kf_ur = c.ur = k.x - d;
    c.x_kf = c.x_cur = triangulate(config_.camera, k.x, k.y, d);
    c.cur_stereo = true;
    corr_[n_] = c;
    prev_[n_] = Prev{k.x, k.y};
    ++n_;
  }
  return true;
}

void VisualOdometry::complete(FrameStatus status) {
  out_.status = status;
  out_.segment = segment_;
  out_.features = n_;
  const Eigen::Matrix3d r_world_cur = r_world_kf_ * r_cur_kf_.transpose();
  out_.r_world_cam = r_world_cur;
  out_.t_world_cam = r_world_kf_ * (-(r_cur_kf_.transpose() * t_cur_kf_)) + t_world_kf_;
  if (status == FrameStatus::Ok || status == FrameStatus::FirstFrame) ++counters_.poses;
  have_prev_ = true;
  stage_ = Stage::Idle;
}

// The end of DetectStereo: the detected corners become the keyframe; the frame completes (first
// frame of a segment, failed, or tracked).
void VisualOdometry::end_detection() {
  kf_features_ = n_;
  const bool was_tracking = have_keyframe_;
  have_keyframe_ = n_ >= config_.motion.min_inliers;
  if (!was_tracking) {
    // Start of a segment (first frame, after a failure or a textureless frame).
    if (!have_keyframe_) {
      if (out_.verdict == MotionVerdict::Ok) {
        out_.verdict = MotionVerdict::TooFewPoints;
        ++counters_.failures;
        ++counters_.fail_by_verdict[static_cast<int>(MotionVerdict::TooFewPoints)];
      }
      n_ = 0;
      complete(FrameStatus::Failed);
      return;
    }
    if (out_.verdict == MotionVerdict::Ok) {
      ++counters_.keyframes;
      out_.keyframe = true;
      complete(FrameStatus::FirstFrame);
    } else {
      ++counters_.keyframes;
      out_.keyframe = true;
      complete(FrameStatus::Failed);
    }
    return;
  }
  complete(FrameStatus::Ok);
}

bool VisualOdometry::run_slice(WorkBudget& budget) {
  if (pending_units_ > 0 && stage_ != Stage::Idle) {  // begin()'s input checks, with the first slice
    charge(budget, pending_units_);
    pending_units_ = 0;
  }
  // Bounded: each pass moves to a later stage or returns.
  for (int pass = 0; pass < 16 && stage_ != Stage::Idle; ++pass) {
    switch (stage_) {
      case Stage::Pyramid:
        if (!slice_pyramid(budget)) return false;
        next_ = 0;
        if (have_keyframe_ && have_prev_) {
          // Prediction: the last frame-to-frame motion applied to the previous estimate.
          r_pred_ = r_vel_ * r_cur_kf_;
          t_pred_ = r_vel_ * t_cur_kf_ + t_vel_;
          stage_ = Stage::Track;
        } else {
          (void)detector_.begin(pyr_[cur_].level(0));
          n_ = 0;
          stage_ = Stage::Detect;
        }
        break;
      case Stage::Track:
        if (!slice_track(budget)) return false;
        next_ = 0;
        stage_ = needs_recovery() ? Stage::Shift : Stage::Stereo;
        break;
      case Stage::Shift:
        if (!slice_shift(budget)) return false;
        next_ = 0;
        stage_ = Stage::Retrack;
        break;
      case Stage::Retrack:
        if (!slice_retrack(budget)) return false;
        next_ = 0;
        stage_ = Stage::Stereo;
        break;
      case Stage::Stereo:
        if (!slice_stereo(budget)) return false;
        compact();
        start_motion();
        stage_ = Stage::Ransac;
        break;
      case Stage::Ransac: {
        const std::uint32_t per = estimator_.hypothesis_cost_units();
        const std::int32_t chunk = 10;
        bool done = false;
        for (int guard = 0; guard < 10000 && !done; ++guard) {
          if (!spend(budget, per * static_cast<std::uint32_t>(chunk))) return false;
          done = estimator_.run_ransac(chunk);
        }
        stage_ = Stage::Refine;
        break;
      }
      case Stage::Refine: {
        if (!spend(budget, estimator_.refine_cost_units())) return false;
        finish_motion();
        if (motion_.verdict != MotionVerdict::Ok) {
          // A new keyframe on this frame (the next frame tracks from it); no pose now.
          (void)detector_.begin(pyr_[cur_].level(0));
          stage_ = Stage::Detect;
          break;
        }
        if (n_ < 3 * config_.motion.min_inliers ||
            static_cast<double>(n_) < config_.keyframe_keep_fraction * kf_features_) {
          make_keyframe();
          break;
        }
        complete(FrameStatus::Ok);
        return true;
      }
      case Stage::Detect:
        if (!slice_detect(budget)) return false;
        stage_ = Stage::DetectStereo;
        break;
      case Stage::DetectStereo: {
        if (!slice_detect_stereo(budget)) return false;
        bool relaxed = false;
        if (!relax_detection(budget, &relaxed)) return false;
        if (relaxed) break;  // too few corners: the weaker ones too, then stereo again
        end_detection();
        return true;
      }
      case Stage::Idle:
        return true;
    }
  }
  return stage_ == Stage::Idle;
}

const VoOutput& VisualOdometry::process(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns) {
  if (begin(left, right, stamp_ns) == FrameStatus::Rejected) return out_;
  WorkBudget unlimited(0);
  // Bounded: an unlimited budget finishes the frame in one slice.
  for (int i = 0; i < 4 && !run_slice(unlimited); ++i) {
  }
  return out_;
}

}  // namespace slipnav::vo
