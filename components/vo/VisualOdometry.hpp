#pragma once
// VisualOdometry: stereo visual odometry over fixed buffers, as a SlicedJob.
// Per frame (rectified grey pair):
//   input checks (size against the calibration, stamp order, a missing right image, black /
//   saturated / textureless and repeated frames: each rejected and counted, no pose) →
//   image pyramid → Lucas-Kanade tracking of the keyframe's features from the previous frame, with
//   a constant-velocity prediction and a forward-backward check (when more than half are lost, as
//   in a sudden fast turn: the whole image's shift by CoarseShift and the lost ones tracked again
//   from there) → same-row stereo match of each
//   tracked feature (SAD + 1-D Lucas-Kanade, sub-pixel) → MotionEstimator (3-point RANSAC with a
//   fixed budget and a deterministic sampler, Gauss-Newton on the reprojection error both ways,
//   covariance) → verdict → keyframe decision: a new keyframe when the inliers fall below
//   keyframe_keep_fraction of the keyframe's features (new Shi-Tomasi corners on a grid fill the
//   cells the surviving tracks leave empty).
// Estimates are always keyframe → current, so while a keyframe lives its errors do not add up.
// Failure (too few inliers, degenerate geometry, no texture, implausible motion): no pose, the
// tracks are dropped, the next usable frame starts a new keyframe and a new `segment`: poses of
// different segments are not connected by the VO (the consumer bridges the gap, e.g. with wheel
// odometry); inside the engine the chain continues with the last constant-velocity motion.
// Frames: camera axes (OpenCV, x right, y down, z forward); "world" is the first keyframe's camera.
// Work: run_slice() spends VoCost units (1 unit = ~1000 instructions, i.e. 1 us on the 1 GIPS model
// core), calibrated against callgrind (timing tests). Allocation free after init().
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "platform/base/InitArena.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/interfaces/Image.hpp"
#include "components/vo/CoarseShift.hpp"
#include "components/vo/CornerDetector.hpp"
#include "components/vo/MotionEstimator.hpp"
#include "components/vo/Pyramid.hpp"

namespace slipnav::vo {

struct VoConfig {
  StereoCamera camera{};             // rectified pair: the images must be exactly this size
  std::int32_t max_features = 300;
  std::int32_t pyramid_levels = 0;   // 0: 1 + floor(log2(width / 80)), at most kMaxLevels, top level >= 8 rows
  CornerConfig corners{};            // cell_px 0 → width / 10
  LkParams lk{};
  StereoMatchParams stereo{};        // max_disparity 0 → the disparity of a point at min_depth_m
  MotionConfig motion{};
  double min_depth_m = 1.0;
  float forward_backward_px = 0.5f;  // tracked back to within this of where it started
  double keyframe_keep_fraction = 0.6;
  float min_texture_std = 4.0f;      // grey-level std of the left image below this: no texture
  // A keyframe with fewer features than this (4 x min_inliers: it survives losing two thirds of its
  // tracks) also takes the corners above CornerConfig::relaxed_gradient.
  std::int32_t min_keyframe_features = 48;
  double recover_below_fraction = 0.5;  // tracked fewer than this of the tracks: coarse shift search
  CoarseShiftConfig coarse{};
};

enum class FrameStatus : std::uint8_t {
  Ok = 0,          // pose estimated
  FirstFrame,      // keyframe established, pose = the segment's origin
  Failed,          // verdict says why; no pose
  Rejected,        // bad input; reject says why; no pose, the state is kept
};

enum class Reject : std::uint8_t { None = 0, SizeMismatch, OutOfOrder, MissingRight, Black, Saturated, NoTexture,
                                   Repeated, Busy };
const char* to_string(Reject r);

struct VoOutput {
  FrameStatus status = FrameStatus::Rejected;
  Reject reject = Reject::None;
  MotionVerdict verdict = MotionVerdict::Ok;
  std::int64_t stamp_ns = 0;
  std::uint32_t segment = 0;            // increments at every reset
  bool keyframe = false;                // this frame became the keyframe
  Eigen::Matrix3d r_world_cam = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_world_cam = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // keyframe → current
  std::int32_t tracked = 0, inliers = 0, features = 0;
  double rms_px = 0;
  bool pose_valid() const { return status == FrameStatus::Ok || status == FrameStatus::FirstFrame; }
};

struct VoCounters {
  std::uint64_t frames = 0, poses = 0, failures = 0, rejected = 0, keyframes = 0, resets = 0;
  std::uint64_t fail_by_verdict[5] = {};
  std::uint64_t reject_by_kind[9] = {};
  std::uint64_t units = 0;  // work units spent
  std::uint64_t coarse_searches = 0;  // frames whose tracking was recovered by the coarse shift
  std::uint64_t relaxed_detections = 0;  // keyframes that also took weak corners (too few strong ones)
};

class VisualOdometry final : public SlicedJob {
 public:
  Status init(InitArena& arena, const VoConfig& config);
  // Starts a frame; Rejected (with the reason in output()) when the input is bad, in which case
  // no slices are needed. right.data == nullptr = the right image was dropped.
  FrameStatus begin(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns);
  bool run_slice(WorkBudget& budget) override;
  bool busy() const { return stage_ != Stage::Idle; }
  // Whole frame at once (ground tools, tests).
  const VoOutput& process(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns);
  const VoOutput& output() const { return out_; }
  const VoCounters& counters() const { return counters_; }
  const VoConfig& config() const { return config_; }
  std::int32_t live_tracks() const { return n_; }

