#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {

TEST(CountingAllocator, ObservesAllocations) { EXPECT_TRUE(heap::counting_works()); }

TEST(CountingAllocator, CountsNewMallocAndContainersOnArmedThreadOnly) {
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount scope;
  EXPECT_EQ(scope.allocations(), 0u);
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(scope.allocations(), 1u);
  std::vector<int> v;
  v.reserve(100);
  EXPECT_EQ(scope.allocations(), 2u);
  std::string s(200, 'x');  // beyond the small-string buffer
  EXPECT_EQ(scope.allocations(), 3u);
  std::uint64_t other_thread_count = 0;
  std::thread other([&] {
    // Not armed: its allocations are not the flight thread's and are not counted for it.
    std::vector<int> w(1000);
    other_thread_count = heap::this_thread_allocations();
  });
  other.join();
  EXPECT_EQ(other_thread_count, 0u);
}

TEST(CountingAllocator, QuietCodeCountsZero) {
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount scope;
  int acc = 0;
  for (int i = 0; i < 1000; ++i) acc += i;
  EXPECT_EQ(acc, 499500);
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(CountingAllocatorDeathTest, AbortSwitchStopsAtFirstAllocationWithBacktrace) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        heap::set_abort_on_allocation(true);
        heap::arm_this_thread();
        void* volatile p = std::malloc(64);
        (void)p;
      },
      "heap allocation on an armed flight thread");
}

}  // namespace slipnav
