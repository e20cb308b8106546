#pragma once
// Scoring of a replay against the stream's truth (ground code). A prediction is made for a map
// cell from a distance; it is scored against the true slip of the first step, after the
// prediction, that the rover drove while inside that cell (thesis 2.10: slip predicted ahead vs
// slip measured on arrival). Results overall and per range band at the time of prediction.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "components/interfaces/Terrain.hpp"

namespace slipnav::replay {

struct PredictionRecord {
  std::int64_t stamp_ns = 0;
  double cell_x_m = 0, cell_y_m = 0;  // cell centre (world)
  double range_m = 0;                 // distance from the rover when predicted
  std::array<float, kMaxTerrainClasses> p{};
  std::int32_t best_class = kNoClass;
  double pitch_deg = 0, roll_deg = 0;
  double slip_x_pct = 0, slip_yaw_pct = 0, sigma_x_pct = 0;
  bool known = false;
  // Filled by score(): truth when the stream has it.
  std::int32_t true_class = kNoClass;
  bool has_true_slip = false;
  double true_slip_x_pct = 0, true_slip_yaw_pct = 0;
  std::int64_t arrival_ns = 0;  // end of the step the truth came from
};

struct TruthStep {
  std::int64_t end_ns = 0;
  double x_m = 0, y_m = 0;  // rover position at the end of the step (world)
  double slip_x_pct = 0, slip_y_pct = 0, slip_yaw_pct = 0;
  // Optional columns (NaN / -1 when the stream lacks them): the step's start, attitude, class.
  std::int64_t start_ns = -1;
  double pitch_rad = NAN, roll_rad = NAN;
  std::int32_t cls = -1;
};

struct BandScore {
  std::uint64_t slip_pairs = 0;
  double slip_x_rmse_pct = 0;
  std::uint64_t class_cells = 0;
  double terrain_accuracy = 0;
};

struct Scores {
  bool has_truth = false;
  std::uint64_t slip_pairs = 0;
  double slip_x_rmse_pct = 0;
  double slip_x_rmse_within_6m_pct = 0;
  std::uint64_t class_cells = 0;
  double terrain_accuracy = 0;  // over distinct (cell) predictions with a true class
  std::array<BandScore, kRangeBands> by_band{};
};

// Class of a world position from the truth class map; kNoClass outside it.
using TruthClassFn = std::int32_t (*)(const void* user, double x_m, double y_m);

// Attaches truth to each record and computes the scores. truth_steps must be time-ordered.
Scores score(std::vector<PredictionRecord>& records, const std::vector<TruthStep>& truth_steps, double cell_m,
             TruthClassFn truth_class, const void* user);

const char* band_name(int band);

}  // namespace slipnav::replay
