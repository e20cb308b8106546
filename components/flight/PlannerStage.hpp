#pragma once
// PlannerStage: the onboard planner (thesis 2.11): A* (GridPlanner) over the rover-centred map
// with the geometric cost plus, for the slip-aware planner, the slip predicted for the heading of
// each of the 8 moves from the cell's plane gradient (directional slip), toward the goal of the
// configuration. Pricing: components/planner/TraversalCost.hpp (docs/planning.md).
// Cycle (own 10 Hz group): every replan_period_ns it snapshots the map window and the rover pose,
// then costs the window's cells within its work budget (1 unit a cell for geometry + 1 a heading
// for slip, so a replan spans a few runs), then searches in one run once the budget holds the
// worst case (1 unit an expansion, n cells), and publishes the path (world points) on path().
// A goal outside the window is reached through the window edge, each edge cell priced by its
// distance still to go at the unknown-cell rate (GridPlanner exit costs).
// Outputs: path() (PlannedPath: state Following / NoPath / GoalReached / NoGoal), events.
// Refuses a non-finite goal or one farther than max_goal_range_m (NoGoal, event, never drives).
// Slip check (connect_slip_check()): every map cell within a live learned hazard's radius
// (SlipHazards: where the rover measured slip over the check's limit) is lethal, for either
// planner; new hazards restart the costing pass (the path in hand crossed them) and the progress
// window (the rover is about to back out).
// Memory: cost layers (9 × cells) and the planner's buffers from the InitArena; no heap after init.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Navigation.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/map/ElevationMap.hpp"
#include "components/planner/CostToGoMemory.hpp"
#include "components/planner/GridPlanner.hpp"
#include "components/planner/TraversalCost.hpp"
#include "components/slip_map/SlipPredictor.hpp"

namespace slipnav {

struct PlannerConfig {
  bool has_goal = false;
  double goal_x_m = 0.0, goal_y_m = 0.0;  // world frame
  bool use_slip = true;                   // false: the geometric planner (slopes and obstacles only)
  double goal_tolerance_m = 0.6;
  double max_goal_range_m = 1000.0;
  std::int64_t replan_period_ns = 1000000000;  // 1 Hz
  // Commitment: window-edge exits within commit_radius_m of the last plan's exit cost this much
  // less (a fraction), so two nearly equal detours (left or right of a hazard) do not alternate
  // from one replan to the next.
  double commit_discount = 0.15;
  double commit_radius_m = 2.0;
  // Cost-to-go memory (CostToGoMemory, LRTA*): every replan raises each place on its path to the
  // cost still to go from there, in coarse cells of memory_cell_m on a torus of memory_side² slots; a
  // window-edge exit on a remembered place costs at least what was found there, so a route tried
  // and found expensive does not look cheap again once it has scrolled out of the window.
  // memory_side 0 (the default until the multi-seed experiment has been run with it): no memory.
  double memory_cell_m = 1.2;
  std::int32_t memory_side = 0;
  // Progress monitor: a rover that has followed paths (or waited for one) for progress_window_s
  // replans (1 a second) and moved less than min_progress_m gives up (STOP, planner.no_progress):
  // stuck in sand, or dithering before a hazard whose far side it cannot see. 0 disables.
  std::int32_t progress_window_s = 20;
  double min_progress_m = 0.5;
  // "No valid answer" for an uphill move (the learned model answers only near the slopes it was
  // driven on, mostly straight up them: no roll): the model is asked again for the same class at
  // the move's pitch times each of these factors with no roll (the first answer wins; a factor
  // outside (0, 1] ends the list). Forward slip grows with the uphill pitch and does not fall with
  // the roll across the move, so that answer is a lower bound for the move's slip: the move costs
  // the larger of its slip cost and no_answer_cost, and is lethal when the bound is. One work unit
  // a question. {0}: no_answer_cost alone (the rule before). Only with cost.no_answer_nearest
  // false: the nearest-answer rule (TraversalCost.hpp) replaces it.
  static constexpr int kBoundSteps = kNoAnswerBoundSteps;
  double no_answer_bound_factors[kBoundSteps] = {kNoAnswerBoundFactors[0], kNoAnswerBoundFactors[1],
                                                 kNoAnswerBoundFactors[2], kNoAnswerBoundFactors[3]};
  TraversalCostConfig cost{};
  SlipPredictorConfig predictor{};
};

namespace planner_event {
constexpr std::uint8_t kGoalRefused = 0x01;  // args: goal x, y (mm)
constexpr std::uint8_t kNoPath = 0x02;       // args: rover x, y (mm), known cells
constexpr std::uint8_t kGoalReached = 0x03;  // args: rover x, y (mm), distance to goal (mm)
constexpr std::uint8_t kPathFound = 0x04;    // args: plan id, points, length (mm) (after NoPath)
constexpr std::uint8_t kNoProgress = 0x05;   // args: rover x, y (mm), metres moved in the window (mm)
}  // namespace planner_event

class PlannerStage final : public Component {
 public:
  PlannerStage(const ElevationMap& map, const CellEvidence& evidence, const PoseHistory& poses, const SlipModel& model,
               const PlannerConfig& config)
      : Component("planner"), map_(map), evidence_(evidence), poses_(poses), model_(model), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  const Topic<PlannedPath>& path() const { return path_topic_; }
  void connect_slip_check(const Topic<SlipHazards>& hazards) { hazards_in_.subscribe(hazards); }
  std::uint64_t cells_slip_hazard() const { return cells_hazard_; }  // cells priced lethal by a hazard, all replans
  const PlannedPath& latest_path() const { return path_; }
  std::uint64_t replans() const { return replans_; }
  std::uint64_t no_path_plans() const { return no_path_; }
  // Moves priced from a slip prediction (of which lethal) and moves without a valid answer, all replans.
  std::uint64_t moves_predicted() const { return priced_known_; }
  std::uint64_t moves_lethal() const { return priced_lethal_; }
  std::uint64_t moves_no_answer() const { return priced_no_answer_; }
  // Of the moves without a valid answer: priced by a gentler pitch's answer, or with
  // cost.no_answer_nearest by the nearest answer (of which lethal).
  std::uint64_t moves_bounded() const { return priced_bounded_; }
  std::uint64_t moves_bounded_lethal() const { return priced_bounded_lethal_; }
  // Of those no rung answered: priced by the worst learned class (cost.no_answer_unlearned_worst).
  std::uint64_t moves_unlearned() const { return priced_unlearned_; }
  PlanState state() const { return path_.state; }
  bool gave_up() const { return gave_up_; }
  // Ground side (figures): the cost layers of the last costing pass, window-relative.
  std::int32_t window_cells() const { return n_; }
  const float* cell_costs() const { return cell_cost_; }
  const float* directional_costs() const { return directional_; }
  const float* exit_costs() const { return exit_cost_; }
  const CostToGoMemory& memory() const { return memory_; }
  std::uint64_t exits_remembered() const { return exits_remembered_; }  // exits priced by the memory

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  enum class Phase : std::uint8_t { Idle, Costing, Search };
  bool no_progress(const Pose3& rover, double& moved_m);
  void start_replan(const Pose3& rover, std::int64_t now_ns);
  void cost_cell(std::int32_t cell);
  bool in_slip_hazard(double x_m, double y_m) const;
  void take_hazards(std::int64_t now_ns);
  float move_slip_cost(const ClassDistribution& classes, double gx, double gy, int k);
  float unlearned_cost(const ClassDistribution& classes, double pitch, double roll);
  void search(const CycleContext& ctx);
  void remember(const PlanResult& r);
  void publish_state(PlanState state, std::int64_t now_ns);

