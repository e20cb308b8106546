// Camera HAL logic without a camera: pairing by timestamp, camera-clock mapping, pixel conversion.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "platform/alloc/CountingAllocator.hpp"
#include "platform/camera/CameraClockMap.hpp"
#include "platform/camera/PixelConvert.hpp"
#include "platform/camera/StereoPairer.hpp"

namespace slipnav::camera {
namespace {

constexpr std::int64_t kMs = 1000000;

// Feeds a frame into the side's free slot, as the camera threads do.
StereoPairer::Pair feed(StereoPairer& p, Side s, std::int64_t stamp_ns) { return p.add(s, p.free_slot(s), stamp_ns); }

TEST(StereoPairer, PairsWithinToleranceCarryingTheLeftStamp) {
  StereoPairer p(5 * kMs);
  EXPECT_FALSE(feed(p, Side::Left, 100 * kMs).paired);
  const StereoPairer::Pair r = feed(p, Side::Right, 103 * kMs);
  ASSERT_TRUE(r.paired);
  EXPECT_EQ(r.stamp_ns, 100 * kMs);
  EXPECT_EQ(r.skew_ns, -3 * kMs);
  EXPECT_EQ(p.pairs(), 1u);
  EXPECT_EQ(p.pending(Side::Left), 0);
  EXPECT_EQ(p.pending(Side::Right), 0);
}

TEST(StereoPairer, FramesBeyondTheToleranceNeverPair) {
  StereoPairer p(5 * kMs);
  EXPECT_FALSE(feed(p, Side::Left, 100 * kMs).paired);
  EXPECT_FALSE(feed(p, Side::Right, 106 * kMs).paired);  // 6 ms apart
  EXPECT_EQ(p.pairs(), 0u);
  // The left frame is dead (every later right frame is later still): dropped at once.
  EXPECT_EQ(p.pending(Side::Left), 0);
  EXPECT_EQ(p.unpaired(Side::Left), 1u);
  // The next left frame matches the waiting right one.
  const StereoPairer::Pair r = feed(p, Side::Left, 107 * kMs);
  ASSERT_TRUE(r.paired);
  EXPECT_EQ(r.stamp_ns, 107 * kMs);
}

TEST(StereoPairer, OneSideAloneNeverPairsNorBlocks) {
  StereoPairer p(5 * kMs);
  for (int i = 0; i < 100; ++i) {
    const StereoPairer::Pair r = feed(p, Side::Left, (100 + 100 * i) * kMs);
    EXPECT_FALSE(r.paired);
    ASSERT_GE(p.free_slot(Side::Left), 0);
  }
  EXPECT_EQ(p.pending(Side::Left), StereoPairer::kSideSlots - 1);
  EXPECT_EQ(p.unpaired(Side::Left), 100u - (StereoPairer::kSideSlots - 1));
  // The right camera comes back: its first frame pairs with the newest left one only.
  const StereoPairer::Pair r = feed(p, Side::Right, (100 + 100 * 99 + 1) * kMs);
  ASSERT_TRUE(r.paired);
  EXPECT_EQ(r.stamp_ns, (100 + 100 * 99) * kMs);
  EXPECT_EQ(p.unpaired(Side::Left), 100u - 1);
}

TEST(StereoPairer, StampsThatDoNotRiseAreRefused) {
  StereoPairer p(5 * kMs);
  ASSERT_FALSE(feed(p, Side::Left, 100 * kMs).paired);
  ASSERT_TRUE(feed(p, Side::Right, 100 * kMs).paired);
  EXPECT_FALSE(feed(p, Side::Left, 100 * kMs).paired);  // repeated stamp
  EXPECT_FALSE(feed(p, Side::Left, 90 * kMs).paired);   // backwards
  EXPECT_EQ(p.stamp_regressions(Side::Left), 2u);
  EXPECT_FALSE(feed(p, Side::Right, 99 * kMs).paired);
  EXPECT_EQ(p.stamp_regressions(Side::Right), 1u);
  // After a reset (a camera reconnected with a new clock) its stamps start again, but a pair
  // older than the last one handed over is still refused.
  p.reset_side(Side::Left);
  EXPECT_FALSE(feed(p, Side::Left, 95 * kMs).paired);
  EXPECT_EQ(p.stamp_regressions(Side::Left), 3u);
}

TEST(StereoPairer, PairStampsRiseStrictlyUnderJitterAndLoss) {
  StereoPairer p(5 * kMs);
  std::uint32_t s = 12345;
  auto rnd = [&s]() {
    s = s * 1664525u + 1013904223u;
    return s >> 8;
  };
  std::int64_t last = -1;
  std::uint64_t pairs = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t t = 100 * kMs * i;
    const bool lose_left = rnd() % 10 == 0, lose_right = rnd() % 10 == 0;
    const std::int64_t jl = static_cast<std::int64_t>(rnd() % 3000000), jr = static_cast<std::int64_t>(rnd() % 3000000);
    StereoPairer::Pair a, b;
    if (rnd() % 2 == 0) {
      if (!lose_left) a = feed(p, Side::Left, t + jl);
      if (!lose_right) b = feed(p, Side::Right, t + jr);
    } else {
      if (!lose_right) a = feed(p, Side::Right, t + jr);
      if (!lose_left) b = feed(p, Side::Left, t + jl);
    }
    for (const StereoPairer::Pair* r : {&a, &b}) {
      if (!r->paired) continue;
      ASSERT_GT(r->stamp_ns, last) << "pair " << pairs;
      ASSERT_LE(r->skew_ns < 0 ? -r->skew_ns : r->skew_ns, 5 * kMs);
      ASSERT_NE(r->left_slot, -1);
      last = r->stamp_ns;
      ++pairs;
    }
  }
  // ~81 % of instants have both frames (0.9 x 0.9): every one of them pairs.
  EXPECT_GT(pairs, 1500u);
  EXPECT_LT(pairs, 1750u);
}

TEST(StereoPairer, NoHeap) {
  StereoPairer p(5 * kMs);
  ASSERT_TRUE(heap::counting_works());
  heap::ScopedCount count;
  for (int i = 0; i < 1000; ++i) {
    (void)feed(p, Side::Left, i * 100 * kMs);
    (void)feed(p, Side::Right, i * 100 * kMs + kMs);
  }
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_EQ(p.pairs(), 1000u);
}

TEST(CameraClockMap, MinimumTransitOffsetNeverLaterThanArrival) {
  CameraClockMap m;
  const std::uint64_t camera0 = 5000000000000ull;  // the camera's clock: unrelated to the run's
  const std::int64_t run0 = 42 * kMs;
  // Transit 2..6 ms; the minimum (2 ms) is seen on frame 3.
  const std::int64_t transit[] = {5, 6, 2, 4, 3, 6};
  for (int i = 0; i < 6; ++i) {
    const std::uint64_t hw = camera0 + static_cast<std::uint64_t>(i) * 100 * kMs;
    const std::int64_t arrival = run0 + i * 100 * kMs + transit[i] * kMs;
    const std::int64_t stamp = m.map(hw, arrival);
    EXPECT_LE(stamp, arrival);
    if (i >= 2) {
      EXPECT_EQ(stamp, run0 + i * 100 * kMs + 2 * kMs) << i;  // exposure + the minimum transit
    }
  }
  EXPECT_EQ(m.resets(), 0u);
}

TEST(CameraClockMap, ACameraClockRestartResetsTheEstimate) {
  CameraClockMap m;
  for (int i = 0; i < 10; ++i)
    (void)m.map(9000000000000ull + static_cast<std::uint64_t>(i) * 100 * kMs, i * 100 * kMs + kMs);
  // The camera rebooted: its clock starts near zero.
  const std::int64_t arrival = 5000 * kMs;
  const std::int64_t stamp = m.map(1000, arrival);
  EXPECT_EQ(m.resets(), 1u);
  EXPECT_EQ(stamp, arrival);  // the first frame after a reset: its own arrival
  EXPECT_EQ(m.map(1000 + 100 * kMs, arrival + 100 * kMs - kMs), arrival + 100 * kMs - kMs);
}

TEST(CameraClockMap, FollowsADriftingCameraClock) {
  CameraClockMap m;
  // The camera's clock runs 100 ppm slow; transit 1 ms. After a few buckets the error stays
  // below one bucket's drift (64 frames x 100 ms x 100 ppm = 0.64 ms) above the true 1 ms.
  std::int64_t worst = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t t = i * 100 * kMs;
    const auto hw = static_cast<std::uint64_t>(static_cast<double>(t) * (1.0 - 100e-6)) + 777;
    const std::int64_t stamp = m.map(hw, t + kMs);
    if (i > 200) worst = std::max(worst, (t + kMs) - stamp);
  }
  EXPECT_LE(worst, kMs + 2 * 640000);
  EXPECT_GE(worst, 0);
}

