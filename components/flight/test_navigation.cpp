// The onboard planner and the path follower over a synthetic map: a sand slope across the
// straight line to the goal (the slip-aware planner goes around it, the geometric one over it),
// goal reached / in an obstacle / refused -> STOP with an event, a stale path -> STOP, the work
// charged to the budget (a replan spans several runs), and no heap after init.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "components/flight/PathFollower.hpp"
#include "components/flight/PlannerStage.hpp"
#include "components/flight/test/SetPose.hpp"
#include "components/map/test/TestHarness.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr double kDeg = 57.29577951308232;

// A 25-degree ridge rising along +x between x = 2 and 4.5 (then falling), |y| < 3.5 sand.
double ridge_height(double x, double y) {
  const double t = std::tan(25.0 / kDeg);
  double h = 0.0;
  if (x > 2.0 && x < 4.5) h = (x - 2.0) * t;
  else if (x >= 4.5 && x < 7.0) h = (7.0 - x) * t;
  (void)y;
  return h;
}
bool sand(double x, double y) { return std::fabs(y) < 3.5 && x > 1.0 && x < 8.0; }

class FakeEvidence final : public CellEvidence {
 public:
  explicit FakeEvidence(const ElevationMap& map) : map_(map) {}
  bool evidence(std::int32_t cell, ClassDistribution& out) const override {
    if (cell < 0) return false;
    double x = 0, y = 0;
    map_.cell_centre(cell, x, y);
    out = ClassDistribution{};
    out.class_count = 2;
    out.best = sand(x, y) ? 1 : 0;
    out.p[out.best] = 1.0f;
    out.confidence = 1.0f;
    return true;
  }

 private:
  const ElevationMap& map_;
};

// Sand: 4 % per degree uphill (25 deg -> 100 %), soil 1 % per degree.
class FakeSlip final : public SlipModel {
 public:
  bool predict(std::int32_t c, SlipAxis axis, double pitch, double, double& slip, double& sigma) const override {
    const double deg = pitch * kDeg;
    slip = axis == SlipAxis::X ? (deg > 0 ? deg : 0.0) * (c == 1 ? 4.0 : 1.0) : 0.0;
    sigma = 1.0;
    return true;
  }
};

// As a learned model: answers only near the slopes it was driven on (pitch up to 15 degrees,
// roll within 3), sand 5 % per degree uphill (60 % at 12 degrees), soil 1 % per degree.
class SupportLimitedSlip final : public SlipModel {
 public:
  bool predict(std::int32_t c, SlipAxis axis, double pitch, double roll, double& slip, double& sigma) const override {
    const double deg = pitch * kDeg;
    if (deg > 15.0 || std::fabs(roll * kDeg) > 3.0) return false;
    slip = axis == SlipAxis::X ? (deg > 0 ? deg : 0.0) * (c == 1 ? 5.0 : 1.0) : 0.0;
    sigma = 1.0;
    return true;
  }
};

using FixedPose = testing_support::SetPose;

