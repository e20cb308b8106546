// Lwpr: learns the cross function (nMSE threshold), refuses to extrapolate, stays within capacity,
// round-trips through its serialisation, rejects bad input and makes no allocation after init.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <vector>

#include "components/lwpr/CrossFunction.hpp"
#include "components/lwpr/Lwpr.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr int kTrain = 2000;
constexpr int kTest = cross::kGrid * cross::kGrid;

struct CrossData {
  std::vector<double> xtr = std::vector<double>(2 * kTrain), ytr = std::vector<double>(kTrain);
  std::vector<double> xte = std::vector<double>(2 * kTest), yte = std::vector<double>(kTest);
  explicit CrossData(std::uint64_t seed = 7) {
    cross::Rng rng(seed);
    cross::training(rng, kTrain, 0.1, xtr.data(), ytr.data());
    cross::test_grid(xte.data(), yte.data());
  }
};

// The reference library's cross-example settings (init_D = 50 I, init_alpha = 250, w_gen = 0.2).
LwprConfig cross_config() {
  LwprConfig c;
  c.init_d = 50.0;
  c.init_alpha = 250.0;
  c.w_gen = 0.2;
  return c;
}
// ... with a smaller smoothness penalty (1e-7): with sigma = 0.1 noise the default 1e-6 keeps the
// fields slightly too wide (see docs/slip.md).
LwprConfig cross_config_tuned() {
  LwprConfig c = cross_config();
  c.penalty = 1e-7;
  return c;
}

void train(Lwpr& model, const CrossData& d, int epochs) {
  cross::Rng order(11);
  std::vector<int> idx(kTrain);
  for (int i = 0; i < kTrain; ++i) idx[i] = i;
  for (int e = 0; e < epochs; ++e) {
    for (int i = kTrain - 1; i > 0; --i) {  // Fisher-Yates with the portable PRNG
      const int j = static_cast<int>(order.next() % static_cast<std::uint64_t>(i + 1));
      std::swap(idx[i], idx[j]);
    }
    for (int i : idx) ASSERT_EQ(model.update(&d.xtr[2 * i], d.ytr[i]), Status::Ok);
  }
}

double nmse(const Lwpr& model, const CrossData& d, int* invalid = nullptr) {
  double mean = 0.0;
  for (double v : d.yte) mean += v;
  mean /= kTest;
  double var = 0.0, se = 0.0;
  int bad = 0;
  for (int k = 0; k < kTest; ++k) {
    const LwprPrediction p = model.predict(&d.xte[2 * k]);
    if (!p.valid) ++bad;
    const double e = (p.valid ? p.value : 0.0) - d.yte[k];
    se += e * e;
    var += (d.yte[k] - mean) * (d.yte[k] - mean);
  }
  if (invalid != nullptr) *invalid = bad;
  return se / var;
}

TEST(Lwpr, LearnsCrossFunctionWithPaperSettings) {
  CrossData d;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(2 * Lwpr::storage_bytes(200)));
  Lwpr reference_settings;
  ASSERT_EQ(reference_settings.init(cross_config(), arena, 200), Status::Ok);
  train(reference_settings, d, 20);
  const double e_ref = nmse(reference_settings, d);
  std::printf("cross (init_D 50, alpha 250, w_gen 0.2, penalty 1e-6): nMSE %.4f with %zu fields\n", e_ref,
              reference_settings.field_count());
  EXPECT_LE(e_ref, 0.03);  // the reference library: 0.0205 with 56 fields
  // Tuned penalty: mean over three data sets (each one a fresh noise draw).
  double sum = 0.0;
  int invalid = 0;
  std::size_t fields = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    CrossData ds(seed);
    InitArena a;
    ASSERT_TRUE(a.reserve(Lwpr::storage_bytes(200)));
    Lwpr model;
    ASSERT_EQ(model.init(cross_config_tuned(), a, 200), Status::Ok);
    train(model, ds, 20);
    int inv = 0;
    const double e = nmse(model, ds, &inv);
    std::printf("cross (same, penalty 1e-7, data %d): nMSE %.4f with %zu fields, %d invalid\n",
                static_cast<int>(seed), e, model.field_count(), inv);
    EXPECT_LE(e, 0.025);
    sum += e;
    invalid += inv;
    fields += model.field_count();
    EXPECT_GE(model.field_count(), 15u);
    EXPECT_LE(model.field_count(), 100u);
    EXPECT_EQ(model.fields_refused(), 0u);
  }
  const double e = sum / 3.0;
  std::printf("cross mean nMSE %.4f, mean fields %.1f\n", e, static_cast<double>(fields) / 3.0);
  EXPECT_LE(e, 0.02);
  EXPECT_EQ(invalid, 0);
}

