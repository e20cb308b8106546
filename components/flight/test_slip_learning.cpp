// SlipLearning over the LWPR regressor (RegressorSlipModel): measured steps on cells seen from afar
// are paired with that evidence and learned, with the counting allocator armed (label noheap);
// frozen, the same steps are paired but not learned. A step the pose backing measured too loosely
// (its sigma over the commanded distance above the limit) is passed on but neither paired nor
// learned.
#include <gtest/gtest.h>

#include "components/flight/RegressorSlipModel.hpp"
#include "components/flight/SlipLearning.hpp"
#include "components/framework/Topology.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

ClassDistribution dist(int best, float p) {
  ClassDistribution d;
  d.class_count = 2;
  d.p[0] = d.p[1] = 1.0f - p;
  d.p[best] = p;
  d.best = best;
  d.confidence = p;
  return d;
}

struct LearnRun {
  std::uint64_t allocations = 0, measured = 0, paired = 0, learned = 0, steps_out = 0, weak = 0, without = 0;
  std::uint64_t weak_events = 0;
};

// A pose backing whose every third step (by end stamp) was measured to 1 cm, the others to 1 mm.
class EveryThirdLoose final : public PoseBacking {
 public:
  double step_sigma_m(std::int64_t, std::int64_t end_ns) const override {
    return (end_ns / 100000000LL) % 3 == 0 ? 0.01 : 0.001;
  }
};

// 40 cells seen from 4.5 m, then driven over: a step on each (0.1 m commanded), slip growing with
// the pitch.
LearnRun run_learning(bool frozen, const PoseBacking* backing = nullptr, double max_slip_sigma_pct = 0.0) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  SlipRegressorConfig rc;
  rc.class_count = 2;
  SlipRegressor regressor(rc);
  RegressorSlipModel model(regressor);
  model.set_frozen(frozen);
  TrainingAssociator associator;
  SlipLearning learning(associator, &model);
  SlipLearning::MeasurementChannel measurements;
  learning.connect(measurements);
  learning.set_backing(backing, max_slip_sigma_pct);
  EXPECT_EQ(topology.add(regressor), Status::Ok);
  EXPECT_EQ(topology.add(learning), Status::Ok);
  EXPECT_EQ(topology.init_all(8u << 20), Status::Ok);
  LearnRun out;
  heap::ScopedCount count;
  WorkBudget budget;
  CycleContext ctx;
  ctx.budget = &budget;
  for (int i = 0; i < 40; ++i) {
    const double x = 0.8 * i, pitch = 0.01 * (i % 10);
    EXPECT_EQ(associator.remember(x, 0.0, dist(i % 2, 0.9f), pitch, 0.0, 4.5f, 1000 + i), Status::Ok);
    SlipMeasurement m;
    m.valid = true;
    m.end_ns = 2000000000LL + 100000000LL * i;
    m.start_ns = m.end_ns - 500000000;
    m.x_world_m = x;
    m.y_world_m = 0.0;
    m.slip_pct[0] = 5.0 + 100.0 * pitch;
    m.commanded_forward_m = 0.1;
    EXPECT_TRUE(measurements.publish(m));
    ctx.tick = static_cast<std::uint64_t>(i);
    ctx.now_ns = m.end_ns;
    learning.step(ctx);
    regressor.step(ctx);
    MeasuredStep s;
    while (learning.measured_steps().pop(s)) ++out.steps_out;
  }
  out.allocations = count.allocations();
  out.measured = learning.steps_measured();
  out.paired = learning.examples_paired();
  out.learned = learning.examples_learned();
  out.weak = learning.steps_weak_vo();
  out.without = learning.steps_without_vo();
  out.weak_events = events.count_at_least(Severity::Info);
  return out;
}

TEST(SlipLearning, LearnsPairedStepsWithoutHeapAndNotWhenFrozen) {
  ASSERT_TRUE(heap::counting_works());
  const LearnRun live = run_learning(false);
  EXPECT_EQ(live.allocations, 0u);
  EXPECT_EQ(live.measured, 40u);
  EXPECT_EQ(live.steps_out, 40u);
  EXPECT_EQ(live.paired, 40u);
  EXPECT_EQ(live.learned, 40u);
  const LearnRun frozen = run_learning(true);
  EXPECT_EQ(frozen.allocations, 0u);
  EXPECT_EQ(frozen.paired, 40u);
  EXPECT_EQ(frozen.learned, 0u);
}

TEST(SlipLearning, StepsTheBackingMeasuredTooLooselyAreNotLearned) {
  const EveryThirdLoose backing;
  // 1 cm over 0.1 m is 10 % of the step: above a 4 % limit; 1 mm (1 %) is not.
  const LearnRun limited = run_learning(false, &backing, 4.0);
  EXPECT_EQ(limited.allocations, 0u);
  EXPECT_EQ(limited.measured, 40u);
  EXPECT_EQ(limited.steps_out, 40u) << "a refused step must still go out for the ground log";
  EXPECT_EQ(limited.weak, 13u) << "end stamps 2.0 s + 0.1 s * i, every third a loose one";
  EXPECT_EQ(limited.without, 0u);
  EXPECT_EQ(limited.paired, 27u);
  EXPECT_EQ(limited.learned, 27u);
  EXPECT_EQ(limited.weak_events, 13u) << "one learning.weak_vo_step event a refused step";
  const LearnRun unlimited = run_learning(false, &backing, 0.0);
  EXPECT_EQ(unlimited.weak, 0u);
  EXPECT_EQ(unlimited.learned, 40u);
}

}  // namespace
}  // namespace slipnav
