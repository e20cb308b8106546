#pragma once
// Scoring of a replay against the stream's truth (ground code). A prediction is made for a map
// cell from a distance; it is scored against the true slip of the first step, after the
// prediction, that the rover drove while inside that cell (thesis 2.10: slip predicted ahead vs
// slip measured on arrival). Results overall and per range band at the time of prediction.
// Two pairings, both reported:
//  - seen heading (slip_x_rmse_pct): the prediction the flight made, at the slopes along the
//    rover's heading when it saw the cell. The pairing the pre-afe9865 learning rule trained on.
//  - driven heading (driven_*): the same evidence from afar (the cell's classes and the plane
//    gradient perceived then) asked at the slopes along the heading the step on arrival was truly
//    driven on (the truth step's mean yaw) — what the planner asks for each move and what the
//    directional model is taught. Needs the model that made the prediction, frozen (held out).
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "components/interfaces/Slip.hpp"
#include "components/interfaces/Terrain.hpp"
#include "components/slip_map/SlipPredictor.hpp"

namespace slipnav::replay {

struct PredictionRecord {
  std::int64_t stamp_ns = 0;
  double cell_x_m = 0, cell_y_m = 0;  // cell centre (world)
  double range_m = 0;                 // distance from the rover when predicted
  std::array<float, kMaxTerrainClasses> p{};
  std::int32_t class_count = 0;
  std::int32_t best_class = kNoClass;
  double pitch_deg = 0, roll_deg = 0;  // along / across the heading the cell was seen from
  double gradient_x = 0, gradient_y = 0;  // the cell's plane gradient when seen
  double slip_x_pct = 0, slip_yaw_pct = 0, sigma_x_pct = 0;
  bool known = false;
  // Filled by score(): truth when the stream has it.
  std::int32_t true_class = kNoClass;
  bool has_true_slip = false;
  double true_slip_x_pct = 0, true_slip_yaw_pct = 0;
  std::int64_t arrival_ns = 0;  // end of the step the truth came from
  // Filled by score() with a DrivenHeadingPredictor and a truth step with a heading: the heading
  // the arrival step was driven on and the prediction from afar at its slopes.
  double driven_heading_rad = NAN;
  bool driven_known = false;
  double driven_slip_x_pct = 0;
};

struct TruthStep {
  std::int64_t end_ns = 0;
  double x_m = 0, y_m = 0;  // rover position at the end of the step (world)
  double slip_x_pct = 0, slip_y_pct = 0, slip_yaw_pct = 0;
  // Optional columns (NaN / -1 when the stream lacks them): the step's start, attitude, class,
  // and the heading it was driven on (mean of its start and end yaw, as SlipMeasurement's).
  std::int64_t start_ns = -1;
  double pitch_rad = NAN, roll_rad = NAN;
  std::int32_t cls = -1;
  double heading_rad = NAN;
};

// The heading a truth step was driven on from steps.csv's yaw_rad (at its end) and act_yaw_rad
// (its true change): the mean of the start and end yaw, wrapped to (-pi, pi]; NaN when not finite.
double step_heading_rad(double end_yaw_rad, double yaw_change_rad);

// The prediction from afar asked again at another heading: the record's classes and gradient,
// the slopes along heading_rad (slope_along, the planner's rule), the model and mixing rule the
// flight's SlipPredictionStage used. The model must be the one the record was made with (frozen).
class DrivenHeadingPredictor {
 public:
  DrivenHeadingPredictor(const SlipModel& model, const SlipPredictorConfig& config) : model_(model), config_(config) {}
  // Returns whether the model answers (known); slip_x_pct is then the forward slip.
  bool slip_x_at(const PredictionRecord& r, double heading_rad, double& slip_x_pct) const;

 private:
  const SlipModel& model_;
  SlipPredictorConfig config_;
};

struct BandScore {
  std::uint64_t slip_pairs = 0;
  double slip_x_rmse_pct = 0;
  std::uint64_t driven_slip_pairs = 0;
  double driven_slip_x_rmse_pct = 0;
  std::uint64_t class_cells = 0;
  double terrain_accuracy = 0;
};

struct Scores {
  bool has_truth = false;
  std::uint64_t slip_pairs = 0;
  double slip_x_rmse_pct = 0;  // seen heading (the flight's prediction)
  double slip_x_rmse_within_6m_pct = 0;
  // Driven heading (a DrivenHeadingPredictor given; else 0 pairs, NaN).
  bool has_driven = false;
  std::uint64_t driven_slip_pairs = 0;
  double driven_slip_x_rmse_pct = 0;
  double driven_slip_x_rmse_within_6m_pct = 0;
  std::uint64_t class_cells = 0;
  double terrain_accuracy = 0;  // over distinct (cell) predictions with a true class
  std::array<BandScore, kRangeBands> by_band{};
};

// Class of a world position from the truth class map; kNoClass outside it.
using TruthClassFn = std::int32_t (*)(const void* user, double x_m, double y_m);

// Attaches truth to each record and computes the scores. truth_steps must be time-ordered.
// driven: the model the records were made with, for the driven-heading score (nullptr: none).
Scores score(std::vector<PredictionRecord>& records, const std::vector<TruthStep>& truth_steps, double cell_m,
             TruthClassFn truth_class, const void* user, const DrivenHeadingPredictor* driven = nullptr);

const char* band_name(int band);

}  // namespace slipnav::replay
