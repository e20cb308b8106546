// Unit tests of the onboard terrain classifier: chi-square k-NN, texton histograms, exact fast
// nearest-texton search, range bands, model file (round trip and every rejection path), the
// classifier itself, the neighbourhood vote, and no heap after init.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>
#include <string>
#include <vector>

#include "components/terrain/TerrainClassifier.hpp"
#include "components/terrain/TerrainFeatures.hpp"
#include "components/terrain/TerrainModel.hpp"
#include "components/terrain/test/TerrainTestModel.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav::terrain {
namespace {

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  if (b.size() < 4 || at > b.size() - 4) {  // (also tells GCC's overflow analysis the bound)
    ADD_FAILURE() << "put_u32 at " << at << " in a " << b.size() << "-byte file";
    return;
  }
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void refresh_crc(std::vector<std::uint8_t>& b) {
  put_u32(b, 12, crc32_ieee(b.data() + kModelHeaderBytes, b.size() - kModelHeaderBytes));
}

TEST(TerrainRangeBand, ThesisBandsAndEdges) {
  ModelMeta m;
  EXPECT_EQ(m.band_of(0.0f), 0);
  EXPECT_EQ(m.band_of(1.99f), 0);
  EXPECT_EQ(m.band_of(2.0f), 1);
  EXPECT_EQ(m.band_of(2.99f), 1);
  EXPECT_EQ(m.band_of(3.0f), 2);
  EXPECT_EQ(m.band_of(4.0f), 3);
  EXPECT_EQ(m.band_of(4.999f), 3);
  EXPECT_EQ(m.band_of(5.0f), 4);
  EXPECT_EQ(m.band_of(40.0f), 4);
  EXPECT_EQ(m.band_of(NAN), 4);
  EXPECT_EQ(m.band_of(-1.0f), 4);
  float r = 0.0f;
  for (int i = 0; i < 160; ++i, r += 0.05f) EXPECT_EQ(m.band_of(r), range_band(r)) << r;  // 0 .. 7.95 m
}

TEST(TerrainChiSquare, KnownValuesAndProperties) {
  const float a[3] = {0.5f, 0.5f, 0.0f};
  const float b[3] = {1.0f, 0.0f, 0.0f};
  EXPECT_NEAR(chi_square(a, b, 3), 0.25f / 1.5f + 0.25f / 0.5f, 1e-6f);
  EXPECT_FLOAT_EQ(chi_square(a, b, 3), chi_square(b, a, 3));
  EXPECT_EQ(chi_square(a, a, 3), 0.0f);
  const float z[3] = {0.0f, 0.0f, 0.0f};
  EXPECT_NEAR(chi_square(a, z, 3), 1.0f, 1e-6f);  // sum of a: each term a_i^2 / a_i
}

TEST(TerrainKnn, VotesNearestAndTies) {
  // 1-D "histograms": distance to query 0.5 grows with |v - 0.5|.
  const float q[2] = {0.5f, 0.5f};
  std::vector<float> db;
  std::vector<std::int32_t> labels;
  const float vals[8] = {0.9f, 0.55f, 0.45f, 0.1f, 0.6f, 0.4f, 0.95f, 0.55f};
  const std::int32_t lab[8] = {2, 1, 0, 2, 0, 1, 2, 0};
  for (int i = 0; i < 8; ++i) {
    db.push_back(vals[i]);
    db.push_back(1.0f - vals[i]);
    labels.push_back(lab[i]);
  }
  KnnResult r;
  ASSERT_EQ(knn_vote(q, db.data(), labels.data(), 8, 2, 3, 3, r), Status::Ok);
  // Nearest three: 0.55 (idx 1, label 1), 0.45 (idx 2, label 0), 0.55 (idx 7, label 0); idx 1 and 7
  // tie exactly and 0.45 is at the same distance in chi-square up to rounding; the first is idx 1 or 2.
  EXPECT_EQ(r.k_used, 3);
  EXPECT_EQ(r.votes[0] + r.votes[1] + r.votes[2], 3);
  EXPECT_EQ(r.votes[2], 0);
  ASSERT_EQ(knn_vote(q, db.data(), labels.data(), 8, 2, 3, 7, r), Status::Ok);
  EXPECT_EQ(r.votes[0], 3);
  EXPECT_EQ(r.votes[1], 2);
  EXPECT_EQ(r.votes[2], 2);  // 0.9 and 0.1 are in, 0.95 is the farthest and out
  // Exact ties keep the lower database index: two identical rows, k = 1.
  const float dup[4] = {0.3f, 0.7f, 0.3f, 0.7f};
  const std::int32_t dl[2] = {1, 0};
  ASSERT_EQ(knn_vote(q, dup, dl, 2, 2, 2, 1, r), Status::Ok);
  EXPECT_EQ(r.nearest_class, 1);
  // k larger than the database uses all of it; bad arguments are refused.
  ASSERT_EQ(knn_vote(q, dup, dl, 2, 2, 2, 7, r), Status::Ok);
  EXPECT_EQ(r.k_used, 2);
  EXPECT_EQ(knn_vote(q, dup, dl, 2, 2, 2, 0, r), Status::InvalidArgument);
  EXPECT_EQ(knn_vote(q, dup, dl, 0, 2, 2, 1, r), Status::InvalidArgument);
  const std::int32_t bad[2] = {5, 0};
  EXPECT_EQ(knn_vote(q, dup, bad, 2, 2, 2, 1, r), Status::BadData);
}

TEST(TerrainKnn, EarlyTerminationMatchesBruteForce) {
  // Reference: every chi-square distance in full, stable sort, first k. knn_vote abandons rows
  // early; it must pick the same neighbours (same votes and nearest class) on sparse histograms.
  Rng r{7};
  const int len = 40;
  const int n = 300;
  std::vector<float> db(static_cast<std::size_t>(n) * len);
  std::vector<std::int32_t> labels(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = r.range(0, 3);
    for (int j = 0; j < len; ++j) db[i * len + j] = r.range(0, 3) == 0 ? 0.0f : static_cast<float>(r.range(0, 100)) / 100.0f;
    if (i % 17 == 0 && i > 0) std::copy_n(&db[(i - 1) * len], len, &db[i * len]);  // exact ties
  }
  for (int q = 0; q < 100; ++q) {
    std::vector<float> query(len);
    if (q % 4 == 0) {
      std::copy_n(&db[(q * 3 % n) * len], len, query.begin());
    } else {
      for (auto& v : query) v = r.range(0, 2) == 0 ? 0.0f : static_cast<float>(r.range(0, 100)) / 100.0f;
    }
    std::vector<std::pair<float, int>> all;
    all.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) all.push_back({chi_square(query.data(), &db[i * len], len), i});
    std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (int k : {1, 7, 15}) {
      int votes[4] = {};
      for (int j = 0; j < k; ++j) ++votes[labels[all[j].second]];
      KnnResult res;
      ASSERT_EQ(knn_vote(query.data(), db.data(), labels.data(), n, len, 4, k, res), Status::Ok);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(res.votes[c], votes[c]) << "query " << q << " k " << k;
      ASSERT_EQ(res.nearest_class, labels[all[0].second]);
      KnnResult full;
      ASSERT_EQ(knn_vote(query.data(), db.data(), labels.data(), n, len, 4, k, full, false), Status::Ok);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(full.votes[c], votes[c]);
    }
  }
}

