#include <gtest/gtest.h>

#include <cmath>

#include "components/slip_map/SlipMap.hpp"
#include "components/slip_map/SlipPredictor.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Class 0 "soil": slip_x = 2·pitch_deg, σ 2, valid for |pitch| < 20°.
// Class 1 "sand": slip_x = 5·pitch_deg, σ 5, valid only for pitch >= 0 (never saw downhill).
// Yaw: only soil answers. Y: nobody.
class FakeModel final : public SlipModel {
 public:
  bool predict(std::int32_t c, SlipAxis axis, double pitch_rad, double, double& slip, double& sigma) const override {
    const double deg = pitch_rad / kDeg;
    if (axis == SlipAxis::Y) return false;
    if (c == 0) {
      if (std::fabs(deg) >= 20.0) return false;
      slip = axis == SlipAxis::X ? 2.0 * deg : 1.0;
      sigma = 2.0;
      return true;
    }
    if (c == 1 && axis == SlipAxis::X) {
      if (deg < 0.0) return false;
      slip = 5.0 * deg;
      sigma = 5.0;
      return true;
    }
    return false;
  }
};

ClassDistribution dist(float p0, float p1) {
  ClassDistribution d;
  d.class_count = 2;
  d.p[0] = p0;
  d.p[1] = p1;
  d.best = p0 >= p1 ? 0 : 1;
  d.confidence = p0 >= p1 ? p0 : p1;
  return d;
}

}  // namespace

TEST(SlipPredictor, WinnerTakeAllUsesBestClassAndAddsClassSpread) {
  FakeModel model;
  SlipPredictorConfig cfg;
  cfg.mode = SlipMixMode::WinnerTakeAll;
  SlipPrediction out;
  ASSERT_TRUE(predict_cell_slip(dist(0.25f, 0.75f), 10 * kDeg, 0.0, model, cfg, out));
  EXPECT_NEAR(out.slip_pct[0], 50.0, 1e-9);
  // σ² = 5² + 0.25·(20 − 50)² = 25 + 225 = 250
  EXPECT_NEAR(out.sigma_pct[0], std::sqrt(250.0), 1e-9);
  EXPECT_TRUE(out.known);
}

TEST(SlipPredictor, SoftMixtureIsProbabilityWeighted) {
  FakeModel model;
  SlipPredictorConfig cfg;
  cfg.mode = SlipMixMode::SoftMixture;
  SlipPrediction out;
  ASSERT_TRUE(predict_cell_slip(dist(0.25f, 0.75f), 10 * kDeg, 0.0, model, cfg, out));
  // μ = 0.25·20 + 0.75·50 = 42.5; E[z²] = 0.25(4+400) + 0.75(25+2500) = 101 + 1893.75 = 1994.75
  EXPECT_NEAR(out.slip_pct[0], 42.5, 1e-9);
  EXPECT_NEAR(out.sigma_pct[0], std::sqrt(1994.75 - 42.5 * 42.5), 1e-9);
  // Yaw: only soil answers (mass 0.25 < 0.5) → that axis stays unanswered.
  EXPECT_EQ(out.sigma_pct[2], 0.0);
}

TEST(SlipPredictor, PredictionsAreBoundedToPhysicalSlip) {
  FakeModel model;
  SlipPredictorConfig cfg;
  cfg.mode = SlipMixMode::WinnerTakeAll;
  SlipPrediction out;
  // Sand at 30°: the fake linear model says 150%; no rover slips more than 100%.
  ASSERT_TRUE(predict_cell_slip(dist(0.0f, 1.0f), 30 * kDeg, 0.0, model, cfg, out));
  EXPECT_EQ(out.slip_pct[0], 100.0);
}

TEST(SlipPredictor, NoValidAnswerIsUnknownNeverZero) {
  FakeModel model;
  SlipPredictorConfig cfg;
  SlipPrediction out;
  // Downhill at -10°: sand (p 0.75) has no answer; soil's mass 0.25 < 0.5 → unknown.
  EXPECT_FALSE(predict_cell_slip(dist(0.25f, 0.75f), -10 * kDeg, 0.0, model, cfg, out));
  EXPECT_FALSE(out.known);
  cfg.mode = SlipMixMode::WinnerTakeAll;
  EXPECT_FALSE(predict_cell_slip(dist(0.25f, 0.75f), -10 * kDeg, 0.0, model, cfg, out));
  // Mostly soil downhill: WTA answers with soil's model.
  ASSERT_TRUE(predict_cell_slip(dist(0.75f, 0.25f), -10 * kDeg, 0.0, model, cfg, out));
  EXPECT_NEAR(out.slip_pct[0], -20.0, 1e-9);
  // No evidence at all, or a NaN slope: unknown.
  ClassDistribution none;
  EXPECT_FALSE(predict_cell_slip(none, 0.0, 0.0, model, cfg, out));
  EXPECT_FALSE(predict_cell_slip(dist(1.0f, 0.0f), std::nan(""), 0.0, model, cfg, out));
  // Too uncertain a class: unknown when a confidence floor is configured.
  cfg.min_class_confidence = 0.8;
  EXPECT_FALSE(predict_cell_slip(dist(0.75f, 0.25f), 5 * kDeg, 0.0, model, cfg, out));
}

