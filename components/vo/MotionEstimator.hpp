#pragma once
// MotionEstimator: the rigid motion of a rectified stereo camera between a keyframe and the
// current frame from feature correspondences.
//   1. Hypotheses: RANSAC over minimal sets of 3 stereo points (closed-form absolute orientation,
//      Kabsch/Horn, on the keyframe's and the current frame's triangulated points), a fixed number
//      of iterations drawn by a deterministic sampler (xorshift seeded per frame), each scored by
//      the truncated squared reprojection error (MSAC) of every correspondence in the current
//      left and right images.
//   2. Refinement: Gauss-Newton over the inliers on the reprojection error in both directions
//      (keyframe points into the current pair and current points into the keyframe pair), with
//      Huber weights, re-selecting inliers once.
//   3. Uncertainty: the 6x6 covariance sigma^2 (J^T W J)^-1 of the motion (rotation then
//      translation, a left perturbation of T_cur_kf), sigma^2 from the weighted residuals.
// Verdict: too few inliers, degenerate geometry (inliers spread over too little of the image or
// an ill-conditioned normal matrix), or an implausibly large motion are failures, never a pose.
// Inputs: correspondences in fixed arrays (VisualOdometry's tracks). Allocation free: Eigen
// fixed-size types only.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace slipnav::vo {

struct StereoCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline_m = 0;
  std::int32_t width = 0, height = 0;
};

// One feature seen in the keyframe (with stereo) and in the current frame.
struct Correspondence {
  Eigen::Vector3d x_kf = Eigen::Vector3d::Zero();   // keyframe camera frame, metres
  Eigen::Vector3d x_cur = Eigen::Vector3d::Zero();  // current camera frame (valid when cur_stereo)
  float kf_u = 0, kf_v = 0, kf_ur = 0;              // keyframe observation (left u, v; right u)
  float u = 0, v = 0, ur = 0;                       // current observation
  bool cur_stereo = false;
  bool inlier = false;
};

struct MotionConfig {
  std::int32_t ransac_iterations = 150;
  double inlier_px = 2.0;          // reprojection error of an inlier, each image coordinate
  double huber_px = 1.0;
  std::int32_t gn_iterations = 10;
  std::int32_t min_inliers = 12;
  double min_spread = 0.10;        // inliers' bounding box / image area
  double max_condition = 1e9;      // of the normal matrix (rotation and translation scaled alike)
  double max_translation_m = 5.0;  // per estimate (keyframe to current)
  double max_rotation_rad = 0.5;
  std::uint64_t seed = 0x5eed5eedULL;
};

enum class MotionVerdict : std::uint8_t { Ok = 0, TooFewPoints, TooFewInliers, Degenerate, Implausible };
const char* to_string(MotionVerdict v);

struct MotionResult {
  MotionVerdict verdict = MotionVerdict::TooFewPoints;
  Eigen::Matrix3d r_cur_kf = Eigen::Matrix3d::Identity();  // x_cur = R x_kf + t
  Eigen::Vector3d t_cur_kf = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::int32_t inliers = 0;
  double rms_px = 0;
  double spread = 0;
  std::int32_t hypotheses = 0;  // RANSAC iterations run
};

class MotionEstimator {
 public:
  // Sets up a frame's estimate; `prior` (x_cur = R x_kf + t) is the initial guess and is tried as
  // a hypothesis too. frame_index seeds the sampler.
  void begin(const StereoCamera& cam, const MotionConfig& config, Correspondence* corr, std::int32_t n,
             const Eigen::Matrix3d& prior_r, const Eigen::Vector3d& prior_t, std::uint64_t frame_index);
  // Runs up to `iterations` more RANSAC hypotheses; true when all are done.
  bool run_ransac(std::int32_t iterations);
  // Refinement, inliers and verdict (call once RANSAC is done).
  MotionResult finish();
  std::uint32_t hypothesis_cost_units() const;  // per RANSAC iteration
  std::uint32_t refine_cost_units() const;

 private:
  double score(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) const;
  bool sample_hypothesis(Eigen::Matrix3d* r, Eigen::Vector3d* t);
  std::int32_t mark_inliers(const Eigen::Matrix3d& r, const Eigen::Vector3d& t);
  double gauss_newton(Eigen::Matrix3d* r, Eigen::Vector3d* t, Eigen::Matrix<double, 6, 6>* info, double* sq);
  double spread() const;
  std::uint64_t next_random();

  StereoCamera cam_{};
  MotionConfig config_{};
  Correspondence* corr_ = nullptr;
  std::int32_t n_ = 0;
  std::int32_t n_stereo_ = 0;
  std::int32_t done_ = 0;
  std::uint64_t rng_ = 1;
  Eigen::Matrix3d best_r_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d best_t_ = Eigen::Vector3d::Zero();
  double best_score_ = 0;
};

// Left-camera projection helpers (rectified pair, right camera at +baseline along x).
bool project(const StereoCamera& cam, const Eigen::Vector3d& p, double* u, double* v, double* ur);
Eigen::Vector3d triangulate(const StereoCamera& cam, double u, double v, double disparity);

}  // namespace slipnav::vo
