// SlipLearning over the LWPR regressor (RegressorSlipModel): measured steps on cells seen from afar
// are paired with that evidence and learned, with the counting allocator armed (label noheap);
// frozen, the same steps are paired but not learned.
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
  std::uint64_t allocations = 0, measured = 0, paired = 0, learned = 0, steps_out = 0;
};

// 40 cells seen from 4.5 m, then driven over: a step on each, slip growing with the pitch.
LearnRun run_learning(bool frozen) {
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

}  // namespace
}  // namespace slipnav