struct Rig {
  explicit Rig(bool use_slip, double goal_x = 20.0, double goal_y = 0.0, const SlipModel* model = nullptr,
               const PlannerConfig& base = PlannerConfig{})
      : map(map_config()), evidence(map) {
    EXPECT_TRUE(h.ok);
    PlannerConfig pc = base;
    pc.has_goal = true;
    pc.goal_x_m = goal_x;
    pc.goal_y_m = goal_y;
    pc.use_slip = use_slip;
    planner = std::make_unique<PlannerStage>(map, evidence, pose, model != nullptr ? *model : slip, pc);
    follower = std::make_unique<PathFollower>(pose);
    follower->connect(planner->path());
    EXPECT_EQ(h.init(map), Status::Ok);
    EXPECT_EQ(h.init(*planner), Status::Ok);
    EXPECT_EQ(h.init(*follower), Status::Ok);
    h.seal();
    map.recentre(0.0, 0.0);
    std::vector<MapPoint> pts;
    // Integer counters; the coordinates are accumulated as before (121 samples per axis: the
    // accumulated -6 + 120 * 0.1 stays just below 6).
    double y = -6.0;
    for (int iy = 0; iy < 121; ++iy, y += 0.1) {
      double x = -6.0;
      for (int ix = 0; ix < 121; ++ix, x += 0.1) {
        pts.push_back({static_cast<float>(x + 0.05), static_cast<float>(y + 0.05),
                       static_cast<float>(ridge_height(x + 0.05, y + 0.05))});
      }
    }
    EXPECT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
    WorkBudget unlimited;
    EXPECT_TRUE(map.update_slopes(unlimited));
  }
  static ElevationMapConfig map_config() {
    ElevationMapConfig c;
    c.size_m = 12.0f;
    c.cell_m = 0.4f;
    return c;
  }
  // Runs the planner (budget units a run) and the follower for `ticks` 100 Hz ticks; the planner
  // every 10th tick as its rate group does.
  void run(int ticks, std::uint32_t units = 3000) {
    for (int k = 0; k < ticks; ++k, ++tick) {
      const std::int64_t now = static_cast<std::int64_t>(tick) * 10000000;
      pose.pose.stamp_ns = now;
      if (tick % 10 == 9) {
        WorkBudget b(units);
        planner->step(CycleContext{tick, now, &b});
        max_used = b.used() > max_used ? b.used() : max_used;
      }
      WorkBudget light;
      follower->step(CycleContext{tick, now, &light});
    }
  }
  std::size_t count_events(const Component& c, std::uint8_t local) {
    std::size_t n = 0;
    Event e;
    while (h.events.pop(e)) {
      if (e.code == c.event_id(local)) ++n;
      seen.push_back(e);
    }
    return n;
  }
  bool path_enters_slope() const {
    const PlannedPath& p = planner->latest_path();
    for (int i = 0; i < p.count; ++i) {
      if (sand(p.x_m[i], p.y_m[i]) && p.x_m[i] > 2.0f && p.x_m[i] < 4.5f) return true;
    }
    return false;
  }
  testing_support::InitHarness h{8u << 20};
  ElevationMap map;
  FakeEvidence evidence;
  FakeSlip slip;
  FixedPose pose;
  std::unique_ptr<PlannerStage> planner;
  std::unique_ptr<PathFollower> follower;
  std::uint64_t tick = 0;
  std::uint32_t max_used = 0;
  std::vector<Event> seen;
};

}  // namespace

TEST(Navigation, SlipAwarePlannerGoesAroundTheSandSlopeGeometricGoesOver) {
  Rig slip(true);
  slip.run(100);
  ASSERT_EQ(slip.planner->state(), PlanState::Following);
  ASSERT_GT(slip.planner->latest_path().count, 5);
  EXPECT_FALSE(slip.path_enters_slope());
  EXPECT_FALSE(slip.planner->latest_path().reaches_goal);  // goal beyond the window: through the edge
  Rig geo(false);
  geo.run(100);
  ASSERT_EQ(geo.planner->state(), PlanState::Following);
  EXPECT_TRUE(geo.path_enters_slope());
  // Both drive: a fresh path ahead gives a forward command.
  EXPECT_TRUE(slip.follower->commands().latest().valid);
  EXPECT_GT(geo.follower->commands().latest().forward_mps, 0.1);
  EXPECT_EQ(geo.follower->stop_reason(), StopReason::None);
}

