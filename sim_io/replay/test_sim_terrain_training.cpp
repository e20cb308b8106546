// The cascade's validation split must not depend on where a stream lies on disk (a clean clone at
// another path once trained different thresholds and failed CI).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "sim_io/replay/SimTerrainTraining.hpp"
#include "sim_io/sim/Simulator.hpp"

namespace slipnav::replay {
namespace {

TEST(StreamSplitId, ScenarioAndSeedWhenTheStreamHasThem) {
  stream::StreamMeta m;
  m.scenario = "mars-yard";
  m.seed = 7;
  EXPECT_EQ(stream_split_id(m, "/abs/path/a"), "mars-yard/seed7");
  EXPECT_EQ(stream_split_id(m, "rel/b"), "mars-yard/seed7");
}

TEST(StreamSplitId, FolderNameOtherwise) {
  const stream::StreamMeta m;
  EXPECT_EQ(stream_split_id(m, "/data/rover/sol12/"), "sol12");
  EXPECT_EQ(stream_split_id(m, "sol12"), "sol12");
  EXPECT_EQ(stream_split_id(m, "./x//"), "x");
}

std::vector<std::string> groups_of(const std::string& dir) {
  std::vector<std::string> names;
  std::vector<terrain_tools::TrainPatch> patches;
  SimPatchOptions opt;
  opt.image_stride = 4;
  std::string err;
  EXPECT_TRUE(collect_sim_patches(dir, opt, names, patches, &err)) << err;
  std::vector<std::string> g;
  for (const auto& p : patches) g.push_back(p.group);
  return g;
}

TEST(SimTerrainTraining, SameGroupsWhereverTheStreamLies) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("slipnav_split_" + std::to_string(::getpid()));
  const fs::path a = root / "a" / "stream", b = root / "elsewhere" / "deeper" / "copy";
  fs::create_directories(a);
  sim::SimConfig cfg;
  cfg.duration_s = 6;
  cfg.out_dir = a.string();
  sim::SimResult res;
  ASSERT_TRUE(sim::simulate(cfg, res)) << res.error;
  fs::create_directories(b.parent_path());
  fs::copy(a, b, fs::copy_options::recursive);
  const std::vector<std::string> ga = groups_of(a.string()), gb = groups_of(b.string());
  ASSERT_FALSE(ga.empty());
  EXPECT_EQ(ga, gb);
  EXPECT_EQ(ga.front().rfind("mars-yard/seed1#", 0), 0u) << ga.front();
  fs::remove_all(root);
}

}  // namespace
}  // namespace slipnav::replay
