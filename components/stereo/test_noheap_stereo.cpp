// No heap after init (label noheap): a full stereo frame — rectify, match, reproject — with the
// counting allocator armed, full-frame and sliced across cycles, makes zero allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/stereo/StereoPipeline.hpp"
#include "components/stereo/test/StereoTestScene.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

StereoCalibration calibration() {
  StereoCalibration c;
  const double k[9] = {280, 0, 161, 0, 282, 121, 0, 0, 1};
  for (int i = 0; i < 9; ++i) c.k1[i] = c.k2[i] = k[i];
  c.d1[0] = -0.1;
  c.d2[0] = -0.08;
  const double a = 0.01;  // a small rotation about y between the cameras
  const double r[9] = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
  for (int i = 0; i < 9; ++i) c.r[i] = r[i];
  c.t[0] = -0.15;
  c.image_width = 320;
  c.image_height = 240;
  return c;
}

StereoPipelineConfig pipeline_config() {
  StereoPipelineConfig c;
  c.num_disparities = 48;
  c.reproject.capacity = 20000;
  Eigen::Matrix3d base;
  base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.camera_to_rover.q = Eigen::Quaterniond(base);
  c.camera_to_rover.t = Eigen::Vector3d(0.2, 0.075, 1.2);
  return c;
}

TEST(StereoNoHeap, FullFrameAndSlicedFramesAllocateNothing) {
  ASSERT_TRUE(heap::counting_works()) << "the counting allocator is not linked: a zero count would prove nothing";
  const StereoCalibration cal = calibration();
  const StereoPipelineConfig config = pipeline_config();
  InitArena arena;
  ASSERT_TRUE(arena.reserve(StereoPipeline::arena_bytes(config, 320, 240)));
  StereoPipeline job;
  ASSERT_EQ(job.init(arena, config, &cal), Status::Ok);
  arena.seal();
  const test::SyntheticPair p = test::make_pair(320, 240, 12, 30, 90);
  const ConstImageU8 l(p.left.data(), 320, 240, 320, 1), r(p.right.data(), 320, 240, 320, 1);
  const double g[3] = {0.05, -0.02, -1.0};
  std::uint64_t allocations = 0;
  int slices = 0;
  {
    heap::ScopedCount count;
    ASSERT_EQ(job.process(l, r, g), Status::Ok);
    // Then three frames sliced over cycles of 40 work units.
    for (int frame = 0; frame < 3; ++frame) {
      ASSERT_EQ(job.begin(l, r, g), Status::Ok);
      bool done = false;
      while (!done && slices < 10000) {
        WorkBudget budget(40);
        done = job.run_slice(budget);
        ++slices;
      }
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(job.frames_completed(), 4u);
  // 240 rectify rows + 240 * 3 matcher units + 120 reprojection rows = 1080 units: at least 27
  // slices of 40 a frame, a few more where a 3-unit matcher row does not fit a slice's remainder.
  EXPECT_GE(slices, 3 * 27);
  EXPECT_LE(slices, 3 * 30);
  EXPECT_GT(job.points().size(), 1000u);
  EXPECT_EQ(job.frames_rejected(), 0u);
}

TEST(StereoNoHeap, RectifiedInputGivesTheSceneDepth) {
  const test::SyntheticPair p = test::make_pair(160, 120, 8, 20, 40);
  StereoPipelineConfig config = pipeline_config();
  config.num_disparities = 32;
  config.camera = PinholeCamera{200, 200, 80, 60, 160, 120};
  config.baseline_m = 0.2;
  config.camera_to_rover = Pose3{};  // identity: points in camera coordinates, z forward
  config.reproject.max_range_m = 100;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(StereoPipeline::arena_bytes(config, 160, 120)));
  StereoPipeline job;
  ASSERT_EQ(job.init(arena, config, nullptr), Status::Ok);
  const ConstImageU8 l(p.left.data(), 160, 120, 160, 1), r(p.right.data(), 160, 120, 160, 1);
  // Gravity along the camera's +y (down in the image) when the rover frame is the camera frame:
  // levelling then rotates camera y onto -z; compare ranges instead, which levelling keeps.
  const double g[3] = {0, 1, 0};
  ASSERT_EQ(job.process(l, r, g), Status::Ok);
  int bg = 0, fg = 0, good_bg = 0, good_fg = 0;
  for (std::size_t i = 0; i < job.points().size(); ++i) {
    const StereoPoint& pt = job.points().points()[i];
    const float t = p.truth[static_cast<std::size_t>(pt.v) * 160 + pt.u];
    if (t < 0) continue;
    const double depth = 200 * 0.2 / t;
    const double ray = std::sqrt(1 + std::pow((pt.u - 80) / 200.0, 2) + std::pow((pt.v - 60) / 200.0, 2));
    const bool good = std::fabs(pt.range_m - depth * ray) < 0.1 * depth;
    if (t > 10) {
      ++fg;
      good_fg += good;
    } else {
      ++bg;
      good_bg += good;
    }
  }
  ASSERT_GT(bg, 500);
  ASSERT_GT(fg, 100);
  EXPECT_GT(static_cast<double>(good_bg) / bg, 0.95);
  EXPECT_GT(static_cast<double>(good_fg) / fg, 0.95);
  // Bad input is rejected and counted, never a crash.
  const ConstImageU8 wrong(p.left.data(), 80, 120, 160, 1);
  EXPECT_EQ(job.begin(wrong, r, g), Status::InvalidArgument);
  const double zero[3] = {0, 0, 0};
  EXPECT_EQ(job.begin(l, r, zero), Status::BadData);
  EXPECT_EQ(job.frames_rejected(), 2u);
}

}  // namespace
}  // namespace slipnav
