// Unit tests of the terrain cascade (thesis chapter 5): cheap feature blocks, the stage softmax and
// risk rule, early exits and their cost, the texton stage reached unchanged, the model file (round
// trip and every rejection path) and no heap after init.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "components/terrain/TerrainCascade.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "components/terrain/test/TerrainTestModel.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav::terrain {
namespace {

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  if (b.size() < 4 || at > b.size() - 4) {
    ADD_FAILURE() << "put_u32 at " << at << " in a " << b.size() << "-byte file";
    return;
  }
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void refresh_crc(std::vector<std::uint8_t>& b) {
  put_u32(b, 12, crc32_ieee(b.data() + kCascadeHeaderBytes, b.size() - kCascadeHeaderBytes));
}

Status init_status(const std::vector<std::uint8_t>& bytes, std::string* msg = nullptr) {
  InitArena arena;
  TerrainCapacities caps;
  EXPECT_TRUE(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  char why[160] = {};
  const Status s = c.init(arena, caps, bytes.data(), bytes.size(), why, sizeof why);
  if (msg != nullptr) *msg = why;
  return s;
}

TEST(TerrainCheapFeatures, BlocksHaveTheirMeaning) {
  std::vector<std::uint8_t> flat(20 * 10, 128);
  auto f = cheap_of(flat, 20, 10, kAllCheapBlocks);
  ASSERT_EQ(f.size(), static_cast<std::size_t>(2 + kGrayHistBins + 28));
  EXPECT_NEAR(f[0], 128.0 / 255.0, 1e-6);
  EXPECT_NEAR(f[1], 0.0, 1e-6);                // no spread
  EXPECT_NEAR(f[2 + (128 >> 4)], 1.0, 1e-6);   // every pixel in one histogram bin
  double sq = 0.0;
  for (std::size_t i = 2; i < 2 + static_cast<std::size_t>(kGrayHistBins); ++i) sq += f[i] * f[i];
  EXPECT_NEAR(sq, 1.0, 1e-5);  // sqrt of fractions: unit norm
  // A colour patch: B, G, R means; 64-bin joint histogram; gray data refused for colour features.
  std::vector<std::uint8_t> bgr(8 * 8 * 3);
  for (std::size_t i = 0; i < bgr.size(); i += 3) {
    bgr[i] = 10;
    bgr[i + 1] = 100;
    bgr[i + 2] = 250;
  }
  f = cheap_of(bgr, 8, 8, kBlockMean | kBlockHist, 3, 3);
  ASSERT_EQ(f.size(), static_cast<std::size_t>(4 + kColourBins));
  EXPECT_NEAR(f[2], 250.0 / 255.0, 1e-6);
  EXPECT_NEAR(f[4 + ((10 >> 6) << 4 | (100 >> 6) << 2 | (250 >> 6))], 1.0, 1e-6);
  std::vector<std::uint8_t> plane(64);
  CheapFeatures cf;
  cf.attach(plane.data(), 64);
  EXPECT_EQ(cf.begin(view(flat, 20, 10), 3), Status::InvalidArgument);
  EXPECT_EQ(cf.begin(view(flat, 20, 10), 1), Status::CapacityExceeded);  // 24 x 14 > 64
  // A 4 x 4 patch (far cells) is padded: texture block defined, no read outside the patch.
  std::vector<std::uint8_t> tiny = make_patch(1, 4, 4, 9);
  f = cheap_of(tiny, 4, 4, kAllCheapBlocks);
  double lbp = 0.0;
  const std::size_t lbp0 = 2 + static_cast<std::size_t>(kGrayHistBins);
  for (std::size_t i = lbp0; i < lbp0 + 20; ++i) lbp += f[i] * f[i];
  EXPECT_NEAR(lbp, 1.0, 1e-5);
}

TEST(TerrainCascade, RiskRuleExitsAndCosts) {
  SyntheticCascade sc(0.0f, 0.0f, 0.0f);  // never leaves early: the texton stage decides
  InitArena arena;
  TerrainCapacities caps;
  ASSERT_TRUE(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  ASSERT_EQ(c.init(arena, caps, sc.bytes.data(), sc.bytes.size()), Status::Ok);
  InitArena arena2;
  ASSERT_TRUE(arena2.reserve(TerrainClassifier::arena_bytes(caps, sc.texton.meta)));
  TerrainClassifier alone;
  ASSERT_EQ(alone.init(arena2, caps, sc.texton.bytes.data(), sc.texton.bytes.size()), Status::Ok);
  int right_cheap[3] = {0, 0, 0};
  for (int i = 0; i < 30; ++i) {
    const int cls = i % 3;
    const auto p = make_patch(cls, 24, 24, 7000 + i);
    ClassDistribution a, b;
    ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, a), Status::Ok);
    ASSERT_EQ(alone.classify(view(p, 24, 24), 1.0f, b), Status::Ok);
    EXPECT_EQ(a.best, b.best);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.p[k], b.p[k]);
    EXPECT_EQ(c.last_exit_stage(), 3);
    EXPECT_FALSE(c.last_provisional());  // the texton stage's decision is final
    // Every stage charged: the cheap ones (fixed + per_pixel x pixels), the texton stage what it
    // counted (the same work as the texton model alone on this patch), rounded up.
    ASSERT_GT(alone.counted_cost_units(), 0u);
    const float all = 1.0f + 2.0f + 3.0f + (kSetupUnitsPerPixel + 0.0625f + 0.125f + 0.1875f) * 576.0f +
                      static_cast<float>(alone.counted_cost_units());
    EXPECT_EQ(c.last_cost_units(), static_cast<std::uint32_t>(std::ceil(all)));
    for (int s = 0; s < 3; ++s) {  // each cheap stage alone (Table 5.1)
      ASSERT_EQ(c.classify_band(view(p, 24, 24), 0, a, s), Status::Ok);
      EXPECT_EQ(c.last_exit_stage(), s);
      right_cheap[s] += a.best == cls ? 1 : 0;
    }
  }
  EXPECT_GE(right_cheap[2], 24);  // the textures are separable by the cheap texture block
  EXPECT_EQ(c.exits(3), 30u);

