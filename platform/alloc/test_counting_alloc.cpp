#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>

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

// Every allocating entry point of glibc is counted, the legacy page-aligned ones included.
TEST(CountingAllocator, CountsEveryAllocatorEntryPoint) {
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount scope;
  void* m = std::malloc(16);
  void* c = std::calloc(4, 8);
  void* r = std::realloc(nullptr, 32);
  void* a = aligned_alloc(64, 128);
  void* pm = nullptr;
  const int pm_rc = posix_memalign(&pm, 64, 100);  // checked after the frees: no early return leaking m, c, r
  void* ma = memalign(64, 100);
  void* va = valloc(100);
  void* pv = pvalloc(100);
  const std::uint64_t counted = scope.allocations();
  for (void* p : {m, c, r, a, pm, ma, va, pv}) {
    EXPECT_NE(p, nullptr);
    std::free(p);
  }
  EXPECT_EQ(pm_rc, 0);
  EXPECT_EQ(counted, 8u);
}

// Counts are per thread: an armed second thread sees its own allocations, and the armed main
// thread's count does not move while the other one allocates.
TEST(CountingAllocator, ArmedThreadCountsItsOwnAllocationsOnly) {
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount scope;
  std::uint64_t other_before = 1, other_after = 0;
  bool other_armed = false;
  std::thread other([&] {
    heap::arm_this_thread();
    other_armed = heap::this_thread_armed();
    other_before = heap::this_thread_allocations();
    std::vector<int> w(1000);
    auto q = std::make_unique<double>(1.0);
    other_after = heap::this_thread_allocations();
    heap::disarm_this_thread();
  });
  other.join();  // (std::thread allocated its state on the main thread before the scope's reads)
  const std::uint64_t main_count = scope.allocations();
  EXPECT_TRUE(other_armed);
  EXPECT_EQ(other_after - other_before, 2u) << "before " << other_before << " after " << other_after;
  auto mine = std::make_unique<int>(1);
  EXPECT_EQ(scope.allocations(), main_count + 1);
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
        void* volatile p = std::malloc(64);  // aborts here
        std::free(p);                        // reached only if the switch failed to abort
      },
      "heap allocation on an armed flight thread");
}

}  // namespace slipnav
