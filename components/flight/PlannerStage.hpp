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
// Memory: cost layers (9 × cells) and the planner's buffers from the InitArena; no heap after init.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Navigation.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/map/ElevationMap.hpp"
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
  TraversalCostConfig cost{};
  SlipPredictorConfig predictor{};
};

namespace planner_event {
constexpr std::uint8_t kGoalRefused = 0x01;  // args: goal x, y (mm)
constexpr std::uint8_t kNoPath = 0x02;       // args: rover x, y (mm), known cells
constexpr std::uint8_t kGoalReached = 0x03;  // args: rover x, y (mm), distance to goal (mm)
constexpr std::uint8_t kPathFound = 0x04;    // args: plan id, points, length (mm) (after NoPath)
}  // namespace planner_event

class PlannerStage final : public Component {
 public:
  PlannerStage(const ElevationMap& map, const CellEvidence& evidence, const PoseHistory& poses, const SlipModel& model,
               const PlannerConfig& config)
      : Component("planner"), map_(map), evidence_(evidence), poses_(poses), model_(model), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  const Topic<PlannedPath>& path() const { return path_topic_; }
  const PlannedPath& latest_path() const { return path_; }
  std::uint64_t replans() const { return replans_; }
  std::uint64_t no_path_plans() const { return no_path_; }
  PlanState state() const { return path_.state; }
  // Ground side (figures): the cost layers of the last costing pass, window-relative.
  std::int32_t window_cells() const { return n_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  enum class Phase : std::uint8_t { Idle, Costing, Search };
  void start_replan(const Pose3& rover, std::int64_t now_ns);
  void cost_cell(std::int32_t cell);
  void search(const CycleContext& ctx);
  void publish_state(PlanState state, std::int64_t now_ns);

  const ElevationMap& map_;
  const CellEvidence& evidence_;
  const PoseHistory& poses_;
  const SlipModel& model_;
  PlannerConfig config_;
  GridPlanner planner_;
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
  std::uint32_t known_cells_ = 0;
  PlannedPath path_;
  Topic<PlannedPath> path_topic_;
  std::uint64_t replans_ = 0, no_path_ = 0;
  ChannelId ch_state_ = kInvalidChannel, ch_cost_ = kInvalidChannel;
};

}  // namespace slipnav