// Directional slip: one sand cell on the 25-degree ridge face (rising along +x), priced for each
// of the 8 move headings from its plane gradient. Straight up it (pitch 25 deg: 100 %) the move is
// lethal; across it (pitch 0, roll 25 deg) or down it the same cell is cheap (FakeSlip: slip grows
// with the uphill pitch only), and the diagonal uphill moves lie between.
TEST(Navigation, DirectionalSlipDiffersForUphillAndCrossSlopeMovesOnTheSameCell) {
  Rig r(true);
  r.run(100);
  ASSERT_EQ(r.planner->state(), PlanState::Following);
  const std::int32_t n = r.planner->window_cells();
  const double h = r.map.cell_m();
  const auto ix = static_cast<std::int32_t>(std::floor(3.1 / h) - static_cast<double>(r.map.origin_gx()));
  const auto iy = static_cast<std::int32_t>(std::floor(0.1 / h) - static_cast<double>(r.map.origin_gy()));
  ASSERT_TRUE(ix > 0 && iy > 0 && ix < n && iy < n);
  const auto cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  auto cost = [&](int k) { return r.planner->directional_costs()[static_cast<std::size_t>(k) * cells +
                                                                 static_cast<std::size_t>(iy * n + ix)]; };
  auto move = [](int dx, int dy) {
    for (int k = 0; k < 8; ++k) {
      if (kMoveDx[k] == dx && kMoveDy[k] == dy) return k;
    }
    return -1;
  };
  EXPECT_GE(cost(move(1, 0)), kLethalCost);   // uphill: 100 % predicted
  EXPECT_LT(cost(move(0, 1)), 0.1f);          // along the contour: 0 % (+ sigma)
  EXPECT_LT(cost(move(0, -1)), 0.1f);
  EXPECT_LT(cost(move(-1, 0)), 0.1f);         // downhill
  // Diagonal uphill: pitch atan(tan 25 / sqrt 2) = 18.3 deg, 73 % + sigma: lethal too (> 60 %).
  EXPECT_GE(cost(move(1, 1)), kLethalCost);
  EXPECT_LT(cost(move(-1, 1)), 0.1f);         // diagonal downhill
}

// A learned model without an answer for the 25-degree sand ridge (it learned up to 15 degrees):
// "no valid answer" alone (2.0) is cheaper than the detour and the planner goes over; the answer
// at a gentler pitch (12.5 degrees: 62.5 %, lethal) bounds the ridge's slip from below and the
// planner goes around.
TEST(Navigation, NoAnswerUphillIsBoundedByTheAnswerAtAGentlerPitch) {
  SupportLimitedSlip learned;
  PlannerConfig with;
  with.cost.no_answer_nearest = false;  // the rule before the nearest answer
  PlannerConfig without = with;
  without.no_answer_bound_factors[0] = 0.0;
  Rig plain(true, 20.0, 0.0, &learned, without);
  plain.run(100);
  ASSERT_EQ(plain.planner->state(), PlanState::Following);
  EXPECT_TRUE(plain.path_enters_slope());
  EXPECT_EQ(plain.planner->moves_bounded(), 0u);
  Rig bounded(true, 20.0, 0.0, &learned, with);
  bounded.run(100);
  ASSERT_EQ(bounded.planner->state(), PlanState::Following);
  EXPECT_FALSE(bounded.path_enters_slope());
  EXPECT_GT(bounded.planner->moves_bounded_lethal(), 0u);
  EXPECT_GT(bounded.planner->moves_no_answer(), bounded.planner->moves_bounded());  // downhill: no bound
}

// The nearest-answer rule (TraversalCostConfig::no_answer_nearest) on the same ridge and model:
// the 25-degree sand is answered at 12.5 degrees (62.5 % + σ: a lethal lower bound), the
// cross-slope moves at no roll, so the planner goes around; every question is charged and a
// replan still fits its second (the same replan count as without the rule).
TEST(Navigation, NoAnswerNearestSendsThePlannerAroundTheRidgeWithinTheReplanBudget) {
  SupportLimitedSlip learned;
  PlannerConfig nearest;
  nearest.cost.no_answer_nearest = true;
  Rig r(true, 20.0, 0.0, &learned, nearest);
  r.run(100);
  ASSERT_EQ(r.planner->state(), PlanState::Following);
  EXPECT_FALSE(r.path_enters_slope());
  EXPECT_GT(r.planner->moves_bounded_lethal(), 0u);
  EXPECT_GT(r.planner->moves_bounded(), r.planner->moves_bounded_lethal());  // priced, not only lethal
  r.run(300);
  EXPECT_GE(r.planner->replans(), 3u);
  EXPECT_LE(r.max_used, 3000u + 8u * kNearestRungs);  // one cell's questions past the budget at most
}