TEST(Lwpr, LearnsCrossFunctionWithDefaults) {
  CrossData d;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(300)));
  Lwpr model;
  ASSERT_EQ(model.init(LwprConfig{}, arena, 300), Status::Ok);
  train(model, d, 20);
  const double e = nmse(model, d);
  std::printf("cross (defaults): nMSE %.4f with %zu fields\n", e, model.field_count());
  EXPECT_LE(e, 0.08);  // the reference library reaches 0.061 with its defaults
}

TEST(Lwpr, UntrainedModelHasNoValidAnswer) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(4)));
  Lwpr model;
  const double x[2] = {0.0, 0.0};
  EXPECT_FALSE(model.predict(x).valid);  // before init
  ASSERT_EQ(model.init(LwprConfig{}, arena, 4), Status::Ok);
  EXPECT_FALSE(model.predict(x).valid);
  ASSERT_EQ(model.update(x, 1.0), Status::Ok);
  EXPECT_FALSE(model.predict(x).valid);  // one sample: the field is not trustworthy yet
}

TEST(Lwpr, RefusesToExtrapolate) {
  CrossData d;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(200)));
  Lwpr model;
  ASSERT_EQ(model.init(cross_config(), arena, 200), Status::Ok);
  train(model, d, 5);
  const double inside[2] = {0.1, -0.2};
  EXPECT_TRUE(model.predict(inside).valid);
  const double far_points[4][2] = {{3.0, 0.0}, {0.0, -3.0}, {2.5, 2.5}, {-10.0, 4.0}};
  for (const auto& p : far_points) {
    const LwprPrediction r = model.predict(p);
    EXPECT_FALSE(r.valid) << p[0] << "," << p[1] << " value " << r.value;
    EXPECT_LT(r.max_w, model.config().predict_cutoff + 1e-12);
  }
  // Confidence grows towards the edge of the data.
  const double edge[2] = {1.15, 0.0};
  const LwprPrediction c_in = model.predict(inside);
  const LwprPrediction c_edge = model.predict(edge);
  if (c_edge.valid) {
    EXPECT_GT(c_edge.confidence, c_in.confidence);
  }
}

// Data varying along x0 only, x1 held near 0 (a traverse that never rolled): without the guard a
// field answers far along x1 (its receptive field there stays init_D wide, its local model
// extrapolates); with it, only within the inputs' spread plus the margin.
TEST(Lwpr, SupportGuardSilencesFieldsOutsideTheirData) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(50)));
  LwprConfig c;
  c.n_in = 2;
  c.norm_in[0] = c.norm_in[1] = 10.0;
  c.init_d = 25.0;
  c.predict_cutoff = 0.01;
  Lwpr model;
  ASSERT_EQ(model.init(c, arena, 50), Status::Ok);
  cross::Rng rng(5);
  for (int i = 0; i < 3000; ++i) {
    const double x[2] = {rng.uniform(0.0, 10.0), rng.uniform(-0.5, 0.5)};
    ASSERT_EQ(model.update(x, 2.0 * x[0] + 3.0 * x[1]), Status::Ok);
  }
  const double inside[2] = {5.0, 0.2};
  const double off_axis[2] = {5.0, 5.0};  // 10 sigma of x1's spread away, within the field width
  ASSERT_TRUE(model.predict(inside).valid);
  ASSERT_TRUE(model.predict(off_axis).valid) << "the unguarded model should still answer here";
  const double margin[2] = {1.0, 1.0};
  model.set_support_guard(2.5, margin);
  const LwprPrediction in = model.predict(inside);
  ASSERT_TRUE(in.valid);
  EXPECT_NEAR(in.value, 2.0 * 5.0 + 3.0 * 0.2, 0.5);
  const double near_edge[2] = {5.0, 1.2};  // within 2.5 sigma (~0.7) + 1.0 margin
  EXPECT_TRUE(model.predict(near_edge).valid);
  EXPECT_FALSE(model.predict(off_axis).valid);
  model.set_support_guard(0.0, nullptr);  // off again
  EXPECT_TRUE(model.predict(off_axis).valid);
}

