// SgmMatcher on synthetic pairs with known disparity: accuracy, slicing, determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/stereo/SgmMatcher.hpp"
#include "components/stereo/test/StereoTestScene.hpp"

namespace slipnav {
namespace {

struct Rig {
  InitArena arena;
  SgmMatcher matcher;
  std::vector<float> disp;
  ImageF32 out;
  Rig(std::int32_t w, std::int32_t h, std::int32_t d, SgmConfig c = SgmConfig{}) {
    c.max_width = w;
    c.max_height = h;
    c.max_disparities = d;
    EXPECT_TRUE(arena.reserve(SgmMatcher::arena_bytes(c)));
    EXPECT_EQ(matcher.init(arena, c), Status::Ok);
    disp.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0f);
    out.data = disp.data();
    out.width = w;
    out.height = h;
    out.stride_floats = w;
  }
};

ConstImageU8 view(const std::vector<std::uint8_t>& v, std::int32_t w, std::int32_t h) {
  return ConstImageU8(v.data(), w, h, w, 1);
}

TEST(SgmMatcher, RecoversSyntheticDisparities) {
  const test::SyntheticPair p = test::make_pair(160, 120, 8, 21, 50);
  Rig rig(160, 120, 32);
  ASSERT_EQ(rig.matcher.match(view(p.left, 160, 120), view(p.right, 160, 120), 32, rig.out), Status::Ok);
  int known = 0, good = 0, valid = 0;
  double abs_err = 0;
  for (int y = 4; y < 116; ++y) {
    for (int x = 4; x < 156; ++x) {
      const auto i = static_cast<std::size_t>(y) * 160 + static_cast<std::size_t>(x);
      const float t = p.truth[i];
      const float d = rig.disp[i];
      if (t < 0) continue;
      ++known;
      if (d < 0) continue;
      ++valid;
      abs_err += std::fabs(d - t);
      if (std::fabs(d - t) <= 1.0f) ++good;
    }
  }
  EXPECT_GT(static_cast<double>(good) / known, 0.95) << "good " << good << " of " << known;
  EXPECT_GT(static_cast<double>(valid) / known, 0.95);
  EXPECT_LT(abs_err / valid, 0.25);
  // The square's centre and the background away from it are exact after rounding.
  EXPECT_NEAR(rig.disp[60 * 160 + 80], 21.0f, 0.5f);
  EXPECT_NEAR(rig.disp[20 * 160 + 40], 8.0f, 0.5f);
  // Occluded pixels (left of the square, hidden in the right view) are mostly rejected.
  int occluded = 0, rejected = 0;
  for (int y = 40; y < 80; ++y) {
    for (int x = 4; x < 156; ++x) {
      const auto i = static_cast<std::size_t>(y) * 160 + static_cast<std::size_t>(x);
      if (p.truth[i] >= 0) continue;
      ++occluded;
      if (rig.disp[i] < 0) ++rejected;
    }
  }
  ASSERT_GT(occluded, 0);
  EXPECT_GT(static_cast<double>(rejected) / occluded, 0.5);
  EXPECT_EQ(rig.matcher.frames_completed(), 1u);
}

// Each cost box (cost_radius 0, 1, 2: 1, 3 or 5 ring rows summed) recovers the square and the background.
TEST(SgmMatcher, EveryCostRadiusRecoversTheSyntheticPair) {
  const test::SyntheticPair p = test::make_pair(160, 120, 8, 21, 50);
  for (std::int32_t r = 0; r <= 2; ++r) {
    SgmConfig c;
    c.cost_radius = r;
    Rig rig(160, 120, 32, c);
    ASSERT_EQ(rig.matcher.match(view(p.left, 160, 120), view(p.right, 160, 120), 32, rig.out), Status::Ok) << r;
    EXPECT_NEAR(rig.disp[60 * 160 + 80], 21.0f, 0.5f) << "cost_radius " << r;
    EXPECT_NEAR(rig.disp[20 * 160 + 40], 8.0f, 0.5f) << "cost_radius " << r;
  }
}

TEST(SgmMatcher, SlicedRunEqualsFullFrameAndRespectsBudget) {
  const test::SyntheticPair p = test::make_pair(96, 64, 5, 12, 30);
  Rig full(96, 64, 16), sliced(96, 64, 16);
  ASSERT_EQ(full.matcher.match(view(p.left, 96, 64), view(p.right, 96, 64), 16, full.out), Status::Ok);
  ASSERT_EQ(sliced.matcher.begin(view(p.left, 96, 64), view(p.right, 96, 64), 16, sliced.out), Status::Ok);
  const std::uint32_t per_row = sliced.matcher.units_per_row();
  EXPECT_EQ(per_row, 1u);
  int slices = 0;
  bool done = false;
  while (!done && slices < 1000) {
    WorkBudget budget(3 * per_row + per_row / 2);
    const std::int32_t before = sliced.matcher.rows_done();
    done = sliced.matcher.run_slice(budget);
    EXPECT_LE(sliced.matcher.rows_done() - before, 3);
    EXPECT_LE(budget.used(), budget.limit());
    ++slices;
  }
  EXPECT_TRUE(done);
  EXPECT_EQ(slices, (64 + 2) / 3);
  for (std::size_t i = 0; i < full.disp.size(); ++i) ASSERT_EQ(full.disp[i], sliced.disp[i]) << i;
  // A budget too small for one row makes no progress and takes nothing.
  SgmConfig wide;
  Rig big(96, 64, 64, wide);
  ASSERT_EQ(big.matcher.begin(view(p.left, 96, 64), view(p.right, 96, 64), 64, big.out), Status::Ok);
  EXPECT_EQ(big.matcher.units_per_row(), 4u);
  WorkBudget tiny(3);
  EXPECT_FALSE(big.matcher.run_slice(tiny));
  EXPECT_EQ(big.matcher.rows_done(), 0);
  EXPECT_EQ(tiny.used(), 0u);
}

TEST(SgmMatcher, DeterministicAcrossFrames) {
  const test::SyntheticPair p = test::make_pair(80, 48, 3, 9, 20);
  Rig rig(80, 48, 16);
  ASSERT_EQ(rig.matcher.match(view(p.left, 80, 48), view(p.right, 80, 48), 16, rig.out), Status::Ok);
  const std::vector<float> first = rig.disp;
  const test::SyntheticPair q = test::make_pair(80, 48, 6, 2, 30);  // a different frame in between
  ASSERT_EQ(rig.matcher.match(view(q.left, 80, 48), view(q.right, 80, 48), 16, rig.out), Status::Ok);
  ASSERT_EQ(rig.matcher.match(view(p.left, 80, 48), view(p.right, 80, 48), 16, rig.out), Status::Ok);
  for (std::size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i], rig.disp[i]) << i;
}

