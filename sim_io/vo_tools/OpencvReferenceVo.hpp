#pragma once
// The reference VO of `slipnav vo-eval`, assembled from stock OpenCV calls only (ground side): per
// frame pair, Shi-Tomasi corners (goodFeaturesToTrack) in the previous left image, pyramidal
// Lucas-Kanade to the previous right image (same-row check → disparity → 3-D points) and to the
// current left image with a forward-backward check, solvePnPRansac (3-point P3P minimal sets) and
// Levenberg-Marquardt refinement on the inliers (solvePnPRefineLM). Frame to frame, no keyframes.
// A failed frame (too few points, RANSAC failure) repeats the previous motion and is counted.
#include <opencv2/core.hpp>

#include "components/vo/MotionEstimator.hpp"
#include "sim_io/vo_tools/VoMetrics.hpp"

namespace slipnav::voeval {

struct ReferenceConfig {
  int max_corners = 300;
  double quality_level = 0.01;
  double min_distance_px = 10;
  int lk_window = 21;
  int lk_levels = 3;
  double forward_backward_px = 1.0;
  int ransac_iterations = 100;
  double ransac_reprojection_px = 2.0;
  double min_depth_m = 1.0;
};

class OpencvReferenceVo {
 public:
  OpencvReferenceVo(const vo::StereoCamera& cam, const ReferenceConfig& config);
  // Returns false on a failed frame (the motion is then the previous one).
  bool step(const cv::Mat& left, const cv::Mat& right);
  const PoseSample& pose() const { return pose_; }  // left camera in the first frame
  int failures() const { return failures_; }

 private:
  vo::StereoCamera cam_;
  ReferenceConfig config_;
  cv::Mat prev_left_, prev_right_;
  cv::Mat k_;
  PoseSample pose_;
  Eigen::Matrix3d r_vel_ = Eigen::Matrix3d::Identity();  // x_cur = R x_prev + t
  Eigen::Vector3d t_vel_ = Eigen::Vector3d::Zero();
  int failures_ = 0;
};

}  // namespace slipnav::voeval