// Never-driven terrain (TraversalCostConfig::no_answer_unlearned_worst): a model that learned sand
// only (SupportLimitedSlip's class 1), so soil has no field at all. Without the rule every soil move
// costs 2.0; with it soil is priced as the worst learned class (sand) would be there: level soil
// 0.05 (0 % + σ 1 %), uphill on the 25-degree soil ridge 3.0 (sand's lethal answer at 12.5 degrees,
// capped: never lethal), counted, every question charged.
TEST(Navigation, NeverDrivenTerrainIsPricedByTheWorstLearnedClassAndCounted) {
  struct SandOnly final : public SlipModel {
    SupportLimitedSlip inner;
    bool predict(std::int32_t c, SlipAxis axis, double pitch, double roll, double& slip, double& sigma) const override {
      return c == 1 && inner.predict(c, axis, pitch, roll, slip, sigma);
    }
  } learned;
  PlannerConfig flat, worst;
  worst.cost.no_answer_unlearned_worst = true;
  Rig a(true, 20.0, 0.0, &learned, flat);
  Rig b(true, 20.0, 0.0, &learned, worst);
  a.run(100);
  b.run(100);
  ASSERT_EQ(b.planner->state(), PlanState::Following);
  EXPECT_EQ(a.planner->moves_unlearned(), 0u);
  EXPECT_GT(b.planner->moves_unlearned(), 0u);
  const std::int32_t n = b.planner->window_cells();
  const auto cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  auto cost = [&](const Rig& r, double x, double y, int k) {
    const double h = r.map.cell_m();
    const auto ix = static_cast<std::int32_t>(std::floor(x / h) - static_cast<double>(r.map.origin_gx()));
    const auto iy = static_cast<std::int32_t>(std::floor(y / h) - static_cast<double>(r.map.origin_gy()));
    EXPECT_TRUE(ix > 0 && iy > 0 && ix < n && iy < n);
    return r.planner->directional_costs()[static_cast<std::size_t>(k) * cells + static_cast<std::size_t>(iy * n + ix)];
  };
  int up = -1;
  for (int k = 0; k < 8; ++k) {
    if (kMoveDx[k] == 1 && kMoveDy[k] == 0) up = k;
  }
  ASSERT_GE(up, 0);
  EXPECT_FLOAT_EQ(cost(a, -2.9, -4.9, up), 2.0f);  // level soil, flat rule
  EXPECT_NEAR(cost(b, -2.9, -4.9, up), 0.05f, 1e-6);
  EXPECT_FLOAT_EQ(cost(a, 3.1, -4.9, up), 2.0f);  // up the soil ridge
  EXPECT_FLOAT_EQ(cost(b, 3.1, -4.9, up), 3.0f);
  b.run(300);
  EXPECT_GE(b.planner->replans(), 3u);
  EXPECT_LE(b.max_used, 3000u + 8u * (kNearestRungs + 2u * (1u + kNearestRungs)));  // one cell's questions past
}

TEST(Navigation, ReplanIsChargedAndSpansRuns) {
  Rig r(true);
  r.run(10);  // one planner run: 3000 units cost 333 of 900 cells, no plan yet
  EXPECT_EQ(r.planner->replans(), 0u);
  EXPECT_EQ(r.max_used, 2997u);
  r.run(30);
  EXPECT_EQ(r.planner->replans(), 1u);
  // Fixed rate: at most one replan a second.
  r.run(300);
  EXPECT_GE(r.planner->replans(), 3u);
  EXPECT_LE(r.planner->replans(), 4u);
  EXPECT_LE(r.max_used, 3000u);
}