ClassDistribution dist2(float p0) {
  ClassDistribution d;
  d.class_count = 2;
  d.p[0] = p0;
  d.p[1] = 1.0f - p0;
  d.best = p0 >= 0.5f ? 0 : 1;
  d.confidence = p0 >= 0.5f ? p0 : 1.0f - p0;
  return d;
}

TEST(SlipPredictor, NeighbourVoteOutvotesAnIsolatedMisclassification) {
  const ClassDistribution own = dist2(0.8f);  // says class 0, among neighbours that say class 1
  const ClassDistribution n1 = dist2(0.1f), n2 = dist2(0.2f), n3 = dist2(0.1f);
  ClassDistribution other = dist2(0.9f);
  other.class_count = 3;  // another model's distribution: ignored
  const ClassDistribution invalid;  // unclassified: ignored
  const ClassDistribution* around[6] = {&n1, &n2, &n3, &other, &invalid, nullptr};
  const ClassDistribution v = vote_with_neighbours(own, around, 6, 2.0f);
  // (2 * 0.8 + 0.1 + 0.2 + 0.1) / 5 = 0.4 for class 0
  EXPECT_NEAR(v.p[0], 0.4f, 1e-6f);
  EXPECT_NEAR(v.p[1], 0.6f, 1e-6f);
  EXPECT_EQ(v.best, 1);
  EXPECT_NEAR(v.confidence, 0.6f, 1e-6f);
  // Agreeing neighbours keep the class; no usable neighbour or weight 0 change nothing.
  const ClassDistribution a1 = dist2(0.9f);
  const ClassDistribution* agree[1] = {&a1};
  EXPECT_EQ(vote_with_neighbours(own, agree, 1, 2.0f).best, 0);
  const ClassDistribution* none[2] = {&invalid, nullptr};
  EXPECT_FLOAT_EQ(vote_with_neighbours(own, none, 2, 2.0f).p[0], 0.8f);
  EXPECT_FLOAT_EQ(vote_with_neighbours(own, around, 6, 0.0f).p[0], 0.8f);
  EXPECT_FALSE(vote_with_neighbours(invalid, around, 6, 2.0f).valid());
}

TEST(SlipMap, CostIsLinearUnknownIsNeutralAndHighSlipIsLethal) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1 << 20));
  SlipMap map;
  ASSERT_EQ(map.init(arena, 30, 30, 0.4), Status::Ok);
  SlipCostConfig cfg;
  cfg.weight_per_pct = 0.1;
  cfg.sigma_weight = 1.0;
  cfg.lethal_slip_pct = 50.0;
  cfg.unknown_cost = 0.7;
  map.set_config(cfg);
  map.set_origin(-6.0, -6.0);
  SlipPrediction p;
  p.known = true;
  p.slip_pct[0] = 20.0;
  p.sigma_pct[0] = 5.0;
  map.store(3, 4, p, 0.0, 100);
  EXPECT_FLOAT_EQ(map.cell(3, 4).cost, 2.5f);
  p.slip_pct[0] = 46.0;  // 46 + 5 > 50
  map.store(3, 5, p, 0.0, 100);
  EXPECT_EQ(map.cell(3, 5).cost, kLethalCost);
  p.slip_pct[0] = -10.0;  // downhill "negative slip" is not a reward
  map.store(3, 6, p, 0.0, 100);
  EXPECT_FLOAT_EQ(map.cell(3, 6).cost, 0.0f);
  SlipPrediction unknown;
  map.store(3, 7, unknown, 0.0, 100);
  EXPECT_FLOAT_EQ(map.cell(3, 7).cost, 0.7f);
  EXPECT_EQ(map.known_cells(), 3u);
  std::int32_t ix = 0, iy = 0;
  ASSERT_TRUE(map.cell_of(-6.0 + 0.4 * 3 + 0.1, -6.0 + 0.4 * 4 + 0.3, ix, iy));
  EXPECT_EQ(ix, 3);
  EXPECT_EQ(iy, 4);
  EXPECT_FALSE(map.cell_of(6.1, 0.0, ix, iy));
  EXPECT_FALSE(map.cell_of(std::nan(""), 0.0, ix, iy));
  map.store(-1, 99, p, 0.0, 0);  // out of range: ignored
}

TEST(SlipMapNoHeap, PredictAndStoreAllocateNothing) {
  ASSERT_TRUE(heap::counting_works());
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1 << 20));
  SlipMap map;
  ASSERT_EQ(map.init(arena, 30, 30, 0.4), Status::Ok);
  arena.seal();
  FakeModel model;
  SlipPredictorConfig cfg;
  heap::ScopedCount count;
  for (int iy = 0; iy < 30; ++iy) {
    for (int ix = 0; ix < 30; ++ix) {
      SlipPrediction out;
      (void)predict_cell_slip(dist(0.6f, 0.4f), (ix - 15) * kDeg, 0.0, model, cfg, out);
      map.store(ix, iy, out, 0.0, 1);
    }
  }
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_GT(map.known_cells(), 0u);
}

}  // namespace slipnav
