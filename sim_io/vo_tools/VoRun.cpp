#include "sim_io/vo_tools/VoRun.hpp"

#include <chrono>
#include <opencv2/imgcodecs.hpp>

#include "sim_io/vo_tools/OpencvReferenceVo.hpp"

namespace slipnav::voeval {

vo::VoConfig default_vo_config(const vo::StereoCamera& cam) {
  vo::VoConfig cfg;
  cfg.camera = cam;
  return cfg;
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

PoseSample sample_of(const vo::VoOutput& o, double t_s) {
  PoseSample p;
  p.t_s = t_s;
  p.r = o.r_world_cam;
  p.t = o.t_world_cam;
  return p;
}

}  // namespace

bool run_both(VoDataset& ds, VoRunResult* ours, VoRunResult* ref, std::string* err) {
  const std::size_t n = ds.left.size();
  std::vector<cv::Mat> left(n), right(n);
  for (std::size_t i = 0; i < n; ++i) {
    left[i] = cv::imread(ds.left[i], cv::IMREAD_GRAYSCALE);
    right[i] = cv::imread(ds.right[i], cv::IMREAD_GRAYSCALE);
    if (left[i].empty() || right[i].empty() || left[i].size() != right[i].size() ||
        left[i].size() != left[0].size()) {
      *err = "cannot read (or sizes differ) " + ds.left[i];
      return false;
    }
  }
  ds.camera.width = left[0].cols;
  ds.camera.height = left[0].rows;
  const vo::VoConfig cfg = default_vo_config(ds.camera);
  InitArena arena;
  vo::VisualOdometry vo;
  if (!arena.reserve(256u << 20) || vo.init(arena, cfg) != Status::Ok) {
    *err = "visual odometry refused the camera configuration";
    return false;
  }
  arena.seal();
  OpencvReferenceVo reference(ds.camera, ReferenceConfig{});
  double t_ours = 0, t_ref = 0, inliers = 0;
  PoseSample last;
  for (std::size_t i = 0; i < n; ++i) {
    const ConstImageU8 l(left[i].data, left[i].cols, left[i].rows, static_cast<std::int32_t>(left[i].step), 1);
    const ConstImageU8 r(right[i].data, right[i].cols, right[i].rows, static_cast<std::int32_t>(right[i].step), 1);
    auto t0 = std::chrono::steady_clock::now();
    const vo::VoOutput& o = vo.process(l, r, ds.stamp_ns[i]);
    t_ours += ms_since(t0);
    // Frames without a measured pose keep the engine's bridged chain (counted as failures).
    if (o.status != vo::FrameStatus::Rejected) last = sample_of(o, ds.truth[i].t_s);
    if (i > 0 && o.status != vo::FrameStatus::Ok) ++ours->failures;
    VoFrameRecord rec;
    rec.status = o.status;
    rec.verdict = o.verdict;
    rec.reject = o.reject;
    rec.tracked = o.tracked;
    rec.inliers = o.inliers;
    rec.features = o.features;
    rec.keyframe = o.keyframe;
    rec.coarse_searches = vo.counters().coarse_searches;
    rec.relaxed_detections = vo.counters().relaxed_detections;
    ours->frames.push_back(rec);
    inliers += o.inliers;
    last.t_s = ds.truth[i].t_s;
    ours->poses.push_back(last);
    t0 = std::chrono::steady_clock::now();
    (void)reference.step(left[i], right[i]);
    t_ref += ms_since(t0);
    PoseSample p = reference.pose();
    p.t_s = ds.truth[i].t_s;
    ref->poses.push_back(p);
  }
  ours->ms_per_frame = t_ours / static_cast<double>(n);
  ref->ms_per_frame = t_ref / static_cast<double>(n);
  ref->failures = reference.failures();
  ours->counters = vo.counters();
  ours->rejected = vo.counters().rejected;
  ours->keyframes = vo.counters().keyframes;
  ours->mean_inliers = inliers / static_cast<double>(n > 1 ? n - 1 : 1);
  ours->units_per_frame = static_cast<double>(vo.counters().units) / static_cast<double>(n);
  return true;
}

}  // namespace slipnav::voeval
