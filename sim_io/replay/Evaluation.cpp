#include "sim_io/replay/Evaluation.hpp"

#include <algorithm>
#include <cmath>

namespace slipnav::replay {

const char* band_name(int band) {
  static const char* kNames[kRangeBands] = {"<2m", "2-3m", "3-4m", "4-5m", ">=5m"};
  return band >= 0 && band < kRangeBands ? kNames[band] : "?";
}

Scores score(std::vector<PredictionRecord>& records, const std::vector<TruthStep>& steps, double cell_m,
             TruthClassFn truth_class, const void* user) {
  Scores s;
  s.has_truth = !steps.empty() || truth_class != nullptr;
  std::array<double, kRangeBands> sq{};
  std::array<std::uint64_t, kRangeBands> correct{};
  double sq_all = 0, sq_6m = 0;
  std::uint64_t n_6m = 0, correct_all = 0;
  const double half = 0.5 * cell_m;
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
    // First step after the prediction that ends inside the cell.
    auto it = std::lower_bound(steps.begin(), steps.end(), r.stamp_ns,
                               [](const TruthStep& t, std::int64_t stamp) { return t.end_ns < stamp; });
    for (; it != steps.end(); ++it) {
      if (std::fabs(it->x_m - r.cell_x_m) <= half && std::fabs(it->y_m - r.cell_y_m) <= half) break;
    }
    if (it == steps.end()) continue;
    r.has_true_slip = true;
    r.true_slip_x_pct = it->slip_x_pct;
    r.true_slip_yaw_pct = it->slip_yaw_pct;
    r.arrival_ns = it->end_ns;
    if (!r.known) continue;  // unknown predictions are counted apart, never as zero slip
    const double e = r.slip_x_pct - r.true_slip_x_pct;
    ++s.slip_pairs;
    sq_all += e * e;
    sq[static_cast<std::size_t>(band)] += e * e;
    ++s.by_band[static_cast<std::size_t>(band)].slip_pairs;
    if (r.range_m < 6.0) {
      sq_6m += e * e;
      ++n_6m;
    }
  }
  if (s.slip_pairs > 0) s.slip_x_rmse_pct = std::sqrt(sq_all / static_cast<double>(s.slip_pairs));
  s.slip_x_rmse_within_6m_pct = n_6m > 0 ? std::sqrt(sq_6m / static_cast<double>(n_6m)) : std::nan("");
  if (s.class_cells > 0) s.terrain_accuracy = static_cast<double>(correct_all) / static_cast<double>(s.class_cells);
  for (int b = 0; b < kRangeBands; ++b) {
    BandScore& bs = s.by_band[static_cast<std::size_t>(b)];
    bs.slip_x_rmse_pct = bs.slip_pairs > 0 ? std::sqrt(sq[static_cast<std::size_t>(b)] / static_cast<double>(bs.slip_pairs))
                                           : std::nan("");
    bs.terrain_accuracy = bs.class_cells > 0 ? static_cast<double>(correct[static_cast<std::size_t>(b)]) /
                                                   static_cast<double>(bs.class_cells)
                                             : std::nan("");
  }
  if (s.slip_pairs == 0) s.slip_x_rmse_pct = std::nan("");
  if (s.class_cells == 0) s.terrain_accuracy = std::nan("");
  return s;
}

}  // namespace slipnav::replay
