#pragma once
// Slip quantities shared by the estimator, the associator, the regressors and the predictor.
#include <cmath>
#include <cstdint>

#include "components/interfaces/Terrain.hpp"

namespace slipnav {

enum class SlipAxis : std::uint8_t { X = 0, Y = 1, Yaw = 2 };
constexpr int kSlipAxes = 3;

// Slip measured over one step (between consecutive stereo frames), percent of commanded motion.
struct SlipMeasurement {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  double slip_pct[kSlipAxes] = {0, 0, 0};
  double commanded_forward_m = 0;  // normaliser
  double x_world_m = 0, y_world_m = 0;  // where the step happened (end of step)
  double pitch_rad = 0, roll_rad = 0;   // rover attitude during the step (IMU)
  double heading_rad = 0;               // rover yaw over the step (mean of its start and end poses)
  bool valid = false;
};

// One example of learning from experience: the evidence the map held for a cell when it was seen
// from afar (class distribution, slopes) paired with the slip measured when the rover drove over it.
struct TrainingExample {
  std::int64_t seen_ns = 0;    // when the cell's evidence was stored
  std::int64_t driven_ns = 0;  // end of the measured step
  std::int32_t cell_x = 0, cell_y = 0;
  float seen_range_m = 0.0f;
  ClassDistribution classes{};
  // The cell's plane gradient (dz/dx, dz/dy) the map held when it was seen, and the slopes along
  // and across the heading the rover drove it on (from that gradient): what the planner asks the
  // model for each move heading, and what the simulator's truth reads. Not the slopes at the
  // heading the cell was seen from.
  double gradient_x = 0.0, gradient_y = 0.0;
  double pitch_rad = 0.0, roll_rad = 0.0;
  double slip_pct[kSlipAxes] = {0, 0, 0};
};

// Slip depends on the slope along the direction of travel: the pitch (along heading_rad, > 0 uphill)
// and roll (across it, > 0 rising to the left) of a plane gradient (dz/dx, dz/dy). One rule for what
// the slip model is taught (TrainingAssociator: the heading a step was driven on) and asked (the
// planner: each of its 8 move headings; plan-eval), as the simulator's truth reads the slope at
// the rover's yaw.
inline void slope_along(double gx, double gy, double heading_rad, double& pitch_rad, double& roll_rad) {
  const double c = std::cos(heading_rad);
  const double s = std::sin(heading_rad);
  pitch_rad = std::atan(gx * c + gy * s);
  roll_rad = std::atan(-gx * s + gy * c);
}

// A prediction for one map cell along a query heading.
struct SlipPrediction {
  double slip_pct[kSlipAxes] = {0, 0, 0};
  double sigma_pct[kSlipAxes] = {0, 0, 0};
  bool known = false;  // false: no valid answer (never read as zero slip)
};

// Per-terrain slip behaviour f(Z | T, G): what the slip predictor asks of the learned regressors.
// predict() returns false when the model has no valid answer for that input (far from its data).
class SlipModel {
 public:
  virtual ~SlipModel() = default;
  virtual bool predict(std::int32_t terrain_class, SlipAxis axis, double pitch_rad, double roll_rad,
                       double& slip_pct, double& sigma_pct) const = 0;
};

}  // namespace slipnav
