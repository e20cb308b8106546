#pragma once
// Reprojector: disparity -> 3-D points in the rectified left camera frame -> rover frame (camera
// extrinsics) -> levelled with the IMU's gravity direction, so z is up (the heading is kept: the
// levelled frame is the rover frame rotated by roll and pitch only).
// Inputs: disparity (ImageF32, pixels, < 0 = none), rectified pinhole camera, baseline, pose of the
//   rectified left camera in the rover frame, gravity direction in the rover frame.
// Outputs: fixed-capacity StereoPoint buffer (x, y, z, range in metres; pixel u, v), rows sampled
//   every `stride` pixels. Points beyond the capacity are dropped and counted.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "components/interfaces/Pose.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct StereoPoint {
  float x_m = 0, y_m = 0, z_m = 0;  // levelled rover frame: x forward, y left, z up
  float range_m = 0;                // distance from the camera
  std::uint16_t u = 0, v = 0;       // pixel in the rectified left image
};

struct ReprojectConfig {
  std::size_t capacity = 40000;    // points per frame
  std::int32_t stride = 2;         // sample every stride-th pixel and row
  float min_disparity_px = 0.5f;   // smaller disparities are too far to trust
  float max_range_m = 40.0f;
};

class Reprojector {
 public:
  Reprojector() = default;
  Reprojector(const Reprojector&) = delete;
  Reprojector& operator=(const Reprojector&) = delete;

  Status init(InitArena& arena, const ReprojectConfig& config);
  // camera_to_rover maps points of the rectified left camera frame (x right, y down, z forward)
  // into the rover frame. InvalidArgument on a non-positive focal length or baseline.
  Status set_geometry(const PinholeCamera& camera, double baseline_m, const Pose3& camera_to_rover);
  // Starts a frame: clears the points and sets the levelling rotation from the gravity direction
  // measured in the rover frame (any length; (0, 0, -1) when level). BadData on a zero or
  // non-finite vector (then the previous levelling is kept and the call is counted).
  Status begin_frame(const double gravity_dir_rover[3]);
  // Reprojects rows [row_begin, row_end) of the disparity (only rows on the stride grid).
  Status reproject_rows(const ImageF32& disparity, std::int32_t row_begin, std::int32_t row_end);

  const StereoPoint* points() const { return points_; }
  std::size_t size() const { return count_; }
  std::size_t capacity() const { return config_.capacity; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t rejected_calls() const { return rejected_; }
  // Camera frame -> levelled rover frame (rotation and translation used for the current frame).
  const Eigen::Matrix3d& rotation() const { return rot_; }
  const Eigen::Vector3d& translation() const { return trans_; }

 private:
  ReprojectConfig config_{};
  StereoPoint* points_ = nullptr;
  std::size_t count_ = 0;
  std::uint64_t dropped_ = 0, rejected_ = 0;
  PinholeCamera camera_{};
  double baseline_m_ = 0;
  Pose3 cam_to_rover_{};
  Eigen::Matrix3d level_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d trans_ = Eigen::Vector3d::Zero();
  bool geometry_ = false;
};

}  // namespace slipnav