  const ElevationMap& map_;
  const CellEvidence& evidence_;
  const PoseHistory& poses_;
  const SlipModel& model_;
  PlannerConfig config_;
  GridPlanner planner_;
  CostToGoMemory memory_;
  std::int32_t n_ = 0;                 // window side (cells)
  float* cell_cost_ = nullptr;         // n × n geometric cost
  float* directional_ = nullptr;       // 8 × n × n slip cost per move heading
  float* exit_cost_ = nullptr;         // n × n
  Phase phase_ = Phase::Idle;
  std::int32_t cursor_ = 0;
  std::int64_t snap_gx_ = 0, snap_gy_ = 0;  // window origin (global cell) of the pass
  double snap_x_ = 0, snap_y_ = 0;          // rover position of the pass
  std::int64_t last_start_ns_ = -1;
  bool goal_ok_ = false;
  bool goal_inside_ = false;
  bool has_exit_ = false;              // the last plan ended on the window edge at exit_x/y_
  double exit_x_ = 0, exit_y_ = 0;
  std::uint32_t known_cells_ = 0;
  PlannedPath path_;
  Topic<PlannedPath> path_topic_;
  static constexpr std::int32_t kMaxProgressWindow = 120;
  float progress_x_[kMaxProgressWindow + 1] = {}, progress_y_[kMaxProgressWindow + 1] = {};
  std::int32_t progress_count_ = 0;  // consecutive following replans recorded (ring of window + 1)
  bool gave_up_ = false;
  std::uint64_t replans_ = 0, no_path_ = 0;
  std::uint64_t priced_known_ = 0, priced_lethal_ = 0, priced_no_answer_ = 0;
  std::uint64_t priced_bounded_ = 0, priced_bounded_lethal_ = 0, priced_unlearned_ = 0;
  std::uint64_t exits_remembered_ = 0;
  Subscription<SlipHazards> hazards_in_;
  SlipHazards hazards_{};
  std::int64_t now_ns_ = 0;  // of the run pricing cells (hazards held until a stamp)
  std::uint64_t cells_hazard_ = 0;
  std::uint32_t extra_units_ = 0;  // bound questions of the cell just priced (charged by on_step)
  ChannelId ch_state_ = kInvalidChannel, ch_cost_ = kInvalidChannel;
};

}  // namespace slipnav
