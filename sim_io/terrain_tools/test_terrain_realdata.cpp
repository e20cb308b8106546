// Real-data floors of the terrain classifier (label realdata): AI4Mars Navcam patches split by site
// (train on some sites, score on sites never seen) and Earth ground-surface photos split by file.
// Skips cleanly when ../shared/data is absent.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>

#include "platform/testing/RealData.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::terrain_tools {
namespace {

std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(SLIPNAV_DEFAULT_DATA_DIR);
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

struct Scores {
  double accuracy = 0.0;
  double balanced = 0.0;
  std::int64_t patches = 0;
};

Scores train_and_score(const std::vector<TrainPatch>& train, const std::vector<TrainPatch>& test, TrainConfig cfg) {
  for (int b = 1; b < kRangeBands; ++b) cfg.band_enabled[b] = false;  // native resolution only
  std::string err;
  const auto model = train_from_patches(train, cfg, &err);
  EXPECT_FALSE(model.empty()) << err;
  GroundClassifier gc;
  EXPECT_TRUE(gc.load(model, &err)) << err;
  EvalResult r;
  EXPECT_TRUE(evaluate(gc.classifier, test, 0, r, &err)) << err;
  return {r.accuracy, r.balanced_accuracy, r.patches};
}

TEST(TerrainRealData, Ai4MarsHeldOutSites) {
  const std::string dir = data_dir() + "/ai4mars/train";
  if (!exists(dir + "/images")) SLIPNAV_DATA_ABSENT() << "AI4Mars data not found at " << dir << " (set SLIPNAV_DATA_DIR)";
  std::vector<MaskClass> map;
  ASSERT_TRUE(parse_class_map("0:soil,1:bedrock,2:sand", map, nullptr));
  SplitConfig tr{Split::Train, 0.2, 0};
  SplitConfig te{Split::Test, 0.2, 0};
  std::vector<TrainPatch> train, test;
  std::string err;
  LoadStats st_tr, st_te;
  ASSERT_TRUE(load_mask_patches(dir, map, 32, 32, tr, 0, train, &st_tr, &err)) << err;
  ASSERT_TRUE(load_mask_patches(dir, map, 32, 32, te, 0, test, &st_te, &err)) << err;
  ASSERT_GT(st_te.groups, 5);
  ASSERT_GT(test.size(), 1000u);
  TrainConfig cfg;
  cfg.class_names = {"soil", "bedrock", "sand"};
  ASSERT_TRUE(preset_features("best", false, cfg.features));
  const Scores best = train_and_score(train, test, cfg);
  TrainConfig thesis = cfg;
  ASSERT_TRUE(preset_features("textbook", false, thesis.features));
  const Scores textbook = train_and_score(train, test, thesis);
  std::printf("AI4Mars held-out sites (%d train sites, %d test sites, %lld test patches):\n"
              "  ours     accuracy %.1f%% balanced %.1f%%\n  textbook accuracy %.1f%% balanced %.1f%%\n",
              st_tr.groups, st_te.groups, static_cast<long long>(best.patches), 100 * best.accuracy,
              100 * best.balanced, 100 * textbook.accuracy, 100 * textbook.balanced);
  EXPECT_GE(best.accuracy, 0.80);
  EXPECT_GE(best.balanced, 0.78);
  EXPECT_GE(best.accuracy, textbook.accuracy);
}

TEST(TerrainRealData, EarthGroundSurfacesHeldOutFiles) {
  const std::string dir = data_dir() + "/ground_surfaces/train";
  if (!exists(dir)) SLIPNAV_DATA_ABSENT() << "ground_surfaces data not found at " << dir << " (set SLIPNAV_DATA_DIR)";
  std::vector<std::string> names;
  std::vector<TrainPatch> train, test;
  std::string err;
  ASSERT_TRUE(load_folder_patches(dir, names, 32, SplitConfig{Split::Train, 0.25, 0}, train, nullptr, &err)) << err;
  ASSERT_TRUE(load_folder_patches(dir, names, 32, SplitConfig{Split::Test, 0.25, 0}, test, nullptr, &err)) << err;
  ASSERT_EQ(names.size(), 5u);
  ASSERT_GT(test.size(), 300u);
  TrainConfig cfg;
  cfg.class_names = names;
  ASSERT_TRUE(preset_features("best", true, cfg.features));
  const Scores best = train_and_score(train, test, cfg);
  TrainConfig thesis = cfg;
  ASSERT_TRUE(preset_features("textbook", true, thesis.features));
  const Scores textbook = train_and_score(train, test, thesis);
  std::printf("Earth held-out files (%lld test patches):\n  ours     accuracy %.1f%% balanced %.1f%%\n"
              "  textbook accuracy %.1f%% balanced %.1f%%\n",
              static_cast<long long>(best.patches), 100 * best.accuracy, 100 * best.balanced, 100 * textbook.accuracy,
              100 * textbook.balanced);
  EXPECT_GE(best.accuracy, 0.93);
  EXPECT_GE(best.accuracy, textbook.accuracy);
}

}  // namespace
}  // namespace slipnav::terrain_tools
