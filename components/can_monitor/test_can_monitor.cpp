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

// The clock, event log, telemetry and topology every test's monitors live in, and a step context.
struct MonitorRig {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
  WorkBudget budget;
  CycleContext ctx;
  MonitorRig() { ctx.budget = &budget; }
};

TEST(CanBusMonitor, TurnsBusEventsIntoFrameworkEvents) {
  MonitorRig rig;
  LoopbackCanBus bus(&rig.clock);
  CanBusMonitor monitor("can0", bus, 3);
  ASSERT_EQ(rig.topology.add(monitor), Status::Ok);
  ASSERT_EQ(rig.topology.init_all(4096), Status::Ok);
  bus.force_bus_off(5);
  monitor.step(rig.ctx);
  EXPECT_EQ(monitor.events_forwarded(), 2u);
  Event e;
  bool saw_bus_off = false;
  while (rig.events.pop(e)) {
    if (e.code == monitor.event_id(can_monitor_event::kStateChanged)) {
      saw_bus_off = true;
      EXPECT_EQ(e.severity, Severity::Error);
      EXPECT_EQ(e.args[0], static_cast<std::int64_t>(CanBusState::BusOff));
      EXPECT_EQ(e.args[2], 3);
    }
  }
  EXPECT_TRUE(saw_bus_off);
  EXPECT_NE(rig.telemetry.find("can0.state"), kInvalidChannel);
}

