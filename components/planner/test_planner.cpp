#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "components/planner/CostToGoMemory.hpp"
#include "components/planner/GridPlanner.hpp"
#include "components/planner/TraversalCost.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

struct Grid {
  Grid(int w, int h) : width(w), height(h), cost(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0f) {}
  float& at(int x, int y) {
    const int i = y * width + x;
    return cost[static_cast<std::size_t>(i)];
  }
  PlanQuery query(GridCell s, GridCell g) const {
    PlanQuery q;
    q.cell_cost = cost.data();
    q.width = width;
    q.height = height;
    q.cell_m = 0.4;
    q.start = s;
    q.goal = g;
    return q;
  }
  int width, height;
  std::vector<float> cost;
};

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(arena.reserve(4 << 20));
    ASSERT_EQ(planner.init(arena, 100 * 100), Status::Ok);
  }
  InitArena arena;
  GridPlanner planner;
};

}  // namespace

TEST_F(PlannerTest, FreeGridGivesOctileShortestPath) {
  Grid grid(20, 20);
  PlanResult r;
  ASSERT_EQ(planner.plan(grid.query({0, 0}, {10, 4}), r), Status::Ok);
  EXPECT_NEAR(r.length_m, 0.4 * (6 + 4 * std::sqrt(2.0)), 1e-9);
  EXPECT_EQ(r.cells[0].x, 0);
  EXPECT_EQ(r.cells[r.length - 1].x, 10);
  EXPECT_EQ(r.cells[r.length - 1].y, 4);
  for (int i = 1; i < r.length; ++i) {  // consecutive cells are neighbours
    EXPECT_LE(std::abs(r.cells[i].x - r.cells[i - 1].x), 1);
    EXPECT_LE(std::abs(r.cells[i].y - r.cells[i - 1].y), 1);
  }
}

TEST_F(PlannerTest, DetoursAroundWallAndExpensiveCells) {
  Grid grid(20, 20);
  for (int y = 0; y < 15; ++y) grid.at(10, y) = 1.0e30f;  // wall with a gap at the top
  PlanResult r;
  ASSERT_EQ(planner.plan(grid.query({2, 2}, {18, 2}), r), Status::Ok);
  bool crossed_in_gap = false;
  for (int i = 0; i < r.length; ++i) {
    EXPECT_FALSE(r.cells[i].x == 10 && r.cells[i].y < 15);
    if (r.cells[i].x == 10) crossed_in_gap = true;
  }
  EXPECT_TRUE(crossed_in_gap);
  // An expensive (sandy) band on the straight line: the cheap detour wins when it is worth it.
  Grid band(20, 9);
  for (int y = 0; y < 7; ++y) band.at(10, y) = 50.0f;
  PlanResult straight;
  ASSERT_EQ(planner.plan(band.query({2, 3}, {18, 3}), straight), Status::Ok);
  for (int i = 0; i < straight.length; ++i) EXPECT_FALSE(straight.cells[i].x == 10 && straight.cells[i].y < 7);
}

TEST_F(PlannerTest, DirectionalCostMakesUphillExpensiveButContourCheap) {
  // A band of cells at x = 8..11 that is expensive to enter moving +x (uphill sand) only.
  Grid grid(20, 12);
  std::vector<float> dir(static_cast<std::size_t>(8 * 20 * 12), 0.0f);
  for (int y = 0; y < 10; ++y) {
    for (int x = 8; x < 12; ++x) {
      for (int k = 0; k < 8; ++k) {
        const int i = k * 240 + y * 20 + x;
        if (kMoveDx[k] > 0) dir[static_cast<std::size_t>(i)] = 40.0f;
      }
    }
  }
  PlanQuery q = grid.query({2, 3}, {18, 3});
  PlanResult plain;
  ASSERT_EQ(planner.plan(q, plain), Status::Ok);
  EXPECT_NEAR(plain.length_m, 0.4 * 16, 1e-9);  // isotropic: straight through
  q.directional_cost = dir.data();
  PlanResult aware;
  ASSERT_EQ(planner.plan(q, aware), Status::Ok);
  for (int i = 1; i < aware.length; ++i) {
    const bool entered_band_moving_x = aware.cells[i].x >= 8 && aware.cells[i].x < 12 && aware.cells[i].y < 10 &&
                                       aware.cells[i].x > aware.cells[i - 1].x;
    EXPECT_FALSE(entered_band_moving_x) << "step " << i;
  }
  EXPECT_GT(aware.length_m, plain.length_m);  // the detour around the band's end
}

