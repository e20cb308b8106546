#include "components/flight/PerceptionStage.hpp"

#include <cmath>

#include "components/interfaces/GreyCopy.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {perception_event::kPairDropped, Severity::Warning, "perception.pair_dropped", {"stamp_ns"}},
    {perception_event::kDegradedLevel, Severity::Warning, "perception.degraded_level", {"stamp_ns"}},
    {perception_event::kFrameFailed, Severity::Warning, "perception.frame_failed", {"stamp_ns", "status"}},
};
}  // namespace

EventTable PerceptionStage::event_table() const { return slipnav::event_table(kEvents); }

Status PerceptionStage::on_init(const InitContext& ctx) {
  if (config_.width <= 0 || config_.height <= 0) return Status::InvalidArgument;
  const Status s = stereo_.init(*ctx.arena, config_.stereo, config_.calibration);
  if (s != Status::Ok) return s;
  const std::size_t pixels = static_cast<std::size_t>(config_.width) * static_cast<std::size_t>(config_.height);
  grey_[0] = ctx.arena->take<std::uint8_t>(pixels);
  grey_[1] = ctx.arena->take<std::uint8_t>(pixels);
  points_capacity_ = config_.stereo.reproject.capacity;
  points_buf_ = ctx.arena->take<MapPoint>(points_capacity_);
  const std::size_t cells = static_cast<std::size_t>(config_.width + 1) * static_cast<std::size_t>(config_.height + 1);
  integral_ = ctx.arena->take<std::uint32_t>(cells);
  integral_sq_ = ctx.arena->take<std::uint64_t>(cells);
  if (grey_[0] == nullptr || grey_[1] == nullptr || points_buf_ == nullptr || integral_ == nullptr ||
      integral_sq_ == nullptr) {
    return Status::CapacityExceeded;
  }
  ch_frames_ = add_channel("frames", "count");
  ch_points_ = add_channel("points", "count");
  return Status::Ok;
}

void PerceptionStage::collect_announcements() {
  ImageHandle h;
  // Bounded by the ring's announcement queue.
  for (std::size_t i = 0; i < ImageRing::kQueueDepth && ring_.poll(h); ++i) {
    ImageMeta meta;
    if (ring_.meta(h, meta) != Status::Ok) continue;
    if (meta.camera_id == 0) {
      pending_left_ = h;
      pending_left_stamp_ = meta.stamp_ns;
    } else if (meta.camera_id == 1 && pending_left_.valid() && meta.stamp_ns == pending_left_stamp_) {
      if (next_.ready) {
        ++dropped_;
        emit(Severity::Warning, perception_event::kPairDropped, next_.stamp_ns);
      }
      next_.left = pending_left_;
      next_.right = h;
      next_.stamp_ns = meta.stamp_ns;
      next_.ready = true;
      pending_left_ = ImageHandle{};
    }
  }
}

bool PerceptionStage::to_grey(const ImageView& view, std::uint8_t* dst) {
  const ConstImageU8& im = view.image;
  if (im.width != config_.width || im.height != config_.height) return false;
  return grey_copy(im, dst);
}

bool PerceptionStage::start_frame(const Pair& pair) {
  ImageView left, right;
  if (ring_.pin(pair.left, left) != Status::Ok) return false;
  if (ring_.pin(pair.right, right) != Status::Ok) {
    ring_.unpin(pair.left);
    return false;
  }
  const bool ok_l = to_grey(left, grey_[0]);
  const bool ok_r = to_grey(right, grey_[1]);
  current_meta_ = *left.meta;
  ring_.unpin(pair.right);
  ring_.unpin(pair.left);
  if (!ok_l || !ok_r) return false;

  // Gravity in the rover frame: the IMU's when valid, else from the pose's attitude (degraded).
  double gravity[3] = {0.0, 0.0, -1.0};
  const ImuSample& imu = imu_.get();
  if (imu.valid) {
    for (int i = 0; i < 3; ++i) gravity[i] = imu.gravity_dir[i];
  } else {
    const Eigen::Vector3d g = current_meta_.rover_pose.q.conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
    for (int i = 0; i < 3; ++i) gravity[i] = g[i];
    ++degraded_;
    emit(Severity::Warning, perception_event::kDegradedLevel, pair.stamp_ns);
  }
  const ConstImageU8 l(grey_[0], config_.width, config_.height, config_.width, 1);
  const ConstImageU8 r(grey_[1], config_.width, config_.height, config_.width, 1);
  const Status s = stereo_.begin(l, r, gravity);
  if (s != Status::Ok) {
    emit(Severity::Warning, perception_event::kFrameFailed, pair.stamp_ns, static_cast<std::int64_t>(s));
    return false;
  }
  current_ = pair;
  ++started_;
  return true;
}

