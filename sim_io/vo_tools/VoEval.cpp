// `slipnav vo-eval`: our stereo visual odometry (components/vo) beside a stock-OpenCV reference VO
// on one stereo sequence with ground truth, in the same run and on the same grey images.
//   slipnav vo-eval --kitti DIR --out OUT     (KITTI odometry layout)
//   slipnav vo-eval --stream DIR --out OUT    (a simulated slipnav stream with truth/)
// Writes OUT/metrics.json, OUT/trajectory.tum (ours), trajectory_opencv_reference.tum,
// trajectory_truth.tum, OUT/trajectory.png (top view of both over the truth) and OUT/frames.csv
// (our VO frame by frame).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include <memory>

#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/report/Plot.hpp"
#include "sim_io/vo_tools/OpencvReferenceVo.hpp"
#include "sim_io/vo_tools/VoDataset.hpp"
#include "sim_io/vo_tools/VoRun.hpp"

namespace slipnav::app {
namespace {

using voeval::PoseSample;

std::string score_json(const voeval::TrajectoryScore& s, double ms, int failures) {
  ground::JsonObject o;
  o.add("translation_error_pct", s.translation_error_pct)
      .add("rotation_error_deg_per_m", s.rotation_error_deg_per_m)
      .add("endpoint_drift_pct", s.endpoint_drift_pct)
      .add("ms_per_frame", ms)
      .add("failures", failures)
      .add("segments", static_cast<std::uint64_t>(s.segments));
  return o.str(0);
}

std::string verdicts_json(const vo::VoCounters& c) {
  ground::JsonObject o;
  for (int v = 1; v < 5; ++v) o.add(vo::to_string(static_cast<vo::MotionVerdict>(v)), c.fail_by_verdict[v]);
  return o.str(0);
}

std::string rejects_json(const vo::VoCounters& c) {
  ground::JsonObject o;
  for (int v = 1; v < 9; ++v) o.add(vo::to_string(static_cast<vo::Reject>(v)), c.reject_by_kind[v]);
  return o.str(0);
}

// Estimates (first camera frame) into the truth's world frame.
std::vector<PoseSample> to_world(const PoseSample& first, const std::vector<PoseSample>& est) {
  std::vector<PoseSample> out(est.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    out[i].t_s = est[i].t_s;
    out[i].r = first.r * est[i].r;
    out[i].t = first.r * est[i].t + first.t;
  }
  return out;
}

report::Series top_series(const std::vector<PoseSample>& p, bool xz, const char* label, int colour) {
  report::Series s;
  s.label = label;
  s.colour = report::palette(colour);
  for (const PoseSample& q : p) {
    s.x.push_back(q.t.x());
    s.y.push_back(xz ? q.t.z() : q.t.y());
  }
  return s;
}

bool write_figure(const std::string& path, const voeval::VoDataset& ds, const std::vector<report::Series>& series) {
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  for (const report::Series& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::fmin(x0, s.x[i]);
      x1 = std::fmax(x1, s.x[i]);
      y0 = std::fmin(y0, s.y[i]);
      y1 = std::fmax(y1, s.y[i]);
    }
  }
  const double span = 1.1 * std::fmax(std::fmax(x1 - x0, y1 - y0), 1.0);
  report::PlotSpec spec;
  spec.title = "Visual odometry, top view: " + ds.name;
  spec.x_label = "x (m)";
  spec.y_label = ds.top_view_xz ? "z, forward (m)" : "y (m)";
  spec.width = 760;
  spec.height = 760;
  spec.fixed_x = spec.fixed_y = true;
  spec.x_min = 0.5 * (x0 + x1) - 0.5 * span;
  spec.x_max = spec.x_min + span;
  spec.y_min = 0.5 * (y0 + y1) - 0.5 * span;
  spec.y_max = spec.y_min + span;
  return report::write_plot(path, spec, series);
}

const char* status_name(vo::FrameStatus s) {
  switch (s) {
    case vo::FrameStatus::Ok: return "ok";
    case vo::FrameStatus::FirstFrame: return "first_frame";
    case vo::FrameStatus::Failed: return "failed";
    case vo::FrameStatus::Rejected: return "rejected";
  }
  return "?";
}

// frames.csv: our VO frame by frame (status, why, how many tracks) beside the frame-to-frame
// translation of our estimate and of the truth, so a failure or a bad frame can be found.
bool write_frames(const std::string& path, const voeval::VoRunResult& ours, const std::vector<PoseSample>& est,
                  const std::vector<PoseSample>& truth) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "frame,t_s,status,verdict,reject,tracked,inliers,features,keyframe,coarse_searches,"
                  "relaxed_detections,step_m,true_step_m,step_error_m\n");
  for (std::size_t i = 0; i < ours.frames.size() && i < est.size() && i < truth.size(); ++i) {
    const voeval::VoFrameRecord& r = ours.frames[i];
    double step = 0, true_step = 0, err = 0;
    if (i > 0) {
      const Eigen::Vector3d d_est = est[i - 1].r.transpose() * (est[i].t - est[i - 1].t);
      const Eigen::Vector3d d_true = truth[i - 1].r.transpose() * (truth[i].t - truth[i - 1].t);
      step = d_est.norm();
      true_step = d_true.norm();
      err = (d_est - d_true).norm();
    }
    std::fprintf(f, "%zu,%.3f,%s,%s,%s,%d,%d,%d,%d,%llu,%llu,%.4f,%.4f,%.4f\n", i, truth[i].t_s,
                 status_name(r.status), vo::to_string(r.verdict), vo::to_string(r.reject), r.tracked, r.inliers,
                 r.features, r.keyframe ? 1 : 0, static_cast<unsigned long long>(r.coarse_searches),
                 static_cast<unsigned long long>(r.relaxed_detections), step, true_step, err);
  }
  return std::fclose(f) == 0;
}

