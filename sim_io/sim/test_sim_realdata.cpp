// --textures with real photographs (AI4Mars Navcam crops, ground-surface photos): skipped cleanly
// when ../shared/data is absent.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "platform/testing/RealData.hpp"
#include "sim_io/sim/Simulator.hpp"

using namespace slipnav;

namespace {
// Removes this process's temporary stream directories when the tests end.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string cmd = "rm -rf /tmp/slipnav_test_simreal_" + std::to_string(::getpid()) + "_*";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cleanup failed: %s\n", cmd.c_str());
  }
};
const ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);
}  // namespace

namespace {
std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? env : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}
bool is_dir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
std::string texture_of(const std::string& classes_csv, const std::string& name) {
  std::ifstream in(classes_csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("," + name + ",") == line.find(',') && line.rfind("id,", 0) != 0) return line.substr(line.rfind(',') + 1);
  }
  return "";
}
std::string run(const std::string& scenario, const std::string& textures, const std::string& tag) {
  sim::SimConfig c;
  c.scenario = scenario;
  c.seed = 1;
  c.duration_s = 0.5;
  c.textures_dir = textures;
  c.out_dir = "/tmp/slipnav_test_simreal_" + std::to_string(::getpid()) + "_" + tag;
  sim::SimResult r;
  EXPECT_TRUE(sim::simulate(c, r)) << r.error;
  EXPECT_EQ(r.images, 2u);
  return c.out_dir;
}
}  // namespace

TEST(SimulatorRealTextures, Ai4MarsCropsTextureTheMarsClasses) {
  const std::string dir = data_dir() + "/ai4mars/train";
  if (!is_dir(dir + "/masks")) SLIPNAV_DATA_ABSENT() << "AI4Mars data not found at " << dir << " (set SLIPNAV_DATA_DIR)";
  const std::string out = run("mars-yard", dir, "ai4mars");
  for (const char* c : {"soil", "sand", "bedrock", "rocks"}) {
    EXPECT_EQ(texture_of(out + "/truth/classes.csv", c).rfind("ai4mars:", 0), 0u) << c;
  }
  EXPECT_EQ(texture_of(out + "/truth/classes.csv", "gravel"), "procedural");  // no AI4Mars label
}

TEST(SimulatorRealTextures, GroundSurfacePhotosTextureTheLagrClasses) {
  const std::string dir = data_dir() + "/ground_surfaces/train";
  if (!is_dir(dir + "/grass")) SLIPNAV_DATA_ABSENT() << "ground_surfaces data not found at " << dir;
  const std::string out = run("lagr-offroad", dir, "ground");
  for (const char* c : {"soil", "gravel", "asphalt", "grass"}) {
    EXPECT_EQ(texture_of(out + "/truth/classes.csv", c).rfind("photo:", 0), 0u) << c;
  }
}
