#include <gtest/gtest.h>

#include "components/framework/Health.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"

namespace slipnav {
namespace {

class Buffered final : public Component {
 public:
  explicit Buffered(std::size_t n, bool fail = false) : Component("buffered"), n_(n), fail_(fail) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  float* data = nullptr;

 protected:
  Status on_init(const InitContext& ctx) override {
    if (fail_) return Status::InvalidArgument;
    data = ctx.arena->take<float>(n_);
    return data == nullptr ? Status::CapacityExceeded : Status::Ok;
  }
  void on_step(const CycleContext&) override { data[0] += 1.0f; }

 private:
  std::size_t n_;
  bool fail_;
};

struct Fixture {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
};

}  // namespace

TEST(Topology, InitTakesArenaMemoryAndReportsTotal) {
  Fixture f;
  Buffered a(1000);
  Buffered b(500);
  ASSERT_EQ(f.topology.add(a), Status::Ok);
  ASSERT_EQ(f.topology.add(b), Status::Ok);
  ASSERT_EQ(f.topology.init_all(64 * 1024), Status::Ok);
  EXPECT_TRUE(a.initialized());
  EXPECT_EQ(a.arena_bytes(), 4000u);
  EXPECT_GE(b.arena_bytes(), 2000u);
  EXPECT_GE(f.topology.static_memory_bytes(), 6000u + sizeof(Buffered) * 2);
  EXPECT_STREQ(f.topology.component_name(a.id()), "buffered");
  EXPECT_EQ(f.topology.add(a), Status::AlreadyInitialized);
}

TEST(Topology, FailedInitNamesTheComponentAndRaisesFatalEvent) {
  Fixture f;
  Buffered good(10);
  Buffered bad(10, true);
  ASSERT_EQ(f.topology.add(good), Status::Ok);
  ASSERT_EQ(f.topology.add(bad), Status::Ok);
  EXPECT_EQ(f.topology.init_all(4096), Status::InvalidArgument);
  EXPECT_EQ(f.topology.failed_component(), &bad);
  EXPECT_FALSE(f.topology.initialized());
  EXPECT_EQ(f.events.count_at_least(Severity::Fatal), 1u);
}

TEST(Topology, ArenaTooSmallFailsInit) {
  Fixture f;
  Buffered big(100000);
  ASSERT_EQ(f.topology.add(big), Status::Ok);
  EXPECT_EQ(f.topology.init_all(1024), Status::CapacityExceeded);
}

TEST(ComponentDeathTest, SteppingBeforeInitAsserts) {
  Buffered c(4);
  WorkBudget budget;
  CycleContext ctx;
  ctx.budget = &budget;
  EXPECT_DEATH(c.step(ctx), "assertion failed");
}

TEST(Telemetry, ChannelsKeepLatestValueAndRejectDuplicates) {
  TelemetryTable t;
  const ChannelId a = t.register_channel("map.cells", "count");
  ASSERT_NE(a, kInvalidChannel);
  EXPECT_EQ(t.register_channel("map.cells", "count"), kInvalidChannel);
  EXPECT_EQ(t.register_channel("", "x"), kInvalidChannel);
  t.set(a, 3.0, 100);
  t.set(a, 4.0, 200);
  EXPECT_EQ(t.channel(a).value, 4.0);
  EXPECT_EQ(t.channel(a).stamp_ns, 200);
  EXPECT_EQ(t.channel(a).updates, 2u);
  EXPECT_EQ(t.find("map.cells"), a);
  t.set(kInvalidChannel, 1.0, 0);  // ignored, no crash
}

TEST(Events, RingKeepsNewestInOrderAndCountsSeverity) {
  EventLog log;
  for (std::size_t i = 0; i < EventLog::kCapacity + 5; ++i) {
    log.emit(static_cast<std::int64_t>(i), i % 2 ? Severity::Error : Severity::Info, 1, 7, static_cast<std::int64_t>(i));
  }
  EXPECT_EQ(log.overwritten(), 5u);
  EXPECT_EQ(log.count_at_least(Severity::Error), (EventLog::kCapacity + 5) / 2);
  Event e;
  ASSERT_TRUE(log.pop(e));
  EXPECT_EQ(e.args[0], 5);
  EXPECT_EQ(e.sequence, 5u);
}

namespace {
constexpr EventSpec kTwoEvents[] = {
    {0x01, Severity::Warning, "test.first", {"a"}},
    {0x02, Severity::Info, "test.second", {}},
};
constexpr EventSpec kRepeatedId[] = {
    {0x01, Severity::Warning, "test.first", {}},
    {0x01, Severity::Info, "test.again", {}},
};
constexpr EventSpec kUnnamed[] = {
    {0x01, Severity::Warning, "test.first", {}},
    {0x02, Severity::Info, nullptr, {}},
};
constexpr EventSpec kZeroId[] = {
    {0x00, Severity::Warning, "test.zero", {}},
};

// A component raising the events of whatever table it is given.
class Raiser final : public Component {
 public:
  explicit Raiser(EventTable table) : Component("raiser"), table_(table) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override { return table_; }
  void raise(std::uint8_t local_id) { emit(local_id, 42); }

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext&) override {}