TEST(TerrainHistogram, TwoTextonsSplitPatch) {
  FeatureConfig cfg;
  cfg.channels = 1;
  cfg.normalise = Normalise::None;
  cfg.texton_count = 2;
  std::vector<std::int16_t> textons(50, 0);
  for (int j = 25; j < 50; ++j) textons[j] = 200;
  std::vector<double> basis(index_basis_doubles(25));
  std::vector<double> proj(index_proj_doubles(2));
  TextonIndex index;
  build_texton_index(textons.data(), 2, 25, basis.data(), proj.data(), index);
  // 14 x 5 patch: columns 0..6 are 0, 7..13 are 200. Valid centres x = 2..11 on row 2: x = 2..6 are
  // nearer the dark texton (at most 2 bright columns of 5), x = 7..11 nearer the bright one.
  std::vector<std::uint8_t> p(14 * 5, 0);
  for (int y = 0; y < 5; ++y) {
    for (int x = 7; x < 14; ++x) p[y * 14 + x] = 200;
  }
  std::vector<std::int16_t> plane(scratch_plane_elems(70));
  std::vector<std::uint8_t> gray(70);
  FeatureScratch scratch{plane.data(), gray.data(), 70};
  float f[2];
  ASSERT_EQ(compute_features(view(p, 14, 5), cfg, index, scratch, f), Status::Ok);
  EXPECT_FLOAT_EQ(f[0], 0.5f);
  EXPECT_FLOAT_EQ(f[1], 0.5f);
  // 6 dark columns of 13: x = 2..7 dark? column 6 dark, 7 bright: centre 7 covers 5..9 = 2 dark -> bright.
  for (int y = 0; y < 5; ++y) p[y * 14 + 7] = 0;  // now columns 0..7 dark: centre 7 covers 3 dark
  ASSERT_EQ(compute_features(view(p, 14, 5), cfg, index, scratch, f), Status::Ok);
  EXPECT_FLOAT_EQ(f[0], 0.6f);
  EXPECT_FLOAT_EQ(f[1], 0.4f);
  // Weight scales the block; too-small and too-large patches are refused.
  cfg.w_texton = 2.0f;
  ASSERT_EQ(compute_features(view(p, 14, 5), cfg, index, scratch, f), Status::Ok);
  EXPECT_FLOAT_EQ(f[0] + f[1], 2.0f);
  // Patches smaller than the neighbourhood are padded by edge replication: every pixel counts.
  ASSERT_EQ(compute_features(ConstImageU8(p.data() + 5, 4, 3, 14, 1), cfg, index, scratch, f), Status::Ok);
  EXPECT_FLOAT_EQ(f[0] + f[1], 2.0f);
  EXPECT_FLOAT_EQ(f[0], 2.0f * 0.75f);  // columns 5..8: 5, 6, 7 dark, 8 bright
  EXPECT_EQ(compute_features(ConstImageU8(p.data(), 0, 5, 14, 1), cfg, index, scratch, f), Status::InvalidArgument);
  std::vector<std::uint8_t> big(20 * 20, 0);
  EXPECT_EQ(compute_features(view(big, 20, 20), cfg, index, scratch, f), Status::CapacityExceeded);
}