TEST(CanBusMonitor, DrainsReplayEventsWithoutHeap) {
  ASSERT_TRUE(heap::counting_works());
  std::string log;
  for (int i = 0; i < 50; ++i) log += "(1." + std::to_string(100000 + i) + ") can0 123#00\nmalformed\n";
  CanLogReplayBus replay;
  ASSERT_EQ(replay.open_memory(log.data(), log.size()), Status::Ok);
  MonitorRig rig;
  CanBusMonitor monitor("replay", replay);
  ASSERT_EQ(rig.topology.add(monitor), Status::Ok);
  ASSERT_EQ(rig.topology.init_all(4096), Status::Ok);
  std::uint64_t frames = 0;
  {
    heap::ScopedCount count;
    for (int step = 0; step < 300; ++step) {
      rig.clock.advance_ns(10000000);
      CanFrame out;
      while (replay.receive(out, rig.clock.now_ns() + 2000000000LL) == Status::Ok) ++frames;
      rig.ctx.now_ns = rig.clock.now_ns();
      monitor.step(rig.ctx);
    }
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_EQ(frames, 50u);
  EXPECT_EQ(monitor.events_forwarded(), 50u);  // one malformed-line event per bad line
}

// Error-passive is a warning, back to error-active good news, bus-off an error; an RX overflow keeps
// the monitor degraded for the hold time after it, and a damaged bus keeps it degraded until it
// is error-active again.
TEST(CanBusMonitor, SeverityFollowsTheStateAndOverflowHoldsDegraded) {
  MonitorRig rig;
  LoopbackCanBus bus(&rig.clock);
  constexpr std::int64_t kHoldNs = 500000000;
  CanBusMonitor monitor("can0", bus, 0, kHoldNs);
  ASSERT_EQ(rig.topology.add(monitor), Status::Ok);
  ASSERT_EQ(rig.topology.init_all(4096), Status::Ok);
  ASSERT_TRUE(monitor.event_table().valid());
  auto step_at = [&](std::int64_t t_ns) {
    rig.ctx.now_ns = t_ns;
    monitor.step(rig.ctx);
  };
  auto severity_of_state_change = [&](std::int64_t state) {
    Event e;
    int found = -1;
    while (rig.events.pop(e)) {
      if (e.code == monitor.event_id(can_monitor_event::kStateChanged) && e.args[0] == state) {
        found = static_cast<int>(e.severity);
      }
    }
    return found;
  };
  step_at(0);
  EXPECT_FALSE(monitor.degraded());
  bus.inject_error_frame(can_err::kController, can_err::kCtrlRxPassive, 1000);
  step_at(1000);
  EXPECT_TRUE(monitor.degraded());
  EXPECT_EQ(severity_of_state_change(static_cast<std::int64_t>(CanBusState::ErrorPassive)),
            static_cast<int>(Severity::Warning));
  bus.inject_error_frame(can_err::kController, can_err::kCtrlActive, 2000);
  step_at(2000);
  EXPECT_FALSE(monitor.degraded());
  EXPECT_EQ(severity_of_state_change(static_cast<std::int64_t>(CanBusState::ErrorActive)),
            static_cast<int>(Severity::Info));

  bus.inject_error_frame(can_err::kController, can_err::kCtrlRxOverflow, 10000);
  step_at(10000);
  EXPECT_TRUE(monitor.degraded());
  step_at(10000 + kHoldNs - 1);
  EXPECT_TRUE(monitor.degraded());
  step_at(10000 + kHoldNs);
  EXPECT_FALSE(monitor.degraded());
  const ChannelId degraded = rig.telemetry.find("can0.degraded");
  ASSERT_NE(degraded, kInvalidChannel);
  EXPECT_EQ(rig.telemetry.channel(degraded).value, 0.0);
  EXPECT_EQ(rig.telemetry.channel(rig.telemetry.find("can0.rx_dropped")).value, 1.0);
}

TEST(CanBusMonitor, RefusesANegativeHoldAndDrainsAtMostItsShareAStep) {
  MonitorRig rig;
  LoopbackCanBus bus(&rig.clock);
  CanBusMonitor bad("bad", bus, 0, -1);
  ASSERT_EQ(rig.topology.add(bad), Status::Ok);
  EXPECT_NE(rig.topology.init_all(4096), Status::Ok);

  MonitorRig second;
  CanBusMonitor monitor("can1", bus);
  ASSERT_EQ(second.topology.add(monitor), Status::Ok);
  ASSERT_EQ(second.topology.init_all(4096), Status::Ok);
  for (int i = 0; i < 40; ++i) bus.inject_error_frame(can_err::kProtocol, 0, i);  // 40 error-frame events
  monitor.step(second.ctx);
  EXPECT_EQ(monitor.events_forwarded(), static_cast<std::uint64_t>(CanBusMonitor::kMaxEventsPerStep));
  monitor.step(second.ctx);
  EXPECT_EQ(monitor.events_forwarded(), 40u);
}

// Every kind of bus event a backend reports reaches the event log under its own name: the log
// replay's unsupported and backwards lines, and a transmit queue that refuses a frame.
TEST(CanBusMonitor, EveryBusEventKindBecomesItsNamedEvent) {
  const std::string log =
      "(1.000000) can0 100#01\n"
      "(1.000100) can0 101##0AABB\n"  // CAN FD: unsupported
      "(0.999000) can0 103#03\n";     // time backwards
  CanLogReplayBus replay;
  ASSERT_EQ(replay.open_memory(log.data(), log.size()), Status::Ok);
  MonitorRig rig;
  LoopbackCanBus bus(&rig.clock);
  ASSERT_EQ(bus.set_tx_limit(1), Status::Ok);
  CanBusMonitor log_monitor("log", replay);
  CanBusMonitor bus_monitor("can0", bus, 1);
  ASSERT_EQ(rig.topology.add(log_monitor), Status::Ok);
  ASSERT_EQ(rig.topology.add(bus_monitor), Status::Ok);
  ASSERT_EQ(rig.topology.init_all(8192), Status::Ok);
  CanFrame frame;
  frame.id = 0x100;
  frame.dlc = 1;
  EXPECT_EQ(bus.send(frame), Status::Ok);
  EXPECT_NE(bus.send(frame), Status::Ok);  // the one-frame transmit log is full
  CanFrame out;
  while (replay.receive(out, 2000000000LL) == Status::Ok) {
  }
  log_monitor.step(rig.ctx);
  bus_monitor.step(rig.ctx);
  int unsupported = 0, backwards = 0, tx_dropped = 0;
  Event e;
  while (rig.events.pop(e)) {
    unsupported += e.code == log_monitor.event_id(can_monitor_event::kLogUnsupported) ? 1 : 0;
    backwards += e.code == log_monitor.event_id(can_monitor_event::kLogTimeBackwards) ? 1 : 0;
    if (e.code == bus_monitor.event_id(can_monitor_event::kTxDropped)) {
      ++tx_dropped;
      EXPECT_EQ(e.args[2], 1);  // the bus index
    }
  }
  EXPECT_EQ(unsupported, 1);
  EXPECT_EQ(backwards, 1);
  EXPECT_EQ(tx_dropped, 1);
  EXPECT_EQ(rig.telemetry.channel(rig.telemetry.find("can0.tx_dropped")).value, 1.0);
}

}  // namespace
}  // namespace slipnav
