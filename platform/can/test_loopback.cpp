// LoopbackCanBus: delivery timing, each injected fault, acceptance filters, capacities, bus-off and
// recovery, and two connected nodes
// (the monitor component that turns bus events into events: components/can_monitor).
#include <gtest/gtest.h>

#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

CanFrame frame(std::uint32_t id, std::int64_t stamp_ns, std::uint8_t dlc = 2, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc && i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  f.stamp_ns = stamp_ns;
  return f;
}

TEST(Loopback, DeliversInOrderAtStampPlusDelay) {
  LoopbackCanBus bus;
  LoopbackFaults faults;
  faults.delay_ns = 500;
  bus.set_faults(faults);
  ASSERT_EQ(bus.inject(frame(0x10, 1000)), Status::Ok);
  ASSERT_EQ(bus.inject(frame(0x11, 2000)), Status::Ok);
  CanFrame out;
  EXPECT_EQ(bus.receive(out, 1499), Status::Empty);
  ASSERT_EQ(bus.receive(out, 1500), Status::Ok);
  EXPECT_EQ(out.id, 0x10u);
  EXPECT_EQ(out.stamp_ns, 1500);
  EXPECT_EQ(bus.receive(out, 2000), Status::Empty);
  ASSERT_EQ(bus.receive(out, 10000), Status::Ok);
  EXPECT_EQ(out.id, 0x11u);
  EXPECT_EQ(out.data[1], 0x12);
  EXPECT_EQ(bus.receive(out, 10000), Status::Empty);
  EXPECT_EQ(bus.stats().rx_frames, 2u);
}

TEST(Loopback, DropAllAndDropSome) {
  LoopbackCanBus bus;
  LoopbackFaults faults;
  faults.drop_ppm = 1000000;
  bus.set_faults(faults);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(bus.inject(frame(0x20, i)), Status::Ok);
  CanFrame out;
  EXPECT_EQ(bus.receive(out, 1000), Status::Empty);
  EXPECT_EQ(bus.fault_stats().dropped, 10u);

  faults.drop_ppm = 250000;  // 25 %
  bus.set_faults(faults);
  int received = 0;
  for (int i = 0; i < 2000; ++i) {
    ASSERT_EQ(bus.inject(frame(0x20, 100 + i)), Status::Ok);
    while (bus.receive(out, 1 << 30) == Status::Ok) ++received;
  }
  EXPECT_EQ(static_cast<std::uint64_t>(received) + bus.fault_stats().dropped - 10u, 2000u);
  EXPECT_GT(received, 1400);
  EXPECT_LT(received, 1600);
}

TEST(Loopback, SameSeedSameFaults) {
  auto run = [](std::uint64_t seed) {
    LoopbackCanBus bus;
    LoopbackFaults faults;
    faults.drop_ppm = 300000;
    faults.corrupt_ppm = 300000;
    faults.seed = seed;
    bus.set_faults(faults);
    std::uint64_t h = 0;
    CanFrame out;
    for (int i = 0; i < 200; ++i) {
      (void)bus.inject(frame(0x30, i, 8));
      while (bus.receive(out, 1 << 30) == Status::Ok) {
        for (int k = 0; k < 8; ++k) h = h * 131 + out.data[k];
        h = h * 131 + static_cast<std::uint64_t>(out.stamp_ns);
      }
    }
    return h;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(Loopback, CorruptFlipsExactlyOneBit) {
  LoopbackCanBus bus;
  LoopbackFaults faults;
  faults.corrupt_ppm = 1000000;
  bus.set_faults(faults);
  for (int i = 0; i < 100; ++i) {
    const CanFrame sent = frame(0x40, i, 8);
    ASSERT_EQ(bus.inject(sent), Status::Ok);
    CanFrame out;
    ASSERT_EQ(bus.receive(out, 1 << 30), Status::Ok);
    int flipped = 0;
    for (int k = 0; k < 8; ++k) flipped += __builtin_popcount(static_cast<unsigned>(out.data[k] ^ sent.data[k]));
    EXPECT_EQ(flipped, 1);
    EXPECT_EQ(out.id, sent.id);
  }
  // Without payload the identifier takes the hit.
  ASSERT_EQ(bus.inject(frame(0x40, 1000, 0)), Status::Ok);
  CanFrame out;
  ASSERT_EQ(bus.receive(out, 1 << 30), Status::Ok);
  EXPECT_EQ(__builtin_popcount(out.id ^ 0x40u), 1);
  EXPECT_EQ(bus.fault_stats().corrupted, 101u);
}

TEST(Loopback, DuplicateDeliversTwice) {
  LoopbackCanBus bus;
  LoopbackFaults faults;
  faults.duplicate_ppm = 1000000;
  bus.set_faults(faults);
  ASSERT_EQ(bus.inject(frame(0x50, 10)), Status::Ok);
  ASSERT_EQ(bus.inject(frame(0x51, 20)), Status::Ok);
  CanFrame out;
  std::uint32_t ids[4];
  for (auto& id : ids) {
    ASSERT_EQ(bus.receive(out, 100), Status::Ok);
    id = out.id;
  }
  EXPECT_EQ(ids[0], 0x50u);
  EXPECT_EQ(ids[1], 0x50u);
  EXPECT_EQ(ids[2], 0x51u);
  EXPECT_EQ(ids[3], 0x51u);
  EXPECT_EQ(bus.fault_stats().duplicated, 2u);
}

TEST(Loopback, ReorderOvertakesThePreviousFrame) {
  LoopbackCanBus bus;
  ASSERT_EQ(bus.inject(frame(0x60, 10)), Status::Ok);
  LoopbackFaults faults;
  faults.reorder_ppm = 1000000;
  bus.set_faults(faults);
  ASSERT_EQ(bus.inject(frame(0x61, 20)), Status::Ok);
  CanFrame out;
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0x61u);
  EXPECT_EQ(out.stamp_ns, 10);
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0x60u);
  EXPECT_EQ(bus.fault_stats().reordered, 1u);
}