TEST(CameraClockMap, NoHardwareStampUsesTheArrival) {
  CameraClockMap m;
  EXPECT_EQ(m.map(0, 123), 123);
  EXPECT_EQ(m.host_stamped(), 1u);
}

TEST(PixelConvert, NamesAndCodes) {
  EXPECT_EQ(pixel_format_from_name("Mono8"), PixelFormat::Mono8);
  EXPECT_EQ(pixel_format_from_name("BayerRG8"), PixelFormat::BayerRG8);
  EXPECT_EQ(pixel_format_from_name("RGB8"), PixelFormat::RGB8);
  EXPECT_EQ(pixel_format_from_name("Mono16"), PixelFormat::Unknown);
  EXPECT_EQ(pixel_format_from_pfnc(kPfncBayerRG8), PixelFormat::BayerRG8);
  EXPECT_EQ(frame_bytes(PixelFormat::RGB8, 4, 2), 24u);
  EXPECT_TRUE(converts_to(PixelFormat::Mono8, 1));
  EXPECT_FALSE(converts_to(PixelFormat::Mono8, 3));
  EXPECT_TRUE(converts_to(PixelFormat::BayerRG8, 3));
}

TEST(PixelConvert, Mono8CopiesAndRefusesShortFrames) {
  const std::vector<std::uint8_t> src = {1, 2, 3, 4, 5, 6};
  std::vector<std::uint8_t> dst(6, 0);
  ASSERT_TRUE(convert_frame(PixelFormat::Mono8, src.data(), src.size(), 3, 2, dst.data(), 1));
  EXPECT_EQ(dst, src);
  EXPECT_FALSE(convert_frame(PixelFormat::Mono8, src.data(), 5, 3, 2, dst.data(), 1));
  EXPECT_FALSE(convert_frame(PixelFormat::Mono8, src.data(), 6, 3, 2, dst.data(), 3));
}

