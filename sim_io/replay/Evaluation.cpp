#include "sim_io/replay/Evaluation.hpp"

#include <algorithm>
#include <cmath>

namespace slipnav::replay {

const char* band_name(int band) {
  static const char* kNames[kRangeBands] = {"<2m", "2-3m", "3-4m", "4-5m", ">=5m"};
  return band >= 0 && band < kRangeBands ? kNames[band] : "?";
}

double step_heading_rad(double end_yaw_rad, double yaw_change_rad) {
  const double mid = end_yaw_rad - 0.5 * yaw_change_rad;
  return std::isfinite(mid) ? std::atan2(std::sin(mid), std::cos(mid)) : std::nan("");
}

bool DrivenHeadingPredictor::slip_x_at(const PredictionRecord& r, double heading_rad, double& slip_x_pct) const {
  if (!std::isfinite(heading_rad)) return false;
  ClassDistribution classes;
  classes.class_count = r.class_count;
  classes.best = r.best_class;
  for (int c = 0; c < kMaxTerrainClasses; ++c) classes.p[c] = r.p[static_cast<std::size_t>(c)];
  if (!classes.valid() || r.best_class < 0 || r.best_class >= kMaxTerrainClasses) return false;
  classes.confidence = classes.p[r.best_class];
  double pitch = 0.0, roll = 0.0;
  slope_along(r.gradient_x, r.gradient_y, heading_rad, pitch, roll);
  SlipPrediction p;
  if (!predict_cell_slip(classes, pitch, roll, model_, config_, p)) return false;
  slip_x_pct = p.slip_pct[0];
  return true;
}

namespace {

// Squared errors of one pairing, overall, within 6 m and per range band.
struct ErrorSums {
  double all = 0, within_6m = 0;
  std::uint64_t n = 0, n_6m = 0;
  std::array<double, kRangeBands> band{};
  std::array<std::uint64_t, kRangeBands> band_n{};
  void add(double e, int b, double range_m) {
    all += e * e;
    ++n;
    band[static_cast<std::size_t>(b)] += e * e;
    ++band_n[static_cast<std::size_t>(b)];
    if (range_m < 6.0) {
      within_6m += e * e;
      ++n_6m;
    }
  }
};

double root_mean(double sum, std::uint64_t n) { return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : std::nan(""); }

// The first step after the prediction that ends inside the cell (end() when none).
std::vector<TruthStep>::const_iterator arrival(const std::vector<TruthStep>& steps, const PredictionRecord& r,
                                                double half) {
  auto it = std::lower_bound(steps.begin(), steps.end(), r.stamp_ns,
                             [](const TruthStep& t, std::int64_t stamp) { return t.end_ns < stamp; });
  for (; it != steps.end(); ++it) {
    if (std::fabs(it->x_m - r.cell_x_m) <= half && std::fabs(it->y_m - r.cell_y_m) <= half) break;
  }
  return it;
}

}  // namespace

Scores score(std::vector<PredictionRecord>& records, const std::vector<TruthStep>& steps, double cell_m,
             TruthClassFn truth_class, const void* user, const DrivenHeadingPredictor* driven) {
  Scores s;
  s.has_truth = !steps.empty() || truth_class != nullptr;
  s.has_driven = driven != nullptr;
  std::array<std::uint64_t, kRangeBands> correct{};
  std::uint64_t correct_all = 0;
  ErrorSums seen_err, driven_err;
  for (PredictionRecord& r : records) {
    const int band = range_band(static_cast<float>(r.range_m));
    if (truth_class != nullptr) {
      r.true_class = truth_class(user, r.cell_x_m, r.cell_y_m);
      if (r.true_class != kNoClass && r.best_class != kNoClass) {
        ++s.class_cells;
        ++s.by_band[static_cast<std::size_t>(band)].class_cells;
        if (r.true_class == r.best_class) {
          ++correct_all;
          ++correct[static_cast<std::size_t>(band)];
        }
      }
    }
    const auto it = arrival(steps, r, 0.5 * cell_m);
    if (it == steps.end()) continue;
    r.has_true_slip = true;
    r.true_slip_x_pct = it->slip_x_pct;
    r.true_slip_yaw_pct = it->slip_yaw_pct;
    r.arrival_ns = it->end_ns;
    // Unknown predictions are counted apart, never as zero slip.
    if (r.known) seen_err.add(r.slip_x_pct - r.true_slip_x_pct, band, r.range_m);
    if (driven == nullptr) continue;
    r.driven_heading_rad = it->heading_rad;
    r.driven_known = driven->slip_x_at(r, it->heading_rad, r.driven_slip_x_pct);
    if (r.driven_known) driven_err.add(r.driven_slip_x_pct - r.true_slip_x_pct, band, r.range_m);
  }
  s.slip_pairs = seen_err.n;
  s.slip_x_rmse_pct = root_mean(seen_err.all, seen_err.n);
  s.slip_x_rmse_within_6m_pct = root_mean(seen_err.within_6m, seen_err.n_6m);
  s.driven_slip_pairs = driven_err.n;
  s.driven_slip_x_rmse_pct = root_mean(driven_err.all, driven_err.n);
  s.driven_slip_x_rmse_within_6m_pct = root_mean(driven_err.within_6m, driven_err.n_6m);
  if (s.class_cells > 0) s.terrain_accuracy = static_cast<double>(correct_all) / static_cast<double>(s.class_cells);
  for (int b = 0; b < kRangeBands; ++b) {
    const auto k = static_cast<std::size_t>(b);
    BandScore& bs = s.by_band[k];
    bs.slip_pairs = seen_err.band_n[k];
    bs.slip_x_rmse_pct = root_mean(seen_err.band[k], seen_err.band_n[k]);
    bs.driven_slip_pairs = driven_err.band_n[k];
    bs.driven_slip_x_rmse_pct = root_mean(driven_err.band[k], driven_err.band_n[k]);
    bs.terrain_accuracy = bs.class_cells > 0 ? static_cast<double>(correct[k]) / static_cast<double>(bs.class_cells)
                                             : std::nan("");
  }
  if (s.class_cells == 0) s.terrain_accuracy = std::nan("");
  return s;
}

}  // namespace slipnav::replay
