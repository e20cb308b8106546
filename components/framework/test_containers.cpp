#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "components/framework/ObjectPool.hpp"
#include "components/framework/SpscQueue.hpp"
#include "components/framework/StaticVector.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

TEST(StaticVector, RefusesBeyondCapacityAndKeepsContents) {
  StaticVector<int, 3> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_TRUE(v.push_back(3));
  EXPECT_FALSE(v.push_back(4));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0] + v[1] + v[2], 6);
  v.swap_remove(0);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], 3);
  EXPECT_EQ(v[1], 2);
  StaticVector<int, 3> copy = v;
  v.clear();
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(copy.size(), 2u);
}

TEST(StaticVectorDeathTest, OutOfRangeIndexAsserts) {
  StaticVector<int, 2> v;
  (void)v.push_back(1);
  EXPECT_DEATH((void)v[1], "assertion failed");
}

TEST(RingBuffer, OverwritesOldestAndCounts) {
  RingBuffer<int, 3> r;
  for (int i = 1; i <= 5; ++i) r.push(i);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.overwritten(), 2u);
  EXPECT_EQ(r[0], 3);
  EXPECT_EQ(r.newest(), 5);
  int out = 0;
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out, 3);
  ASSERT_TRUE(r.pop(out));
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out, 5);
  EXPECT_FALSE(r.pop(out));
}

TEST(ObjectPool, AcquiresUntilEmptyAndReusesReleased) {
  struct Item {
    explicit Item(int v) : value(v) {}
    int value;
  };
  ObjectPool<Item, 2> pool;
  Item* a = pool.acquire(1);
  Item* b = pool.acquire(2);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_NE(a, b);
  EXPECT_EQ(pool.acquire(3), nullptr);
  EXPECT_EQ(pool.available(), 0u);
  pool.release(a);
  Item* c = pool.acquire(4);
  EXPECT_EQ(c, a);  // the freed slot is handed out again
  EXPECT_EQ(c->value, 4);
  EXPECT_EQ(b->value, 2);
}

TEST(ObjectPoolDeathTest, DoubleReleaseAsserts) {
  ObjectPool<int, 2> pool;
  int* a = pool.acquire(1);
  pool.release(a);
  EXPECT_DEATH(pool.release(a), "assertion failed");
}

TEST(SpscQueue, FifoAndFullQueueDropsAreCounted) {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  EXPECT_EQ(q.dropped(), 1u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.try_pop(v));
}

TEST(SpscQueue, TwoThreadsDeliverEveryItemInOrder) {
  SpscQueue<std::uint32_t, 64> q;
  constexpr std::uint32_t kItems = 200000;
  // Both sides yield when they cannot proceed: pure spinning took minutes on a loaded 2-core machine
  // (each side burns its time slice while the other is descheduled). If the consumer gives up, the
  // producer is told to stop, so the join cannot hang on a full queue.
  std::atomic<bool> consumer_gave_up{false};
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kItems && !consumer_gave_up.load(std::memory_order_relaxed);) {
      if (q.try_push(i)) {
        ++i;
      } else {
        std::this_thread::yield();
      }
    }
  });
  std::uint32_t expected = 0;
  std::uint32_t out_of_order = 0;
  std::uint64_t idle = 0;
  while (expected < kItems && idle < 200000000ULL) {
    std::uint32_t v = 0;
    if (q.try_pop(v)) {
      if (v != expected) ++out_of_order;
      ++expected;
    } else {
      ++idle;
      std::this_thread::yield();
    }
  }
  consumer_gave_up = true;
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(expected, kItems) << "consumer idle " << idle << " times";
}

TEST(InitArena, TakesAlignedBlocksUntilFullThenRefuses) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1024));
  EXPECT_FALSE(arena.reserve(1024));  // once only
  double* a = arena.take<double>(10);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u);
  EXPECT_EQ(a[3], 0.0);
  EXPECT_EQ(arena.take<double>(1000), nullptr);
  EXPECT_EQ(arena.failed_takes(), 1u);
  EXPECT_GE(arena.used_bytes(), 80u);
}

TEST(InitArenaDeathTest, TakeAfterSealAsserts) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(256));
  arena.seal();
  EXPECT_DEATH((void)arena.take<int>(1), "assertion failed");
}

}  // namespace slipnav

namespace slipnav {
namespace {

// SLIPNAV_ASSERT prints the condition and the values it was given, then aborts.
TEST(Assert, PrintsTheValuesItWasGiven) {
  const int index = 5;
  const std::size_t size = 3;
  EXPECT_DEATH(SLIPNAV_ASSERT(index < static_cast<int>(size), index, size),
               "assertion failed: index < static_cast<int>\\(size\\) \\[index = 5, size = 3\\] at .*test_containers");
  const double gain = -0.25;
  EXPECT_DEATH(SLIPNAV_ASSERT(gain > 0.0, gain), "gain > 0.0 \\[gain = -0.25\\]");
  const bool sealed = true;
  EXPECT_DEATH(SLIPNAV_ASSERT(!sealed, sealed), "!sealed \\[sealed = true\\]");
  EXPECT_DEATH(SLIPNAV_ASSERT(index == 0), "assertion failed: index == 0 at ");
  StaticVector<int, 2> v;
  EXPECT_DEATH((void)v[1], "i < size_ \\[i = 1, size_ = 0\\]");
  SLIPNAV_ASSERT(index == 5, index);  // true: nothing happens
}

}  // namespace
}  // namespace slipnav