TEST(Navigation, GoalReachedStopsWithAnEvent) {
  Rig r(true, 0.3, 0.2);
  r.run(20);
  EXPECT_EQ(r.planner->state(), PlanState::GoalReached);
  EXPECT_EQ(r.count_events(*r.planner, planner_event::kGoalReached), 1u);
  EXPECT_FALSE(r.follower->commands().latest().valid);  // STOP
  EXPECT_EQ(r.follower->stop_reason(), StopReason::GoalReached);
}

// Closed loop over flat ground (the pose moved by the follower's commands, unicycle): goals off
// the cell centres are reached. The path used to end at the centre of the first cell within the
// goal tolerance; a rover standing in such a cell but farther than the tolerance from the goal
// (0.75 m here: its cell's centre is 0.55 m from the goal) got a one-point path, which the
// follower refuses (STOP), and sat there until the progress monitor gave up (dune-crossing,
// docs/planning.md).
TEST(Navigation, GoalOffTheCellCentresIsReachedFromACellInsideTheTolerance) {
  struct Case {
    double x, y, goal_x, goal_y;
  };
  const Case cases[] = {{0.02, 0.02, 0.75, 0.2}, {0.0, 0.0, -3.2, -2.4}, {0.0, 0.0, -2.8, 3.6}};
  for (const Case& c : cases) {
    Rig r(true, c.goal_x, c.goal_y);
    double x = c.x, y = c.y, yaw = 0.0;
    int k = 0;
    for (; k < 12000 && r.planner->state() != PlanState::GoalReached; ++k) {
      r.pose.pose.t = Eigen::Vector3d(x, y, 0);
      r.pose.pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      r.run(1);
      const DriveCommand& cmd = r.follower->commands().latest();
      if (!cmd.valid) continue;
      yaw += cmd.yaw_rate_rad_s * 0.01;
      x += cmd.forward_mps * std::cos(yaw) * 0.01;
      y += cmd.forward_mps * std::sin(yaw) * 0.01;
    }
    EXPECT_EQ(r.planner->state(), PlanState::GoalReached)
        << "goal " << c.goal_x << ", " << c.goal_y << ": at " << x << ", " << y << " after " << k / 100 << " s";
    EXPECT_LE(std::hypot(c.goal_x - x, c.goal_y - y), 0.61);
    EXPECT_LT(k, 6000) << "goal " << c.goal_x << ", " << c.goal_y;  // a 4-5 m drive at 0.2 m/s: < 60 s
  }
}

TEST(Navigation, PathToAGoalInTheWindowEndsAtTheGoalPoint) {
  Rig r(true, -3.2, -2.4);
  r.run(40);
  ASSERT_EQ(r.planner->state(), PlanState::Following);
  const PlannedPath& p = r.planner->latest_path();
  ASSERT_TRUE(p.reaches_goal);
  ASSERT_GE(p.count, 2);
  EXPECT_FLOAT_EQ(p.x_m[p.count - 1], -3.2f);
  EXPECT_FLOAT_EQ(p.y_m[p.count - 1], -2.4f);
}

