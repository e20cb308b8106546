#pragma once
// Slip-aware planning experiment (thesis 2.11, Fig. 2.25), ground tool `slipnav plan-eval`:
// on a simulated scenario with a goal behind a sandy slope, plan with the grid planner twice —
// geometric cost only, and geometric + slip cost from a slip model — then drive both paths in the
// simulator's ground truth (true class, true slope along the path, the simulator's slip curves)
// and report length, accumulated true slip, time and whether the rover got stuck.
// "No path" is a result, not a failure: when the planner prices every route lethal (e.g. a learned
// model that answers lethal slip across the whole slope) that variant is reported with
// "no_path": true in metrics.json and "no path" in the report, and the run still succeeds.
// Slip model: the learned SlipRegressor of a models directory (the demo's, trained from
// experience on other traverses), applied to the cells' true class and slopes (perception is
// scored separately by replay); without models, the simulator's own curves (an oracle bound).
#include <string>

namespace slipnav::planning {

struct PlanEvalOptions {
  std::string scenario = "sandy-slope";
  unsigned long long seed = 1;
  std::string out_dir = "out/plan";
  std::string models_dir;  // slip.model (+ terrain.model for the class names); empty: oracle
  double cell_m = 0.4;
  double stuck_slip_pct = 80.0;   // slip at or above this ...
  double stuck_distance_m = 1.0;  // ... for this distance along the path = stuck
  double speed_mps = 0.2;
  // Geometric cost as a geometry-only planner has it: slopes up to the rover's limit are
  // traversable with a mild penalty (one extra cell length per 30 degrees), steeper ones lethal.
  double max_slope_deg = 30.0;
  double slope_cost_per_deg = 1.0 / 30.0;
  // Cost of a move whose slip the model cannot answer (no rung of the nearest-answer rule answers;
  // with no_answer_nearest false: any, and an uphill one costs at least the answer at a gentler
  // pitch without roll, kNoAnswerBoundFactors).
  double unknown_slip_cost = 2.0;
  // A move whose pessimistic slip (slip + sigma) exceeds this is lethal (SlipCostConfig's rule).
  double lethal_slip_pct = 60.0;
  // A no-answer move priced from the nearest answer instead (the flight rule with
  // TraversalCostConfig::no_answer_nearest, no_answer_nearest_cost).
  bool no_answer_nearest = true;  // false: unknown_slip_cost with the uphill bound (the rule before)
};

int run_plan_eval(const PlanEvalOptions& options, std::string* report, std::string* err);

}  // namespace slipnav::planning
