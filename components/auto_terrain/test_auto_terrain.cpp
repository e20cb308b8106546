// AutoTerrainModel / AutoSlipModel: file round trip and refusals, vision posterior, slip curves,
// no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "components/auto_terrain/AutoTerrain.hpp"
#include "components/terrain/test/TerrainTestModel.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav::auto_terrain {
namespace {

// Two components in 2-D (identity projection of a 4-bin histogram's first two bins), unit
// covariances at (-2, 0) and (2, 0); slip 5 % flat vs 5 + 3·pitch/10 + 40·s((pitch-10)/3).
std::unique_ptr<AutoTerrainModel> two_components() {
  auto m = std::make_unique<AutoTerrainModel>();
  m->components = 2;
  m->dims = 2;
  m->feature_length = 4;
  m->histogram_dims = 2;
  m->colour_dims = 0;
  m->projection[0 * 4 + 0] = 1.0;
  m->projection[1 * 4 + 1] = 1.0;
  for (int r = 0; r < 2; ++r) m->scale[r] = 1.0;
  for (int j = 0; j < 2; ++j) {
    AutoComponent& c = m->c[j];
    c.log_weight = std::log(0.5);
    c.mean[0] = j == 0 ? -2.0 : 2.0;
    c.chol[0] = c.chol[3] = 1.0;
    c.sigma_pct = 1.0 + j;
    c.theta[0] = 5.0;
    if (j == 1) {
      c.theta[1] = 3.0;
      c.theta[3] = 40.0;
    }
    c.pitch_lo_deg = -10.0;
    c.pitch_hi_deg = 20.0;
  }
  return m;
}

std::vector<std::uint8_t> encode(const AutoTerrainModel& m) {
  std::vector<std::uint8_t> bytes(auto_model_bytes(m));
  EXPECT_EQ(encode_auto_model(m, bytes.data(), bytes.size()), bytes.size());
  return bytes;
}

TEST(AutoTerrainModel, RoundTripIsExactAndPosteriorFollowsTheGaussians) {
  const auto m = two_components();
  const std::vector<std::uint8_t> bytes = encode(*m);
  auto back = std::make_unique<AutoTerrainModel>();
  char why[160] = {};
  ASSERT_EQ(decode_auto_model(bytes.data(), bytes.size(), *back, why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(encode(*back), bytes);
  const float h_left[4] = {-1.5f, 0.2f, 0, 0}, h_mid[4] = {0, 0, 0, 0};
  const double colour[3] = {0, 0, 0};
  double x[kMaxAutoDims];
  ClassDistribution d;
  project_features(*back, h_left, colour, x);
  ASSERT_TRUE(vision_posterior(*back, x, d));
  EXPECT_EQ(d.best, 0);
  // Equal weights, equal covariances: the posterior is the logistic of the discriminant 4·x.
  EXPECT_NEAR(d.p[0], 1.0 / (1.0 + std::exp(4.0 * -1.5)), 1e-6) << d.p[0];
  project_features(*back, h_mid, colour, x);
  ASSERT_TRUE(vision_posterior(*back, x, d));
  EXPECT_NEAR(d.p[0], 0.5, 1e-6);
  x[1] = NAN;
  EXPECT_FALSE(vision_posterior(*back, x, d));
}

TEST(AutoTerrainModel, RefusesDamagedFiles) {
  const auto m = two_components();
  std::vector<std::uint8_t> bytes = encode(*m);
  auto back = std::make_unique<AutoTerrainModel>();
  char why[160] = {};
  std::vector<std::uint8_t> bad = bytes;
  bad[bad.size() / 2] ^= 0x10;
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::ChecksumMismatch);
  EXPECT_NE(std::string(why).find("checksum mismatch"), std::string::npos) << why;
  EXPECT_EQ(decode_auto_model(bytes.data(), bytes.size() - 1, *back, why, sizeof why), Status::BadData);
  EXPECT_NE(std::string(why).find("truncated"), std::string::npos) << why;
  bad = bytes;
  bad[4] = 3;
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::VersionMismatch);
  bad = bytes;
  bad[4] = 2;  // a Gaussian payload read as the factor-analyser layout: its sizes do not fit
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData);
  bad = bytes;
  bad[0] = 'X';
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData);
  // A NaN slip coefficient or a zero covariance factor written by a broken trainer is refused.
  auto nan_model = two_components();
  nan_model->c[1].theta[2] = NAN;
  bad = encode(*nan_model);
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData);
  EXPECT_EQ(back->components, 0);
  auto singular = two_components();
  singular->c[0].chol[3] = 0.0;
  bad = encode(*singular);
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData);
  // Sizes the flight side cannot hold are not encoded at all.
  auto big = two_components();
  big->components = kMaxAutoComponents + 1;
  std::vector<std::uint8_t> out(1 << 20);
  EXPECT_EQ(encode_auto_model(*big, out.data(), out.size()), 0u);
}