// A straight drive up a gentle slope, as the demo's minute on sandy-slope teaches the soil model:
// 20 examples in one field, pitch rising 0 -> 1.5 deg, roll nearly constant, every cell paired
// twice (the same slopes up to 0.001 deg: the first two examples the field regresses on), slip
// 3 % + 0.5 %/deg of pitch with 2 % noise, independent of roll. The first projection's early
// coefficient is the secant slope between two near-identical inputs (noise / 0.001 deg), its
// residual poisons the second projection's statistics for good, and the answer off the data line
// (or along it) is tens to a thousand percent. Returns the worst of |answer at roll -/+2 deg -
// answer on the line| and |answer on the line - truth|, pitch 0..3 deg, in percent.
double collinear_drive_worst_pct(double ridge, std::uint64_t seed) {
  InitArena arena;
  if (!arena.reserve(Lwpr::storage_bytes(20))) return 1e9;
  LwprConfig c;  // SlipRegressor's scaling: degrees / 10, percent / 10
  c.n_in = 2;
  c.norm_in[0] = c.norm_in[1] = 10.0;
  c.norm_out = 10.0;
  c.predict_cutoff = 0.01;
  c.ridge = ridge;
  Lwpr model;
  if (!ok(model.init(c, arena, 20))) return 1e9;
  cross::Rng rng(seed);
  for (int i = 0; i < 20; ++i) {
    const double pitch = 0.15 * ((i + 1) / 2) + 1e-3 * rng.normal();
    const double roll = 0.5 + (i % 2 ? 0.1 : 1e-3) * rng.normal();
    const double x[2] = {pitch, roll};
    if (!ok(model.update(x, 3.0 + 0.5 * pitch + 2.0 * rng.normal()))) return 1e9;
  }
  double worst = 0.0;
  for (double pitch = 0.0; pitch <= 3.01; pitch += 1.0) {
    const double on[2] = {pitch, 0.5}, left[2] = {pitch, -1.5}, right[2] = {pitch, 2.5};
    const LwprPrediction p0 = model.predict(on), p1 = model.predict(left), p2 = model.predict(right);
    if (!p0.valid || !p1.valid || !p2.valid) return 1e9;
    worst = std::fmax(worst, std::fmax(std::fabs(p1.value - p0.value), std::fabs(p2.value - p0.value)));
    worst = std::fmax(worst, std::fabs(p0.value - (3.0 + 0.5 * pitch)));
  }
  return worst;
}

TEST(Lwpr, RidgeKeepsNearCollinearProjectionsFromExtrapolating) {
  constexpr double kSlipRidge = 9e-4;  // SlipRegressorConfig::default_lwpr()
  int blown_without = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    if (collinear_drive_worst_pct(0.0, seed) > 10.0) ++blown_without;
    EXPECT_LT(collinear_drive_worst_pct(kSlipRidge, seed), 8.0) << "seed " << seed;
  }
  EXPECT_GE(blown_without, 15) << "the drive no longer shows the instability the ridge is for";
}

TEST(Lwpr, LearnsALinearFunctionIn1D) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(50)));
  LwprConfig c;
  c.n_in = 1;
  Lwpr model;
  ASSERT_EQ(model.init(c, arena, 50), Status::Ok);
  cross::Rng rng(3);
  for (int i = 0; i < 5000; ++i) {
    const double x = rng.uniform(-1.0, 1.0);
    ASSERT_EQ(model.update(&x, 2.0 * x - 0.5), Status::Ok);
  }
  double x = -0.9;
  for (int i = 0; i < 19; ++i, x += 0.1) {  // -0.9 .. 0.9 in 0.1 steps
    const LwprPrediction p = model.predict(&x);
    ASSERT_TRUE(p.valid);
    EXPECT_NEAR(p.value, 2.0 * x - 0.5, 0.02) << x;
  }
}

