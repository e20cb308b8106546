#include "sim_io/replay/SimTerrainTraining.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "components/patch_index/MapCellIndex.hpp"
#include "sim_io/replay/Truth.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "sim_io/terrain_tools/TerrainCascadeTraining.hpp"

namespace slipnav::replay {

bool interpolate_pose(const std::vector<Pose3>& poses, std::int64_t stamp, Pose3& out) {
  auto it = std::lower_bound(poses.begin(), poses.end(), stamp,
                             [](const Pose3& p, std::int64_t s) { return p.stamp_ns < s; });
  if (it == poses.end()) return false;
  if (it->stamp_ns == stamp) {
    out = *it;
    return true;
  }
  if (it == poses.begin()) return false;
  const Pose3& b = *it;
  const Pose3& a = *(it - 1);
  const double s = static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  out.stamp_ns = stamp;
  out.t = a.t + s * (b.t - a.t);
  out.q = a.q.slerp(s, b.q);
  return true;
}

bool cut_cell_patch(const cv::Mat& img, const stream::StereoCalibration& cal, const Pose3& cam_from_world,
                    const TruthCell& c, double cell, cv::Mat& out) {
  const double fx = cal.K1[0], fy = cal.K1[4], cx = cal.K1[2], cy = cal.K1[5];
  const double x0 = c.x_m - 0.5 * cell, y0 = c.y_m - 0.5 * cell;
  cv::Point2f quad[4];
  const double xs[4] = {x0, x0 + cell, x0 + cell, x0}, ys[4] = {y0, y0, y0 + cell, y0 + cell};
  for (int k = 0; k < 4; ++k) {
    const double z = c.height_m + c.dzdx * (xs[k] - c.x_m) + c.dzdy * (ys[k] - c.y_m);
    const Eigen::Vector3d pc = cam_from_world.apply(Eigen::Vector3d(xs[k], ys[k], z));
    if (pc.z() < 0.3) return false;
    quad[k] = cv::Point2f(static_cast<float>(fx * pc.x() / pc.z() + cx), static_cast<float>(fy * pc.y() / pc.z() + cy));
    if (!(quad[k].x >= 0 && quad[k].y >= 0 && quad[k].x < img.cols - 1 && quad[k].y < img.rows - 1)) return false;
  }
  double area = 0;
  for (int k = 0; k < 4; ++k) area += quad[k].x * quad[(k + 1) % 4].y - quad[(k + 1) % 4].x * quad[k].y;
  area = std::fabs(area) * 0.5;
  if (area < 16.0) return false;
  // Cut as the onboard index cuts (side = sqrt(footprint), capped at its patch_max_px).
  const int side = std::clamp(static_cast<int>(std::lround(std::sqrt(area))), 8, MapCellIndexConfig{}.patch_max_px);
  const cv::Point2f dst[4] = {{0, static_cast<float>(side)}, {static_cast<float>(side), static_cast<float>(side)},
                              {static_cast<float>(side), 0}, {0, 0}};
  // Quad corners are (x0,y0) (x1,y0) (x1,y1) (x0,y1): near-left, near-right, far-right, far-left
  // for a rover looking along +x; the orientation only needs to be consistent with the index.
  cv::warpPerspective(img, out, cv::getPerspectiveTransform(quad, dst), cv::Size(side, side), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  return true;
}

std::string stream_split_id(const stream::StreamMeta& meta, const std::string& dir) {
  // The cascade's validation split hashes this, so it must not depend on where the stream lies:
  // a path made `slipnav demo --out A` and `--out B` fly different cascades.
  if (!meta.scenario.empty()) return meta.scenario + "/seed" + std::to_string(meta.seed);
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const std::size_t slash = d.find_last_of('/');
  return slash == std::string::npos ? d : d.substr(slash + 1);
}

bool collect_sim_patches(const std::string& dir, const SimPatchOptions& opt, std::vector<std::string>& names,
                         std::vector<terrain_tools::TrainPatch>& out, std::string* err) {
  stream::StreamData data;
  stream::ReadOptions ro;
  if (!stream::read_stream(dir, data, ro) || !data.has_calibration) {
    if (err) *err = dir + ": not a readable stream with calibration";
    return false;
  }
  StreamTruth truth;
  if (!load_truth(dir, truth, err)) return false;
  if (truth.slope_n == 0) {
    if (err) *err = dir + "/truth/slopes.csv: unusable";
    return false;
  }
  if (names.empty()) names = truth.class_names;
  std::vector<int> to_vocab(truth.class_names.size(), -1);
  for (std::size_t t = 0; t < truth.class_names.size(); ++t) {
    for (std::size_t v = 0; v < names.size(); ++v) {
      if (names[v] == truth.class_names[t]) to_vocab[t] = static_cast<int>(v);
    }
  }
  const stream::StereoCalibration& cal = data.calibration;
  const double cell = truth.slope_cell_m;
  const std::string stream_id = stream_split_id(data.meta, dir);
  std::vector<std::vector<terrain_tools::TrainPatch>> per_class(names.size());
  for (std::size_t i = 0; i < data.images.size(); i += static_cast<std::size_t>(std::max(1, opt.image_stride))) {
    const stream::ImageEntry& e = data.images[i];
    Pose3 rover;
    if (!interpolate_pose(data.poses, e.stamp_ns, rover)) continue;
    cv::Mat img;
    try {
      img = cv::imread(dir + "/" + e.left, opt.channels == 3 ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      continue;
    }
    if (img.empty()) continue;
    const Pose3 cam = rover.compose(cal.rover_from_left);
    const Pose3 cam_from_world = cam.inverse();
    for (const TruthCell& c : truth.slopes) {
      const double range = (Eigen::Vector3d(c.x_m, c.y_m, c.height_m) - cam.t).norm();
      if (range < opt.min_range_m || range > opt.max_range_m) continue;
      if (c.cls < 0 || static_cast<std::size_t>(c.cls) >= to_vocab.size() || to_vocab[static_cast<std::size_t>(c.cls)] < 0) continue;
      const double x0 = c.x_m - 0.5 * cell, y0 = c.y_m - 0.5 * cell;
      if (truth.purity(x0, y0, cell, c.cls) < 0.9) continue;
      terrain_tools::TrainPatch p;
      if (!cut_cell_patch(img, cal, cam_from_world, c, cell, p.image)) continue;
      p.class_id = to_vocab[static_cast<std::size_t>(c.cls)];
      p.range_m = static_cast<float>(range);
      p.group = stream_id + "#" + std::to_string(i / 20);  // blocks of 20 frames: the cascade's validation split
      per_class[static_cast<std::size_t>(p.class_id)].push_back(std::move(p));
    }
  }
  for (auto& v : per_class) {
    if (static_cast<int>(v.size()) > opt.max_per_class) {
      // Deterministic thinning: keep evenly spaced patches.
      std::vector<terrain_tools::TrainPatch> kept;
      const double step = static_cast<double>(v.size()) / opt.max_per_class;
      for (int k = 0; k < opt.max_per_class; ++k) kept.push_back(v[static_cast<std::size_t>(k * step)]);
      v.swap(kept);
    }
    for (auto& p : v) out.push_back(std::move(p));
  }
  return true;
}

bool train_sim_terrain(const std::vector<std::string>& streams, const std::string& model_path,
                       const SimPatchOptions& opt, std::string* report, std::string* err) {
  std::vector<std::string> names;
  std::vector<terrain_tools::TrainPatch> patches;
  for (const std::string& s : streams) {
    if (!collect_sim_patches(s, opt, names, patches, err)) return false;
  }
  if (patches.empty()) {
    if (err) *err = "no training patches found in the streams";
    return false;
  }
  std::vector<int> all_counts(names.size(), 0);
  for (const auto& p : patches) ++all_counts[static_cast<std::size_t>(p.class_id)];
  // The model's vocabulary: the classes the training streams actually show (a class never seen
  // cannot be learned; the replay scores its cells as unknown-class).
  std::vector<int> remap(names.size(), -1);
  std::vector<std::string> present;
  std::vector<int> counts;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (all_counts[c] < 20) continue;
    remap[c] = static_cast<int>(present.size());
    present.push_back(names[c]);
    counts.push_back(all_counts[c]);
  }
  std::vector<terrain_tools::TrainPatch> kept;
  for (auto& p : patches) {
    if (remap[static_cast<std::size_t>(p.class_id)] < 0) continue;
    p.class_id = remap[static_cast<std::size_t>(p.class_id)];
    kept.push_back(std::move(p));
  }
  patches.swap(kept);
  names = present;
  if (names.size() < 2) {
    if (err) *err = "fewer than two terrain classes with training patches";
    return false;
  }
  terrain_tools::TrainConfig cfg;
  cfg.class_names = names;
  cfg.features.channels = static_cast<std::uint32_t>(opt.channels);
  cfg.features.normalise = terrain::Normalise::PatchMeanStd;
  cfg.features.lbp = 1;
  cfg.features.grad = 1;
  cfg.features.colour = opt.channels == 3 ? 1 : 0;
  stream::StreamData first;
  if (stream::read_stream(streams.front(), first) && first.has_calibration) {
    cfg.focal_px = static_cast<float>(first.calibration.K1[0]);
  }
  cfg.cell_m = 0.4f;
  terrain_tools::TrainReport tr;
  terrain_tools::CascadeTrainReport cr;
  const std::vector<std::uint8_t> bytes = opt.cascade
                                              ? terrain_tools::train_cascade(patches, cfg, {}, err, &cr)
                                              : terrain_tools::train_from_patches(patches, cfg, err, &tr);
  if (bytes.empty()) return false;
  if (opt.cascade) tr = cr.texton;
  if (!terrain_tools::write_file(model_path, bytes)) {
    if (err) *err = "cannot write " + model_path;
    return false;
  }
  if (report != nullptr) {
    *report = "";
    for (std::size_t c = 0; c < names.size(); ++c) *report += names[c] + ": " + std::to_string(counts[c]) + " patches; ";
    *report += std::to_string(tr.textons) + " textons, " + std::to_string(bytes.size()) + " bytes";
    if (opt.cascade) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "; cascade thresholds %.3f %.3f %.3f, validation accuracy %.1f%% (texton model %.1f%%) at %.0f "
                    "units a patch (texton model %.0f), exits %.2f %.2f %.2f %.2f",
                    static_cast<double>(cr.thresholds[0]), static_cast<double>(cr.thresholds[1]),
                    static_cast<double>(cr.thresholds[2]), 100.0 * cr.cascade_accuracy, 100.0 * cr.stage_accuracy[3],
                    cr.cascade_cost, cr.stage_cost[3], cr.exit_fraction[0], cr.exit_fraction[1], cr.exit_fraction[2],
                    cr.exit_fraction[3]);
      *report += buf;
    }
  }
  return true;
}

}  // namespace slipnav::replay
