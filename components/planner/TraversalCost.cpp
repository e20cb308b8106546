#include "components/planner/TraversalCost.hpp"

#include <cmath>

#include "components/planner/GridPlanner.hpp"

namespace slipnav {

namespace {
constexpr double kDegPerRad = 57.29577951308232;
}

float geometric_cost(const TraversalCostConfig& config, bool slope_known, bool obstacle, double gx, double gy) {
  if (!slope_known) return static_cast<float>(config.unknown_cost);
  if (obstacle || !std::isfinite(gx) || !std::isfinite(gy)) return kLethalCost;
  const double slope_deg = std::atan(std::hypot(gx, gy)) * kDegPerRad;
  if (slope_deg > config.max_slope_deg) return kLethalCost;
  return static_cast<float>(slope_deg * config.slope_cost_per_deg);
}

float nearest_answer_cost(const TraversalCostConfig& config, double pitch_rad, double roll_rad, double rung_pitch_rad,
                          double slip_pct, double sigma_pct) {
  const SlipCostConfig& s = config.slip;
  const double answer = slip_pct + s.sigma_weight * sigma_pct;
  if (!std::isfinite(answer)) return kLethalCost;
  const bool uphill = pitch_rad > 0.0;
  if (uphill && !(answer <= s.lethal_slip_pct)) return kLethalCost;  // a lethal lower bound
  const double rate = config.no_answer_penalty_pct_per_deg;
  const double moved_pitch_deg = std::fabs(pitch_rad - rung_pitch_rad) * kDegPerRad;
  double pitch_rate = rate;
  if (uphill && rung_pitch_rad > 0.0) {
    const double secant = slip_pct / (rung_pitch_rad * kDegPerRad);  // % per degree, level to the rung
    if (secant > pitch_rate) pitch_rate = secant;
  }
  double slip = (answer > 0.0 ? answer : 0.0) + rate * std::fabs(roll_rad) * kDegPerRad + pitch_rate * moved_pitch_deg;
  if (!(slip <= s.lethal_slip_pct)) slip = s.lethal_slip_pct;  // capped: a guess is no proof
  if (slip < 0.0) slip = 0.0;                                   // (a lethal limit below zero)
  return static_cast<float>(s.weight_per_pct * slip);
}

double move_heading_rad(int k) {
  if (k < 0 || k >= 8) return 0.0;
  return std::atan2(static_cast<double>(kMoveDy[k]), static_cast<double>(kMoveDx[k]));
}

}  // namespace slipnav