TEST(SgmMatcher, RejectsBadInputWithoutCrashing) {
  SgmMatcher uninit;
  std::vector<std::uint8_t> img(64 * 48, 100);
  std::vector<float> d(64 * 48);
  ImageF32 out{d.data(), 64, 48, 64};
  EXPECT_EQ(uninit.begin(view(img, 64, 48), view(img, 64, 48), 16, out), Status::NotInitialized);

  Rig rig(64, 48, 16);
  std::vector<std::uint8_t> big(128 * 48, 100);
  EXPECT_EQ(rig.matcher.begin(view(big, 128, 48), view(big, 128, 48), 16, out), Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.begin(view(img, 64, 48), view(img, 64, 47), 16, out), Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.begin(view(img, 64, 48), view(img, 64, 48), 32, out), Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.begin(view(img, 64, 48), view(img, 64, 48), 0, out), Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.begin(ConstImageU8(img.data(), 32, 16, 96, 3), view(img, 32, 16), 16, out),
            Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.begin(ConstImageU8(nullptr, 64, 48, 64, 1), view(img, 64, 48), 16, out),
            Status::InvalidArgument);
  ImageF32 small{d.data(), 32, 48, 32};
  EXPECT_EQ(rig.matcher.begin(view(img, 64, 48), view(img, 64, 48), 16, small), Status::InvalidArgument);
  EXPECT_EQ(rig.matcher.rejected_frames(), 7u);
  EXPECT_FALSE(rig.matcher.busy());
  // A flat image: no texture, every disparity ties; the matcher still returns (mostly invalid).
  EXPECT_EQ(rig.matcher.match(view(img, 64, 48), view(img, 64, 48), 16, out), Status::Ok);

  SgmConfig bad;
  bad.max_disparities = 300;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(1 << 16));
  SgmMatcher m;
  EXPECT_EQ(m.init(arena, bad), Status::InvalidArgument);
  SgmConfig huge;
  huge.max_width = 2000;
  EXPECT_EQ(m.init(arena, huge), Status::CapacityExceeded);
}

}  // namespace
}  // namespace slipnav

namespace slipnav {
namespace {

TEST(SgmMatcher, Avx2CloneIsBitIdenticalToThePortableKernel) {
  const test::SyntheticPair p = test::make_pair(120, 72, 7, 19, 30);
  SgmConfig avx;
  avx.allow_avx2 = true;  // used only where the CPU has AVX2; otherwise both runs are portable
  Rig a(120, 72, 32), b(120, 72, 32, avx);
  ASSERT_EQ(a.matcher.match(view(p.left, 120, 72), view(p.right, 120, 72), 32, a.out), Status::Ok);
  ASSERT_EQ(b.matcher.match(view(p.left, 120, 72), view(p.right, 120, 72), 32, b.out), Status::Ok);
  for (std::size_t i = 0; i < a.disp.size(); ++i) ASSERT_EQ(a.disp[i], b.disp[i]) << i;
}

}  // namespace
}  // namespace slipnav
