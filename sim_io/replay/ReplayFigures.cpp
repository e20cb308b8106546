#include "sim_io/replay/ReplayFigures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_io/report/Plot.hpp"

namespace slipnav::replay {

namespace {

constexpr double kSlipMax = 60.0;  // colour scale top (%)

cv::Scalar class_colour(int c) {
  static const cv::Scalar k[] = {{60, 140, 220}, {40, 200, 240}, {160, 160, 160}, {80, 80, 200},
                                 {60, 180, 60},  {200, 120, 40}, {200, 60, 200},  {120, 60, 20}};
  return k[static_cast<std::size_t>(c) % 8];
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.45, int thick = 1) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(30, 30, 30), thick, cv::LINE_AA);
}

bool write_slip_map(const std::string& path, const FigureInputs& in) {
  // Nearest-range known prediction of each world cell.
  std::map<std::pair<int, int>, const PredictionRecord*> best;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  const double cell = 0.4;
  for (const PredictionRecord& r : *in.records) {
    const int ix = static_cast<int>(std::floor(r.cell_x_m / cell));
    const int iy = static_cast<int>(std::floor(r.cell_y_m / cell));
    auto& slot = best[{ix, iy}];
    if (slot == nullptr || (r.known && (!slot->known || r.range_m < slot->range_m))) slot = &r;
    x0 = std::min(x0, r.cell_x_m);
    x1 = std::max(x1, r.cell_x_m);
    y0 = std::min(y0, r.cell_y_m);
    y1 = std::max(y1, r.cell_y_m);
  }
  for (const Pose3& p : *in.path) {
    x0 = std::min(x0, p.t.x());
    x1 = std::max(x1, p.t.x());
    y0 = std::min(y0, p.t.y());
    y1 = std::max(y1, p.t.y());
  }
  if (x0 > x1) return false;
  x0 -= 1.0, y0 -= 1.0, x1 += 1.0, y1 += 1.0;
  const int ppm = static_cast<int>(std::clamp(700.0 / std::max(x1 - x0, y1 - y0), 10.0, 40.0));
  const int left = 70, top = 50, right = 40, bottom = 110;
  const int W = static_cast<int>((x1 - x0) * ppm), H = static_cast<int>((y1 - y0) * ppm);
  cv::Mat img(H + top + bottom, W + left + right, CV_8UC3, cv::Scalar(255, 255, 255));
  auto P = [&](double x, double y) {
    return cv::Point(left + static_cast<int>((x - x0) * ppm), top + H - static_cast<int>((y - y0) * ppm));
  };
  cv::rectangle(img, P(x0, y1), P(x1, y0), cv::Scalar(235, 235, 235), cv::FILLED);
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);
  for (const auto& kv : best) {
    const PredictionRecord& r = *kv.second;
    const double cx0 = kv.first.first * cell, cy0 = kv.first.second * cell;
    const cv::Point a = P(cx0, cy0 + cell), b = P(cx0 + cell, cy0);
    if (r.known) {
      const int v = static_cast<int>(std::clamp(r.slip_x_pct / kSlipMax, 0.0, 1.0) * 255.0);
      const cv::Vec3b c = lut.at<cv::Vec3b>(0, v);
      cv::rectangle(img, a, b - cv::Point(1, 1), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    } else {
      cv::rectangle(img, a, b - cv::Point(1, 1), cv::Scalar(170, 170, 170), cv::FILLED);
      cv::line(img, a, b, cv::Scalar(120, 120, 120), 1);
    }
  }
  for (std::size_t i = 1; i < in.path->size(); ++i) {
    cv::line(img, P((*in.path)[i - 1].t.x(), (*in.path)[i - 1].t.y()), P((*in.path)[i].t.x(), (*in.path)[i].t.y()),
             cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  }
  if (!in.path->empty()) {
    cv::circle(img, P(in.path->front().t.x(), in.path->front().t.y()), 5, cv::Scalar(0, 160, 0), cv::FILLED);
    cv::circle(img, P(in.path->back().t.x(), in.path->back().t.y()), 5, cv::Scalar(0, 0, 200), cv::FILLED);
  }
  // Axes in metres.
  const double step = (x1 - x0) > 20 ? 5.0 : 2.0;
  for (double x = std::ceil(x0 / step) * step; x <= x1; x += step) {
    cv::line(img, P(x, y0), P(x, y0) + cv::Point(0, 5), cv::Scalar(30, 30, 30), 1);
    char b[16];
    std::snprintf(b, sizeof(b), "%.0f", x);
    text(img, b, P(x, y0) + cv::Point(-8, 20));
  }
  for (double y = std::ceil(y0 / step) * step; y <= y1; y += step) {
    cv::line(img, P(x0, y), P(x0, y) - cv::Point(5, 0), cv::Scalar(30, 30, 30), 1);
    char b[16];
    std::snprintf(b, sizeof(b), "%.0f", y);
    text(img, b, P(x0, y) + cv::Point(-35, 5));
  }
  cv::rectangle(img, P(x0, y1), P(x1, y0), cv::Scalar(30, 30, 30), 1);
  text(img, "Predicted forward slip per 0.4 m cell (nearest range); path green->red", {left, 30},
       0.5, 1);
  text(img, "x (m, world)", {left + W / 2 - 40, top + H + 40}, 0.5);
  text(img, "y (m)", {10, top + H / 2}, 0.5);
  report::draw_colorbar(img, cv::Rect(left, top + H + 65, std::min(300, W), 16), 0.0, kSlipMax, cv::COLORMAP_TURBO,
                        "slip X (%)");
  const int gx = left + std::min(300, W) + 30;
  if (gx + 120 < img.cols) {
    cv::rectangle(img, {gx, top + H + 65}, {gx + 16, top + H + 81}, cv::Scalar(170, 170, 170), cv::FILLED);
    text(img, "unknown (no valid answer)", {gx + 22, top + H + 78});
  }
  return cv::imwrite(path, img);
}

bool write_terrain_overlay(const std::string& path, const FigureInputs& in) {
  FlightSystem& sys = *in.system;
  ImageRing& ring = sys.ring();
  // The newest left image still in the ring.
  ImageHandle best;
  std::int64_t best_stamp = -1;
  // Walk the index's observations for a current left handle with the latest stamp.
  const ElevationMap& map = sys.map();
  for (std::int32_t c = 0; c < map.cell_count(); ++c) {
    const CellObservation* obs = sys.index().observations(c);
    const std::int32_t n = sys.index().observation_count(c);
    for (std::int32_t k = 0; k < n; ++k) {
      if (!ring.current(obs[k].view)) continue;
      ImageMeta meta;
      if (ring.meta(obs[k].view, meta) != Status::Ok || meta.camera_id != 0) continue;
      if (meta.stamp_ns > best_stamp) {
        best_stamp = meta.stamp_ns;
        best = obs[k].view;
      }
    }
  }
  if (!best.valid()) return false;
  ImageView view;
  if (ring.pin(best, view) != Status::Ok) return false;
  cv::Mat src(view.image.height, view.image.width, view.image.channels == 3 ? CV_8UC3 : CV_8UC1,
              const_cast<std::uint8_t*>(view.image.data), static_cast<std::size_t>(view.image.stride));
  cv::Mat img;
  if (src.channels() == 1) {
    cv::cvtColor(src, img, cv::COLOR_GRAY2BGR);
  } else {
    img = src.clone();
  }
  const ImageMeta meta = *view.meta;
  ring.unpin(best);
  cv::Mat overlay = img.clone();
  const Pose3 cam_from_world = meta.camera_pose.inverse();
  int drawn = 0;
  for (std::int32_t c = 0; c < map.cell_count(); ++c) {
    const CellTerrain t = sys.index().cached(c);
    if (t.state != CellTerrainState::Classified || !map.has_height(c)) continue;
    double bx0, by0, bx1, by1;
    map.cell_bounds(c, bx0, by0, bx1, by1);
    const double z = map.cell(c).mean_z;
    const double xs[4] = {bx0, bx1, bx1, bx0}, ys[4] = {by0, by0, by1, by1};
    std::vector<cv::Point> quad;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d pc = cam_from_world.apply(Eigen::Vector3d(xs[k], ys[k], z));
      if (pc.z() < 0.2) break;
      quad.emplace_back(static_cast<int>(meta.camera.fx * pc.x() / pc.z() + meta.camera.cx),
                        static_cast<int>(meta.camera.fy * pc.y() / pc.z() + meta.camera.cy));
    }
    if (quad.size() != 4) continue;
    cv::fillConvexPoly(overlay, quad, class_colour(t.classes.best), cv::LINE_AA);
    ++drawn;
  }
  cv::addWeighted(overlay, 0.45, img, 0.55, 0.0, img);
  const int scale = img.cols < 500 ? 2 : 1;
  cv::Mat big;
  cv::resize(img, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::Mat canvas(big.rows + 40 + 24 * ((in.class_count + 2) / 3), big.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  big.copyTo(canvas(cv::Rect(0, 40, big.cols, big.rows)));
  char title[160];
  std::snprintf(title, sizeof(title), "Terrain classes of %d map cells over the left image at t=%.1f s", drawn,
                static_cast<double>(meta.stamp_ns - in.t0_ns) * 1e-9);
  text(canvas, title, {8, 26}, 0.5);
  for (int c = 0; c < in.class_count; ++c) {
    const cv::Point p(10 + (c % 3) * (canvas.cols / 3), big.rows + 55 + 24 * (c / 3));
    cv::rectangle(canvas, p, p + cv::Point(16, 14), class_colour(c), cv::FILLED);
    text(canvas, in.class_names[static_cast<std::size_t>(c)], p + cv::Point(22, 12));
  }
  return cv::imwrite(path, canvas);
}

bool write_slip_vs_truth(const std::string& path, const FigureInputs& in) {
  report::Series truth_s, measured_s, predicted_s;
  truth_s.label = "true slip (simulator)";
  truth_s.colour = report::palette(6);
  measured_s.label = "measured (wheels vs pose)";
  measured_s.kind = report::Series::Kind::Scatter;
  measured_s.colour = report::palette(0);
  measured_s.thickness = 2;
  predicted_s.label = "predicted from afar (nearest range)";
  predicted_s.kind = report::Series::Kind::Scatter;
  predicted_s.colour = report::palette(1);
  predicted_s.thickness = 3;
  if (in.truth != nullptr) {
    for (const TruthStep& s : in.truth->steps) {
      truth_s.x.push_back(static_cast<double>(s.end_ns - in.t0_ns) * 1e-9);
      truth_s.y.push_back(s.slip_x_pct);
    }
  }
  for (const MeasuredStep& m : *in.measured) {
    measured_s.x.push_back(static_cast<double>(m.measurement.end_ns - in.t0_ns) * 1e-9);
    measured_s.y.push_back(m.measurement.slip_pct[0]);
  }
  // Per arrival step, the prediction made from the nearest range before arrival.
  std::map<std::int64_t, const PredictionRecord*> per_arrival;
  for (const PredictionRecord& r : *in.records) {
    if (!r.known || !r.has_true_slip) continue;
    auto& slot = per_arrival[r.arrival_ns];
    if (slot == nullptr || r.range_m < slot->range_m) slot = &r;
  }
  for (const auto& kv : per_arrival) {
    predicted_s.x.push_back(static_cast<double>(kv.first - in.t0_ns) * 1e-9);
    predicted_s.y.push_back(kv.second->slip_x_pct);
  }
  report::PlotSpec spec;
  spec.title = "Forward slip along the traverse: predicted before arrival, measured, true";
  spec.x_label = "time since start (s)";
  spec.y_label = "slip X (% of commanded)";
  spec.width = 1000;
  return report::write_plot(path, spec, {truth_s, measured_s, predicted_s});
}

bool write_error_by_range(const std::string& path, const FigureInputs& in) {
  report::Series rmse, driven, acc;
  rmse.kind = report::Series::Kind::Bars;
  rmse.label = in.scores->has_driven ? "slip X RMS error, at the heading seen (%)" : "slip X RMS error (%)";
  rmse.colour = report::palette(0);
  driven.kind = report::Series::Kind::Bars;
  driven.label = "slip X RMS error, at the heading driven (%)";
  driven.colour = report::palette(1);
  acc.kind = report::Series::Kind::Bars;
  acc.label = "terrain accuracy (% of cells)";
  acc.colour = report::palette(2);
  report::PlotSpec spec;
  for (int b = 0; b < kRangeBands; ++b) {
    const BandScore& bs = in.scores->by_band[static_cast<std::size_t>(b)];
    rmse.x.push_back(b);
    rmse.y.push_back(bs.slip_pairs > 0 ? bs.slip_x_rmse_pct : std::nan(""));
    driven.x.push_back(b);
    driven.y.push_back(bs.driven_slip_pairs > 0 ? bs.driven_slip_x_rmse_pct : std::nan(""));
    acc.x.push_back(b);
    acc.y.push_back(bs.class_cells > 0 ? 100.0 * bs.terrain_accuracy : std::nan(""));
    char name[64];
    if (in.scores->has_driven) {
      std::snprintf(name, sizeof(name), "%s (n=%llu / %llu)", band_name(b), static_cast<unsigned long long>(bs.slip_pairs),
                    static_cast<unsigned long long>(bs.driven_slip_pairs));
    } else {
      std::snprintf(name, sizeof(name), "%s (n=%llu)", band_name(b), static_cast<unsigned long long>(bs.slip_pairs));
    }
    spec.x_category_names.push_back(name);
  }
  spec.title = "Error by range at the time of prediction";
  spec.x_label = "range band (n = predictions scored against arrival)";
  spec.y_label = "percent";
  spec.fixed_y = true;
  spec.y_min = 0;
  spec.y_max = 105;
  spec.fixed_x = true;
  spec.x_min = -0.6;
  spec.x_max = kRangeBands - 0.4;
  if (!in.scores->has_driven) return report::write_plot(path, spec, {rmse, acc});
  return report::write_plot(path, spec, {rmse, driven, acc});
}

bool write_disparity(const std::string& path, const FigureInputs& in) {
  const ImageF32 d = in.system->perception().stereo().disparity();
  if (d.data == nullptr || d.width <= 0) return false;
  cv::Mat vis(d.height, d.width, CV_8UC3, cv::Scalar(0, 0, 0));
  float dmax = 1.0f;
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) dmax = std::max(dmax, d.row(y)[x]);
  }
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const float v = d.row(y)[x];
      if (v < 0) continue;  // no disparity: black
      vis.at<cv::Vec3b>(y, x) = lut.at<cv::Vec3b>(0, static_cast<int>(std::min(255.0f, 255.0f * v / dmax)));
    }
  }
  return cv::imwrite(path, vis);
}

}  // namespace

bool write_figures(const std::string& out_dir, const FigureInputs& in, std::string* err) {
  bool ok = true;
  try {
    if (!write_slip_map(out_dir + "/slip_map.png", in)) {
      ok = false;
      if (err) *err += "slip_map.png: nothing to draw; ";
    }
    if (!write_terrain_overlay(out_dir + "/terrain_overlay.png", in)) {
      ok = false;
      if (err) *err += "terrain_overlay.png: no classified view; ";
    }
    if (!write_slip_vs_truth(out_dir + "/slip_vs_truth.png", in)) ok = false;
    (void)write_disparity(out_dir + "/disparity_last_frame.png", in);
    if (!write_error_by_range(out_dir + "/error_by_range.png", in)) ok = false;
  } catch (const cv::Exception& e) {
    if (err) *err += e.what();
    return false;
  }
  return ok;
}

}  // namespace slipnav::replay