TEST(TerrainTextonSearch, ProjectionBasisIsOrthonormal) {
  // The lower bound |P(x - t)|^2 <= |x - t|^2 holds because P has orthonormal rows.
  for (int dim : {25, 75}) {
    std::vector<double> basis(index_basis_doubles(dim));
    std::vector<double> proj(index_proj_doubles(1));
    const std::vector<std::int16_t> t(static_cast<std::size_t>(dim), 3);
    TextonIndex index;
    build_texton_index(t.data(), 1, dim, basis.data(), proj.data(), index);
    for (int a = 0; a < kProjDims; ++a) {
      for (int b = 0; b < kProjDims; ++b) {
        double dot = 0.0;
        for (int j = 0; j < dim; ++j) dot += basis[a * dim + j] * basis[b * dim + j];
        EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-12) << dim << " " << a << " " << b;
      }
    }
  }
}

TEST(TerrainTextonSearch, FastIsIdenticalToNaiveOnRandomAndTiedDictionaries) {
  Rng r{42};
  for (int trial = 0; trial < 6; ++trial) {
    const int dim = trial % 2 == 0 ? 25 : 75;
    const int count = 180;
    std::vector<std::int16_t> t(static_cast<std::size_t>(count) * dim);
    for (auto& v : t) v = static_cast<std::int16_t>(r.range(-200, 200));
    // Duplicates and equal-distance textons: exact ties must go to the lowest index, as naive.
    for (int k = 0; k < 20; ++k) {
      const int src = r.range(0, count - 1);
      const int dst = r.range(0, count - 1);
      std::memcpy(&t[static_cast<std::size_t>(dst) * dim], &t[static_cast<std::size_t>(src) * dim], sizeof(std::int16_t) * dim);
    }
    std::vector<double> basis(index_basis_doubles(dim));
    std::vector<double> proj(index_proj_doubles(count));
    TextonIndex index;
    build_texton_index(t.data(), count, dim, basis.data(), proj.data(), index);
    std::int32_t prev = -1;
    std::vector<std::int16_t> x(static_cast<std::size_t>(dim));
    for (int q = 0; q < 3000; ++q) {
      if (q % 3 == 0) {  // exactly on a texton, or a texton plus small noise
        const int k = r.range(0, count - 1);
        for (int j = 0; j < dim; ++j) x[j] = static_cast<std::int16_t>(t[static_cast<std::size_t>(k) * dim + j] + (q % 2 ? r.range(-3, 3) : 0));
      } else {
        for (auto& v : x) v = static_cast<std::int16_t>(r.range(-260, 260));
      }
      const std::int32_t naive = nearest_texton_naive(x.data(), t.data(), count, dim);
      ASSERT_EQ(nearest_texton_fast(x.data(), index, prev, nullptr), naive) << "trial " << trial << " query " << q;
      ASSERT_EQ(nearest_texton_fast(x.data(), index, -1, nullptr), naive);
      ASSERT_EQ(nearest_texton_fast(x.data(), index, q % count, nullptr), naive);
      prev = naive;
    }
  }
}