// Version 2: two factor analysers (q = 2) over a 2-value feature vector + mean colour (D = 5).
std::unique_ptr<AutoTerrainModel> two_factors() {
  auto m = std::make_unique<AutoTerrainModel>();
  m->kind = kAutoFactor;
  m->components = 2;
  m->feature_length = 2;
  m->colour_dims = 3;
  m->dims = 5;
  m->latent_dims = 2;
  for (int r = 0; r < 5; ++r) {
    m->input_offset[r] = 0.1 * r;
    m->input_scale[r] = 2.0 - 0.2 * r;
  }
  for (int j = 0; j < 2; ++j) {
    FactorComponent& f = m->f[j];
    m->c[j].log_weight = std::log(j == 0 ? 0.3 : 0.7);
    m->c[j].sigma_pct = 2.0;
    m->c[j].theta[0] = 4.0 + j;
    m->c[j].pitch_lo_deg = -10.0;
    m->c[j].pitch_hi_deg = 20.0;
    for (int r = 0; r < 5; ++r) {
      f.mean[r] = (j == 0 ? -0.5 : 0.8) + 0.1 * r;
      f.psi[r] = 0.3 + 0.2 * r + 0.1 * j;
      f.loadings[r * 2 + 0] = 0.5 * std::sin(1.0 + r + j);
      f.loadings[r * 2 + 1] = 0.4 * std::cos(2.0 * r - j);
    }
  }
  return m;
}

// log N(x; μ, W Wᵀ + Ψ) the long way: the full 5 x 5 covariance and its Cholesky factor.
double full_log_density(const FactorComponent& f, const double* x) {
  double s[25], l[25] = {};
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b) {
      s[a * 5 + b] = f.loadings[a * 2] * f.loadings[b * 2] + f.loadings[a * 2 + 1] * f.loadings[b * 2 + 1] + (a == b ? f.psi[a] : 0.0);
    }
  }
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b <= a; ++b) {
      double v = s[a * 5 + b];
      for (int k = 0; k < b; ++k) v -= l[a * 5 + k] * l[b * 5 + k];
      l[a * 5 + b] = a == b ? std::sqrt(v) : v / l[b * 5 + b];
    }
  }
  double u[5], maha = 0, log_det = 0;
  for (int a = 0; a < 5; ++a) {
    double v = x[a] - f.mean[a];
    for (int k = 0; k < a; ++k) v -= l[a * 5 + k] * u[k];
    u[a] = v / l[a * 5 + a];
    maha += u[a] * u[a];
    log_det += std::log(l[a * 5 + a]);
  }
  return -0.5 * (5 * std::log(2.0 * 3.14159265358979323846) + maha) - log_det;
}

