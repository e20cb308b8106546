// TrainingAssociator: distant evidence is paired with the slip measured later on the same cell.
#include <gtest/gtest.h>

#include <cmath>

#include "components/slip/TrainingAssociator.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

ClassDistribution dist(int best, float p) {
  ClassDistribution d;
  d.class_count = 3;
  for (int c = 0; c < 3; ++c) d.p[c] = (1.0f - p) / 2.0f;
  d.p[best] = p;
  d.best = best;
  d.confidence = p;
  return d;
}

SlipMeasurement step_at(double x, double y, std::int64_t end_ns, double slip_x) {
  SlipMeasurement m;
  m.valid = true;
  m.end_ns = end_ns;
  m.start_ns = end_ns - 500000000;
  m.x_world_m = x;
  m.y_world_m = y;
  m.slip_pct[0] = slip_x;
  m.slip_pct[2] = -slip_x;
  return m;
}

struct Fixture {
  InitArena arena;
  TrainingAssociator a;
  explicit Fixture(TrainingAssociatorConfig c = {}) {
    EXPECT_TRUE(arena.reserve(1 << 20));
    EXPECT_EQ(a.init(c, arena), Status::Ok);
  }
};

TEST(TrainingAssociator, PairsDistantEvidenceWithLaterSlip) {
  Fixture f;
  ASSERT_EQ(f.a.remember(4.1, 2.05, dist(1, 0.8f), 0.1, -0.02, 4.5f, 1000), Status::Ok);
  ASSERT_EQ(f.a.remember(8.1, 2.05, dist(2, 0.6f), 0.2, 0.0, 6.0f, 1000), Status::Ok);
  TrainingExample ex;
  // Driving over a different cell: nothing.
  EXPECT_EQ(f.a.associate(step_at(1.0, 1.0, 5000000000, 12.0), ex), Status::Empty);
  // Same 0.4 m cell as (4.1, 2.05): [4.0, 4.4) x [2.0, 2.4).
  ASSERT_EQ(f.a.associate(step_at(4.35, 2.3, 5000000000, 12.0), ex), Status::Ok);
  EXPECT_EQ(ex.classes.best, 1);
  EXPECT_FLOAT_EQ(ex.classes.p[1], 0.8f);
  EXPECT_DOUBLE_EQ(ex.gradient_x, 0.1);
  EXPECT_DOUBLE_EQ(ex.gradient_y, -0.02);
  EXPECT_DOUBLE_EQ(ex.pitch_rad, std::atan(0.1));  // driven along +x (heading 0)
  EXPECT_DOUBLE_EQ(ex.roll_rad, std::atan(-0.02));
  EXPECT_DOUBLE_EQ(ex.slip_pct[0], 12.0);
  EXPECT_DOUBLE_EQ(ex.slip_pct[2], -12.0);
  EXPECT_EQ(ex.seen_ns, 1000);
  EXPECT_EQ(ex.driven_ns, 5000000000);
  EXPECT_EQ(ex.cell_x, 10);
  EXPECT_EQ(ex.cell_y, 5);
  EXPECT_FLOAT_EQ(ex.seen_range_m, 4.5f);
  EXPECT_EQ(f.a.paired(), 1u);
  EXPECT_EQ(f.a.unmatched(), 1u);
}

// Slip depends on the slope along the direction of travel: the example's pitch and roll are the
// stored gradient's along the heading the cell was driven on, whatever heading it was seen from.
TEST(TrainingAssociator, SlopesAreThoseOfTheHeadingDriven) {
  Fixture f;
  // A cell rising 0.3 in +x (a 16.7 deg slope facing -x), seen from wherever.
  ASSERT_EQ(f.a.remember(2.1, 2.1, dist(0, 0.9f), 0.3, 0.0, 5.0f, 1000), Status::Ok);
  TrainingExample ex;
  SlipMeasurement up = step_at(2.2, 2.2, 2000000000, 30.0);
  up.heading_rad = 0.0;  // straight up
  ASSERT_EQ(f.a.associate(up, ex), Status::Ok);
  EXPECT_NEAR(ex.pitch_rad, std::atan(0.3), 1e-12);
  EXPECT_NEAR(ex.roll_rad, 0.0, 1e-12);
  SlipMeasurement across = step_at(2.2, 2.2, 3000000000, 5.0);
  across.heading_rad = 1.5707963267948966;  // along the contour, the slope rising to the right
  ASSERT_EQ(f.a.associate(across, ex), Status::Ok);
  EXPECT_NEAR(ex.pitch_rad, 0.0, 1e-12);
  EXPECT_NEAR(ex.roll_rad, -std::atan(0.3), 1e-12);
  SlipMeasurement down = step_at(2.2, 2.2, 4000000000, -3.0);
  down.heading_rad = 3.141592653589793;
  ASSERT_EQ(f.a.associate(down, ex), Status::Ok);
  EXPECT_NEAR(ex.pitch_rad, -std::atan(0.3), 1e-12);
  EXPECT_DOUBLE_EQ(ex.gradient_x, 0.3);
  EXPECT_DOUBLE_EQ(ex.gradient_y, 0.0);
  // A step without a finite heading is bad input, not an example.
  SlipMeasurement bad = step_at(2.2, 2.2, 5000000000, 1.0);
  bad.heading_rad = std::nan("");
  EXPECT_EQ(f.a.associate(bad, ex), Status::BadData);
}