TEST_F(PlannerTest, UnreachableGoalAndBadQueries) {
  Grid grid(10, 10);
  for (int y = 0; y < 10; ++y) grid.at(5, y) = 1.0e30f;
  PlanResult r;
  EXPECT_EQ(planner.plan(grid.query({0, 0}, {9, 9}), r), Status::Empty);
  EXPECT_EQ(planner.plan(grid.query({0, 0}, {10, 9}), r), Status::InvalidArgument);
  grid.at(0, 0) = std::nanf("");
  EXPECT_EQ(planner.plan(grid.query({0, 0}, {3, 3}), r), Status::Empty);  // NaN cost = blocked
  Grid big(200, 200);
  EXPECT_EQ(planner.plan(big.query({0, 0}, {1, 1}), r), Status::CapacityExceeded);
}

TEST_F(PlannerTest, DeterministicAndAllocationFree) {
  ASSERT_TRUE(heap::counting_works());
  Grid grid(60, 60);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) grid.at(x, y) = static_cast<float>(((x * 7 + y * 13) % 11) / 5.0);
  }
  const PlanQuery q = grid.query({1, 1}, {58, 57});
  PlanResult a;
  PlanResult b;
  std::vector<GridCell> first;
  {
    heap::ScopedCount count;
    ASSERT_EQ(planner.plan(q, a), Status::Ok);
    EXPECT_EQ(count.allocations(), 0u);
  }
  first.assign(a.cells, a.cells + a.length);
  const double cost = a.cost;
  ASSERT_EQ(planner.plan(q, b), Status::Ok);
  ASSERT_EQ(b.length, static_cast<std::int32_t>(first.size()));
  EXPECT_EQ(b.cost, cost);
  for (int i = 0; i < b.length; ++i) {
    EXPECT_EQ(b.cells[i].x, first[static_cast<std::size_t>(i)].x);
    EXPECT_EQ(b.cells[i].y, first[static_cast<std::size_t>(i)].y);
  }
}

}  // namespace slipnav

