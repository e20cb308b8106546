// No heap after init on every CAN path: loopback send/receive with all faults on, candump
// parse/format, log replay, recording (including buffer flushes to the file), draining bus events. The monitor
// component has its own no-heap test (components/can_monitor).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/CanLogRecorder.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/CandumpLog.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

TEST(CanNoHeap, CountingWorks) { ASSERT_TRUE(heap::counting_works()); }

TEST(CanNoHeap, LoopbackWithFaults) {
  ASSERT_TRUE(heap::counting_works());
  SimClock clock(0);
  LoopbackCanBus a(&clock), b(&clock);
  a.connect(&b);
  LoopbackFaults faults;
  faults.drop_ppm = 100000;
  faults.corrupt_ppm = 100000;
  faults.duplicate_ppm = 100000;
  faults.reorder_ppm = 100000;
  faults.jitter_ns = 1000;
  b.set_faults(faults);
  CanFilter filter;
  filter.mask = 0;
  ASSERT_EQ(b.set_filters(&filter, 1), Status::Ok);
  std::uint64_t received = 0;
  {
    heap::ScopedCount count;
    for (int i = 0; i < 5000; ++i) {
      CanFrame f;
      f.id = static_cast<std::uint32_t>(i & 0x7FF);
      f.dlc = 8;
      f.data[0] = static_cast<std::uint8_t>(i);
      (void)a.send(f);
      CanFrame sent;
      while (a.pop_sent(sent)) {
      }
      clock.advance_ns(125000);
      CanFrame out;
      while (b.receive(out, clock.now_ns()) == Status::Ok) ++received;
      CanBusEvent e;
      while (b.poll_event(e)) {
      }
    }
    b.force_bus_off(clock.now_ns());
    b.recover(clock.now_ns());
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_GT(received, 4000u);
}

TEST(CanNoHeap, ParseFormatReplayRecord) {
  ASSERT_TRUE(heap::counting_works());
  // Build a log and a scratch file at init.
  std::string log;
  char line[candump::kMaxLineChars];
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.extended = i % 2 == 1;
    f.id = static_cast<std::uint32_t>(i);
    f.dlc = static_cast<std::uint8_t>(i % 9);
    f.stamp_ns = 1000000000LL + i * 1000000LL;
    const std::size_t n = candump::format_line(f, "can0", line, sizeof(line));
    log.append(line, n);
    if (i % 100 == 0) log += "malformed line\n";
  }
  const std::string path = std::string("/tmp/slipnav_can_noheap_") + std::to_string(::getpid()) + ".log";
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1 << 16));
  CanLogRecorder recorder;
  ASSERT_EQ(recorder.open(path.c_str(), arena, 4096), Status::Ok);
  CanLogReplayBus replay;
  ASSERT_EQ(replay.open_memory(log.data(), log.size()), Status::Ok);
  RecordingCanBus rec(replay, recorder, "can0");
  SimClock clock(0);
  std::uint64_t bus_events = 0;

  std::uint64_t frames = 0;
  std::uint64_t parsed = 0;
  {
    heap::ScopedCount count;
    // Direct parse + format of every line.
    candump::CandumpReader reader;
    reader.reset(log.data(), log.size());
    candump::Record r;
    while (reader.next(r) == Status::Ok) {
      parsed += candump::format_line(r.frame, r.iface, line, sizeof(line)) > 0;
    }
    // Replay on the simulated clock, 10 ms steps, recording everything, draining bus events.
    for (int step = 0; step < 300; ++step) {
      clock.advance_ns(10000000);
      CanFrame out;
      while (rec.receive(out, clock.now_ns()) == Status::Ok) ++frames;
      CanBusEvent e;
      while (rec.poll_event(e)) ++bus_events;
    }
    EXPECT_EQ(recorder.flush(), Status::Ok);
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_EQ(parsed, 2000u);
  EXPECT_EQ(frames, 2000u);
  EXPECT_GT(recorder.stats().flushes, 5u);
  EXPECT_EQ(replay.stats().rx_errors, 20u);
  EXPECT_GT(bus_events, 0u);
  EXPECT_EQ(recorder.close(), Status::Ok);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace slipnav