TEST(TrainingAssociator, IgnoresCloseObservationsAndKeepsTheNewestDistantOne) {
  Fixture f;
  EXPECT_EQ(f.a.remember(-3.9, -0.1, dist(0, 0.9f), 0.0, 0.0, 1.0f, 10), Status::Empty);  // too close
  ASSERT_EQ(f.a.remember(-3.9, -0.1, dist(0, 0.9f), 0.05, 0.0, 5.0f, 20), Status::Ok);
  ASSERT_EQ(f.a.remember(-3.7, -0.3, dist(2, 0.7f), 0.07, 0.01, 3.0f, 30), Status::Ok);  // same cell, newer
  EXPECT_EQ(f.a.stored(), 1u);
  TrainingExample ex;
  ASSERT_EQ(f.a.associate(step_at(-3.61, -0.39, 100, 5.0), ex), Status::Ok);
  EXPECT_EQ(ex.classes.best, 2);
  EXPECT_DOUBLE_EQ(ex.gradient_x, 0.07);
  EXPECT_DOUBLE_EQ(ex.pitch_rad, std::atan(0.07));
  // Evidence recorded after the step cannot supervise it.
  EXPECT_EQ(f.a.associate(step_at(-3.61, -0.39, 25, 5.0), ex), Status::Empty);
}

TEST(TrainingAssociator, FullTableRefusesThenReusesExpiredEntries) {
  TrainingAssociatorConfig c;
  c.capacity = 8;
  c.max_probe = 8;
  c.max_age_ns = 1000;
  Fixture f(c);
  int refused = 0;
  for (int i = 0; i < 12; ++i) {
    if (f.a.remember(i * 1.0, 0.0, dist(0, 0.9f), 0.0, 0.0, 5.0f, 100) == Status::CapacityExceeded) ++refused;
  }
  EXPECT_EQ(refused, 4);
  EXPECT_EQ(f.a.refused_full(), 4u);
  EXPECT_EQ(f.a.stored(), 8u);
  // Much later every entry has expired: new cells fit again.
  EXPECT_EQ(f.a.remember(50.0, 0.0, dist(1, 0.9f), 0.0, 0.0, 5.0f, 5000), Status::Ok);
  TrainingExample ex;
  EXPECT_EQ(f.a.associate(step_at(50.1, 0.1, 5100, 1.0), ex), Status::Ok);
  EXPECT_EQ(f.a.associate(step_at(0.1, 0.1, 5100, 1.0), ex), Status::Empty);  // expired
}

TEST(TrainingAssociator, BadInputIsRefused) {
  Fixture f;
  ClassDistribution invalid;
  EXPECT_EQ(f.a.remember(0, 0, invalid, 0, 0, 5.0f, 0), Status::BadData);
  EXPECT_EQ(f.a.remember(std::nan(""), 0, dist(0, 0.9f), 0, 0, 5.0f, 0), Status::BadData);
  EXPECT_EQ(f.a.remember(1e30, 0, dist(0, 0.9f), 0, 0, 5.0f, 0), Status::BadData);
  TrainingExample ex;
  SlipMeasurement m = step_at(0, 0, 0, 1.0);
  m.valid = false;
  EXPECT_EQ(f.a.associate(m, ex), Status::BadData);
  EXPECT_EQ(f.a.bad_inputs(), 4u);
}

TEST(TrainingAssociatorNoHeap, RememberAndAssociateMakeNoAllocation) {
  ASSERT_TRUE(heap::counting_works());
  Fixture f;
  f.arena.seal();
  std::uint64_t allocations = 0;
  int paired = 0;
  {
    heap::ScopedCount count;
    for (int i = 0; i < 2000; ++i) {
      (void)f.a.remember(0.37 * i, 0.11 * i, dist(i % 3, 0.8f), 0.01 * (i % 10), 0.0, 4.0f, i);
      TrainingExample ex;
      const int lagged = i / 2;  // integer division on purpose: the step revisits cell i / 2
      if (f.a.associate(step_at(0.37 * lagged, 0.11 * lagged, i + 1, 3.0), ex) == Status::Ok) ++paired;
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(paired, 1000);
}

}  // namespace
}  // namespace slipnav
