// StereoComponent in a topology on the simulated clock: a frame sliced over 100 Hz ticks within
// the member's work budget, telemetry, events on bad input, and no heap on the periodic path.
#include <gtest/gtest.h>

#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/stereo/StereoComponent.hpp"
#include "components/stereo/test/StereoTestScene.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

TEST(StereoComponent, FrameSlicedOverTicksWithTelemetryAndNoHeap) {
  ASSERT_TRUE(heap::counting_works());
  const test::SyntheticPair p = test::make_pair(160, 120, 8, 20, 40);
  StereoPipelineConfig config;
  config.num_disparities = 32;
  config.camera = PinholeCamera{200, 200, 80, 60, 160, 120};
  config.baseline_m = 0.2;
  config.reproject.capacity = 8000;
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  StereoComponent stereo(config, nullptr);
  ASSERT_EQ(topology.add(stereo), Status::Ok);
  ASSERT_EQ(topology.init_all(StereoPipeline::arena_bytes(config, 160, 120) + 4096), Status::Ok);
  RateGroup group("100Hz", 1);
  // 120 rows x 2 units + 60 reprojection rows = 300 units: 10 ticks of 30 units.
  ASSERT_EQ(group.add(stereo, 10000000, 30, 1000), Status::Ok);
  Scheduler scheduler(clock, 10000000);
  ASSERT_EQ(scheduler.add_group(group), Status::Ok);
  scheduler.start(0);
  const ConstImageU8 l(p.left.data(), 160, 120, 160, 1), r(p.right.data(), 160, 120, 160, 1);
  const double g[3] = {0, 0, -1};
  std::uint64_t allocations = 0;
  int ticks = 0;
  {
    heap::ScopedCount count;
    ASSERT_EQ(stereo.submit(l, r, g, 123), Status::Ok);
    while (!stereo.take_frame() && ticks < 100) {
      scheduler.run_next_tick();
      ++ticks;
    }
    const ConstImageU8 wrong(p.left.data(), 100, 120, 160, 1);
    EXPECT_EQ(stereo.submit(wrong, r, g, 456), Status::InvalidArgument);
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ticks, 10);
  EXPECT_EQ(stereo.frame_stamp_ns(), 123);
  EXPECT_GT(stereo.points().size(), 2000u);
  EXPECT_LE(group.member_stats(0).max_units, 30u);
  const ChannelId frames = telemetry.find("stereo.frames");
  ASSERT_NE(frames, kInvalidChannel);
  EXPECT_EQ(telemetry.channel(frames).value, 1.0);
  EXPECT_GT(telemetry.channel(telemetry.find("stereo.density")).value, 0.8);
  EXPECT_EQ(telemetry.channel(telemetry.find("stereo.rejected")).value, 1.0);
  bool saw_bad = false;
  Event e;
  while (events.pop(e)) saw_bad = saw_bad || e.code == event_code::kStereoBadFrame;
  EXPECT_TRUE(saw_bad);
}

}  // namespace
}  // namespace slipnav