TEST(PixelConvert, Rgb8ToBgrAndGrey) {
  const std::vector<std::uint8_t> src = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30};
  std::vector<std::uint8_t> bgr(12), grey(4);
  ASSERT_TRUE(convert_frame(PixelFormat::RGB8, src.data(), src.size(), 2, 2, bgr.data(), 3));
  EXPECT_EQ(bgr, (std::vector<std::uint8_t>{0, 0, 255, 0, 255, 0, 255, 0, 0, 30, 20, 10}));
  ASSERT_TRUE(convert_frame(PixelFormat::RGB8, src.data(), src.size(), 2, 2, grey.data(), 1));
  EXPECT_EQ(grey, (std::vector<std::uint8_t>{77, 149, 29, 18}));  // BT.601, weights 77/150/29 of 256
}

// A uniform colour seen through an RGGB mosaic demosaics back to that colour at every pixel.
TEST(PixelConvert, BayerRG8UniformColourRoundTrips) {
  const int w = 8, h = 6;
  const std::uint8_t R = 200, G = 120, B = 40;
  std::vector<std::uint8_t> mosaic(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      mosaic[i] = (y % 2 == 0) ? (x % 2 == 0 ? R : G) : (x % 2 == 0 ? G : B);
    }
  }
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(3 * w * h));
  ASSERT_TRUE(convert_frame(PixelFormat::BayerRG8, mosaic.data(), mosaic.size(), w, h, bgr.data(), 3));
  for (int i = 0; i < w * h; ++i) {
    ASSERT_EQ(bgr[static_cast<std::size_t>(3 * i)], B) << i;
    ASSERT_EQ(bgr[static_cast<std::size_t>(3 * i + 1)], G) << i;
    ASSERT_EQ(bgr[static_cast<std::size_t>(3 * i + 2)], R) << i;
  }
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(w * h));
  ASSERT_TRUE(convert_frame(PixelFormat::BayerRG8, mosaic.data(), mosaic.size(), w, h, grey.data(), 1));
  EXPECT_EQ(grey[0], (77 * R + 150 * G + 29 * B + 128) / 256);
  heap::ScopedCount count;
  ASSERT_TRUE(convert_frame(PixelFormat::BayerRG8, mosaic.data(), mosaic.size(), w, h, bgr.data(), 3));
  EXPECT_EQ(count.allocations(), 0u);
}

}  // namespace
}  // namespace slipnav::camera