TEST(Loopback, JitterStaysWithinBoundsAndKeepsTimeOrder) {
  LoopbackCanBus bus;
  LoopbackFaults faults;
  faults.delay_ns = 100;
  faults.jitter_ns = 1000;
  bus.set_faults(faults);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(bus.inject(frame(0x70, i * 10)), Status::Ok);
  CanFrame out;
  std::int64_t last = -1;
  int n = 0;
  while (bus.receive(out, 1 << 30) == Status::Ok) {
    EXPECT_GE(out.stamp_ns, last);
    last = out.stamp_ns;
    ++n;
  }
  EXPECT_EQ(n, 100);
  EXPECT_LE(last, 99 * 10 + 100 + 1000);
}

TEST(Loopback, AcceptanceFilters) {
  LoopbackCanBus bus;
  CanFilter filters[2];
  filters[0].id = 0x100;
  filters[0].mask = 0x7F0;  // 0x100..0x10F
  filters[1].id = 0x18FF0000;
  filters[1].mask = 0x1FFF0000;
  filters[1].extended = true;
  ASSERT_EQ(bus.set_filters(filters, 2), Status::Ok);
  ASSERT_EQ(bus.inject(frame(0x105, 1)), Status::Ok);
  ASSERT_EQ(bus.inject(frame(0x110, 2)), Status::Ok);            // outside the mask
  ASSERT_EQ(bus.inject(frame(0x105, 3, 2, true)), Status::Ok);   // extended 0x105: wrong format
  ASSERT_EQ(bus.inject(frame(0x18FF1234, 4, 2, true)), Status::Ok);
  CanFrame out;
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0x105u);
  EXPECT_FALSE(out.extended);
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0x18FF1234u);
  EXPECT_EQ(bus.receive(out, 100), Status::Empty);
  EXPECT_EQ(bus.stats().filtered, 2u);
  EXPECT_EQ(bus.set_filters(filters, CanBus::kMaxFilters + 1), Status::InvalidArgument);
  ASSERT_EQ(bus.set_filters(nullptr, 0), Status::Ok);  // accept all again
  ASSERT_EQ(bus.inject(frame(0x110, 5)), Status::Ok);
  EXPECT_EQ(bus.receive(out, 100), Status::Ok);
}

TEST(Loopback, ReceiveQueueOverflowIsCounted) {
  LoopbackCanBus bus;
  for (std::size_t i = 0; i < LoopbackCanBus::kRxCapacity + 5; ++i) {
    ASSERT_EQ(bus.inject(frame(0x80, static_cast<std::int64_t>(i))), Status::Ok);
  }
  EXPECT_EQ(bus.rx_pending(), LoopbackCanBus::kRxCapacity);
  EXPECT_EQ(bus.stats().rx_dropped, 5u);
  CanBusEvent e;
  ASSERT_TRUE(bus.poll_event(e));
  EXPECT_EQ(e.kind, CanBusEventKind::RxOverflow);
}

