// No heap after init, proven on the framework: a topology run on the flight thread with the
// counting allocator armed makes zero allocations; a component that allocates in step() is caught.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "components/framework/Health.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/reference/ReferenceWorkload.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

// Deliberately broken: grows a std::vector on the periodic path.
class AllocatesInStep final : public Component {
 public:
  AllocatesInStep() : Component("allocates") {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  std::size_t size() const { return values_.size(); }

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext& ctx) override { values_.push_back(static_cast<int>(ctx.tick)); }

 private:
  std::vector<int> values_;
};

std::uint64_t run_armed(Component& extra, bool with_extra) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ReferenceWorkload workload(4096);
  HealthMonitor health;
  EXPECT_EQ(topology.add(workload), Status::Ok);
  EXPECT_EQ(topology.add(health), Status::Ok);
  if (with_extra) {
    EXPECT_EQ(topology.add(extra), Status::Ok);
  }
  EXPECT_EQ(health.watch(workload, 100000000), Status::Ok);
  EXPECT_EQ(topology.init_all(1 << 16), Status::Ok);
  RateGroup fast("100Hz", 1);
  RateGroup slow("1Hz", 100);
  EXPECT_EQ(fast.add(workload, 5000000, 1000, 100), Status::Ok);
  if (with_extra) {
    EXPECT_EQ(fast.add(extra, 5000000), Status::Ok);
  }
  EXPECT_EQ(slow.add(health, 5000000), Status::Ok);
  Scheduler scheduler(clock, 10000000);
  scheduler.set_event_log(&events);
  EXPECT_EQ(scheduler.add_group(fast), Status::Ok);
  EXPECT_EQ(scheduler.add_group(slow), Status::Ok);
  scheduler.start(0);
  heap::ScopedCount count;  // armed from here: the periodic path
  scheduler.run_until_ns(5000000000LL);  // 5 simulated seconds, 501 ticks
  const std::uint64_t allocations = count.allocations();
  EXPECT_EQ(scheduler.ticks(), 501u);
  EXPECT_GT(workload.passes(), 0u);
  return allocations;
}

}  // namespace

TEST(NoHeap, FrameworkPeriodicPathAllocatesNothing) {
  ASSERT_TRUE(heap::counting_works()) << "the counting allocator is not observing allocations";
  AllocatesInStep unused;
  EXPECT_EQ(run_armed(unused, false), 0u);
}

TEST(NoHeap, ComponentThatAllocatesInStepIsCaught) {
  ASSERT_TRUE(heap::counting_works());
  AllocatesInStep offender;
  const std::uint64_t allocations = run_armed(offender, true);
  EXPECT_GT(allocations, 0u);  // vector growth: log2(501) reallocations at least
  EXPECT_GE(allocations, 9u);
  EXPECT_EQ(offender.size(), 501u);
}

TEST(NoHeapDeathTest, AbortSwitchNamesTheOffenderInTheBacktrace) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  AllocatesInStep offender;
  EXPECT_DEATH(
      {
        heap::set_abort_on_allocation(true);
        (void)run_armed(offender, true);
      },
      "heap allocation on an armed flight thread");
}

}  // namespace slipnav