TEST(TerrainTextonSearch, PatchFeaturesIdenticalAndCheaper) {
  SyntheticModel m;
  InitArena arena;
  TerrainCapacities caps;
  caps.max_patch_width = 64;
  caps.max_patch_height = 64;
  ASSERT_TRUE(arena.reserve(TerrainClassifier::arena_bytes(caps, m.meta)));
  TerrainClassifier c;
  ASSERT_EQ(c.init(arena, caps, m.bytes.data(), m.bytes.size()), Status::Ok);
  std::uint64_t fast_evals = 0;
  std::uint64_t naive_evals = 0;
  for (int i = 0; i < 30; ++i) {
    const auto p = make_patch(i % 3, 32, 32, 5000 + i);
    ClassDistribution a;
    ClassDistribution b;
    std::uint64_t e0 = c.distance_evals();
    ASSERT_EQ(c.classify_band(view(p, 32, 32), 0, a, SearchMode::Fast), Status::Ok);
    std::vector<float> fa(c.last_features(), c.last_features() + m.meta.feature_length);
    fast_evals += c.distance_evals() - e0;
    e0 = c.distance_evals();
    ASSERT_EQ(c.classify_band(view(p, 32, 32), 0, b, SearchMode::Naive), Status::Ok);
    naive_evals += c.distance_evals() - e0;
    for (int j = 0; j < m.meta.feature_length; ++j) ASSERT_EQ(fa[j], c.last_features()[j]);
    EXPECT_EQ(a.best, b.best);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.p[k], b.p[k]);
  }
  EXPECT_LT(fast_evals, naive_evals);
}

