// StereoHandoff and ImageDirCamera: slots cycle between the threads without loss or reuse while
// held; a stream's images and poses are played on the clock in stream order, pose before image,
// shifted by the offset fixed at the first CAN frame.
#include <gtest/gtest.h>

#include <thread>

#include "sim_io/run/ImageDirCamera.hpp"

namespace slipnav::run {
namespace {

TEST(StereoHandoff, SlotsCycleAndRunOut) {
  StereoHandoff h;
  ASSERT_TRUE(h.init(8, 4, 3));
  EXPECT_FALSE(h.init(8, 4, 3));  // once
  int slots[StereoHandoff::kSlots];
  for (auto& s : slots) {
    s = h.acquire();
    ASSERT_GE(s, 0);
  }
  EXPECT_EQ(h.acquire(), -1);  // all held: the camera must drop, never overwrite
  h.left(slots[1]).data[0] = 7;
  h.right(slots[1]).data[0] = 9;
  ASSERT_TRUE(h.publish(slots[1], 123));
  int got = -1;
  std::int64_t stamp = 0;
  ASSERT_TRUE(h.take(got, stamp));
  EXPECT_EQ(got, slots[1]);
  EXPECT_EQ(stamp, 123);
  EXPECT_EQ(h.left_view(got).data[0], 7);
  EXPECT_EQ(h.right_view(got).data[0], 9);
  EXPECT_NE(h.left_view(got).data, h.right_view(got).data);
  EXPECT_FALSE(h.take(got, stamp));
  h.release(got);
  EXPECT_EQ(h.acquire(), slots[1]);
  EXPECT_FALSE(StereoHandoff().init(0, 4, 3));
  EXPECT_FALSE(StereoHandoff().init(8, 4, 2));
}

TEST(AnchoringCanBus, RecordsTheFirstDataFrameOnly) {
  struct TwoFrames final : CanBus {
    int n = 0;
    CanBusStats s;
    Status send(const CanFrame&) override { return Status::Ok; }
    Status receive(CanFrame& out, std::int64_t) override {
      if (n >= 3) return Status::Empty;
      out = CanFrame{};
      out.error = n == 0;  // an error frame first: not an anchor
      out.id = 0x100u + static_cast<std::uint32_t>(n);
      out.stamp_ns = 1000 * (n + 1);
      ++n;
      return Status::Ok;
    }
    Status set_filters(const CanFilter*, std::size_t) override { return Status::Ok; }
    CanBusState state() const override { return CanBusState::ErrorActive; }
    const CanBusStats& stats() const override { return s; }
  } inner;
  CanAnchor anchor;
  AnchoringCanBus bus(inner, anchor);
  CanFrame f;
  while (bus.receive(f, 0) == Status::Ok) {
  }
  EXPECT_EQ(anchor.id.load(), 0x101u);
  EXPECT_EQ(anchor.stamp_ns.load(), 2000);
}

TEST(ImageDirCamera, RefusesADirectoryWithoutImages) {
  SimClock clock(0);
  StereoHandoff h;
  ASSERT_TRUE(h.init(8, 4, 3));
  PoseSource poses;
  CanAnchor anchor;
  ImageDirCamera cam(clock, h, poses, anchor);
  std::string why;
  EXPECT_FALSE(cam.open("/nonexistent-stream", ImageDirCamera::Sync::None, why));
  EXPECT_NE(why.find("images.csv"), std::string::npos) << why;
  EXPECT_FALSE(cam.start(why));
}

}  // namespace
}  // namespace slipnav::run