  // Thresholds 1: every patch leaves at stage 0 and costs stage 0 only.
  SyntheticCascade first(1.0f, 1.0f, 1.0f);
  InitArena arena3;
  ASSERT_TRUE(arena3.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c1;
  ASSERT_EQ(c1.init(arena3, caps, first.bytes.data(), first.bytes.size()), Status::Ok);
  const auto p = make_patch(2, 10, 10, 77);
  ClassDistribution d;
  ASSERT_EQ(c1.classify(view(p, 10, 10), 3.0f, d), Status::Ok);
  EXPECT_EQ(c1.last_exit_stage(), 0);
  EXPECT_TRUE(c1.last_provisional());  // an early exit: a nearer view may change it
  EXPECT_EQ(c1.last_cost_units(), 10u);  // ceil(1 + (0.0625 + 0.02 setup) x 100)
  EXPECT_TRUE(d.valid());
  // Bad input: counted, nothing charged.
  EXPECT_EQ(c1.classify(ConstImageU8(nullptr, 0, 0, 0, 1), 1.0f, d), Status::InvalidArgument);
  EXPECT_EQ(c1.last_cost_units(), 0u);
  EXPECT_EQ(c1.rejected(), 1u);
}

TEST(TerrainCascade, LeavesAtTheFirstStageUnderItsThreshold) {
  SyntheticCascade sc(0.3f, 0.2f, 0.1f);
  InitArena arena;
  TerrainCapacities caps;
  ASSERT_TRUE(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  ASSERT_EQ(c.init(arena, caps, sc.bytes.data(), sc.bytes.size()), Status::Ok);
  int exits[4] = {0, 0, 0, 0};
  for (int i = 0; i < 45; ++i) {
    const int w = 6 + (i * 5) % 40;
    const auto p = make_patch(i % 3, w, w, 9100 + i);
    ClassDistribution d;
    ASSERT_EQ(c.classify(view(p, w, w), 2.5f, d), Status::Ok);
    // The rule, recomputed outside the classifier.
    int expect = 3;
    for (int s = 0; s < 3 && expect == 3; ++s) {
      const auto f = cheap_of(p, w, w, sc.meta.stages[s].blocks);
      ClassDistribution ds;
      stage_distribution(sc.meta.stages[s], 3, f.data(), ds);
      if (1.0f - ds.confidence < sc.meta.stages[s].threshold) expect = s;
    }
    EXPECT_EQ(c.last_exit_stage(), expect) << "patch " << i;
    float cost = 0.0f;
    for (int s = 0; s <= expect && s < 3; ++s) cost += c.stage_cost_units(s, w * w);
    if (expect == 3) cost += static_cast<float>(c.final_stage().counted_cost_units());
    EXPECT_EQ(c.last_cost_units(), static_cast<std::uint32_t>(std::ceil(cost)));
    ++exits[expect];
  }
  for (int s = 0; s < 4; ++s) EXPECT_EQ(c.exits(s), static_cast<std::uint64_t>(exits[s]));
  EXPECT_GT(exits[1] + exits[2], 0);  // the test exercises more than one exit
}

// Told the most a patch may use, the cascade skips a texton stage not expected to fit and decides
// at its last cheap stage (provisional, counted); with room enough the texton stage runs, and its
// running cost estimate follows what it counted.
TEST(TerrainCascade, CostLimitLeavesAtTheLastCheapStage) {
  SyntheticCascade sc(0.0f, 0.0f, 0.0f);  // no cheap stage lets a patch go by its risk
  InitArena arena;
  TerrainCapacities caps;
  ASSERT_TRUE(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  ASSERT_EQ(c.init(arena, caps, sc.bytes.data(), sc.bytes.size()), Status::Ok);
  const auto p = make_patch(1, 24, 24, 4242);
  const float cheap = 1.0f + 2.0f + 3.0f + (kSetupUnitsPerPixel + 0.0625f + 0.125f + 0.1875f) * 576.0f;
  ClassDistribution d;
  c.limit_next_cost_units(static_cast<std::uint32_t>(cheap) + 50u);  // cheap stages fit, texton not
  ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, d), Status::Ok);
  EXPECT_EQ(c.last_exit_stage(), 2);
  EXPECT_TRUE(c.last_provisional());
  EXPECT_EQ(c.capped(), 1u);
  EXPECT_EQ(c.last_cost_units(), static_cast<std::uint32_t>(std::ceil(cheap)));
  EXPECT_TRUE(d.valid());
  // A limit that the last cheap stage does not fit either: stage 1 decides (stages 0 and 1: 49 + 74 units).
  c.limit_next_cost_units(130u);
  ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, d), Status::Ok);
  EXPECT_EQ(c.last_exit_stage(), 1);
  EXPECT_EQ(c.last_cost_units(),
            static_cast<std::uint32_t>(std::ceil(1.0f + 2.0f + (kSetupUnitsPerPixel + 0.0625f + 0.125f) * 576.0f)));
  EXPECT_EQ(c.capped(), 2u);
  // The limit held for that patch only: the next one, unlimited, reaches the texton stage.
  ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, d), Status::Ok);
  EXPECT_EQ(c.last_exit_stage(), 3);
  EXPECT_EQ(c.capped(), 2u);
  const std::uint32_t texton = c.final_stage().counted_cost_units();
  // A generous limit: the texton stage runs.
  c.limit_next_cost_units(100000u);
  ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, d), Status::Ok);
  EXPECT_EQ(c.last_exit_stage(), 3);
  EXPECT_EQ(c.capped(), 2u);
  // The estimate never under-states what the stage counted on a patch it has seen (upper envelope).
  EXPECT_GE(c.texton_estimate_units(576), static_cast<float>(texton) - 1.0f);
  for (int i = 0; i < 160; ++i) ASSERT_EQ(c.classify(view(p, 24, 24), 1.0f, d), Status::Ok);
  EXPECT_NEAR(c.texton_estimate_units(576), static_cast<float>(texton), 0.05f * static_cast<float>(texton));
}