TEST(Loopback, SendStampsWithClockAndRefusesWhenFull) {
  SimClock clock(5000);
  LoopbackCanBus bus(&clock);
  ASSERT_EQ(bus.set_tx_limit(2), Status::Ok);
  EXPECT_EQ(bus.set_tx_limit(0), Status::InvalidArgument);
  EXPECT_EQ(bus.send(frame(0x90, 0)), Status::Ok);
  clock.advance_ns(10);
  EXPECT_EQ(bus.send(frame(0x91, 0)), Status::Ok);
  EXPECT_EQ(bus.send(frame(0x92, 0)), Status::CapacityExceeded);  // the ENOBUFS case
  EXPECT_EQ(bus.stats().tx_dropped, 1u);
  EXPECT_EQ(bus.stats().tx_frames, 2u);
  CanFrame out;
  ASSERT_TRUE(bus.pop_sent(out));
  EXPECT_EQ(out.id, 0x90u);
  EXPECT_EQ(out.stamp_ns, 5000);
  ASSERT_TRUE(bus.pop_sent(out));
  EXPECT_EQ(out.stamp_ns, 5010);
  EXPECT_FALSE(bus.pop_sent(out));
  CanFrame bad = frame(0x800, 0);
  EXPECT_EQ(bus.send(bad), Status::InvalidArgument);
  bad = frame(0x1, 0, 9);
  EXPECT_EQ(bus.send(bad), Status::InvalidArgument);
  EXPECT_EQ(bus.stats().tx_errors, 2u);
  CanBusEvent e;
  ASSERT_TRUE(bus.poll_event(e));
  EXPECT_EQ(e.kind, CanBusEventKind::TxDropped);
}

TEST(Loopback, TwoNodesAndEcho) {
  SimClock clock(100);
  LoopbackCanBus a(&clock), b(&clock);
  a.connect(&b);
  b.connect(&a);
  a.set_echo(true);
  ASSERT_EQ(a.send(frame(0xA0, 0)), Status::Ok);
  ASSERT_EQ(b.send(frame(0xB0, 0)), Status::Ok);
  CanFrame out;
  ASSERT_EQ(b.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0xA0u);
  ASSERT_EQ(a.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0xA0u);  // echo of its own frame
  ASSERT_EQ(a.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, 0xB0u);
  EXPECT_EQ(b.receive(out, 100), Status::Empty);
}

TEST(Loopback, BusOffStopsTrafficUntilRecovery) {
  LoopbackCanBus bus;
  bus.set_deliver_error_frames(true);
  EXPECT_EQ(bus.state(), CanBusState::ErrorActive);
  bus.inject_error_frame(can_err::kController, can_err::kCtrlTxPassive, 10);
  EXPECT_EQ(bus.state(), CanBusState::ErrorPassive);
  bus.force_bus_off(20);
  EXPECT_EQ(bus.state(), CanBusState::BusOff);
  EXPECT_EQ(bus.stats().bus_off_events, 1u);
  EXPECT_EQ(bus.stats().error_frames, 2u);
  EXPECT_EQ(bus.send(frame(0x1, 0)), Status::IoError);
  EXPECT_EQ(bus.inject(frame(0x2, 30)), Status::Ok);
  EXPECT_EQ(bus.fault_stats().lost_bus_off, 1u);
  CanFrame out;
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);  // the two error frames were delivered
  EXPECT_TRUE(out.error);
  EXPECT_EQ(out.id, can_err::kController);
  ASSERT_EQ(bus.receive(out, 100), Status::Ok);
  EXPECT_EQ(out.id, can_err::kBusOff);
  EXPECT_EQ(bus.receive(out, 100), Status::Empty);
  bus.recover(40);
  EXPECT_EQ(bus.state(), CanBusState::ErrorActive);
  EXPECT_EQ(bus.send(frame(0x1, 0)), Status::Ok);
  // Events: error frame, passive, error frame, bus-off, error frame, restarted, active.
  CanBusEventKind expected[] = {CanBusEventKind::ErrorFrame, CanBusEventKind::StateChanged, CanBusEventKind::ErrorFrame,
                                CanBusEventKind::StateChanged, CanBusEventKind::ErrorFrame, CanBusEventKind::Restarted,
                                CanBusEventKind::StateChanged};
  for (CanBusEventKind k : expected) {
    CanBusEvent e;
    ASSERT_TRUE(bus.poll_event(e));
    EXPECT_EQ(e.kind, k) << to_string(e.kind);
  }
  CanBusEvent e;
  EXPECT_FALSE(bus.poll_event(e));
}

}  // namespace
}  // namespace slipnav