void PerceptionStage::build_texture_integrals() {
  // The texture test reads the image the matcher saw: the rectified left image.
  const ConstImageU8 img = config_.calibration != nullptr
                               ? stereo_.rectified_left()
                               : ConstImageU8(grey_[0], config_.width, config_.height, config_.width, 1);
  if (img.data == nullptr) return;
  const std::int32_t w = config_.width, h = config_.height;
  const std::size_t stride = static_cast<std::size_t>(w) + 1;
  for (std::int32_t x = 0; x <= w; ++x) {
    integral_[x] = 0;
    integral_sq_[x] = 0;
  }
  for (std::int32_t y = 0; y < h; ++y) {
    std::uint32_t row = 0;
    std::uint64_t row_sq = 0;
    const std::uint8_t* src = img.row(y);
    std::uint32_t* out = integral_ + (static_cast<std::size_t>(y) + 1) * stride;
    std::uint64_t* out_sq = integral_sq_ + (static_cast<std::size_t>(y) + 1) * stride;
    const std::uint32_t* above = integral_ + static_cast<std::size_t>(y) * stride;
    const std::uint64_t* above_sq = integral_sq_ + static_cast<std::size_t>(y) * stride;
    out[0] = 0;
    out_sq[0] = 0;
    for (std::int32_t x = 0; x < w; ++x) {
      row += src[x];
      row_sq += static_cast<std::uint64_t>(src[x]) * src[x];
      out[x + 1] = above[x + 1] + row;
      out_sq[x + 1] = above_sq[x + 1] + row_sq;
    }
  }
}

bool PerceptionStage::textured(std::int32_t u, std::int32_t v) const {
  if (config_.min_texture_std <= 0.0f) return true;
  const std::int32_t r = 3;
  const std::int32_t x0 = u - r < 0 ? 0 : u - r, y0 = v - r < 0 ? 0 : v - r;
  const std::int32_t x1 = u + r + 1 > config_.width ? config_.width : u + r + 1;
  const std::int32_t y1 = v + r + 1 > config_.height ? config_.height : v + r + 1;
  const std::size_t stride = static_cast<std::size_t>(config_.width) + 1;
  auto at = [&](const auto* t, std::int32_t x, std::int32_t y) { return t[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)]; };
  const double n = static_cast<double>((x1 - x0) * (y1 - y0));
  const double sum = static_cast<double>(at(integral_, x1, y1)) - at(integral_, x0, y1) - at(integral_, x1, y0) + at(integral_, x0, y0);
  const double sq = static_cast<double>(at(integral_sq_, x1, y1)) - static_cast<double>(at(integral_sq_, x0, y1)) -
                    static_cast<double>(at(integral_sq_, x1, y0)) + static_cast<double>(at(integral_sq_, x0, y0));
  const double var = sq / n - (sum / n) * (sum / n);
  return var >= static_cast<double>(config_.min_texture_std) * config_.min_texture_std;
}

void PerceptionStage::finish_frame() {
  build_texture_integrals();
  const Pose3& rover = current_meta_.rover_pose;
  // The levelled rover frame differs from the world only by the heading and the position.
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(rover.yaw_rad(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Reprojector& pts = stereo_.points();
  const std::size_t available = pts.size() < points_capacity_ ? pts.size() : points_capacity_;
  std::size_t n = 0;
  for (std::size_t i = 0; i < available; ++i) {
    const StereoPoint& p = pts.points()[i];
    if (!textured(p.u, p.v)) {
      ++points_textureless_;
      continue;
    }
    Eigen::Vector3d w;
    w.noalias() = yaw * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
    w += rover.t;
    points_buf_[n].x = static_cast<float>(w.x());
    points_buf_[n].y = static_cast<float>(w.y());
    points_buf_[n].z = static_cast<float>(w.z());
    ++n;
  }
  map_.recentre(rover.t.x(), rover.t.y());
  insert_n_ = n;
  insert_next_ = 0;
  inserting_ = true;
}

void PerceptionStage::insert_slice() {
  WorkBudget points(config_.insert_points_per_tick);
  Status s = Status::Ok;
  const std::size_t before = insert_next_;
  insert_next_ = map_.insert_some(points_buf_, insert_n_, insert_next_, current_meta_.camera_pose.t, points, &s);
  if (clock() != nullptr) {
    clock()->charge_ns(static_cast<std::int64_t>(insert_next_ - before) * config_.insert_ns_per_point);
  }
  if (insert_next_ < insert_n_) return;
  inserting_ = false;
  (void)index_.add_view(current_.left);  // refusals are counted and reported by the index
  points_ += insert_n_;
  ++completed_;
  last_stamp_ns_ = current_.stamp_ns;
  publish(ch_frames_, static_cast<double>(completed_));
  publish(ch_points_, static_cast<double>(insert_n_));
}

void PerceptionStage::on_step(const CycleContext& ctx) {
  collect_announcements();
  if (inserting_) {
    insert_slice();
    return;
  }
  // Bounded: at most two frames started per cycle (a failed start lets the next pair try).
  for (int attempt = 0; attempt < 2 && !busy_ && next_.ready; ++attempt) {
    const Pair pair = next_;
    next_.ready = false;
    busy_ = start_frame(pair);
  }
  if (!busy_) return;
  if (stereo_.run_slice(*ctx.budget)) {
    busy_ = false;
    finish_frame();
  }
}

}  // namespace slipnav