TEST(TerrainCascadeFile, RoundTrip) {
  SyntheticCascade sc(0.25f, 0.15f, 0.05f);
  CascadeMeta m;
  const std::uint8_t* t = nullptr;
  std::size_t tn = 0;
  ASSERT_EQ(parse_cascade(sc.bytes.data(), sc.bytes.size(), m, &t, &tn, nullptr, 0), Status::Ok);
  EXPECT_EQ(std::memcmp(sc.bytes.data(), "SNTC", 4), 0);
  EXPECT_EQ(sc.bytes[4], 1u);  // version, little-endian
  ASSERT_EQ(tn, sc.texton.bytes.size());
  EXPECT_EQ(std::memcmp(t, sc.texton.bytes.data(), tn), 0);
  EXPECT_EQ(m.stage_count, 3);
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(m.stages[s].blocks, sc.meta.stages[s].blocks);
    EXPECT_EQ(m.stages[s].threshold, sc.meta.stages[s].threshold);
    for (std::int32_t i = 0; i < 3 * m.stages[s].length; ++i) EXPECT_EQ(m.stages[s].weight[i], sc.meta.stages[s].weight[i]);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(m.stages[s].bias[i], sc.meta.stages[s].bias[i]);
  }
  EXPECT_EQ(init_status(sc.bytes), Status::Ok);
  EXPECT_TRUE(is_cascade_image(sc.bytes.data(), sc.bytes.size()));
  EXPECT_FALSE(is_cascade_image(sc.texton.bytes.data(), sc.texton.bytes.size()));
}