TEST(TerrainModelFile, RoundTripAndLittleEndianLayout) {
  SyntheticModel m;
  const auto& b = m.bytes;
  EXPECT_EQ(std::memcmp(b.data(), "SNTX", 4), 0);
  EXPECT_EQ(b[4], 1);  // version 1, little-endian
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[16], 1);  // channels = 1, little-endian
  const std::uint32_t payload = b[8] | (b[9] << 8) | (b[10] << 16) | (static_cast<std::uint32_t>(b[11]) << 24);
  EXPECT_EQ(payload, b.size() - kModelHeaderBytes);
  ModelMeta meta;
  std::vector<std::int16_t> t(m.textons.size());
  std::vector<float> h(m.hist.size());
  std::vector<std::int32_t> l(m.labels.size());
  char why[160];
  ASSERT_EQ(parse_model(b.data(), b.size(), meta, t.data(), h.data(), l.data(), why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(t, m.textons);
  EXPECT_EQ(h, m.hist);
  EXPECT_EQ(l, m.labels);
  EXPECT_EQ(meta.class_count, 3);
  EXPECT_STREQ(meta.class_names[1], "speckle");
  EXPECT_EQ(meta.band_n[0], 18);
  EXPECT_EQ(meta.band_n[1], 0);
  EXPECT_EQ(meta.features.lbp, 1u);
  // CRC-32 check value of "123456789".
  const std::uint8_t digits[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32_ieee(digits, 9), 0xCBF43926u);
}

TEST(TerrainModelFile, RejectsDamagedAndMismatchedFiles) {
  SyntheticModel m;
  ModelMeta meta;
  char why[160];
  auto parse = [&](const std::vector<std::uint8_t>& b) {
    why[0] = '\0';
    return parse_model(b.data(), b.size(), meta, nullptr, nullptr, nullptr, why, sizeof why);
  };
  ASSERT_EQ(parse(m.bytes), Status::Ok);
  // Truncated anywhere.
  for (std::size_t keep : {std::size_t{0}, std::size_t{10}, std::size_t{16}, m.bytes.size() / 2, m.bytes.size() - 1}) {
    std::vector<std::uint8_t> b(m.bytes.begin(), m.bytes.begin() + static_cast<std::ptrdiff_t>(keep));
    EXPECT_EQ(parse(b), Status::BadData) << keep;
    EXPECT_NE(std::strlen(why), 0u);
  }
  {  // a flipped bit in the payload
    auto b = m.bytes;
    b[b.size() / 2] ^= 0x10;
    EXPECT_EQ(parse(b), Status::ChecksumMismatch);
    EXPECT_NE(std::strstr(why, "checksum"), nullptr);
  }
  {  // wrong version
    auto b = m.bytes;
    put_u32(b, 4, 2);
    EXPECT_EQ(parse(b), Status::VersionMismatch);
    EXPECT_NE(std::strstr(why, "version"), nullptr);
  }
  {  // wrong magic
    auto b = m.bytes;
    b[0] = 'X';
    EXPECT_EQ(parse(b), Status::BadData);
    EXPECT_NE(std::strstr(why, "magic"), nullptr);
  }
  {  // appended bytes (size field no longer matches)
    auto b = m.bytes;
    b.push_back(0);
    EXPECT_EQ(parse(b), Status::BadData);
  }
  {  // consistent CRC but inconsistent content: a class count of 9
    auto b = m.bytes;
    put_u32(b, 16 + 4 * 18, 9);
    refresh_crc(b);
    EXPECT_EQ(parse(b), Status::BadData);
    EXPECT_NE(std::strstr(why, "class count"), nullptr);
  }
  {  // consistent CRC but a texton value beyond the quantiser's range: the metadata pass (no
     // outputs) refuses it too, not only the decoding pass (fuzz_terrain_model found the gap)
    auto b = m.bytes;
    const std::size_t first_texton_at = 16 + 4 * 19 + 3 * kClassNameBytes + 8;
    b[first_texton_at] = 0xFF;
    b[first_texton_at + 1] = 0x7F;  // 32767 > kQuantClamp
    refresh_crc(b);
    EXPECT_EQ(parse(b), Status::BadData);
    EXPECT_NE(std::strstr(why, "texton value"), nullptr) << why;
  }
  {  // consistent CRC but a texton dimension that does not match the feature configuration
    auto b = m.bytes;
    const std::size_t dim_at = 16 + 4 * 19 + 3 * kClassNameBytes + 4;
    put_u32(b, dim_at, 24);
    refresh_crc(b);
    EXPECT_EQ(parse(b), Status::BadData);
  }
  {  // the classifier refuses it too, with the message, and stays uninitialised
    auto b = m.bytes;
    b[b.size() / 3] ^= 0xFF;
    InitArena arena;
    ASSERT_TRUE(arena.reserve(1 << 20));
    TerrainClassifier c;
    EXPECT_EQ(c.init(arena, TerrainCapacities{}, b.data(), b.size(), why, sizeof why), Status::ChecksumMismatch);
    EXPECT_FALSE(c.initialized());
    ClassDistribution d;
    const auto p = make_patch(0, 32, 32, 1);
    EXPECT_EQ(c.classify(view(p, 32, 32), 1.0f, d), Status::NotInitialized);
    EXPECT_FALSE(d.valid());
  }
}

TEST(TerrainClassifier, ClassifiesBandsFallbackAndBadInput) {
  SyntheticModel m;
  InitArena arena;
  TerrainCapacities caps;
  caps.max_patch_width = 48;
  caps.max_patch_height = 48;
  ASSERT_TRUE(arena.reserve(TerrainClassifier::arena_bytes(caps, m.meta)));
  TerrainClassifier c;
  char why[160];
  {  // capacities smaller than the model are refused
    InitArena small;
    ASSERT_TRUE(small.reserve(TerrainClassifier::arena_bytes(caps, m.meta)));
    TerrainClassifier tight;
    TerrainCapacities t = caps;
    t.max_textons = 10;
    EXPECT_EQ(tight.init(small, t, m.bytes.data(), m.bytes.size(), why, sizeof why), Status::CapacityExceeded);
    t = caps;
    t.max_train_histograms = 5;
    EXPECT_EQ(tight.init(small, t, m.bytes.data(), m.bytes.size(), why, sizeof why), Status::CapacityExceeded);
  }
  ASSERT_EQ(c.init(arena, caps, m.bytes.data(), m.bytes.size(), why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(c.class_count(), 3);
  EXPECT_STREQ(c.class_name(2), "stripes");
  EXPECT_STREQ(c.class_name(7), "?");
  // Empty bands fall back to the nearest filled one (nearer first).
  EXPECT_EQ(c.band_source(0), 0);
  EXPECT_EQ(c.band_source(1), 0);
  EXPECT_EQ(c.band_source(2), 2);
  EXPECT_EQ(c.band_source(3), 2);
  EXPECT_EQ(c.band_source(4), 2);
  int correct = 0;
  for (int i = 0; i < 30; ++i) {
    const int cls = i % 3;
    const auto p = make_patch(cls, 32, 32, 9000 + i);
    ClassDistribution d;
    ASSERT_EQ(c.classify(view(p, 32, 32), 1.0f + 0.2f * static_cast<float>(i), d), Status::Ok);
    ASSERT_TRUE(d.valid());
    float sum = 0.0f;
    for (int k = 0; k < 3; ++k) {
      sum += d.p[k];
      EXPECT_GT(d.p[k], 0.0f);  // smoothed: never exactly zero
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    EXPECT_EQ(d.confidence, d.p[d.best]);
    EXPECT_LE(d.confidence, (7.0f + 0.5f) / (7.0f + 1.5f) + 1e-6f);
    correct += d.best == cls ? 1 : 0;
  }
  EXPECT_GE(correct, 27);
  EXPECT_GE(TerrainClassifier::arena_bytes_max(caps, false), TerrainClassifier::arena_bytes(caps, m.meta));
  EXPECT_GE(TerrainClassifier::arena_bytes_max(caps, true),
            TerrainClassifier::arena_bytes_max(caps, false) + caps.max_model_bytes);
  {  // a 4 x 4 far patch (the index's minimum) is classified, not refused
    ClassDistribution tiny;
    const auto src = make_patch(1, 32, 32, 5);
    EXPECT_EQ(c.classify(ConstImageU8(src.data(), 4, 4, 32, 1), 6.0f, tiny), Status::Ok);
    EXPECT_TRUE(tiny.valid());
    // The work reported grows with the patch: the k-NN terms and the per-pixel blocks of a 4 x 4
    // patch, then a 32 x 32 one (784 texton pixels of 25-dim textons) costs far more.
    const std::uint32_t tiny_units = c.counted_cost_units();
    const std::uint64_t terms = c.knn_terms();
    EXPECT_GE(tiny_units, 1u);
    ASSERT_EQ(c.classify(view(src, 32, 32), 6.0f, tiny), Status::Ok);
    EXPECT_GT(c.knn_terms(), terms);
    EXPECT_GT(c.counted_cost_units(), 4u * tiny_units);
  }
  // Colour patches are converted to gray for a gray model; the same texture gives the same answer.
  const auto g = make_patch(1, 32, 32, 77, 1);
  const auto bgr = make_patch(1, 32, 32, 77, 3);
  ClassDistribution dg;
  ClassDistribution dc;
  ASSERT_EQ(c.classify(view(g, 32, 32), 1.0f, dg), Status::Ok);
  ASSERT_EQ(c.classify(view(bgr, 32, 32, 3), 1.0f, dc), Status::Ok);
  EXPECT_EQ(dg.best, dc.best);
  // Bad input: Status, counted, no crash.
  const std::uint64_t rejected = c.rejected();
  ClassDistribution d;
  EXPECT_EQ(c.classify(view(g, 0, 32), 1.0f, d), Status::InvalidArgument);
  EXPECT_FALSE(d.valid());
  EXPECT_EQ(c.counted_cost_units(), 0u);  // refused before any work
  std::vector<std::uint8_t> big(64 * 64, 0);
  EXPECT_EQ(c.classify(view(big, 64, 64), 1.0f, d), Status::InvalidArgument);
  EXPECT_EQ(c.classify(ConstImageU8(nullptr, 32, 32, 32, 1), 1.0f, d), Status::InvalidArgument);
  EXPECT_EQ(c.classify(ConstImageU8(g.data(), 32, 32, 32, 2), 1.0f, d), Status::InvalidArgument);
  EXPECT_EQ(c.classify_band(view(g, 32, 32), 7, d), Status::InvalidArgument);
  EXPECT_EQ(c.rejected(), rejected + 5);
  EXPECT_EQ(c.init(arena, caps, m.bytes.data(), m.bytes.size()), Status::AlreadyInitialized);
}

// Flown alone, the index admits the texton model on estimate_cost_units(): the full-search bound
// before a band's first patch, then an envelope of what it counted (texton evaluations per texton
// pixel, shared; k-NN terms per band's database), never below what a patch already seen used.
TEST(TerrainClassifier, EstimatesItsCostFromAnEnvelopeOfWhatItCounted) {
  EXPECT_EQ(TerrainClassifier().estimate_cost_units(1024, 1.0f), 0u);  // not initialised
  struct Rig {
    SyntheticModel m;
    InitArena arena;
    TerrainClassifier c;
  } r;
  TerrainCapacities caps;
  caps.max_patch_width = caps.max_patch_height = 48;
  ASSERT_TRUE(r.arena.reserve(TerrainClassifier::arena_bytes(caps, r.m.meta)));
  ASSERT_EQ(r.c.init(r.arena, caps, r.m.bytes.data(), r.m.bytes.size()), Status::Ok);
  TerrainClassifier& c = r.c;
  const std::uint32_t full_near = c.estimate_cost_units(32 * 32, 1.0f);
  const std::uint32_t full_far = c.estimate_cost_units(32 * 32, 3.5f);
  EXPECT_EQ(c.estimate_cost_units(32 * 32, 2.5f), full_near);  // band 1 falls back on band 0's database
  std::uint32_t most = 0;
  for (int i = 0; i < 12; ++i) {  // the first 8: the warm-up, at the full bound
    const auto p = make_patch(i % 3, 32, 32, 4000 + i);
    ClassDistribution d;
    ASSERT_EQ(c.classify(view(p, 32, 32), 1.0f, d), Status::Ok);
    EXPECT_EQ(c.last_cost_units(), c.counted_cost_units());
    most = std::max(most, c.counted_cost_units());
    EXPECT_GE(c.estimate_cost_units(32 * 32, 1.0f), most);  // the envelope holds every patch seen
  }
  EXPECT_LT(c.estimate_cost_units(32 * 32, 1.0f), full_near);  // the search prunes: below the bound
  EXPECT_GT(c.estimate_cost_units(32 * 32, 1.0f), c.estimate_cost_units(16 * 16, 1.0f));
  // Band 2's database has not been searched: its k-NN part is still the full bound, until 8
  // patches of the band were (the warm-up).
  const std::uint32_t far_before = c.estimate_cost_units(32 * 32, 3.5f);
  EXPECT_LE(far_before, full_far);
  for (int i = 0; i < 8; ++i) {
    EXPECT_GE(c.estimate_cost_units(32 * 32, 3.5f), far_before);  // the texton envelope may still rise
    const auto p = make_patch(i % 3, 32, 32, 4100 + i);
    ClassDistribution d;
    ASSERT_EQ(c.classify(view(p, 32, 32), 3.5f, d), Status::Ok);
    EXPECT_GE(c.estimate_cost_units(32 * 32, 3.5f), c.counted_cost_units());
  }
  // Its envelope replaces the bound (no lower here: the synthetic band's database is too small
  // for the early termination to save a unit).
  EXPECT_LE(c.estimate_cost_units(32 * 32, 3.5f), full_far);
}

TEST(TerrainClassifier, InitFromFile) {
  SyntheticModel m;
  const std::string path = ::testing::TempDir() + "terrain_test.model";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(m.bytes.data(), 1, m.bytes.size(), f), m.bytes.size());
  std::fclose(f);
  TerrainCapacities caps;
  char why[160];
  {
    InitArena arena;
    ASSERT_TRUE(arena.reserve(TerrainClassifier::arena_bytes(caps, m.meta) + m.bytes.size() + 128));
    TerrainClassifier c;
    ASSERT_EQ(c.init_from_file(arena, caps, path.c_str(), why, sizeof why), Status::Ok) << why;
    EXPECT_EQ(c.class_count(), 3);
  }
  {
    InitArena arena;
    ASSERT_TRUE(arena.reserve(1 << 20));
    TerrainClassifier c;
    EXPECT_EQ(c.init_from_file(arena, caps, (path + ".missing").c_str(), why, sizeof why), Status::IoError);
    TerrainCapacities tiny = caps;
    tiny.max_model_bytes = 100;
    EXPECT_EQ(c.init_from_file(arena, tiny, path.c_str(), why, sizeof why), Status::CapacityExceeded);
    EXPECT_FALSE(c.initialized());
  }
  std::remove(path.c_str());
}

TEST(TerrainNoHeap, ClassifyAfterInitAllocatesNothing) {
  ASSERT_TRUE(heap::counting_works());
  SyntheticModel m;
  InitArena arena;
  TerrainCapacities caps;
  ASSERT_TRUE(arena.reserve(TerrainClassifier::arena_bytes(caps, m.meta)));
  TerrainClassifier c;
  ASSERT_EQ(c.init(arena, caps, m.bytes.data(), m.bytes.size()), Status::Ok);
  arena.seal();
  std::vector<std::vector<std::uint8_t>> patches;
  patches.reserve(12);
  for (int i = 0; i < 12; ++i) patches.push_back(make_patch(i % 3, 16 + i * 4, 32, 300 + i));
  ClassDistribution grid[12];
  ClassDistribution voted[12];
  std::uint64_t allocations = 0;
  std::uint64_t estimated_units = 0, counted_units = 0;
  {
    heap::ScopedCount count;
    for (int rep = 0; rep < 5; ++rep) {
      for (int i = 0; i < 12; ++i) {
        // The estimate before a patch and the count after it (charging by work) allocate nothing either.
        estimated_units += c.estimate_cost_units((16 + i * 4) * 32, 0.5f * static_cast<float>(i));
        if (c.classify(view(patches[static_cast<std::size_t>(i)], 16 + i * 4, 32), 0.5f * static_cast<float>(i), grid[i]) != Status::Ok) {
          grid[i] = ClassDistribution{};
        }
        counted_units += c.last_cost_units();
      }
      if (c.classify(ConstImageU8(nullptr, 0, 0, 0, 1), 1.0f, grid[0]) == Status::Ok) grid[0] = ClassDistribution{};
      if (neighbourhood_vote(grid, 4, 3, 1, 2.0f, voted) != Status::Ok) voted[0] = ClassDistribution{};
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(c.classified(), 55u);
  EXPECT_GT(counted_units, 0u);
  EXPECT_GE(estimated_units, counted_units / 2) << "estimates " << estimated_units << ", counted " << counted_units;
}

TEST(TerrainNeighbourhoodVote, OutlierFollowsItsNeighbours) {
  ClassDistribution in[9];
  for (auto& d : in) {
    d.class_count = 2;
    d.p[0] = 0.8f;
    d.p[1] = 0.2f;
    finish_distribution(d);
  }
  in[4].p[0] = 0.3f;
  in[4].p[1] = 0.7f;
  finish_distribution(in[4]);
  in[8] = ClassDistribution{};  // invalid cell: ignored, stays invalid
  ClassDistribution out[9];
  ASSERT_EQ(neighbourhood_vote(in, 3, 3, 1, 1.0f, out), Status::Ok);
  EXPECT_EQ(out[4].best, 0);
  EXPECT_NEAR(out[4].p[0], (7 * 0.8f + 0.3f) / 8.0f, 1e-6f);
  EXPECT_FALSE(out[8].valid());
  // radius 0 is the identity on valid cells.
  ASSERT_EQ(neighbourhood_vote(in, 3, 3, 0, 1.0f, out), Status::Ok);
  EXPECT_EQ(out[4].best, 1);
  EXPECT_EQ(neighbourhood_vote(in, 3, 3, -1, 1.0f, out), Status::InvalidArgument);
  EXPECT_EQ(neighbourhood_vote(in, 3, 3, 1, 1.0f, in), Status::InvalidArgument);
}

}  // namespace
}  // namespace slipnav::terrain
