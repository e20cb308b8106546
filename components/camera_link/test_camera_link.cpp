// CameraLinkMonitor: a camera lost and back becomes events, pairs going stale and recovering are
// reported with the outage, latency quantiles, and no heap on the flight thread.
#include <gtest/gtest.h>

#include <vector>

#include "components/camera_link/CameraLinkMonitor.hpp"
#include "components/framework/Topology.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr std::int64_t kMs = 1000000;

struct Rig {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
  camera::StereoStatus status;
  CameraLinkMonitor monitor;
  WorkBudget budget{0};
  std::uint64_t tick = 0;

  Rig() {
    monitor.watch(&status, 500 * kMs);
    EXPECT_EQ(topology.add(monitor), Status::Ok);
    EXPECT_EQ(topology.init_all(1 << 16), Status::Ok);
  }
  // One 10 ms master tick; a pair (stamped 3 ms before) on every 10th tick when `pairs`.
  void run_ms(std::int64_t ms, bool pairs) {
    for (std::int64_t i = 0; i < ms / 10; ++i) {
      clock.advance_ns(10 * kMs);
      if (pairs && tick % 10 == 0) monitor.on_pair(clock.now_ns() - 3 * kMs, clock.now_ns());
      CycleContext ctx;
      ctx.tick = tick++;
      ctx.now_ns = clock.now_ns();
      ctx.budget = &budget;
      monitor.step(ctx);
    }
  }
  std::vector<Event> drain() {
    std::vector<Event> out;
    Event e;
    while (events.pop(e)) out.push_back(e);
    return out;
  }
  static int count(const std::vector<Event>& ev, std::uint8_t code) {
    int n = 0;
    for (const Event& e : ev) n += event_local_id(e.code) == code ? 1 : 0;
    return n;
  }
};

TEST(CameraLinkMonitor, OutageGoesStaleThenRecoversWithTheOutageReported) {
  Rig r;
  r.run_ms(2000, true);
  EXPECT_FALSE(r.monitor.stale());
  EXPECT_EQ(Rig::count(r.drain(), camera_event::kCameraPairsStale), 0);
  // The right camera dies: the source counts the loss, no pairs for 3 s.
  r.status.side[1].losses.store(1);
  r.status.side[1].state.store(static_cast<std::uint8_t>(camera::LinkState::Lost));
  r.run_ms(3000, false);
  EXPECT_TRUE(r.monitor.stale());
  std::vector<Event> ev = r.drain();
  EXPECT_EQ(Rig::count(ev, camera_event::kCameraLost), 1);
  ASSERT_EQ(Rig::count(ev, camera_event::kCameraPairsStale), 1);
  for (const Event& e : ev) {
    if (event_local_id(e.code) == camera_event::kCameraPairsStale) {
      EXPECT_GT(e.args[0], 500 * kMs);
      EXPECT_EQ(e.args[2], static_cast<std::int64_t>(camera::LinkState::Lost));
    }
  }
  // It streams again.
  r.status.side[1].connects.store(2);
  r.run_ms(1000, true);
  EXPECT_FALSE(r.monitor.stale());
  ev = r.drain();
  EXPECT_EQ(Rig::count(ev, camera_event::kCameraStreaming), 1);
  ASSERT_EQ(Rig::count(ev, camera_event::kCameraPairsRecovered), 1);
  EXPECT_EQ(r.monitor.recoveries(), 1u);
  EXPECT_GE(r.monitor.longest_outage_ns(), 3000 * kMs);
  EXPECT_LE(r.monitor.longest_outage_ns(), 3100 * kMs);
  EXPECT_EQ(r.monitor.stamps_not_rising(), 0u);
}

TEST(CameraLinkMonitor, NoCameraAtAllIsStale) {
  Rig r;
  r.run_ms(4900, false);
  EXPECT_FALSE(r.monitor.stale());  // the startup grace
  r.run_ms(200, false);
  EXPECT_TRUE(r.monitor.stale());
  EXPECT_EQ(r.monitor.stale_events(), 1u);
  r.run_ms(5000, false);
  EXPECT_EQ(r.monitor.stale_events(), 1u);  // one event for one outage
}

