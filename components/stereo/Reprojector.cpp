// Reprojector: disparity to levelled rover-frame points. See Reprojector.hpp.
#include "components/stereo/Reprojector.hpp"

#include <cmath>

namespace slipnav {

Status Reprojector::init(InitArena& arena, const ReprojectConfig& config) {
  if (points_ != nullptr) return Status::AlreadyInitialized;
  if (config.capacity == 0 || config.stride < 1 || config.stride > 64 || !(config.min_disparity_px > 0.0f) ||
      !(config.max_range_m > 0.0f)) {
    return Status::InvalidArgument;
  }
  config_ = config;
  points_ = arena.take<StereoPoint>(config.capacity);
  return points_ == nullptr ? Status::CapacityExceeded : Status::Ok;
}

Status Reprojector::set_geometry(const PinholeCamera& camera, double baseline_m, const Pose3& camera_to_rover) {
  if (!(camera.fx > 0) || !(camera.fy > 0) || !(baseline_m > 0) || camera.width <= 0 || camera.height <= 0 ||
      camera.width > 65535 || camera.height > 65535) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  camera_ = camera;
  baseline_m_ = baseline_m;
  cam_to_rover_ = camera_to_rover;
  geometry_ = true;
  rot_ = level_ * cam_to_rover_.q.toRotationMatrix();
  trans_ = level_ * cam_to_rover_.t;
  return Status::Ok;
}

Status Reprojector::begin_frame(const double gravity_dir_rover[3]) {
  count_ = 0;
  const Eigen::Vector3d g(gravity_dir_rover[0], gravity_dir_rover[1], gravity_dir_rover[2]);
  const double n = g.norm();
  if (!std::isfinite(n) || n < 1e-6) {
    ++rejected_;
    return Status::BadData;
  }
  // The smallest rotation taking the measured "down" onto -z: roll and pitch, no heading change.
  const Eigen::Vector3d a = g / n, b = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = a.cross(b);
  const double s = axis.norm(), c = a.dot(b);
  if (s < 1e-12) {
    // Level (identity) or upside down (half a turn about x).
    level_ = c > 0 ? Eigen::Matrix3d::Identity()
                   : Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  } else {
    level_ = Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
  }
  rot_ = level_ * cam_to_rover_.q.toRotationMatrix();
  trans_ = level_ * cam_to_rover_.t;
  return Status::Ok;
}

Status Reprojector::reproject_rows(const ImageF32& disparity, std::int32_t row_begin, std::int32_t row_end) {
  if (!geometry_ || points_ == nullptr || disparity.data == nullptr || disparity.width != camera_.width ||
      disparity.height != camera_.height || row_begin < 0 || row_end > disparity.height || row_begin > row_end) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  const std::int32_t stride = config_.stride;
  const double fb = camera_.fx * baseline_m_;
  const double inv_fx = 1.0 / camera_.fx, inv_fy = 1.0 / camera_.fy;
  const float min_d = config_.min_disparity_px, max_r = config_.max_range_m;
  std::int32_t y = (row_begin + stride - 1) / stride * stride;
  for (; y < row_end; y += stride) {
    const float* d = disparity.row(y);
    for (std::int32_t x = 0; x < disparity.width; x += stride) {
      const float dv = d[x];
      if (!(dv >= min_d)) continue;  // also NaN
      const double z = fb / dv;
      const Eigen::Vector3d pc((x - camera_.cx) * z * inv_fx, (y - camera_.cy) * z * inv_fy, z);
      const double range = pc.norm();
      if (range > max_r) continue;
      if (count_ >= config_.capacity) {
        ++dropped_;
        continue;
      }
      Eigen::Vector3d pr;
      pr.noalias() = rot_ * pc;
      pr += trans_;
      StereoPoint& p = points_[count_++];
      p.x_m = static_cast<float>(pr.x());
      p.y_m = static_cast<float>(pr.y());
      p.z_m = static_cast<float>(pr.z());
      p.range_m = static_cast<float>(range);
      p.u = static_cast<std::uint16_t>(x);
      p.v = static_cast<std::uint16_t>(y);
    }
  }
  return Status::Ok;
}

}  // namespace slipnav
