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

double move_heading_rad(int k) {
  if (k < 0 || k >= 8) return 0.0;
  return std::atan2(static_cast<double>(kMoveDy[k]), static_cast<double>(kMoveDx[k]));
}

}  // namespace slipnav
