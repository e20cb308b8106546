// No heap after init for the map / image ring / patch index path: full frames (recentre, insert a
// frame of points whole and sliced, sliced slope update, ring write + poll, add_view, sliced projection, region
// query with patch cut + stand-in classification, single-cell queries, telemetry steps) run on an
// armed thread with zero allocations. A negative control proves the counter is live.
#include <gtest/gtest.h>

#include <vector>

#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/patch_index/MapCellIndex.hpp"
#include "components/patch_index/test/MeanIntensityClassifier.hpp"
#include "components/patch_index/test/SyntheticPanorama.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr std::int32_t kW = 320, kH = 240;

struct Frame {
  std::vector<MapPoint> points;
  synth::PanoramaFrame image;
  double x, y;
};

std::vector<Frame> make_frames() {
  std::vector<Frame> frames;
  const PinholeCamera cam = synth::camera(kW, kH, 70.0 * synth::kPi / 180.0);
  for (int k = 0; k < 6; ++k) {
    Frame f;
    f.x = 0.3 * k;  // the rover drives: the map scrolls
    f.y = 0.1 * k;
    f.points = synth::plane_points(f.x + 2.5, f.y, 3.0, 3);  // a frame's worth of points ahead
    f.image.meta.camera = cam;
    f.image.meta.camera_pose = synth::mast_camera(f.x, f.y, 1.5, 0.2 * k, 0.6);
    f.image.meta.rover_pose.t = Eigen::Vector3d(f.x, f.y, 0);
    f.image.meta.stamp_ns = k * 200000000LL;
    f.image.pixels = synth::render(f.image.meta.camera_pose, cam);
    frames.push_back(std::move(f));
  }
  return frames;
}

ImageRingConfig ring_config() {
  ImageRingConfig c;
  c.slots = 4;  // small: slots are overwritten during the run (stale paths exercised)
  c.max_width = kW;
  c.max_height = kH;
  c.max_channels = 1;
  return c;
}

TEST(NoHeap, PerceptionFramesAllocateNothingAfterInit) {
  ASSERT_TRUE(heap::counting_works()) << "the counting allocator is not observing allocations";
  const std::vector<Frame> frames = make_frames();  // test data, made before arming
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ElevationMap map;
  ImageRing ring(ring_config());
  MeanIntensityClassifier classifier;
  ASSERT_TRUE(classifier.add_class("smooth", 185, 6));
  ASSERT_TRUE(classifier.add_class("rough", 85, 30));
  MapCellIndexConfig icfg;
  icfg.confidence_threshold = 0.9f;  // exercise the re-look path too
  MapCellIndex index(map, ring, classifier, icfg);
  ASSERT_EQ(topology.add(map), Status::Ok);
  ASSERT_EQ(topology.add(ring), Status::Ok);
  ASSERT_EQ(topology.add(index), Status::Ok);
  ASSERT_EQ(topology.init_all(8u << 20), Status::Ok);
  RateGroup group("5Hz", 1);
  ASSERT_EQ(group.add(map, 50000000, 300), Status::Ok);
  ASSERT_EQ(group.add(ring, 50000000), Status::Ok);
  ASSERT_EQ(group.add(index, 50000000, 20000), Status::Ok);
  Scheduler scheduler(clock, 200000000);
  scheduler.set_event_log(&events);
  ASSERT_EQ(scheduler.add_group(group), Status::Ok);
  scheduler.start(0);

  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;  // the periodic path from here
    for (const Frame& f : frames) {
      map.recentre(f.x, f.y);
      ASSERT_EQ(map.insert(f.points.data(), f.points.size(), Eigen::Vector3d(f.x, f.y, 1.5)), Status::Ok);
      for (std::size_t next = 0; next < f.points.size();) {  // the sliced form, 1500 points a cycle
        WorkBudget slice(1500);
        next = map.insert_some(f.points.data(), f.points.size(), next, Eigen::Vector3d(f.x, f.y, 1.5), slice);
      }
      WorkBudget slopes(400);
      (void)map.update_slopes(slopes);
      ImageHandle h;
      ASSERT_EQ(ring.write(ConstImageU8(f.image.pixels.data(), kW, kH, kW, 1), f.image.meta, &h), Status::Ok);
      while (ring.poll(h)) ASSERT_EQ(index.add_view(h), Status::Ok);
      index.query_region(f.x + 0.5, f.y - 3.0, f.x + 5.0, f.y + 3.0);
      for (int c = 0; c < 5; ++c) scheduler.run_next_tick();  // sliced: map, ring, index steps
      CellTerrain t;
      WorkBudget one(5000);
      (void)index.query(f.x + 2.2, f.y, one, t);
      (void)map.slope_at(f.x + 2.0, f.y, 0.3);
      (void)map.cell_at(f.x + 2.0, f.y);
    }
    // Stale handles and bad points are also handled without allocating.
    ImageView v;
    ImageHandle old;
    old.slot = 0;
    old.generation = 1;
    (void)ring.pin(old, v);
    MapPoint bad{NAN, 0, 0};
    (void)map.insert(&bad, 1, Eigen::Vector3d::Zero());
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(index.patches_classified(), 20u);
  EXPECT_EQ(index.images_received(), frames.size());
  EXPECT_GT(map.slopes_computed(), 1000u);
  EXPECT_GT(map.cells_cleared(), 0u);
  EXPECT_GT(ring.stale_lookups(), 0u);
}

TEST(NoHeap, CounterSeesAnAllocationOnTheSamePath) {
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount count;
  std::vector<MapPoint> grows;
  grows.push_back({0, 0, 0});  // what a careless insert() would do
  EXPECT_GT(count.allocations(), 0u);
}

}  // namespace
}  // namespace slipnav