struct VoEvalOptions {
  std::string kitti, stream, out;
};

int vo_eval(const VoEvalOptions& o) {
  const std::string& kitti = o.kitti;
  const std::string& stream_dir = o.stream;
  const std::string& out = o.out;
  if (kitti.empty() == stream_dir.empty()) {
    std::fprintf(stderr, "vo-eval: give exactly one of --kitti DIR and --stream DIR\n");
    return kExitUsage;
  }
  voeval::VoDataset ds;
  std::string err;
  if (!(kitti.empty() ? voeval::load_stream_dataset(stream_dir, &ds, &err) : voeval::load_kitti(kitti, &ds, &err))) {
    std::fprintf(stderr, "vo-eval: %s\n", err.c_str());
    return 1;
  }
  voeval::VoRunResult ours, ref;
  if (!voeval::run_both(ds, &ours, &ref, &err)) {
    std::fprintf(stderr, "vo-eval: %s\n", err.c_str());
    return 1;
  }
  const std::vector<double> lengths = {10, 20, 30, 40};
  const std::vector<PoseSample> ours_w = to_world(ds.truth.front(), ours.poses);
  const std::vector<PoseSample> ref_w = to_world(ds.truth.front(), ref.poses);
  const voeval::TrajectoryScore s_ours = voeval::score_trajectory(ds.truth, ours_w, lengths);
  const voeval::TrajectoryScore s_ref = voeval::score_trajectory(ds.truth, ref_w, lengths);
  if (!make_dirs(out)) {
    std::fprintf(stderr, "vo-eval: cannot create %s\n", out.c_str());
    return 1;
  }
  const double distance = voeval::path_length_m(ds.truth);
  ground::JsonObject m;
  m.add("dataset", ds.name)
      .add("frames", static_cast<std::uint64_t>(ds.truth.size()))
      .add("distance_m", distance)
      .add("image_width", ds.camera.width)
      .add("image_height", ds.camera.height)
      .add_raw("segment_lengths_m", "[10, 20, 30, 40]")
      .add_raw("slipnav", score_json(s_ours, ours.ms_per_frame, ours.failures))
      .add_raw("opencv_reference", score_json(s_ref, ref.ms_per_frame, ref.failures))
      .add("slipnav_rejected_frames", static_cast<std::uint64_t>(ours.rejected))
      .add("slipnav_keyframes", static_cast<std::uint64_t>(ours.keyframes))
      .add("slipnav_coarse_searches", ours.counters.coarse_searches)
      .add("slipnav_relaxed_detections", ours.counters.relaxed_detections)
      .add_raw("slipnav_failures_by_verdict", verdicts_json(ours.counters))
      .add_raw("slipnav_rejects_by_kind", rejects_json(ours.counters))
      .add("slipnav_mean_inliers", ours.mean_inliers)
      .add("slipnav_work_units_per_frame", ours.units_per_frame)
      .add("time_ratio_slipnav_over_reference", ref.ms_per_frame > 0 ? ours.ms_per_frame / ref.ms_per_frame : 0.0);
  const bool written = m.write(out + "/metrics.json") && voeval::write_tum(out + "/trajectory.tum", ours_w) &&
                       voeval::write_tum(out + "/trajectory_opencv_reference.tum", ref_w) &&
                       voeval::write_tum(out + "/trajectory_truth.tum", ds.truth) &&
                       write_frames(out + "/frames.csv", ours, ours_w, ds.truth);
  const std::vector<report::Series> series = {top_series(ds.truth, ds.top_view_xz, "truth", 7),
                                              top_series(ours_w, ds.top_view_xz, "slipnav", 0),
                                              top_series(ref_w, ds.top_view_xz, "opencv_reference", 1)};
  if (!written || !write_figure(out + "/trajectory.png", ds, series)) {
    std::fprintf(stderr, "vo-eval: cannot write into %s\n", out.c_str());
    return 1;
  }
  std::printf("%zu frames, %.1f m; %zu sub-segments of 10-40 m\n", ds.truth.size(), distance, s_ours.segments);
  std::printf("%-17s %9s %12s %9s %9s %8s\n", "vo", "trans_%", "rot_deg/m", "drift_%", "ms/frame", "failures");
  std::printf("%-17s %9.3f %12.5f %9.3f %9.2f %8d\n", "slipnav", s_ours.translation_error_pct,
              s_ours.rotation_error_deg_per_m, s_ours.endpoint_drift_pct, ours.ms_per_frame, ours.failures);
  std::printf("%-17s %9.3f %12.5f %9.3f %9.2f %8d\n", "opencv_reference", s_ref.translation_error_pct,
              s_ref.rotation_error_deg_per_m, s_ref.endpoint_drift_pct, ref.ms_per_frame, ref.failures);
  return 0;
}

}  // namespace

Job declare_vo_eval(CLI::App& cmd) {
  auto o = std::make_shared<VoEvalOptions>();
  cmd.add_option("--kitti", o->kitti, "KITTI odometry layout: image_0/, image_1/, calib.txt, poses.txt");
  cmd.add_option("--stream", o->stream, "a simulated slipnav stream (truth/ and the true pose.txt)");
  cmd.add_option("--out", o->out, "output directory: metrics.json, trajectory.tum, trajectory.png")->required();
  return [o] { return vo_eval(*o); };
}

}  // namespace slipnav::app