TEST(Navigation, GoalInsideAnObstacleStopsWithAnEvent) {
  Rig walled(true, 2.0, 0.0);
  // A 1 m block around the goal: the map flags it as a step (obstacle).
  std::vector<MapPoint> pts;
  // Integer counters, coordinates accumulated as before: 40 rows; 9 columns (the accumulated
  // 1.8 + 8 * 0.05 stays just below 2.2).
  double y = -1.0;
  for (int iy = 0; iy < 40; ++iy, y += 0.05) {
    double x = 1.8;
    for (int ix = 0; ix < 9; ++ix, x += 0.05) pts.push_back({static_cast<float>(x), static_cast<float>(y), 1.0f});
  }
  ASSERT_EQ(walled.map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  WorkBudget unlimited;
  walled.map.update_slopes(unlimited);
  walled.run(250);
  EXPECT_EQ(walled.planner->state(), PlanState::NoPath);
  EXPECT_EQ(walled.count_events(*walled.planner, planner_event::kNoPath), 1u);  // once, not every replan
  EXPECT_GE(walled.planner->no_path_plans(), 2u);
  EXPECT_FALSE(walled.follower->commands().latest().valid);
  EXPECT_EQ(walled.follower->stop_reason(), StopReason::NoPath);
}

TEST(Navigation, NonFiniteOrFarGoalIsRefused) {
  Rig nan_goal(true, std::nan(""), 0.0);
  nan_goal.run(20);
  EXPECT_EQ(nan_goal.planner->state(), PlanState::NoGoal);
  EXPECT_EQ(nan_goal.count_events(*nan_goal.planner, planner_event::kGoalRefused), 1u);
  EXPECT_FALSE(nan_goal.follower->commands().latest().valid);
  Rig far(true, 5000.0, 0.0);
  far.run(20);
  EXPECT_EQ(far.planner->state(), PlanState::NoGoal);
}

TEST(Navigation, FollowerStopsOnAStalePathAndTurnsTowardsAPathBehind) {
  Rig r(false);
  r.run(40);
  ASSERT_EQ(r.planner->state(), PlanState::Following);
  // The rover faces away from the path: turn in place first.
  r.pose.pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()));
  r.run(5);
  EXPECT_EQ(r.follower->commands().latest().forward_mps, 0.0);
  EXPECT_NE(r.follower->commands().latest().yaw_rate_rad_s, 0.0);
  // The planner stops publishing (its path ages past the follower's timeout): STOP.
  PathFollower lone(r.pose);
  Topic<PlannedPath> frozen;
  PlannedPath p = r.planner->latest_path();
  frozen.publish(p, p.stamp_ns);
  lone.connect(frozen);
  testing_support::InitHarness h(1u << 20);
  ASSERT_EQ(h.init(lone), Status::Ok);
  WorkBudget b;
  lone.step(CycleContext{0, p.stamp_ns, &b});
  EXPECT_TRUE(lone.commands().latest().valid);
  lone.step(CycleContext{500, p.stamp_ns + 5000000000, &b});
  EXPECT_FALSE(lone.commands().latest().valid);
  EXPECT_EQ(lone.stop_reason(), StopReason::StalePath);
}

// A rover that follows its paths but does not move (stuck, or dithering) gives up: STOP + event.
TEST(Navigation, NoProgressGivesUpWithAnEvent) {
  Rig r(false);
  r.run(2000);  // 20 replans: not yet
  EXPECT_FALSE(r.planner->gave_up());
  EXPECT_EQ(r.planner->state(), PlanState::Following);
  r.run(1000);
  EXPECT_TRUE(r.planner->gave_up());
  EXPECT_EQ(r.planner->state(), PlanState::NoPath);
  EXPECT_EQ(r.count_events(*r.planner, planner_event::kNoProgress), 1u);
  EXPECT_FALSE(r.follower->commands().latest().valid);
  EXPECT_EQ(r.follower->stop_reason(), StopReason::NoPath);
}