namespace slipnav {

// Exit costs: a goal beyond the window is reached through the edge cell minimising
// g + exit_cost; a wall across the direct line sends the path through its gap.
TEST_F(PlannerTest, ExitCostsPickTheCheapestEdgeCell) {
  Grid grid(20, 20);
  std::vector<float> exits(grid.cost.size(), 1.0e30f);
  for (int y = 0; y < 20; ++y) {
    const int i = y * 20 + 19;
    exits[static_cast<std::size_t>(i)] = static_cast<float>(std::abs(y - 10));
  }
  PlanQuery q = grid.query({0, 10}, {0, 0});  // goal ignored with exit costs
  q.exit_cost = exits.data();
  PlanResult r;
  ASSERT_EQ(planner.plan(q, r), Status::Ok);
  EXPECT_EQ(r.goal.x, 19);
  EXPECT_EQ(r.goal.y, 10);
  EXPECT_NEAR(r.length_m, 0.4 * 19, 1e-9);
  for (int y = 0; y < 18; ++y) grid.at(10, y) = 1.0e30f;  // wall, gap at y = 18, 19
  ASSERT_EQ(planner.plan(q, r), Status::Ok);
  bool through_gap = false;
  for (int i = 0; i < r.length; ++i) through_gap = through_gap || (r.cells[i].x == 10 && r.cells[i].y >= 18);
  EXPECT_TRUE(through_gap);
  // The cheapest total, not the nearest exit: the edge cell at the gap's height costs 8 to exit,
  // going back down to y = 10 along the edge costs more than 8 · 0.4 m... both are valid; the
  // result must be no worse than the straight exit at y = 18 with its cost.
  EXPECT_LE(r.cost, 0.4 * (std::hypot(10.0, 8.0) * 1.5 + 9 + 8) + 1e-9);
  for (int y = 0; y < 20; ++y) grid.at(10, y) = 1.0e30f;  // closed wall: no exit reachable
  EXPECT_EQ(planner.plan(q, r), Status::Empty);
}

// The cost-to-go memory: a place's value only rises; a place aliasing onto a slot replaces it;
// bound_near gives the values around less the distance; disabled or bad input remembers nothing.
TEST(CostToGoMemory, ValuesRiseAliasesReplaceAndNeighboursBound) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1 << 20));
  CostToGoMemory off;
  ASSERT_EQ(off.init(arena, 0, 1.2), Status::Ok);
  double v = -1.0;
  EXPECT_FALSE(off.raise(0.0, 0.0, 5.0));
  EXPECT_FALSE(off.lookup(0.0, 0.0, v));
  CostToGoMemory bad;
  EXPECT_EQ(bad.init(arena, 8, 0.0), Status::InvalidArgument);
  CostToGoMemory m;
  ASSERT_EQ(m.init(arena, 8, 1.2), Status::Ok);
  EXPECT_FALSE(m.lookup(0.5, 0.5, v));
  EXPECT_TRUE(m.raise(0.5, 0.5, 10.0));
  EXPECT_TRUE(m.raise(1.0, 1.0, 7.0));  // the same coarse cell, lower: kept at 10
  ASSERT_TRUE(m.lookup(0.1, 1.1, v));
  EXPECT_DOUBLE_EQ(v, 10.0);
  EXPECT_TRUE(m.raise(0.2, 0.2, 12.0));
  ASSERT_TRUE(m.lookup(0.5, 0.5, v));
  EXPECT_DOUBLE_EQ(v, 12.0);
  EXPECT_EQ(m.places(), 1u);
  // bound_near from the next cell: 12 less the distance to the cell centre (0.6, 0.6).
  ASSERT_TRUE(m.bound_near(1.8, 0.6, v));
  EXPECT_NEAR(v, 12.0 - 1.2, 1e-6);
  EXPECT_FALSE(m.bound_near(3.0, 0.6, v));  // two cells away: nothing
  // 8 slots a side: the cell 8 cells east aliases onto the same slot and replaces it.
  EXPECT_TRUE(m.raise(0.5 + 8 * 1.2, 0.5, 3.0));
  EXPECT_FALSE(m.lookup(0.5, 0.5, v));
  ASSERT_TRUE(m.lookup(0.5 + 8 * 1.2, 0.5, v));
  EXPECT_DOUBLE_EQ(v, 3.0);
  EXPECT_EQ(m.places(), 1u);
  EXPECT_TRUE(m.raise(-0.5, -0.5, 1.0));  // negative coordinates: their own cell
  EXPECT_EQ(m.places(), 2u);
  EXPECT_FALSE(m.raise(std::nan(""), 0.0, 1.0));
  EXPECT_FALSE(m.raise(0.0, 0.0, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(m.lookup(1e300, 0.0, v));
}

}  // namespace slipnav

