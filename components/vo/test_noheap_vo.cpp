// No heap after init (label noheap): visual odometry frames — tracked, sliced, keyframes, bad input
// rejected, a sudden turn recovered by the coarse shift search — with the counting allocator
// armed make zero allocations.
#include <gtest/gtest.h>

#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "components/vo/test/VoTestScene.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav::vo {
namespace {

TEST(VoNoHeap, TrackedSlicedAndRejectedFramesAllocateNothing) {
  ASSERT_TRUE(heap::counting_works()) << "the counting allocator is not linked: a zero count would prove nothing";
  const test::Scene scene;
  const StereoCamera& cam = scene.cam;
  std::vector<std::vector<std::uint8_t>> left(7), right(7);
  for (int i = 0; i < 7; ++i) {
    const double yaw_rad = i == 6 ? 16.0 * M_PI / 180.0 : 0.0;  // the last frame: a sudden turn
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.44, Eigen::Vector3d::UnitX())).toRotationMatrix();
    scene.render(r, Eigen::Vector3d(0, 0, 0.15 * i), false, &left[static_cast<std::size_t>(i)]);
    scene.render(r, Eigen::Vector3d(0, 0, 0.15 * i), true, &right[static_cast<std::size_t>(i)]);
  }
  std::vector<std::uint8_t> black(left[0].size(), 0);
  InitArena arena;
  ASSERT_TRUE(arena.reserve(16u << 20));
  VisualOdometry vo;
  VoConfig cfg;
  cfg.camera = cam;
  cfg.keyframe_keep_fraction = 0.95;  // keyframes on the way
  ASSERT_EQ(vo.init(arena, cfg), Status::Ok);
  arena.seal();
  auto view = [&](const std::vector<std::uint8_t>& px) { return ConstImageU8(px.data(), cam.width, cam.height, cam.width, 1); };
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int i = 0; i < 3; ++i) (void)vo.process(view(left[i]), view(right[i]), (i + 1) * 100000000LL);
    (void)vo.process(view(black), view(right[3]), 350000000LL);
    for (int i = 3; i < 7; ++i) {
      ASSERT_EQ(vo.begin(view(left[i]), view(right[i]), (i + 1) * 100000000LL), FrameStatus::Ok);
      bool done = false;
      for (int k = 0; k < 100000 && !done; ++k) {
        WorkBudget b(500);
        done = vo.run_slice(b);
      }
      ASSERT_TRUE(done);
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(vo.counters().poses, 7u);
  EXPECT_EQ(vo.counters().coarse_searches, 1u);
  EXPECT_GE(vo.counters().keyframes, 2u);
  EXPECT_EQ(vo.counters().rejected, 1u);
}

}  // namespace
}  // namespace slipnav::vo
