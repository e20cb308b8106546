// Unit tests of the terrain ground tools: k-means, training from patches (deterministic, usable by
// the onboard classifier), far-band emulation, site split, class maps and metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <opencv2/core.hpp>

#include "sim_io/terrain_tools/TerrainCascadeTraining.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::terrain_tools {
namespace {

cv::Mat texture(int cls, int size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m(size, size, CV_8UC1);
  const int base = rng.uniform(50, 180);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      int v = base;
      if (cls == 0) v += (x + y) / 4 + rng.uniform(-2, 3);
      if (cls == 1) v += rng.uniform(-50, 51);
      if (cls == 2) v += ((x / 3) % 2 ? 35 : -35) + rng.uniform(-4, 5);
      m.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return m;
}

std::vector<TrainPatch> textures(int per_class, std::uint64_t seed) {
  std::vector<TrainPatch> v;
  for (int i = 0; i < per_class; ++i) {
    for (int c = 0; c < 3; ++c) {
      TrainPatch p;
      p.image = texture(c, 32, seed + 13 * i + c);
      p.class_id = c;
      v.push_back(p);
    }
  }
  return v;
}

TrainConfig small_config() {
  TrainConfig cfg;
  cfg.class_names = {"smooth", "speckle", "stripes"};
  cfg.textons_per_class = 6;
  cfg.kmeans_samples_per_class = 2000;
  cfg.kmeans_iterations = 10;
  cfg.features.lbp = 1;
  cfg.features.grad = 1;
  return cfg;
}

TEST(TerrainKmeans, DeterministicAndFindsSeparatedClusters) {
  std::vector<float> pts;
  cv::RNG rng(3);
  const float centres[3][2] = {{0, 0}, {100, 0}, {0, 100}};
  for (int i = 0; i < 300; ++i) {
    pts.push_back(centres[i % 3][0] + static_cast<float>(rng.gaussian(2.0)));
    pts.push_back(centres[i % 3][1] + static_cast<float>(rng.gaussian(2.0)));
  }
  double inertia = 0.0;
  const auto a = kmeans(pts, 2, 3, 20, 7, &inertia);
  const auto b = kmeans(pts, 2, 3, 20, 7, nullptr);
  EXPECT_EQ(a, b);
  for (const auto& c : centres) {
    double best = 1e9;
    for (int k = 0; k < 3; ++k) best = std::min(best, static_cast<double>(std::hypot(a[2 * k] - c[0], a[2 * k + 1] - c[1])));
    EXPECT_LT(best, 1.5);
  }
  EXPECT_LT(inertia / 300.0, 2 * 4.0 * 1.5);  // about 2 sigma^2 per point
}

TEST(TerrainTraining, TrainsADeterministicModelTheClassifierLoads) {
  const auto train = textures(20, 1);
  TrainConfig cfg = small_config();
  std::string err;
  TrainReport rep;
  const auto model = train_from_patches(train, cfg, &err, &rep);
  ASSERT_FALSE(model.empty()) << err;
  EXPECT_EQ(train_from_patches(train, cfg, &err), model);  // bit-identical retraining
  EXPECT_EQ(rep.textons, 18);
  for (int b = 0; b < kRangeBands; ++b) EXPECT_EQ(rep.band_histograms[b], 60) << b;
  GroundClassifier gc;
  ASSERT_TRUE(gc.load(model, &err)) << err;
  EXPECT_EQ(gc.classifier.class_count(), 3);
  EXPECT_STREQ(gc.classifier.class_name(1), "speckle");
  const auto test = textures(10, 500);
  EvalResult r;
  ASSERT_TRUE(evaluate(gc.classifier, test, 0, r, &err)) << err;
  EXPECT_EQ(r.patches, 30);
  EXPECT_GE(r.accuracy, 0.9);
  // Far band: emulated patches classified by the band-4 database.
  std::vector<TrainPatch> far = test;
  for (auto& p : far) {
    p.image = emulate_range(p.image, 6.0f, cfg.focal_px, cfg.cell_m);
    p.range_m = 6.0f;
  }
  ASSERT_TRUE(evaluate(gc.classifier, far, -1, r, &err));
  EXPECT_GE(r.accuracy, 0.7);
  // Only band 0 enabled: the other bands are empty and fall back to it.
  cfg.band_enabled[1] = cfg.band_enabled[2] = cfg.band_enabled[3] = cfg.band_enabled[4] = false;
  const auto near_only = train_from_patches(train, cfg, &err, &rep);
  ASSERT_FALSE(near_only.empty());
  EXPECT_EQ(rep.band_histograms[0], 60);
  EXPECT_EQ(rep.band_histograms[3], 0);
  // Patches with a known range go to their band only.
  auto ranged = train;
  for (auto& p : ranged) p.range_m = 3.5f;
  cfg = small_config();
  ASSERT_FALSE(train_from_patches(ranged, cfg, &err, &rep).empty());
  EXPECT_EQ(rep.band_histograms[2], 60);
  EXPECT_EQ(rep.band_histograms[0], 0);
  // Errors: bad class id, missing class, colour features on gray patches.
  auto bad = train;
  bad[0].class_id = 5;
  EXPECT_TRUE(train_from_patches(bad, cfg, &err).empty());
  cfg.class_names.push_back("missing");
  EXPECT_TRUE(train_from_patches(train, cfg, &err).empty());
  EXPECT_NE(err.find("missing"), std::string::npos);
  cfg = small_config();
  cfg.features.channels = 3;
  EXPECT_TRUE(train_from_patches(train, cfg, &err).empty());
}

// Classes 0 and 1 as textures(); class 2 is class 1 (stripes) with its pixels shuffled: the same
// mean, spread and histogram, so only the cascade's texture stage (or the texton model) tells it.
std::vector<TrainPatch> same_histogram_textures(int per_class, std::uint64_t seed) {
  std::vector<TrainPatch> v;
  for (int i = 0; i < per_class; ++i) {
    for (int c = 0; c < 3; ++c) {
      TrainPatch p;
      p.image = texture(c == 0 ? 0 : 2, 32, seed + 13 * i + c);
      if (c == 2) {
        cv::RNG rng(seed + 7 * i);
        cv::Mat flat = p.image.reshape(1, 1);
        for (int k = flat.cols - 1; k > 0; --k) std::swap(flat.at<std::uint8_t>(0, k), flat.at<std::uint8_t>(0, rng.uniform(0, k + 1)));
      }
      p.class_id = c;
      p.group = "g" + std::to_string((i * 3 + c) % 12);
      v.push_back(p);
    }
  }
  return v;
}

TEST(TerrainCascadeTraining, ThresholdsMinimiseErrorWithinTheCostLimit) {
  std::vector<TrainPatch> train = same_histogram_textures(30, 11);
  TrainConfig cfg = small_config();
  for (int b = 1; b < kRangeBands; ++b) cfg.band_enabled[b] = false;
  CascadeTrainConfig cc;
  cc.softmax_iterations = 150;
  std::string err;
  CascadeTrainReport rep;
  const std::vector<std::uint8_t> a = train_cascade(train, cfg, cc, &err, &rep);
  ASSERT_FALSE(a.empty()) << err;
  EXPECT_EQ(train_cascade(train, cfg, cc, &err), a);  // deterministic
  EXPECT_GT(rep.validation_patches, 0);
  EXPECT_GT(rep.fit_patches, rep.validation_patches);
  EXPECT_LE(rep.cascade_cost, rep.cost_limit + 1e-9);  // default limit: 0.2 x the texton model's units
  EXPECT_NEAR(rep.cost_limit, 0.2 * rep.stage_cost[3], 1e-9);
  double exits = 0.0;
  for (double f : rep.exit_fraction) exits += f;
  EXPECT_NEAR(exits, 1.0, 1e-9);
  // The file the rover loads: its thresholds are the report's, and it classifies held-out textures.
  GroundCascade g;
  ASSERT_TRUE(g.load(a, &err)) << err;
  for (int s = 0; s < 3; ++s) EXPECT_EQ(g.classifier.meta().stages[s].threshold, rep.thresholds[s]);
  int right = 0, n = 0;
  for (const TrainPatch& p : same_histogram_textures(10, 999)) {
    ClassDistribution d;
    ASSERT_EQ(g.classifier.classify_band(mat_view(p.image), 0, d), Status::Ok);
    right += d.best == p.class_id ? 1 : 0;
    ++n;
  }
  EXPECT_GE(right, n * 9 / 10);
  // No limit to speak of: the error is at most the texton model's (thresholds 0 are on the grid).
  cc.cost_limit_units = 1e9;
  CascadeTrainReport loose;
  ASSERT_FALSE(train_cascade(train, cfg, cc, &err, &loose).empty()) << err;
  EXPECT_GE(loose.cascade_accuracy, loose.stage_accuracy[3] - 1e-12);
  // A limit only stage 0 fits: every validation patch leaves there.
  cc.cost_limit_units = rep.stage_cost[0] + 1e-3;
  CascadeTrainReport tight;
  ASSERT_FALSE(train_cascade(train, cfg, cc, &err, &tight).empty()) << err;
  EXPECT_NEAR(tight.exit_fraction[0], 1.0, 1e-12);
  EXPECT_LE(tight.cascade_cost, cc.cost_limit_units);
  EXPECT_LT(tight.cascade_accuracy, 0.85);         // stage 0 cannot tell shuffled from striped
  EXPECT_GT(rep.cascade_accuracy, tight.cascade_accuracy + 0.1);  // the default limit buys the texture stage
  EXPECT_GT(rep.exit_fraction[2] + rep.exit_fraction[3], 0.2);
}

TEST(TerrainTraining, EmulateRangeShrinksToTheFootprint) {
  const cv::Mat p = texture(1, 32, 9);
  // focal 400 px, cell 0.16 m: footprint 64 / r px.
  EXPECT_EQ(emulate_range(p, 1.5f, 400.0f, 0.16f).cols, 32);  // 42.7 px >= 32: unchanged
  EXPECT_EQ(emulate_range(p, 4.0f, 400.0f, 0.16f).cols, 16);
  EXPECT_EQ(emulate_range(p, 6.0f, 400.0f, 0.16f).cols, 11);
  EXPECT_EQ(emulate_range(p, 100.0f, 400.0f, 0.16f).cols, 5);  // never below the 5x5 neighbourhood
  // Down-sampling with blur reduces contrast of the speckle.
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(p, m0, s0);
  cv::meanStdDev(emulate_range(p, 6.0f, 400.0f, 0.16f), m1, s1);
  EXPECT_LT(s1[0], 0.7 * s0[0]);
  EXPECT_NEAR(m1[0], m0[0], 3.0);
}

TEST(TerrainData, SiteSplitAndClassMap) {
  EXPECT_EQ(msl_site("NLA_399014214EDR_F0030078NCAM00402M1.jpg"), "003");
  EXPECT_EQ(msl_site("NLB_1234_F0651174NCAM.jpg"), "065");
  EXPECT_EQ(msl_site("nosite.jpg"), "");
  SplitConfig train{Split::Train, 0.3, 5};
  SplitConfig test{Split::Test, 0.3, 5};
  int n_test = 0;
  for (int s = 0; s < 1000; ++s) {
    const std::string key = std::to_string(s);
    EXPECT_NE(in_split(key, train), in_split(key, test));  // every key in exactly one side
    EXPECT_EQ(in_split(key, test), in_split(key, test));
    n_test += in_split(key, test) ? 1 : 0;
  }
  EXPECT_NEAR(n_test, 300, 60);
  std::vector<MaskClass> map;
  std::string err;
  ASSERT_TRUE(parse_class_map("0:soil,1:bedrock,2:sand,3:big_rock", map, &err));
  ASSERT_EQ(map.size(), 4u);
  EXPECT_EQ(map[3].mask_value, 3);
  EXPECT_EQ(map[3].name, "big_rock");
  EXPECT_FALSE(parse_class_map("0soil", map, &err));
  EXPECT_FALSE(parse_class_map("x:soil", map, &err));
  EXPECT_FALSE(parse_class_map("300:soil", map, &err));
  EXPECT_FALSE(parse_class_map("", map, &err));
}

TEST(TerrainMetrics, AccuracyBalancedPrecisionRecall) {
  EvalResult r;
  r.classes = {"a", "b"};
  r.confusion = {{90, 10}, {5, 15}};
  finish_metrics(r);
  EXPECT_EQ(r.patches, 120);
  EXPECT_NEAR(r.accuracy, 105.0 / 120.0, 1e-12);
  EXPECT_NEAR(r.balanced_accuracy, (0.9 + 0.75) / 2.0, 1e-12);
  EXPECT_NEAR(r.precision[0], 90.0 / 95.0, 1e-12);
  EXPECT_NEAR(r.recall[1], 0.75, 1e-12);
}

}  // namespace
}  // namespace slipnav::terrain_tools