namespace slipnav {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

// A learned model's support, as the rover's are: sand answered only up to 10 degrees of pitch
// without roll (3 % a degree uphill), soil only within 5 degrees of level (3 %). Forward slip, σ 2 %.
struct SupportLimited {
  int terrain = 0;  // 0 soil, 1 sand
  int* asked = nullptr;
  bool operator()(double pitch_rad, double roll_rad, double& slip_pct, double& sigma_pct) const {
    if (asked != nullptr) ++*asked;
    const double p = pitch_rad * kDegPerRad, r = std::fabs(roll_rad * kDegPerRad);
    sigma_pct = 2.0;
    if (terrain == 1) {
      if (p > 10.0 + 1e-9 || r > 1.0) return false;
      slip_pct = 3.0 * (p > 0.0 ? p : 0.0);
      return true;
    }
    if (std::fabs(p) > 5.0 || r > 5.0) return false;
    slip_pct = 3.0;
    return true;
  }
};

// The task's case: a 16 m crossing of 20-degree sand the model has no answer for, against an 11 m
// detour over soil it has no answer for either (8 degrees of roll). The flat rule prices both at
// 2.0 a cell length (48 against 33); the nearest-answer rule at 3.0 (the sand answered at 10
// degrees: 30 % + σ, rising at least 3 % a degree beyond: capped at the lethal 60 %) and 1.05
// (level soil: 3 % + σ + 2 % a degree of the 8 moved), so the crossing costs over twice the detour.
TEST(TraversalCost, NoAnswerNearestPricesUnknownSandUphillWellAboveASoilDetour) {
  TraversalCostConfig c;
  c.no_answer_nearest = true;
  std::uint32_t questions = 0;
  const float sand = no_answer_nearest_cost(c, 20.0 / kDegPerRad, 0.0, SupportLimited{1}, questions);
  EXPECT_EQ(questions, 1u);  // (20, 0) was the question already asked: 10 degrees answers
  const float soil = no_answer_nearest_cost(c, 0.0, 8.0 / kDegPerRad, SupportLimited{0}, questions);
  EXPECT_EQ(questions, 2u);  // (0, 0): one question (the rungs at pitch 0 coincide)
  EXPECT_FLOAT_EQ(sand, 3.0f);
  EXPECT_NEAR(soil, 0.05 * (3.0 + 2.0 + 2.0 * 8.0), 1e-6);
  const double crossing = 16.0 * (1.0 + sand), detour = 11.0 * (1.0 + soil);
  EXPECT_GT(crossing, 2.0 * detour);
  EXPECT_LT(16.0 * 3.0, 2.0 * 11.0 * 3.0);  // the flat rule: not even twice
}

// Uphill beyond the support: the slip grows at least as fast as it did from level to the rung
// answered (the secant, here 3 % a degree), not only at the base rate (2 %): 15 degrees of sand
// answered at 7.5 (22.5 % + σ) costs 0.05 × (24.5 + 3 × 7.5) = 2.35, above the flat 2.0 (at the
// base rate it would be 1.975, below it).
TEST(TraversalCost, NoAnswerNearestExtrapolatesUphillAtLeastAlongTheSecant) {
  TraversalCostConfig c;
  c.no_answer_nearest = true;
  std::uint32_t questions = 0;
  const float sand = no_answer_nearest_cost(c, 15.0 / kDegPerRad, 0.0, SupportLimited{1}, questions);
  EXPECT_NEAR(sand, 0.05 * (24.5 + 3.0 * 7.5), 1e-5);
  EXPECT_GT(sand, static_cast<float>(c.no_answer_cost));
}

// A lethal answer at a gentler uphill pitch is a lower bound: lethal. Downhill the same answer
// (the rung is less downhill, so more slip than the move's) is priced, capped, never lethal; no
// rung answering (an untrained class) is no_answer_cost; at most kNearestRungs questions.
TEST(TraversalCost, NoAnswerNearestIsLethalOnlyOnALethalUphillBoundAndBounded) {
  TraversalCostConfig c;
  c.no_answer_nearest = true;
  auto lethal = [](double, double, double& s, double& g) {
    s = 90.0;
    g = 1.0;
    return true;
  };
  std::uint32_t q = 0;
  EXPECT_GE(no_answer_nearest_cost(c, 20.0 / kDegPerRad, 0.1, lethal, q), kLethalCost);
  EXPECT_FLOAT_EQ(no_answer_nearest_cost(c, -20.0 / kDegPerRad, 0.1, lethal, q),
                  static_cast<float>(0.05 * c.slip.lethal_slip_pct));
  int asked = 0;
  auto none = [&](double, double, double&, double&) {
    ++asked;
    return false;
  };
  EXPECT_FLOAT_EQ(no_answer_nearest_cost(c, 20.0 / kDegPerRad, 0.1, none, q), static_cast<float>(c.no_answer_cost));
  EXPECT_EQ(asked, kNearestRungs);
}


// Never-driven terrain (no_answer_unlearned_cost): classes 0 soil and 1 sand learned as
// SupportLimited, class 2 never. Each class is asked alone; the dearest learned answer prices the
// move, capped at the lethal slip's cost and never lethal. Level ground across 4 degrees of roll:
// soil answers at the move's slopes (3 % + σ 2 = 0.25), sand only at no roll (0 + σ + 2 % a degree
// of the 4 dropped = 0.5): 0.5, dearer than soil, below the flat 2.0. 20 degrees uphill: sand's
// nearest answer is capped at 3.0 (not lethal), and the search stops there (class 2 not asked).
TEST(TraversalCost, NoAnswerUnlearnedIsPricedByTheWorstLearnedClassCappedNotLethal) {
  TraversalCostConfig c;
  c.no_answer_unlearned_worst = true;
  int asked_never = 0;
  auto ask_class = [&](std::int32_t cls, double p, double r, double& m, double& g) {
    if (cls == 2) {
      ++asked_never;
      return false;
    }
    return SupportLimited{cls}(p, r, m, g);
  };
  std::uint32_t q = 0;
  bool answered = false;
  const float level = no_answer_unlearned_cost(c, 0.0, 4.0 / kDegPerRad, 3, ask_class, q, answered);
  EXPECT_TRUE(answered);
  EXPECT_NEAR(level, 0.05 * (0.0 + 2.0 + 2.0 * 4.0), 1e-6);
  EXPECT_LT(level, static_cast<float>(c.no_answer_cost));
  EXPECT_EQ(asked_never, 2);  // (0, 4°), then (0, 0) once: the rungs at pitch 0 coincide
  TraversalCostConfig floored = c;  // unlearned_floor_cost: the price only raises the flat one
  floored.unlearned_floor_cost = c.no_answer_cost;
  EXPECT_FLOAT_EQ(no_answer_unlearned_cost(floored, 0.0, 4.0 / kDegPerRad, 3, ask_class, q, answered),
                  static_cast<float>(c.no_answer_cost));
  q = 0;
  asked_never = 0;
  const float up = no_answer_unlearned_cost(c, 20.0 / kDegPerRad, 0.0, 3, ask_class, q, answered);
  EXPECT_FLOAT_EQ(up, static_cast<float>(0.05 * c.slip.lethal_slip_pct));
  EXPECT_LT(up, kLethalCost);
  EXPECT_EQ(asked_never, 0);  // the cap was reached at sand
  // A class answering lethal slip at the move's slopes: capped at the lethal slip's cost, not lethal.
  auto lethal = [](std::int32_t, double, double, double& m, double& g) {
    m = 90.0;
    g = 1.0;
    return true;
  };
  EXPECT_FLOAT_EQ(no_answer_unlearned_cost(c, 20.0 / kDegPerRad, 0.0, 3, lethal, q, answered),
                  static_cast<float>(0.05 * c.slip.lethal_slip_pct));
  // No class answers: no_answer_cost, answered false, at most 1 + kNearestRungs questions a class.
  auto none = [](std::int32_t, double, double, double&, double&) { return false; };
  q = 0;
  EXPECT_FLOAT_EQ(no_answer_unlearned_cost(c, 20.0 / kDegPerRad, 0.1, kMaxTerrainClasses + 5, none, q, answered),
                  static_cast<float>(c.no_answer_cost));
  EXPECT_FALSE(answered);
  EXPECT_EQ(q, static_cast<std::uint32_t>(kMaxTerrainClasses * (1 + kNearestRungs)));
}

}  // namespace
}  // namespace slipnav