// A box of sand ridges open to the west (rising east at x 2..4.5 for |y| < 11.5, rising north at
// y 9..11.5 and south at y -9..-11.5 for x in -6..7; uphill sand is lethal), the rover inside it
// at the origin, the goal 40 m east. The 12 m window sees one end of the box at a time: the rover
// heads north, sees the north ridge and turns south; the north ridge scrolls out of the window
// and is forgotten, the rover sees the south ridge and turns north again: without a memory it
// goes back and forth for ever (the shape of dune-crossing seed 21, docs/planning.md). With the
// cost-to-go memory the ends it left keep what they were found to cost and it leaves the box.
namespace {
double box_ridge(double u) {
  const double t = std::tan(25.0 / kDeg);
  if (u > 0.0 && u < 2.5) return u * t;
  if (u >= 2.5 && u < 5.0) return (5.0 - u) * t;
  return 0.0;
}
double box_height(double x, double y) {
  double h = std::fabs(y) < 11.5 ? box_ridge(x - 2.0) : 0.0;
  if (x > -6.0 && x < 7.0) h = std::max(h, std::max(box_ridge(y - 9.0), box_ridge(-9.0 - y)));
  return h;
}

class AllSand final : public CellEvidence {
 public:
  bool evidence(std::int32_t cell, ClassDistribution& out) const override {
    if (cell < 0) return false;
    out = ClassDistribution{};
    out.class_count = 2;
    out.best = 1;
    out.p[1] = 1.0f;
    out.confidence = 1.0f;
    return true;
  }
};

struct BoxDrive {
  explicit BoxDrive(std::int32_t memory_side) : map(Rig::map_config()) {
    PlannerConfig pc;
    pc.has_goal = true;
    pc.goal_x_m = 40.0;
    pc.goal_y_m = 0.0;
    pc.memory_side = memory_side;
    pc.progress_window_s = 0;  // the test watches the drive itself
    planner = std::make_unique<PlannerStage>(map, evidence, pose, slip, pc);
    EXPECT_EQ(h.init(map), Status::Ok);
    EXPECT_EQ(h.init(*planner), Status::Ok);
    h.seal();
    see();
  }
  // Perfect perception of the window around the rover (it forgets what scrolls out).
  void see() {
    map.recentre(pose.pose.t.x(), pose.pose.t.y());
    pts.clear();
    for (int iy = 0; iy < 60; ++iy) {
      for (int ix = 0; ix < 60; ++ix) {
        const double x = std::floor(pose.pose.t.x()) - 6.0 + 0.1 + 0.2 * ix;
        const double y = std::floor(pose.pose.t.y()) - 6.0 + 0.1 + 0.2 * iy;
        pts.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(box_height(x, y))});
      }
    }
    EXPECT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(pose.pose.t.x(), pose.pose.t.y(), 1.5)), Status::Ok);
    WorkBudget unlimited;
    EXPECT_TRUE(map.update_slopes(unlimited));
  }
  // One second: the planner's ten runs, then the rover moves 1 m along the latest path.
  void second() {
    for (int k = 0; k < 100; ++k, ++tick) {
      const std::int64_t now = static_cast<std::int64_t>(tick) * 10000000;
      pose.pose.stamp_ns = now;
      WorkBudget b(3000);
      if (tick % 10 == 9) planner->step(CycleContext{tick, now, &b});
    }
    const PlannedPath& p = planner->latest_path();
    double x = pose.pose.t.x(), y = pose.pose.t.y(), left = 1.0;
    for (int i = 1; i < p.count && left > 0.0; ++i) {
      const double d = std::hypot(p.x_m[i] - x, p.y_m[i] - y);
      const double f = d > left ? left / d : 1.0;
      x += (p.x_m[i] - x) * f;
      y += (p.y_m[i] - y) * f;
      left -= d * f;
    }
    if (std::fabs(y - pose.pose.t.y()) > 0.3) {
      const int dir = y > pose.pose.t.y() ? 1 : -1;
      if (dir != heading_y && heading_y != 0) ++reversals;
      heading_y = dir;
    }
    pose.pose.t = Eigen::Vector3d(x, y, 0.0);
    see();
  }
  bool in_box() const { return pose.pose.t.x() > -6.0 && std::fabs(pose.pose.t.y()) < 11.5; }
  int heading_y = 0, reversals = 0;  // the sign of the last north-south move, its changes
  std::uint64_t tick = 0;
  FixedPose pose;
  AllSand evidence;
  FakeSlip slip;
  testing_support::InitHarness h{8u << 20};
  ElevationMap map;
  std::unique_ptr<PlannerStage> planner;
  std::vector<MapPoint> pts;
};
}  // namespace

