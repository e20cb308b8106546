#pragma once
// Navigation types shared by the onboard planner, the path follower and the ground side: the
// planned path (a Topic value: fixed capacity, copied, never allocated) and the terrain evidence
// the planner asks for per map cell.
#include <cstdint>

#include "components/interfaces/Terrain.hpp"

namespace slipnav {

// What the planner concluded at its last replan.
enum class PlanState : std::uint8_t {
  NoGoal = 0,        // navigation enabled without a goal (or goal refused): the rover is held
  Planning = 1,      // costing the map, no path yet
  Following = 2,     // a path to the goal (or to the map edge towards it) exists
  NoPath = 3,        // no traversable path: STOP
  GoalReached = 4,   // within the goal tolerance: STOP
};

struct PlannedPath {
  static constexpr int kMaxPoints = 160;  // > the diagonal of the largest planner window (cells)
  std::int64_t stamp_ns = 0;
  std::uint32_t plan_id = 0;              // increments with every replan
  PlanState state = PlanState::NoGoal;
  std::int32_t count = 0;                 // points in x_m / y_m (world, cell centres, start first)
  float x_m[kMaxPoints] = {};
  float y_m[kMaxPoints] = {};
  float cost = 0.0f;                      // planner cost (metres-equivalent)
  float length_m = 0.0f;
  bool reaches_goal = false;              // false: the path ends on the window edge towards the goal
};

// The slip check's learned hazards (SlipCheck -> PlannerStage, a Topic value): places where the
// rover measured slip above its limit. The planner prices every map cell whose centre lies within
// radius_m of a live hazard lethal, for any planner, until until_ns (INT64_MAX: for ever).
struct SlipHazards {
  static constexpr int kMaxHazards = 32;
  std::int32_t count = 0;
  float x_m[kMaxHazards] = {};        // world frame
  float y_m[kMaxHazards] = {};
  float radius_m[kMaxHazards] = {};
  std::int64_t until_ns[kMaxHazards] = {};
};

// What the slip check asks of the drive (SlipCheck -> PathFollower, a Topic value).
enum class SlipCheckMode : std::uint8_t {
  Clear = 0,       // follow the planner's paths
  BackingOut = 1,  // drive backward through back_x_m / back_y_m (nearest first), ignoring the plan
  GaveUp = 2,      // tripped more than its limit: STOP for good
};

struct SlipCheckState {
  static constexpr int kMaxBackPoints = 64;
  SlipCheckMode mode = SlipCheckMode::Clear;
  std::uint32_t trips = 0;
  std::int32_t back_count = 0;        // points of the back-out path (the path driven, newest first)
  float back_x_m[kMaxBackPoints] = {};
  float back_y_m[kMaxBackPoints] = {};
};

// The terrain evidence of one map cell (storage index of the ElevationMap): P(T | A) as the slip
// predictor uses it (voted with its neighbours). False: the cell is not classified.
class CellEvidence {
 public:
  virtual ~CellEvidence() = default;
  virtual bool evidence(std::int32_t map_cell, ClassDistribution& out) const = 0;
};

}  // namespace slipnav
