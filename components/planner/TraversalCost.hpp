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
#include <cmath>
#include <cstdint>

#include "components/interfaces/Slip.hpp"
#include "components/interfaces/Terrain.hpp"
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
  // A "no valid answer" move priced from the nearest answer (no_answer_nearest_cost below); false:
  // no_answer_cost with the uphill bound (PlannerConfig::no_answer_bound_factors), the rule before
  // (docs/planning.md "No-answer moves priced from the nearest answer": measured on both).
  bool no_answer_nearest = true;
  double no_answer_penalty_pct_per_deg = 2.0;  // slip assumed added per degree the slopes were moved
  // A "no valid answer" move no rung answers either (a class the model never learned) priced by
  // the worst answer of any learned class (no_answer_unlearned_cost below); false: no_answer_cost
  // (docs/planning.md "Never-driven terrain priced from the worst learned class": measured on both).
  bool no_answer_unlearned_worst = false;
  double unlearned_floor_cost = 0.0;  // that price is at least this (no_answer_cost: it only raises)
  SlipCostConfig slip{};
};

// The uphill bound of a "no valid answer" move (PlannerConfig::no_answer_bound_factors, which
// starts from these; docs/planning.md "The uphill bound"): the model is asked again at the move's
// pitch times each factor with no roll; the first answer's slip cost is a lower bound. Shared with
// the ground tool plan-eval so both price a no-answer move by the same rule.
constexpr int kNoAnswerBoundSteps = 4;
constexpr double kNoAnswerBoundFactors[kNoAnswerBoundSteps] = {1.0, 0.75, 0.5, 0.25};

// The nearest-answer rule for a "no valid answer" move (TraversalCostConfig::no_answer_nearest;
// docs/planning.md "No-answer moves priced from the nearest answer"). The model is asked again for
// the same class at the move's slopes moved toward the ground it was driven on (no roll; pitch × 1,
// 0.5, 0: rungs already asked are skipped). The first answer, made pessimistic for the distance
// moved, prices the move:
//   slip = max(0, μ + k σ) + rate × |roll| + max(rate, μ / rung pitch) × (pitch − rung pitch),
// rate = no_answer_penalty_pct_per_deg; the second term for an uphill move answered at an uphill
// rung: forward slip grows at least as fast as it did from level to the rung (it is convex in the
// uphill pitch, the physics the uphill bound uses; the rule never reads the simulator's curves).
// Capped at the lethal slip's cost (a guess is no proof), lethal only for an uphill move whose
// answer itself is lethal (a lower bound, as the uphill bound). No rung answers: no_answer_cost.
constexpr int kNearestRungs = 3;
constexpr double kNearestRungFactors[kNearestRungs] = {1.0, 0.5, 0.0};

// One rung's price (slopes in radians; slip_pct, sigma_pct: the model's forward slip μ, σ at the rung).
float nearest_answer_cost(const TraversalCostConfig& config, double pitch_rad, double roll_rad, double rung_pitch_rad,
                          double slip_pct, double sigma_pct);

// The rule over the rungs: ask(pitch_rad, roll_rad, slip_pct, sigma_pct) -> bool is the model's
// question (one work unit each, counted in `questions`). Bounded: at most kNearestRungs questions.
template <class Ask>
float no_answer_nearest_cost(const TraversalCostConfig& config, double pitch_rad, double roll_rad, Ask&& ask,
                             std::uint32_t& questions) {
  double last_pitch = pitch_rad, last_roll = roll_rad;  // the question already asked
  for (int i = 0; i < kNearestRungs; ++i) {
    const double rung = pitch_rad * kNearestRungFactors[i];
    if (rung == last_pitch && last_roll == 0.0) continue;
    last_pitch = rung;
    last_roll = 0.0;
    ++questions;
    double slip_pct = 0.0, sigma_pct = 0.0;
    if (ask(rung, 0.0, slip_pct, sigma_pct)) {
      return nearest_answer_cost(config, pitch_rad, roll_rad, rung, slip_pct, sigma_pct);
    }
  }
  return static_cast<float>(config.no_answer_cost);
}

// Never-driven terrain (TraversalCostConfig::no_answer_unlearned_worst; docs/planning.md "Never-driven
// terrain priced from the worst learned class"): a move whose classes no rung answers for is priced
// as the worst learned class would be there. Each class c < class_count is asked alone
// (ask_class(c, pitch, roll, slip_pct, sigma_pct) -> bool, one work unit each, in `questions`) at the
// move's own slopes (slip cost weight · max(0, μ + k σ)), else at the nearest rungs (as
// no_answer_nearest_cost); the dearest answer prices the move, capped at the lethal slip's cost and
// never lethal (what other terrain does is no proof), at least unlearned_floor_cost. Stops once a
// class reaches the cap. No class
// answers: no_answer_cost, answered false. Bounded: at most (1 + kNearestRungs) questions a class.
template <class AskClass>
float no_answer_unlearned_cost(const TraversalCostConfig& config, double pitch_rad, double roll_rad,
                               std::int32_t class_count, AskClass&& ask_class, std::uint32_t& questions,
                               bool& answered) {
  const SlipCostConfig& s = config.slip;
  const float cap = static_cast<float>(s.weight_per_pct * s.lethal_slip_pct);
  const std::int32_t n = class_count < kMaxTerrainClasses ? class_count : kMaxTerrainClasses;
  float worst = 0.0f;
  answered = false;
  for (std::int32_t c = 0; c < n && !(worst >= cap); ++c) {
    ++questions;
    double slip_pct = 0.0, sigma_pct = 0.0;
    float cost = 0.0f;
    bool got = ask_class(c, pitch_rad, roll_rad, slip_pct, sigma_pct);
    if (got) {
      const double pess = slip_pct + s.sigma_weight * sigma_pct;
      cost = std::isfinite(pess) ? static_cast<float>(s.weight_per_pct * (pess > 0.0 ? pess : 0.0)) : cap;
    } else {
      auto ask = [&](double p, double r, double& m, double& g) {
        if (!ask_class(c, p, r, m, g)) return false;
        got = true;
        return true;
      };
      cost = no_answer_nearest_cost(config, pitch_rad, roll_rad, ask, questions);
    }
    if (!got) continue;
    answered = true;
    if (!(cost <= cap)) cost = cap;  // capped, never lethal
    if (cost > worst) worst = cost;
  }
  if (!answered) return static_cast<float>(config.no_answer_cost);
  const auto floor = static_cast<float>(config.unlearned_floor_cost);
  return worst > floor ? worst : floor;
}

// Geometric cost of a cell from its plane gradient (dz/dx, dz/dy). kLethalCost when not traversable.
float geometric_cost(const TraversalCostConfig& config, bool slope_known, bool obstacle, double gx, double gy);

// Pitch (along) and roll (across) of the plane gradient for a heading: slope_along
// (components/interfaces/Slip.hpp, shared with the learning side).

// Heading (radians) of GridPlanner move k (kMoveDx/kMoveDy).
double move_heading_rad(int k);

}  // namespace slipnav
