// CanBusMonitor: bus events of a backend become framework events and telemetry, without heap.
#include <gtest/gtest.h>

#include <string>

#include "components/can_monitor/CanBusMonitor.hpp"
#include "components/framework/Topology.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

TEST(CanBusMonitor, TurnsBusEventsIntoFrameworkEvents) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  LoopbackCanBus bus(&clock);
  CanBusMonitor monitor("can0", bus, 3);
  ASSERT_EQ(topology.add(monitor), Status::Ok);
  ASSERT_EQ(topology.init_all(4096), Status::Ok);
  bus.force_bus_off(5);
  CycleContext ctx;
  WorkBudget budget;
  ctx.budget = &budget;
  monitor.step(ctx);
  EXPECT_EQ(monitor.events_forwarded(), 2u);
  Event e;
  bool saw_bus_off = false;
  while (events.pop(e)) {
    if (e.code == monitor.event_id(can_monitor_event::kStateChanged)) {
      saw_bus_off = true;
      EXPECT_EQ(e.severity, Severity::Error);
      EXPECT_EQ(e.args[0], static_cast<std::int64_t>(CanBusState::BusOff));
      EXPECT_EQ(e.args[2], 3);
    }
  }
  EXPECT_TRUE(saw_bus_off);
  EXPECT_NE(telemetry.find("can0.state"), kInvalidChannel);
}

TEST(CanBusMonitor, DrainsReplayEventsWithoutHeap) {
  ASSERT_TRUE(heap::counting_works());
  std::string log;
  for (int i = 0; i < 50; ++i) log += "(1." + std::to_string(100000 + i) + ") can0 123#00\nmalformed\n";
  CanLogReplayBus replay;
  ASSERT_EQ(replay.open_memory(log.data(), log.size()), Status::Ok);
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  CanBusMonitor monitor("replay", replay);
  ASSERT_EQ(topology.add(monitor), Status::Ok);
  ASSERT_EQ(topology.init_all(4096), Status::Ok);
  WorkBudget budget;
  CycleContext ctx;
  ctx.budget = &budget;
  std::uint64_t frames = 0;
  {
    heap::ScopedCount count;
    for (int step = 0; step < 300; ++step) {
      clock.advance_ns(10000000);
      CanFrame out;
      while (replay.receive(out, clock.now_ns() + 2000000000LL) == Status::Ok) ++frames;
      ctx.now_ns = clock.now_ns();
      monitor.step(ctx);
    }
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_EQ(frames, 50u);
  EXPECT_EQ(monitor.events_forwarded(), 50u);  // one malformed-line event per bad line
}

}  // namespace
}  // namespace slipnav