 private:
  EventTable table_;
};
}  // namespace

TEST(Events, TablesNameCodesUnderTheirBase) {
  EventLog log;
  ASSERT_TRUE(log.register_table(0x0300, event_table(kTwoEvents)));
  EXPECT_STREQ(log.code_name(0x0301), "test.first");
  EXPECT_STREQ(log.code_name(0x0302), "test.second");
  EXPECT_STREQ(log.code_name(0x0303), "unnamed");
  EXPECT_STREQ(log.code_name(0x0401), "unnamed");  // no table under 0x0400
  EXPECT_FALSE(log.register_table(0x0301, event_table(kTwoEvents)));  // not a base
  EXPECT_FALSE(log.register_table(0x0300, event_table(kZeroId)));     // base taken by another table
}

TEST(Events, TableValidityCatchesRepeatedZeroAndUnnamedIds) {
  std::size_t bad = 99;
  EXPECT_TRUE(event_table(kTwoEvents).valid(&bad));
  EXPECT_FALSE(event_table(kRepeatedId).valid(&bad));
  EXPECT_EQ(bad, 1u);
  EXPECT_FALSE(event_table(kUnnamed).valid(&bad));
  EXPECT_EQ(bad, 1u);
  EXPECT_FALSE(event_table(kZeroId).valid(&bad));
  EXPECT_EQ(bad, 0u);
}

TEST(Events, TopologyGivesBasesAndRefusesABadTable) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  Raiser a(event_table(kTwoEvents));
  Raiser b(event_table(kTwoEvents));
  ASSERT_EQ(topology.add(a), Status::Ok);
  ASSERT_EQ(topology.add(b), Status::Ok);
  ASSERT_EQ(topology.init_all(1024), Status::Ok);
  EXPECT_EQ(a.event_base(), 0x0100);
  EXPECT_EQ(b.event_base(), 0x0200);
  b.raise(0x01);
  Event e;
  ASSERT_TRUE(events.pop(e));
  EXPECT_EQ(e.code, 0x0201);
  EXPECT_EQ(e.severity, Severity::Warning);  // the table's severity
  EXPECT_STREQ(events.code_name(e.code), "test.first");

  EventLog events2;
  Topology bad_topology(clock, events2, telemetry);
  Raiser c(event_table(kUnnamed));
  ASSERT_EQ(bad_topology.add(c), Status::Ok);
  EXPECT_EQ(bad_topology.init_all(1024), Status::InvalidArgument);
  EXPECT_EQ(bad_topology.failed_component(), &c);
}

TEST(Health, StaleComponentRaisesEventOnceStopsWatchdogAndRecovers) {
  Fixture f;
  Buffered worker(4);
  HealthMonitor health;
  ASSERT_EQ(f.topology.add(worker), Status::Ok);
  ASSERT_EQ(f.topology.add(health), Status::Ok);
  ASSERT_EQ(health.watch(worker, 50), Status::Ok);
  int pets = 0;
  health.set_watchdog([](void* u) { ++*static_cast<int*>(u); }, &pets);
  ASSERT_EQ(f.topology.init_all(4096), Status::Ok);
  WorkBudget budget;
  CycleContext ctx;
  ctx.budget = &budget;
  ctx.now_ns = 0;
  worker.step(ctx);
  health.step(ctx);
  EXPECT_EQ(pets, 1);
  for (std::int64_t t = 60; t <= 200; t += 20) {  // worker silent
    ctx.now_ns = t;
    health.step(ctx);
  }
  EXPECT_EQ(health.stale_count(), 1u);
  EXPECT_EQ(pets, 1);  // no pets while a component is stale
  EXPECT_EQ(f.events.count_at_least(Severity::Error), 1u);  // edge-triggered: one event
  ctx.now_ns = 220;
  worker.step(ctx);
  health.step(ctx);
  EXPECT_EQ(health.stale_count(), 0u);
  EXPECT_EQ(pets, 2);
}

}  // namespace slipnav
