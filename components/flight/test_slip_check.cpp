// The slip check: trips only when the slip over its window of commanded travel exceeds the limit
// (event, counter, degraded), marks where the rover slipped as hazards, backs out along the path
// driven and clears; gives up after max_trips; hazards expire after their hold; reverse steps are
// not checked; no heap after init.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/flight/SlipCheck.hpp"
#include "components/flight/test/SetPose.hpp"
#include "components/map/test/TestHarness.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

using MovingPose = testing_support::SetPose;

struct CheckRig {
  explicit CheckRig(const SlipCheckConfig& config = SlipCheckConfig{}) : check(pose, config) {
    check.connect(steps);
    EXPECT_EQ(h.init(check), Status::Ok);
    h.seal();
  }
  // One 100 Hz tick with the rover at (x, y).
  void tick(double x_m, double y_m) {
    pose.pose.t = Eigen::Vector3d(x_m, y_m, 0.0);
    pose.pose.stamp_ns = now_ns;
    WorkBudget b;
    check.step(CycleContext{ticks++, now_ns, &b});
    now_ns += 10000000;
  }
  // The rover drives from x0 to x1 along y = 0 in 0.02 m ticks.
  void drive(double x0, double x1) {
    const int n = static_cast<int>(std::lround(std::fabs(x1 - x0) / 0.02));
    for (int i = 0; i <= n; ++i) tick(x0 + (x1 - x0) * i / n, 0.0);
  }
  // A measured step of commanded_m at slip_pct ending at (x, 0), then a tick where the rover is.
  void step(double slip_pct, double x_m, double commanded_m = 0.2) {
    SlipMeasurement m;
    m.valid = true;
    m.commanded_forward_m = commanded_m;
    m.slip_pct[0] = slip_pct;
    m.x_world_m = x_m;
    m.end_ns = now_ns;
    EXPECT_TRUE(steps.publish(m));
    tick(pose.pose.t.x(), pose.pose.t.y());
  }
  std::size_t count_events(std::uint8_t local) {
    std::size_t n = 0;
    Event e;
    while (h.events.pop(e)) {
      if (e.code == check.event_id(local)) ++n;
    }
    return n;
  }
  testing_support::InitHarness h{1u << 20};
  MovingPose pose;
  SlipCheck::StepChannel steps;
  SlipCheck check;
  std::uint64_t ticks = 0;
  std::int64_t now_ns = 0;
};

TEST(SlipCheck, TripsOnlyWhenTheSlipOverItsWindowExceedsTheLimit) {
  CheckRig r;  // 40 % over 0.6 m
  r.drive(0.0, 3.0);
  r.step(30.0, 3.0);
  r.step(90.0, 3.0);  // one bad step: the window (0.6 m, 3 steps) is not full yet
  r.step(20.0, 3.0);  // (30 + 90 + 20) / 3 = 46.7 %: over the limit
  EXPECT_EQ(r.check.trips(), 1u);
  CheckRig s;
  s.drive(0.0, 3.0);
  for (int i = 0; i < 10; ++i) s.step(i == 5 ? 90.0 : 10.0, 3.0);  // 36.7 % at most over any 3
  EXPECT_EQ(s.check.trips(), 0u);
  EXPECT_FALSE(s.check.degraded());
  EXPECT_EQ(s.check.mode(), SlipCheckMode::Clear);
  EXPECT_EQ(s.check.hazards().sequence(), 0u);
  EXPECT_NEAR(s.check.last_window_slip_pct(), 10.0, 1e-6);
  EXPECT_EQ(s.check.steps_checked(), 10u);
}

