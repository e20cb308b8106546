// StereoHandoff and ImageDirCamera: slots cycle between the threads without loss or reuse while
// held; a stream's images and poses are played on the clock in stream order, pose before image,
// shifted by the offset fixed at the first CAN frame.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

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

namespace slipnav::run {
namespace {

// A three-pair stream written with the StreamRecorder: poses every 100 ms, two CAN frames.
std::string make_stream(const char* name) {
  const std::string dir = std::string("/tmp/slipnav-camera-") + name + "-" + std::to_string(::getpid());
  stream::StreamMeta meta;
  meta.start_ns = 900000000;
  meta.camera.width = 8;
  meta.camera.height = 4;
  meta.camera.channels = 3;
  stream::StereoCalibration cal;
  cal.width = 8;
  cal.height = 4;
  stream::StreamRecorder rec;
  std::string err;
  EXPECT_TRUE(rec.open(dir, meta, cal, &err)) << err;
  for (int k = 0; k <= 12; ++k) {
    Pose3 p;
    p.stamp_ns = 900000000LL + 100000000LL * k;
    p.t = Eigen::Vector3d(0.1 * k, 0.0, 0.0);
    EXPECT_TRUE(rec.record_pose(p));
  }
  CanFrame a, b;
  a.id = 0x100;
  a.dlc = 1;
  a.stamp_ns = 950000000;
  b.id = 0x200;
  b.dlc = 1;
  b.stamp_ns = 1200000000;
  EXPECT_TRUE(rec.record_can(a));
  EXPECT_TRUE(rec.record_can(b));
  std::vector<std::uint8_t> l(8 * 4 * 3), r(8 * 4 * 3);
  for (int i = 0; i < 3; ++i) {
    std::fill(l.begin(), l.end(), static_cast<std::uint8_t>(10 + i));
    std::fill(r.begin(), r.end(), static_cast<std::uint8_t>(100 + i));
    const ConstImageU8 lv(l.data(), 8, 4, 24, 3), rv(r.data(), 8, 4, 24, 3);
    EXPECT_TRUE(rec.record_images(1000000000LL + 500000000LL * i, lv, rv));
  }
  EXPECT_TRUE(rec.close());
  return dir;
}

// Waits (real time, bounded) until the camera thread says it has nothing more to give.
bool wait_finished(const ImageDirCamera& cam) {
  for (int i = 0; i < 2000 && !cam.stats().finished.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return cam.stats().finished.load();
}

TEST(ImageDirCamera, PlaysImagesAndPosesShiftedToTheFirstCanFrame) {
  const std::string dir = make_stream("play");
  SimClock clock(0);  // touched by the camera thread only while it runs
  StereoHandoff h;
  ASSERT_TRUE(h.init(8, 4, 3));
  PoseSource poses;
  CanAnchor anchor;
  anchor.id.store(0x200);
  anchor.stamp_ns.store(10000000000LL);  // the 1.2 s frame arrived at run time 10 s
  ImageDirCamera cam(clock, h, poses, anchor);
  std::string why;
  ASSERT_TRUE(cam.open(dir, ImageDirCamera::Sync::FirstCanFrame, why)) << why;
  EXPECT_EQ(cam.images_in_stream(), 3u);
  EXPECT_EQ(cam.poses_in_stream(), 13u);
  ASSERT_TRUE(cam.start(why)) << why;
  ASSERT_TRUE(wait_finished(cam));
  cam.stop();
  const std::int64_t offset = 10000000000LL - 1200000000LL;
  EXPECT_EQ(cam.offset_ns(), offset);
  EXPECT_EQ(cam.stats().pairs_published.load(), 3u);
  EXPECT_EQ(cam.stats().poses_published.load(), 13u);
  EXPECT_EQ(cam.stats().decode_errors.load(), 0u);
  EXPECT_GE(clock.now_ns(), 2100000000LL + offset);  // played up to the last pose on the clock
  poses.drain();
  for (int i = 0; i < 3; ++i) {
    int slot = -1;
    std::int64_t stamp = 0;
    ASSERT_TRUE(h.take(slot, stamp));
    EXPECT_EQ(stamp, 1000000000LL + 500000000LL * i + offset);
    EXPECT_EQ(h.left_view(slot).data[0], 10 + i);
    EXPECT_EQ(h.right_view(slot).data[5], 100 + i);
    Pose3 p;
    ASSERT_TRUE(poses.pose_at(stamp, p)) << i;  // the pose of the pair's stamp was there first
    EXPECT_NEAR(p.t.x(), 0.1 + 0.5 * i, 1e-9);
    h.release(slot);
  }
  int slot = -1;
  std::int64_t stamp = 0;
  EXPECT_FALSE(h.take(slot, stamp));
}

TEST(ImageDirCamera, ACorruptImageIsCountedAndThePlaybackGoesOn) {
  const std::string dir = make_stream("corrupt");
  {
    std::FILE* f = std::fopen((dir + "/images/left/000001.png").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("not a png", f);
    std::fclose(f);
  }
  SimClock clock(0);
  StereoHandoff h;
  ASSERT_TRUE(h.init(8, 4, 3));
  PoseSource poses;
  CanAnchor anchor;
  ImageDirCamera cam(clock, h, poses, anchor);
  std::string why;
  ASSERT_TRUE(cam.open(dir, ImageDirCamera::Sync::None, why)) << why;
  ASSERT_TRUE(cam.start(why));
  ASSERT_TRUE(wait_finished(cam));
  cam.stop();
  EXPECT_EQ(cam.stats().decode_errors.load(), 1u);
  EXPECT_EQ(cam.stats().pairs_published.load(), 2u);
  int good = 0, unusable = 0, slot = -1;
  std::int64_t stamp = 0;
  while (h.take(slot, stamp)) {
    (stamp < 0 ? unusable : good) += 1;
    h.release(slot);
  }
  EXPECT_EQ(good, 2);
  EXPECT_EQ(unusable, 1);  // handed back so its slot is not lost
}

}  // namespace
}  // namespace slipnav::run