TEST(CameraLinkMonitor, LatencyQuantilesAndStampOrder) {
  Rig r;
  for (int i = 0; i < 100; ++i) r.monitor.on_pair(i * 100 * kMs, i * 100 * kMs + (i + 1) * 100000);  // 0.1 .. 10 ms
  EXPECT_NEAR(r.monitor.latency_quantile_ns(0.5), 5 * kMs, 100000);  // the bin's upper edge
  EXPECT_NEAR(r.monitor.latency_quantile_ns(0.95), 9500000, 100000);
  EXPECT_EQ(r.monitor.latency_max_ns(), 10 * kMs);
  r.monitor.on_pair(50 * kMs, 100 * 100 * kMs);  // an older stamp after newer ones
  EXPECT_EQ(r.monitor.stamps_not_rising(), 1u);
}

TEST(CameraLinkMonitor, CounterEventsAreRateLimited) {
  Rig r;
  for (int i = 0; i < 300; ++i) {
    r.status.side[0].frames_incomplete.fetch_add(1);
    r.run_ms(10, true);
  }
  // 3 s of a counter rising every tick: about one event a second, not 300.
  const int n = Rig::count(r.drain(), camera_event::kCameraIncomplete);
  EXPECT_GE(n, 2);
  EXPECT_LE(n, 4);
}

TEST(CameraLinkMonitor, NoHeapWhenStepped) {
  Rig r;
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount count;
  r.run_ms(1000, true);
  r.status.side[0].losses.store(3);
  r.run_ms(1000, false);
  r.run_ms(1000, true);
  EXPECT_EQ(count.allocations(), 0u);
}

// The pairing layer's counters (wrong format, unpaired frames and stamp regressions, dropped pairs)
// each become one event carrying the counts, when they change, and not again while they stand.
TEST(CameraLinkMonitor, FormatUnpairedAndDroppedCountersBecomeEvents) {
  Rig r;
  r.run_ms(100, true);
  r.drain();
  r.status.side[1].format_mismatches.store(4);
  r.status.unpaired[0].store(2);
  r.status.stamp_regressions[1].store(1);
  r.status.pairs_dropped.store(7);
  r.run_ms(100, true);
  std::vector<Event> ev = r.drain();
  ASSERT_EQ(Rig::count(ev, camera_event::kCameraFormat), 1);
  ASSERT_EQ(Rig::count(ev, camera_event::kCameraUnpaired), 1);
  ASSERT_EQ(Rig::count(ev, camera_event::kCameraPairsDropped), 1);
  for (const Event& e : ev) {
    const std::uint8_t id = event_local_id(e.code);
    if (id == camera_event::kCameraFormat) {
      EXPECT_EQ(e.args[0], 1);
      EXPECT_EQ(e.args[1], 4);
    } else if (id == camera_event::kCameraUnpaired) {
      EXPECT_EQ(e.args[0], 2);
      EXPECT_EQ(e.args[1], 0);
      EXPECT_EQ(e.args[2], 1);
    } else if (id == camera_event::kCameraPairsDropped) {
      EXPECT_EQ(e.args[0], 7);
    }
  }
  r.run_ms(3000, true);
  EXPECT_TRUE(r.drain().empty());
  EXPECT_TRUE(r.monitor.event_table().valid());
}

TEST(CameraLinkMonitor, InitRefusesNoStatusOrNoStaleLimit) {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology unwatched{clock, events, telemetry};
  CameraLinkMonitor none;
  ASSERT_EQ(unwatched.add(none), Status::Ok);
  EXPECT_EQ(unwatched.init_all(1 << 12), Status::InvalidArgument);
  Topology zero{clock, events, telemetry};
  camera::StereoStatus status;
  CameraLinkMonitor no_limit;
  no_limit.watch(&status, 0);
  ASSERT_EQ(zero.add(no_limit), Status::Ok);
  EXPECT_EQ(zero.init_all(1 << 12), Status::InvalidArgument);
}

}  // namespace
}  // namespace slipnav