TEST(Navigation, CostToGoMemoryLeadsTheRoverOutOfABoxItSeesOneEndOfAtATime) {
  BoxDrive forgetful(0);
  for (int s = 0; s < 240; ++s) forgetful.second();
  EXPECT_TRUE(forgetful.in_box());        // four minutes later still inside
  EXPECT_GE(forgetful.reversals, 6);      // going back and forth
  EXPECT_EQ(forgetful.planner->exits_remembered(), 0u);
  BoxDrive remembering(64);
  int out_s = -1;
  ASSERT_TRUE(heap::counting_works());
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;  // the memory's raise / bound_near on every replan allocate nothing
    for (int s = 0; s < 450 && out_s < 0; ++s) {
      remembering.second();
      if (!remembering.in_box()) out_s = s;
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(out_s, 0);
  EXPECT_GT(remembering.planner->exits_remembered(), 0u);
  EXPECT_EQ(remembering.planner->state(), PlanState::Following);
}

// The slip check's hazards: the geometric planner drives straight over the ridge (x 2..4.5) to
// the goal 20 m east; a learned hazard on its path (where a rover slipped) is lethal to it, so the
// next plan keeps every point out of the hazard's radius; the pass in hand restarts at once.
TEST(Navigation, SlipHazardIsLethalAndTheFollowerBacksOutWhileTheCheckSaysSo) {
  Rig r(false);
  Topic<SlipHazards> hazards;
  Topic<SlipCheckState> check;
  r.planner->connect_slip_check(hazards);
  r.follower->connect_slip_check(check);
  r.run(40);
  ASSERT_EQ(r.planner->state(), PlanState::Following);
  auto crosses = [&](double x, double y, double radius) {
    const PlannedPath& p = r.planner->latest_path();
    for (int i = 0; i < p.count; ++i) {
      if (std::hypot(p.x_m[i] - x, p.y_m[i] - y) < radius) return true;
    }
    return false;
  };
  ASSERT_TRUE(crosses(3.0, 0.0, 1.0));
  SlipHazards h;
  h.count = 1;
  h.x_m[0] = 3.0f;
  h.y_m[0] = 0.0f;
  h.radius_m[0] = 1.0f;
  h.until_ns[0] = std::numeric_limits<std::int64_t>::max();
  hazards.publish(h, 0);
  const std::uint64_t replans = r.planner->replans();
  r.run(40);
  EXPECT_GE(r.planner->replans(), replans + 1);
  EXPECT_EQ(r.planner->state(), PlanState::Following);
  EXPECT_FALSE(crosses(3.0, 0.0, 1.0 - 0.2));  // cell centres: within half a cell of the radius
  EXPECT_GT(r.planner->cells_slip_hazard(), 0u);
  // Backing out: the follower drives backward toward the back-out path behind the rover (its
  // rear leads), whatever the plan says; GaveUp: STOP for good.
  SlipCheckState st;
  st.mode = SlipCheckMode::BackingOut;
  st.back_count = 3;
  for (int i = 0; i < 3; ++i) st.back_x_m[i] = -0.5f * static_cast<float>(i + 1);
  check.publish(st, 0);
  r.run(10);
  EXPECT_TRUE(r.follower->commands().latest().valid);
  EXPECT_LT(r.follower->commands().latest().forward_mps, 0.0);
  EXPECT_NEAR(r.follower->commands().latest().yaw_rate_rad_s, 0.0, 1e-9);
  st.mode = SlipCheckMode::Clear;
  check.publish(st, 0);
  r.run(10);
  EXPECT_GT(r.follower->commands().latest().forward_mps, 0.0);
  st.mode = SlipCheckMode::GaveUp;
  check.publish(st, 0);
  r.run(10);
  EXPECT_FALSE(r.follower->commands().latest().valid);
  EXPECT_EQ(r.follower->stop_reason(), StopReason::SlipCheckGaveUp);
}

TEST(Navigation, NoHeapAfterInit) {
  ASSERT_TRUE(heap::counting_works());
  Rig slip(true);
  Rig geo(false);
  heap::ScopedCount count;
  slip.run(250);
  geo.run(250);
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_GE(slip.planner->replans(), 2u);
}

}  // namespace slipnav