TEST(TerrainCascadeFile, RejectsDamagedAndInconsistentFiles) {
  const SyntheticCascade sc;
  const std::vector<std::uint8_t>& good = sc.bytes;
  std::string msg;
  auto bad = good;
  bad.resize(10);
  EXPECT_EQ(init_status(bad), Status::BadData);  // truncated header
  bad = good;
  bad.pop_back();
  EXPECT_EQ(init_status(bad), Status::BadData);  // size mismatch
  bad = good;
  bad[0] = 'X';
  EXPECT_EQ(init_status(bad), Status::BadData);
  bad = good;
  put_u32(bad, 4, 2);
  EXPECT_EQ(init_status(bad), Status::VersionMismatch);
  bad = good;
  bad[good.size() / 2] ^= 0x40;
  EXPECT_EQ(init_status(bad, &msg), Status::ChecksumMismatch) << msg;
  // Stage 1's blocks not a superset of stage 0's (CRC refreshed: the consistency check refuses).
  const std::size_t stage0 = kCascadeHeaderBytes + 20;
  const std::size_t stage1 = stage0 + 20 + 2 * 2 * 4 + 3 * (2 + 1) * 4;  // stage 0: length 2, 3 classes
  bad = good;
  put_u32(bad, stage1, kBlockHist);
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("growing"), std::string::npos) << msg;
  bad = good;  // threshold above 1
  put_u32(bad, stage0 + 8, 0x40000000u);
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("threshold"), std::string::npos) << msg;
  bad = good;  // a cost per pixel that would overflow the units (found by fuzz_terrain_cascade)
  put_u32(bad, stage0 + 16, 0x7E967699u);  // 1e38
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("bounded"), std::string::npos) << msg;
  bad = good;  // a NaN weight
  put_u32(bad, stage0 + 20 + 2 * 2 * 4, 0x7FC00000u);
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
  bad = good;  // stage length disagreeing with its blocks
  put_u32(bad, stage0 + 4, 3);
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad), Status::BadData);
  bad = good;  // oversized stage length: refused before reading
  put_u32(bad, stage0 + 4, 100000);
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad), Status::BadData);
  bad = good;  // class count of the cascade (2) not the texton model's (3)
  CascadeMeta two = sc.meta;
  two.class_count = 2;
  bad.resize(cascade_file_bytes(two, sc.texton.bytes.size()));
  ASSERT_GT(serialise_cascade(two, sc.texton.bytes.data(), sc.texton.bytes.size(), bad.data(), bad.size()), 0u);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("do not match"), std::string::npos) << msg;
  bad = good;  // damaged embedded texton model (outer CRC refreshed): its own CRC refuses it
  bad[good.size() - sc.texton.bytes.size() / 2] ^= 0x01;
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::ChecksumMismatch) << msg;
  bad = good;  // trailing bytes
  bad.insert(bad.end(), {0, 0, 0, 0});
  put_u32(bad, 8, static_cast<std::uint32_t>(bad.size() - kCascadeHeaderBytes));
  refresh_crc(bad);
  EXPECT_EQ(init_status(bad, &msg), Status::BadData);
  EXPECT_NE(msg.find("trailing"), std::string::npos) << msg;
}

TEST(TerrainCascadeNoHeap, ClassifyAfterInitAllocatesNothing) {
  ASSERT_TRUE(heap::counting_works());
  SyntheticCascade sc(0.05f, 0.0f, 0.0f);  // stage 0 (mean, spread) is unsure of some
  InitArena arena;
  TerrainCapacities caps;
  ASSERT_TRUE(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  ASSERT_EQ(c.init(arena, caps, sc.bytes.data(), sc.bytes.size()), Status::Ok);
  arena.seal();
  std::vector<std::vector<std::uint8_t>> patches;
  patches.reserve(12);
  for (int i = 0; i < 12; ++i) patches.push_back(make_patch(i % 3, 4 + i * 4, 4 + i * 4, 300 + i));
  ClassDistribution d[12];
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int rep = 0; rep < 3; ++rep) {
      for (int i = 0; i < 12; ++i) {
        const int w = 4 + i * 4;
        if (c.classify(view(patches[static_cast<std::size_t>(i)], w, w), 0.5f * static_cast<float>(i), d[i]) !=
            Status::Ok) {
          d[i] = ClassDistribution{};
        }
      }
      if (c.classify(ConstImageU8(nullptr, 0, 0, 0, 1), 1.0f, d[0]) == Status::Ok) d[0] = ClassDistribution{};
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  std::uint64_t total = 0;
  for (int s = 0; s < 4; ++s) total += c.exits(s);
  EXPECT_EQ(total, 36u);
  EXPECT_GT(c.exits(3), 0u);  // the texton stage ran inside the counted region too
  EXPECT_GT(c.exits(0) + c.exits(1) + c.exits(2), 0u);
}

}  // namespace
}  // namespace slipnav::terrain
