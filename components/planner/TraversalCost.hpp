#pragma once
// TraversalCost: the pricing rule of the onboard planner (docs/planning.md "pricing"), one place
// for the flight planner and the ground planning tool.
//
// A cell's cost c (added to 1 per cell length moved, GridPlanner) is
//   geometric:  slope known, no obstacle:  slope_deg · slope_cost_per_deg  (lethal above
//               max_slope_deg: the rover's geometric limit); obstacle flag: lethal;
//               slope unknown (never seen, too little stereo support): unknown_cost
//   slip (slip-aware planner only, per move heading k of the 8; GridPlanner's directional cost):
//               slope known and terrain classified, a model answers: the slip cost of
//               SlipMap (weight_per_pct · max(0, slip + k σ), lethal above lethal_slip_pct);
//               classified but no model answers ("no valid answer"): no_answer_cost;
//               slope known, terrain not classified yet: unclassified_cost;
//               slope unknown: nothing more (unknown_cost already paid).
// Range: stereo height noise grows with range squared, so a geometric hazard (obstacle flag or
// slope above the limit) in a cell never seen from closer than obstacle_trust_range_m costs
// distant_hazard_cost instead of being lethal: the rover heads that way and sees it again closer
// (then it is lethal). A planner that trusted far false obstacles boxed itself in.
// A lethal move is never made: the planner does not enter a cell along a heading whose
// pessimistic predicted slip exceeds lethal_slip_pct.
#include <cstdint>

#include "components/interfaces/Slip.hpp"
#include "components/slip_map/SlipMap.hpp"

namespace slipnav {

struct TraversalCostConfig {
  double max_slope_deg = 30.0;
  double slope_cost_per_deg = 1.0 / 30.0;  // one extra cell length per 30 degrees
  double unknown_cost = 0.5;               // unseen: neither free nor forbidden
  double unclassified_cost = 0.5;
  double no_answer_cost = 2.0;             // seen, but the learned models cannot say: like ~40 % slip
  double obstacle_trust_range_m = 4.0;
  double distant_hazard_cost = 3.0;
  SlipCostConfig slip{};
};

// The uphill bound of a "no valid answer" move (PlannerConfig::no_answer_bound_factors, which
// starts from these; docs/planning.md "The uphill bound"): the model is asked again at the move's
// pitch times each factor with no roll; the first answer's slip cost is a lower bound. Shared with
// the ground tool plan-eval so both price a no-answer move by the same rule.
constexpr int kNoAnswerBoundSteps = 4;
constexpr double kNoAnswerBoundFactors[kNoAnswerBoundSteps] = {1.0, 0.75, 0.5, 0.25};

// Geometric cost of a cell from its plane gradient (dz/dx, dz/dy). kLethalCost when not traversable.
float geometric_cost(const TraversalCostConfig& config, bool slope_known, bool obstacle, double gx, double gy);

// Pitch (along) and roll (across) of the plane gradient for a heading: slope_along
// (components/interfaces/Slip.hpp, shared with the learning side).

// Heading (radians) of GridPlanner move k (kMoveDx/kMoveDy).
double move_heading_rad(int k);

}  // namespace slipnav