TEST(SlipCheck, TripMarksTheSlippedPlacesAndBacksOutAlongThePathDriven) {
  CheckRig r;
  r.drive(0.0, 3.0);
  r.step(50.0, 2.8);
  r.step(50.0, 2.9);
  EXPECT_EQ(r.check.trips(), 0u);
  r.step(50.0, 3.0);
  EXPECT_EQ(r.check.trips(), 1u);
  EXPECT_EQ(r.count_events(slip_check_event::kTripped), 1u);
  EXPECT_TRUE(r.check.degraded());
  const SlipHazards& hz = r.check.hazards().latest();
  ASSERT_EQ(hz.count, 3);
  EXPECT_FLOAT_EQ(hz.x_m[0], 3.0f);
  EXPECT_FLOAT_EQ(hz.x_m[2], 2.8f);
  EXPECT_FLOAT_EQ(hz.radius_m[0], 0.6f);
  const SlipCheckState& st = r.check.state().latest();
  ASSERT_EQ(st.mode, SlipCheckMode::BackingOut);
  ASSERT_GE(st.back_count, 2);
  EXPECT_NEAR(st.back_x_m[0], 3.0, 0.15);                // nearest first
  EXPECT_NEAR(st.back_x_m[st.back_count - 1], 1.0, 0.15);  // 2 m back along the trail
  // Backing: steps are not checked; 1 m back it is not done yet, at the end it is.
  r.step(95.0, 2.0, -0.2);
  r.drive(3.0, 2.0);
  EXPECT_EQ(r.check.mode(), SlipCheckMode::BackingOut);
  r.drive(2.0, 1.05);
  EXPECT_EQ(r.check.mode(), SlipCheckMode::Clear);
  EXPECT_EQ(r.check.back_outs(), 1u);
  EXPECT_EQ(r.count_events(slip_check_event::kBackedOut), 1u);
  EXPECT_EQ(r.check.steps_checked(), 3u);
  EXPECT_FALSE(r.check.degraded());
}

TEST(SlipCheck, GivesUpOnTheTripAfterMaxTrips) {
  SlipCheckConfig c;
  c.max_trips = 1;
  c.back_out_timeout_s = 5.0;
  CheckRig r(c);
  r.drive(0.0, 3.0);
  for (int i = 0; i < 3; ++i) r.step(60.0, 3.0);
  ASSERT_EQ(r.check.mode(), SlipCheckMode::BackingOut);
  for (int i = 0; i < 500; ++i) r.tick(3.0, 0.0);  // it cannot back out: the timeout clears it
  EXPECT_EQ(r.check.mode(), SlipCheckMode::Clear);
  EXPECT_EQ(r.check.back_out_timeouts(), 1u);
  for (int i = 0; i < 3; ++i) r.step(60.0, 3.0);
  EXPECT_EQ(r.check.mode(), SlipCheckMode::GaveUp);
  EXPECT_TRUE(r.check.gave_up());
  EXPECT_EQ(r.check.trips(), 2u);
  EXPECT_EQ(r.count_events(slip_check_event::kGaveUp), 1u);
  EXPECT_EQ(r.check.state().latest().mode, SlipCheckMode::GaveUp);
  EXPECT_EQ(r.check.hazards().latest().count, 6);
}

TEST(SlipCheck, HazardsExpireAfterTheirHoldTimeAndReverseStepsAreNotChecked) {
  SlipCheckConfig c;
  c.hazard_hold_s = 2.0;
  CheckRig r(c);
  r.drive(0.0, 3.0);
  for (int i = 0; i < 5; ++i) r.step(90.0, 3.0, -0.2);  // driven backward: not checked
  EXPECT_EQ(r.check.trips(), 0u);
  EXPECT_EQ(r.check.steps_checked(), 0u);
  for (int i = 0; i < 3; ++i) r.step(60.0, 3.0);
  ASSERT_EQ(r.check.hazards().latest().count, 3);
  for (int i = 0; i < 150; ++i) r.tick(1.0, 0.0);
  EXPECT_EQ(r.check.hazards().latest().count, 3);
  for (int i = 0; i < 60; ++i) r.tick(1.0, 0.0);
  EXPECT_EQ(r.check.hazards().latest().count, 0);
}

TEST(SlipCheck, RefusesABadConfiguration) {
  SlipCheckConfig c;
  c.window_m = 0.0;
  MovingPose pose;
  SlipCheck check(pose, c);
  SlipCheck::StepChannel steps;
  check.connect(steps);
  testing_support::InitHarness h(1u << 20);
  EXPECT_EQ(h.init(check), Status::InvalidArgument);
}

TEST(SlipCheck, NoHeapAfterInit) {
  ASSERT_TRUE(heap::counting_works());
  CheckRig r;
  heap::ScopedCount count;
  r.drive(0.0, 3.0);
  for (int i = 0; i < 3; ++i) r.step(60.0, 3.0);
  r.drive(3.0, 1.0);
  for (int i = 0; i < 3; ++i) r.step(60.0, 1.0);
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_EQ(r.check.trips(), 2u);
}

}  // namespace
}  // namespace slipnav