TEST(Lwpr, FullCapacityIsReportedAndLearningContinues) {
  CrossData d;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(6)));
  Lwpr model;
  ASSERT_EQ(model.init(cross_config(), arena, 6), Status::Ok);
  train(model, d, 2);
  EXPECT_TRUE(model.full());
  EXPECT_EQ(model.field_count(), 6u);
  EXPECT_GT(model.fields_refused(), 0u);
  const std::uint64_t before = model.updates();
  const double x[2] = {d.xtr[0], d.xtr[1]};
  EXPECT_EQ(model.update(x, d.ytr[0]), Status::Ok);
  EXPECT_EQ(model.updates(), before + 1);
  EXPECT_EQ(model.field_count(), 6u);
}

TEST(Lwpr, BadInputIsRefusedAndCounted) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(4)));
  Lwpr model;
  const double x[2] = {0.0, 0.0};
  EXPECT_EQ(model.update(x, 1.0), Status::NotInitialized);
  LwprConfig bad;
  bad.n_in = 5;
  EXPECT_EQ(model.init(bad, arena, 4), Status::InvalidArgument);
  bad = LwprConfig{};
  bad.w_gen = 0.0;
  EXPECT_EQ(model.init(bad, arena, 4), Status::InvalidArgument);
  ASSERT_EQ(model.init(LwprConfig{}, arena, 4), Status::Ok);
  const double nan_x[2] = {std::nan(""), 0.0};
  EXPECT_EQ(model.update(nan_x, 1.0), Status::BadData);
  EXPECT_EQ(model.update(x, INFINITY), Status::BadData);
  EXPECT_EQ(model.update(x, 1.0, 0.0), Status::BadData);
  EXPECT_EQ(model.bad_samples(), 3u);
  EXPECT_EQ(model.field_count(), 0u);
  EXPECT_FALSE(model.predict(nan_x).valid);
}

TEST(Lwpr, SerialisationRoundTripsAndRejectsDamage) {
  CrossData d;
  InitArena arena;
  ASSERT_TRUE(arena.reserve(2 * Lwpr::storage_bytes(200) + Lwpr::storage_bytes(2)));
  Lwpr a, b;
  ASSERT_EQ(a.init(cross_config(), arena, 200), Status::Ok);
  ASSERT_EQ(b.init(LwprConfig{}, arena, 200), Status::Ok);
  train(a, d, 3);
  std::vector<std::uint8_t> buf(Lwpr::serialized_bytes(a.field_count()));
  ByteWriter w(buf.data(), buf.size());
  a.serialize(w);
  ASSERT_FALSE(w.overflow());
  ByteReader r(buf.data(), w.size());
  ASSERT_EQ(b.deserialize(r), Status::Ok);
  EXPECT_EQ(r.remaining(), 0u);
  ASSERT_EQ(b.field_count(), a.field_count());
  for (int k = 0; k < kTest; k += 37) {
    const LwprPrediction pa = a.predict(&d.xte[2 * k]);
    const LwprPrediction pb = b.predict(&d.xte[2 * k]);
    EXPECT_EQ(pa.valid, pb.valid);
    EXPECT_EQ(pa.value, pb.value);  // bit-identical
    EXPECT_EQ(pa.confidence, pb.confidence);
  }
  // Truncated record.
  ByteReader shortr(buf.data(), w.size() - 3);
  EXPECT_EQ(b.deserialize(shortr), Status::BadData);
  EXPECT_EQ(b.field_count(), 0u);
  // Too many fields for the destination.
  Lwpr small;
  ASSERT_EQ(small.init(LwprConfig{}, arena, 2), Status::Ok);
  ByteReader r2(buf.data(), w.size());
  EXPECT_EQ(small.deserialize(r2), Status::CapacityExceeded);
}

TEST(LwprNoHeap, UpdateAndPredictMakeNoAllocationAfterInit) {
  ASSERT_TRUE(heap::counting_works());
  CrossData d;  // test data allocated before counting
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Lwpr::storage_bytes(200)));
  Lwpr model;
  ASSERT_EQ(model.init(cross_config(), arena, 200), Status::Ok);
  arena.seal();
  double sum = 0.0;
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int e = 0; e < 2; ++e) {
      for (int i = 0; i < kTrain; ++i) {
        if (!ok(model.update(&d.xtr[2 * i], d.ytr[i]))) sum += 1e9;
      }
    }
    for (int k = 0; k < kTest; ++k) sum += model.predict(&d.xte[2 * k]).value;
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(model.field_count(), 5u);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace slipnav
