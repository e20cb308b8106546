#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <cerrno>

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

TEST(SimClock, SetJumpsBothWaysButChargesOnlyForward) {
  SimClock clock;
  clock.set_ns(9000);
  EXPECT_EQ(clock.now_ns(), 9000);
  clock.set_ns(10);  // replay rewinds to a stream's first stamp
  EXPECT_EQ(clock.now_ns(), 10);
  clock.advance_ns(0);
  EXPECT_EQ(clock.now_ns(), 10);
}

TEST(MonotonicClock, ChargingIsANoOpAndPastDeadlinesReturnAtOnce) {
  MonotonicClock clock;
  const std::int64_t t0 = clock.now_ns();
  clock.charge_ns(1000000000);  // real time passes by itself: charging does not sleep
  clock.sleep_until_ns(t0 - 1000000000);
  EXPECT_LT(clock.now_ns() - t0, 500000000);
}

TEST(Realtime, AnInvalidPriorityIsRefusedWithItsErrno) {
  RealtimeRequest request;
  request.fifo_priority = 1000;  // SCHED_FIFO priorities are 1..99: refused even for root
  const RealtimeResult result = apply_realtime(request);
  EXPECT_FALSE(result.fifo_applied);
  EXPECT_EQ(result.fifo_errno, EINVAL);
  EXPECT_FALSE(result.memory_locked);
  EXPECT_FALSE(result.affinity_applied);
}

// Whether the machine permits SCHED_FIFO depends on its privileges: each request is either applied
// or reported with its errno, never neither; the thread is put back afterwards. Not mlockall: under
// AddressSanitizer it would try to fault in the terabytes of shadow memory.
TEST(Realtime, EveryRequestIsAppliedOrReported) {
  RealtimeRequest request;
  request.fifo_priority = 1;
  request.cpu = 0;
  const RealtimeResult result = apply_realtime(request);
  EXPECT_NE(result.fifo_applied, result.fifo_errno != 0) << "errno " << result.fifo_errno;
  EXPECT_NE(result.affinity_applied, result.affinity_errno != 0) << "errno " << result.affinity_errno;
  if (result.fifo_applied) {
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    EXPECT_EQ(policy, SCHED_FIFO);
    param.sched_priority = 0;
    EXPECT_EQ(pthread_setschedparam(pthread_self(), SCHED_OTHER, &param), 0);
  }
  cpu_set_t all;
  CPU_ZERO(&all);
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) CPU_SET(static_cast<unsigned>(cpu), &all);
  EXPECT_EQ(pthread_setaffinity_np(pthread_self(), sizeof(all), &all), 0);
}

}  // namespace slipnav
