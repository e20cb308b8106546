#pragma once
// Frames and poses shared by every component.
//   world: fixed, z up (gravity-aligned), x/y horizontal; the map and the planner live here.
//   rover: x forward, y left, z up, origin at the centre of the wheelbase on the ground.
//   camera: OpenCV convention, x right, y down, z forward (optical axis).
// A Pose3 maps points of its child frame into its parent: p_parent = q * p_child + t.
#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>
#include <cstdint>

namespace slipnav {

struct Pose3 {
  std::int64_t stamp_ns = 0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return q * p + t; }
  Pose3 inverse() const {
    Pose3 r;
    r.stamp_ns = stamp_ns;
    r.q = q.conjugate();
    r.t = -(r.q * t);
    return r;
  }
  Pose3 compose(const Pose3& child) const {  // this * child
    Pose3 r;
    r.stamp_ns = child.stamp_ns;
    r.q = q * child.q;
    r.t = q * child.t + t;
    return r;
  }
  // Heading (yaw about world z) of the rover's x axis.
  double yaw_rad() const {
    const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
    return std::atan2(x.y(), x.x());
  }
};

// Pinhole camera (rectified): fx, fy, cx, cy in pixels.
struct PinholeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::int32_t width = 0, height = 0;
};

}  // namespace slipnav
