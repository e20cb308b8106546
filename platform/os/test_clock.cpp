#include <gtest/gtest.h>

#include "platform/os/Clock.hpp"
#include "platform/os/Realtime.hpp"

namespace slipnav {

TEST(SimClock, AdvancesOnlyWhenTold) {
  SimClock clock(1000);
  EXPECT_EQ(clock.now_ns(), 1000);
  clock.advance_ns(250);
  EXPECT_EQ(clock.now_ns(), 1250);
  clock.sleep_until_ns(1200);  // a deadline in the past does not move time backwards
  EXPECT_EQ(clock.now_ns(), 1250);
  clock.sleep_until_ns(5000);
  EXPECT_EQ(clock.now_ns(), 5000);
  clock.charge_ns(-10);  // negative cost ignored: time is monotonic
  EXPECT_EQ(clock.now_ns(), 5000);
}

TEST(MonotonicClock, IsMonotonicAndSleepsToDeadline) {
  MonotonicClock clock;
  const std::int64_t t0 = clock.now_ns();
  clock.sleep_until_ns(t0 + 2000000);  // 2 ms
  const std::int64_t t1 = clock.now_ns();
  EXPECT_GE(t1, t0 + 2000000);
}

TEST(Realtime, RefusalFallsBackWithoutFailing) {
  RealtimeRequest request;
  request.cpu = 100000;  // no such CPU: must be refused, reported, and not crash
  const RealtimeResult result = apply_realtime(request);
  EXPECT_FALSE(result.affinity_applied);
  EXPECT_NE(result.affinity_errno, 0);
}

}  // namespace slipnav