 private:
  enum class Stage : std::uint8_t { Idle, Pyramid, Track, Shift, Retrack, Stereo, Ransac, Refine, Detect, DetectStereo };
  struct Prev {
    float u = 0, v = 0;
  };
  FrameStatus reject(Reject why, std::int64_t stamp_ns);
  Reject check_input(ConstImageU8 left, ConstImageU8 right, std::int64_t stamp_ns);
  bool spend(WorkBudget& budget, std::uint32_t units);
  bool slice_pyramid(WorkBudget& budget);
  bool slice_track(WorkBudget& budget);
  bool needs_recovery() const;
  bool slice_shift(WorkBudget& budget);
  bool slice_retrack(WorkBudget& budget);
  // Work done beyond what was spent for it: charged in full even when it overdraws the budget.
  void charge(WorkBudget& budget, std::uint32_t units);
  // Forward and backward track; the work it ran beyond `prepaid` units is charged.
  bool track_checked(WorkBudget& budget, std::uint32_t prepaid, float u, float v, float gx, float gy, float* x,
                     float* y);
  bool slice_stereo(WorkBudget& budget);
  bool slice_detect(WorkBudget& budget);
  bool slice_detect_stereo(WorkBudget& budget);
  bool relax_detection(WorkBudget& budget, bool* relaxed);
  std::uint32_t select_units() const;
  void compact();
  void start_motion();
  void finish_motion();
  void make_keyframe();
  void fail(MotionVerdict why);
  void predict_guess(const Correspondence& c, float* gx, float* gy) const;
  void complete(FrameStatus status);
  void end_detection();  // run_slice()'s DetectStereo end: keyframe and frame status

  VoConfig config_{};
  bool initialized_ = false;
  Pyramid pyr_[2];        // left pyramids: previous and current (swapped each frame)
  Pyramid right_;         // current right image (level 0 only)
  int cur_ = 0;
  CornerDetector detector_;
  CoarseShift coarse_;
  std::uint32_t pending_units_ = 0;  // work done in begin(), charged with the first slice
  bool relaxed_ = false;              // this keyframe's detection has taken the weak corners too
  float shift_u_ = 0, shift_v_ = 0;  // the coarse shift of this frame, level-0 pixels
  MotionEstimator estimator_;
  Correspondence* corr_ = nullptr;  // the live tracks
  Prev* prev_ = nullptr;
  Corner* corners_ = nullptr;
  std::int32_t n_ = 0, n_corners_ = 0, next_ = 0;
  std::int32_t kf_features_ = 0;
  bool have_keyframe_ = false;
  bool have_prev_ = false;
  std::int64_t last_stamp_ns_ = 0;
  bool have_stamp_ = false;
  std::uint64_t last_hash_ = 0;
  std::uint64_t frame_index_ = 0;
  Stage stage_ = Stage::Idle;
  std::int32_t pyr_level_ = 1, pyr_row_ = 0;
  // Motion: keyframe in world, current relative to keyframe, constant-velocity prediction.
  Eigen::Matrix3d r_world_kf_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_world_kf_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_cur_kf_ = Eigen::Matrix3d::Identity();  // previous frame's estimate until updated
  Eigen::Vector3d t_cur_kf_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_pred_ = Eigen::Matrix3d::Identity();    // this frame's predicted r_cur_kf
  Eigen::Vector3d t_pred_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_vel_ = Eigen::Matrix3d::Identity();     // last frame-to-frame motion
  Eigen::Vector3d t_vel_ = Eigen::Vector3d::Zero();
  MotionResult motion_{};
  VoOutput out_{};
  VoCounters counters_{};
  std::uint32_t segment_ = 0;
};

}  // namespace slipnav::vo
