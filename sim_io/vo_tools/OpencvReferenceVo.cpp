#include "sim_io/vo_tools/OpencvReferenceVo.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace slipnav::voeval {

OpencvReferenceVo::OpencvReferenceVo(const vo::StereoCamera& cam, const ReferenceConfig& config)
    : cam_(cam), config_(config) {
  k_ = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
}

bool OpencvReferenceVo::step(const cv::Mat& left, const cv::Mat& right) {
  if (prev_left_.empty()) {
    prev_left_ = left.clone();
    prev_right_ = right.clone();
    return true;
  }
  bool ok = false;
  Eigen::Matrix3d r = r_vel_;
  Eigen::Vector3d t = t_vel_;
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(prev_left_, corners, config_.max_corners, config_.quality_level, config_.min_distance_px);
  const cv::Size win(config_.lk_window, config_.lk_window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<cv::Point2f> in_right, fwd, back;
  std::vector<unsigned char> st_r, st_f, st_b;
  std::vector<float> e;
  if (corners.size() >= 6) {
    cv::calcOpticalFlowPyrLK(prev_left_, prev_right_, corners, in_right, st_r, e, win, config_.lk_levels, crit);
    cv::calcOpticalFlowPyrLK(prev_left_, left, corners, fwd, st_f, e, win, config_.lk_levels, crit);
    cv::calcOpticalFlowPyrLK(left, prev_left_, fwd, back, st_b, e, win, config_.lk_levels, crit);
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    const double max_d = cam_.fx * cam_.baseline_m / config_.min_depth_m;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const double d = corners[i].x - in_right[i].x;
      const cv::Point2f fb = back[i] - corners[i];
      if (!st_r[i] || !st_f[i] || !st_b[i] || std::abs(in_right[i].y - corners[i].y) > 1.0 || d < 0.5 || d > max_d ||
          fb.dot(fb) > config_.forward_backward_px * config_.forward_backward_px) {
        continue;
      }
      const Eigen::Vector3d p = vo::triangulate(cam_, corners[i].x, corners[i].y, d);
      obj.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      img.push_back(fwd[i]);
    }
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    if (obj.size() >= 6 &&
        cv::solvePnPRansac(obj, img, k_, cv::noArray(), rvec, tvec, false, config_.ransac_iterations,
                           static_cast<float>(config_.ransac_reprojection_px), 0.99, inliers, cv::SOLVEPNP_P3P) &&
        inliers.size() >= 6) {
      std::vector<cv::Point3f> obj_in;
      std::vector<cv::Point2f> img_in;
      for (const int i : inliers) {
        obj_in.push_back(obj[static_cast<std::size_t>(i)]);
        img_in.push_back(img[static_cast<std::size_t>(i)]);
      }
      cv::solvePnPRefineLM(obj_in, img_in, k_, cv::noArray(), rvec, tvec);
      cv::Mat rm;
      cv::Rodrigues(rvec, rm);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) r(a, b) = rm.at<double>(a, b);
        t(a) = tvec.at<double>(a);
      }
      ok = r.allFinite() && t.allFinite();
    }
  }
  if (!ok) {
    ++failures_;
    r = r_vel_;
    t = t_vel_;
  }
  r_vel_ = r;
  t_vel_ = t;
  // pose_cur = pose_prev * T_prev_cur, T_prev_cur = (R, t)^-1.
  pose_.t = pose_.r * (-(r.transpose() * t)) + pose_.t;
  pose_.r = pose_.r * r.transpose();
  prev_left_ = left.clone();
  prev_right_ = right.clone();
  return ok;
}

}  // namespace slipnav::voeval