TEST(AutoTerrainModel, FactorModelRoundTripsAndItsDensityIsTheFullCovariances) {
  const auto m = two_factors();
  const std::vector<std::uint8_t> bytes = encode(*m);
  EXPECT_EQ(bytes[4], kAutoModelVersionFactor);
  auto back = std::make_unique<AutoTerrainModel>();
  char why[160] = {};
  ASSERT_EQ(decode_auto_model(bytes.data(), bytes.size(), *back, why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(back->kind, kAutoFactor);
  EXPECT_EQ(encode(*back), bytes);
  const float h[2] = {0.7f, -0.2f};
  const double colour[3] = {0.2, 0.4, 0.6};
  double x[kMaxAutoInputDims];
  project_features(*back, h, colour, x);
  EXPECT_NEAR(x[1], (2.0 - 0.2) * (-0.2f - 0.1), 1e-6);
  EXPECT_NEAR(x[4], (2.0 - 0.8) * (0.6 - 0.4), 1e-12);
  double lp[2];
  for (int j = 0; j < 2; ++j) {
    lp[j] = full_log_density(back->f[j], x);
    EXPECT_NEAR(component_log_density(*back, j, x), lp[j], 1e-9);
  }
  ClassDistribution d;
  ASSERT_TRUE(vision_posterior(*back, x, d));
  const double p0 = 0.3 * std::exp(lp[0]) / (0.3 * std::exp(lp[0]) + 0.7 * std::exp(lp[1]));
  EXPECT_NEAR(d.p[0], p0, 1e-6);
  AutoSlipModel slip(*back);
  double s = 0, sigma = 0;
  ASSERT_TRUE(slip.predict(1, SlipAxis::X, 0.0, 0.0, s, sigma));
  EXPECT_NEAR(s, 5.0, 1e-12);
}

TEST(AutoTerrainModel, FactorModelRefusesNonPositiveNoiseAndBadSizes) {
  auto back = std::make_unique<AutoTerrainModel>();
  char why[160] = {};
  for (double psi : {0.0, -0.5, static_cast<double>(NAN)}) {
    auto m = two_factors();
    m->f[1].psi[3] = psi;
    const std::vector<std::uint8_t> bad = encode(*m);
    EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData) << psi;
    EXPECT_NE(std::string(why).find("psi"), std::string::npos) << why;
    EXPECT_EQ(back->components, 0);
  }
  auto nan_w = two_factors();
  nan_w->f[0].loadings[3] = NAN;
  std::vector<std::uint8_t> bad = encode(*nan_w);
  EXPECT_EQ(decode_auto_model(bad.data(), bad.size(), *back, why, sizeof why), Status::BadData);
  std::vector<std::uint8_t> out(1 << 20);
  auto big = two_factors();
  big->latent_dims = kMaxLatentDims + 1;
  EXPECT_EQ(encode_auto_model(*big, out.data(), out.size()), 0u);
  big = two_factors();
  big->dims = 6;  // not L + colour
  EXPECT_EQ(encode_auto_model(*big, out.data(), out.size()), 0u);
  const std::vector<std::uint8_t> bytes = encode(*two_factors());
  EXPECT_EQ(decode_auto_model(bytes.data(), bytes.size() - 8, *back, why, sizeof why), Status::BadData);
}

TEST(AutoSlipModel, CurvesAreClampedToTheLearnedSlopesAndOnlyXIsAnswered) {
  const auto m = two_components();
  AutoSlipModel model(*m);
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  double s = 0, sigma = 0;
  ASSERT_TRUE(model.predict(0, SlipAxis::X, 12.0 * kRad, 0.0, s, sigma));
  EXPECT_NEAR(s, 5.0, 1e-9);
  EXPECT_EQ(sigma, 1.0);
  ASSERT_TRUE(model.predict(1, SlipAxis::X, 10.0 * kRad, 0.0, s, sigma));
  double b[kSlipBasis];
  slip_basis(10.0, b);
  EXPECT_NEAR(s, 5.0 + 3.0 * 1.0 + 40.0 * 0.5, 1e-9);
  double at_edge = 0, beyond = 0;
  ASSERT_TRUE(model.predict(1, SlipAxis::X, 20.0 * kRad, 0.0, at_edge, sigma));
  ASSERT_TRUE(model.predict(1, SlipAxis::X, 22.5 * kRad, 0.0, beyond, sigma));
  EXPECT_EQ(at_edge, beyond);  // held at the edge of the learned range within the margin ...
  EXPECT_FALSE(model.predict(1, SlipAxis::X, 23.5 * kRad, 0.0, beyond, sigma));  // ... no answer beyond it
  EXPECT_FALSE(model.predict(1, SlipAxis::X, -13.5 * kRad, 0.0, beyond, sigma));
  EXPECT_FALSE(model.predict(1, SlipAxis::Yaw, 0.0, 0.0, s, sigma));
  EXPECT_FALSE(model.predict(2, SlipAxis::X, 0.0, 0.0, s, sigma));
  EXPECT_FALSE(model.predict(0, SlipAxis::X, NAN, 0.0, s, sigma));
  TrainingExample e;
  EXPECT_EQ(model.learn(e), Status::Unsupported);
}

TEST(AutoTerrainNoHeap, DecodeProjectPosteriorAndSlipAllocateNothing) {
  ASSERT_TRUE(heap::counting_works());
  const auto m = two_components();
  const std::vector<std::uint8_t> bytes = encode(*m);
  auto back = std::make_unique<AutoTerrainModel>();
  AutoSlipModel model(*back);
  std::uint8_t pixels[8 * 8 * 3];
  for (std::size_t i = 0; i < sizeof pixels; ++i) pixels[i] = static_cast<std::uint8_t>(i * 7);
  const ConstImageU8 patch(pixels, 8, 8, 24, 3);
  std::uint64_t allocations = 0;
  double sum = 0;
  {
    heap::ScopedCount count;
    if (decode_auto_model(bytes.data(), bytes.size(), *back, nullptr, 0) != Status::Ok) sum += 1e9;
    for (int i = 0; i < 100; ++i) {
      const float h[4] = {static_cast<float>(i % 7) - 3.0f, 0.5f, 0, 0};
      double colour[3], x[kMaxAutoDims], s = 0, sigma = 0;
      patch_mean_colour(patch, colour);
      project_features(*back, h, colour, x);
      ClassDistribution d;
      if (!vision_posterior(*back, x, d)) sum += 1e9;
      if (model.predict(d.best, SlipAxis::X, 0.1, 0.0, s, sigma)) sum += s + colour[0];
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(sum, 0.0);
  EXPECT_LT(sum, 1e9);
}

TEST(AutoTerrainNoHeap, FactorModelDecodeProjectPosteriorAllocateNothing) {
  ASSERT_TRUE(heap::counting_works());
  const std::vector<std::uint8_t> bytes = encode(*two_factors());
  auto back = std::make_unique<AutoTerrainModel>();
  std::uint64_t allocations = 0;
  double sum = 0;
  {
    heap::ScopedCount count;
    if (decode_auto_model(bytes.data(), bytes.size(), *back, nullptr, 0) != Status::Ok) sum += 1e9;
    for (int i = 0; i < 100; ++i) {
      const float h[2] = {static_cast<float>(i % 5) - 2.0f, 0.5f};
      const double colour[3] = {0.1, 0.2, 0.01 * i};
      double x[kMaxAutoInputDims];
      project_features(*back, h, colour, x);
      ClassDistribution d;
      if (!vision_posterior(*back, x, d)) sum += 1e9;
      sum += d.p[0];
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(sum, 0.0);
  EXPECT_LT(sum, 1e9);
}

// The flight classifier over a real (synthetic) texton classifier: a 1-D model whose projection is
// the difference of the mean feature vectors of "smooth" (class 0) and "speckle" (class 1) patches,
// centred and scaled so the two means land at x = -1 and +1; components N(-1, 0.5²), N(+1, 0.5²).
struct ClassifierRig {
  terrain::SyntheticModel texton;
  InitArena arena;
  terrain::TerrainClassifier features;
  std::unique_ptr<AutoTerrainModel> model = std::make_unique<AutoTerrainModel>();

  ClassifierRig() {
    terrain::TerrainCapacities caps;
    caps.max_patch_width = 48;
    caps.max_patch_height = 48;
    EXPECT_TRUE(arena.reserve(terrain::TerrainClassifier::arena_bytes(caps, texton.meta)));
    EXPECT_EQ(features.init(arena, caps, texton.bytes.data(), texton.bytes.size()), Status::Ok);
    const int L = features.meta().feature_length;
    std::vector<double> mean[2] = {std::vector<double>(static_cast<std::size_t>(L), 0.0),
                                   std::vector<double>(static_cast<std::size_t>(L), 0.0)};
    for (int cls = 0; cls < 2; ++cls) {
      for (int i = 0; i < 6; ++i) {
        const auto p = terrain::make_patch(cls, 32, 32, 500 + 10 * i + cls);
        ClassDistribution d;
        EXPECT_EQ(features.classify(terrain::view(p, 32, 32), 1.5f, d), Status::Ok);
        for (int k = 0; k < L; ++k) mean[cls][static_cast<std::size_t>(k)] += features.last_features()[k] / 6.0;
      }
    }
    double norm2 = 0;
    for (int k = 0; k < L; ++k) {
      const double v = mean[1][static_cast<std::size_t>(k)] - mean[0][static_cast<std::size_t>(k)];
      model->projection[k] = v;
      model->feature_mean[k] = 0.5 * (mean[0][static_cast<std::size_t>(k)] + mean[1][static_cast<std::size_t>(k)]);
      norm2 += v * v;
    }
    model->components = 2;
    model->dims = 1;
    model->feature_length = L;
    model->histogram_dims = 1;
    model->colour_dims = 0;
    model->scale[0] = 2.0 / norm2;
    for (int j = 0; j < 2; ++j) {
      model->c[j].log_weight = std::log(0.5);
      model->c[j].mean[0] = j == 0 ? -1.0 : 1.0;
      model->c[j].chol[0] = 0.5;
      model->c[j].theta[0] = 3.0 + 10.0 * j;
      model->c[j].pitch_lo_deg = -10;
      model->c[j].pitch_hi_deg = 20;
    }
  }
};

TEST(AutoTerrainClassifier, AnswersThePosteriorOfTheModelOverTheTextonFeatures) {
  ClassifierRig rig;
  AutoTerrainClassifier auto_cls(rig.features, *rig.model);
  ASSERT_EQ(auto_cls.check(), Status::Ok);
  EXPECT_EQ(auto_cls.class_count(), 2);
  EXPECT_STREQ(auto_cls.class_name(1), "speckle");  // the terrain.model's names (learn-auto: auto-0 ..)
  EXPECT_STREQ(auto_cls.class_name(5), "auto");     // beyond them
  int right = 0;
  for (int i = 0; i < 20; ++i) {
    const int cls = i % 2;
    const auto p = terrain::make_patch(cls, 32, 32, 7000 + i);
    ClassDistribution d;
    ASSERT_EQ(auto_cls.classify(terrain::view(p, 32, 32), 2.0f, d), Status::Ok);
    EXPECT_EQ(d.class_count, 2);
    EXPECT_NEAR(d.p[0] + d.p[1], 1.0, 1e-5);
    right += d.best == cls ? 1 : 0;
  }
  EXPECT_GE(right, 18) << "held-out patches put in their own component";
  EXPECT_EQ(auto_cls.rejected(), 0u);
}

TEST(AutoTerrainClassifier, RefusesMismatchedModelsAndCountsRejectedPatches) {
  ClassifierRig rig;
  terrain::TerrainClassifier uninitialised;
  EXPECT_EQ(AutoTerrainClassifier(uninitialised, *rig.model).check(), Status::NotInitialized);
  auto empty = std::make_unique<AutoTerrainModel>();
  EXPECT_EQ(AutoTerrainClassifier(rig.features, *empty).check(), Status::NotInitialized);
  rig.model->feature_length += 1;  // a model trained over another dictionary
  EXPECT_EQ(AutoTerrainClassifier(rig.features, *rig.model).check(), Status::InvalidArgument);
  rig.model->feature_length -= 1;
  AutoTerrainClassifier auto_cls(rig.features, *rig.model);
  ASSERT_EQ(auto_cls.check(), Status::Ok);
  // A patch larger than the classifier's capacity: its status is passed on, counted, nothing answered.
  const auto big = terrain::make_patch(0, 64, 64, 3);
  ClassDistribution d;
  d.best = 1;
  EXPECT_NE(auto_cls.classify(terrain::view(big, 64, 64), 2.0f, d), Status::Ok);
  EXPECT_EQ(auto_cls.rejected(), 1u);
  EXPECT_EQ(d.class_count, 0);
  // A model whose projection yields no finite x: BadData, counted, never a NaN distribution.
  rig.model->scale[0] = NAN;
  const auto p = terrain::make_patch(1, 32, 32, 11);
  EXPECT_EQ(auto_cls.classify(terrain::view(p, 32, 32), 2.0f, d), Status::BadData);
  EXPECT_EQ(auto_cls.rejected(), 2u);
  EXPECT_EQ(d.class_count, 0);
}

TEST(AutoTerrainModel, LoadReadsAGoodFileAndRefusesMissingOversizedAndDamagedOnes) {
  const std::vector<std::uint8_t> bytes = encode(*two_components());
  const std::string dir = ::testing::TempDir();
  const auto write = [&](const std::string& name, const std::vector<std::uint8_t>& b) {
    std::string path = dir + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    EXPECT_NE(f, nullptr);
    if (f != nullptr) {
      EXPECT_EQ(std::fwrite(b.data(), 1, b.size(), f), b.size());
      EXPECT_EQ(std::fclose(f), 0);
    }
    return path;
  };
  std::vector<std::uint8_t> buf(bytes.size());
  auto m = std::make_unique<AutoTerrainModel>();
  char why[160] = {};
  const std::string good = write("auto_good.model", bytes);
  ASSERT_EQ(load_auto_model(good.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(m->components, 2);
  EXPECT_EQ(encode(*m), bytes);
  EXPECT_EQ(load_auto_model((dir + "/no_such.model").c_str(), buf.data(), buf.size(), *m, why, sizeof why),
            Status::IoError);
  EXPECT_NE(std::string(why).find("cannot open"), std::string::npos) << why;
  EXPECT_EQ(m->components, 0);  // a refusal leaves no model behind
  EXPECT_EQ(load_auto_model(nullptr, buf.data(), buf.size(), *m, why, sizeof why), Status::IoError);
  // One byte more than the buffer holds: refused, not decoded from its first part.
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  const std::string too_long = write("auto_long.model", longer);
  EXPECT_EQ(load_auto_model(too_long.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::CapacityExceeded);
  EXPECT_NE(std::string(why).find("larger than"), std::string::npos) << why;
  ASSERT_EQ(load_auto_model(good.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::Ok) << why;
  std::vector<std::uint8_t> damaged = bytes;
  damaged[damaged.size() - 3] ^= 0x01;
  const std::string bad = write("auto_bad.model", damaged);
  EXPECT_EQ(load_auto_model(bad.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::ChecksumMismatch);
  EXPECT_EQ(m->components, 0);
  const std::string cut = write("auto_cut.model", std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10));
  ASSERT_EQ(load_auto_model(good.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(load_auto_model(cut.c_str(), buf.data(), buf.size(), *m, why, sizeof why), Status::BadData);
  EXPECT_EQ(m->components, 0);
}

TEST(AutoTerrainNoHeap, ClassifierAllocatesNothing) {
  ASSERT_TRUE(heap::counting_works());
  ClassifierRig rig;
  AutoTerrainClassifier auto_cls(rig.features, *rig.model);
  ASSERT_EQ(auto_cls.check(), Status::Ok);
  const auto p = terrain::make_patch(1, 32, 32, 99);
  std::uint64_t allocations = 0;
  int ok = 0;
  {
    heap::ScopedCount count;
    for (int i = 0; i < 20; ++i) {
      ClassDistribution d;
      ok += auto_cls.classify(terrain::view(p, 32, 32), 2.0f, d) == Status::Ok ? 1 : 0;
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ok, 20);
}

}  // namespace
}  // namespace slipnav::auto_terrain
