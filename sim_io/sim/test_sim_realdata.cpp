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
#include "sim_io/sim/Texture.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/core.hpp>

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
// Mean absolute difference of the first left images of two streams (grey levels).
double left_image_difference(const std::string& a, const std::string& b) {
  const cv::Mat ia = cv::imread(a + "/images/left/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat ib = cv::imread(b + "/images/left/000000.png", cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(ia.empty());
  EXPECT_EQ(ia.size(), ib.size());
  if (ia.empty() || ia.size() != ib.size() || ia.type() != ib.type()) return 0.0;
  cv::Mat d;
  cv::absdiff(ia, ib, d);
  return cv::mean(d)[0];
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
  // The imagery really changed: the same traverse rendered with procedural textures differs.
  const std::string procedural = run("mars-yard", "", "procedural-mars");
  EXPECT_GT(left_image_difference(out, procedural), 5.0) << "grey levels, photo vs procedural rendering";
}

TEST(SimulatorRealTextures, GroundSurfacePhotosTextureTheLagrClasses) {
  const std::string dir = data_dir() + "/ground_surfaces/train";
  if (!is_dir(dir + "/grass")) SLIPNAV_DATA_ABSENT() << "ground_surfaces data not found at " << dir;
  const std::string out = run("lagr-offroad", dir, "ground");
  for (const char* c : {"soil", "gravel", "asphalt", "grass"}) {
    EXPECT_EQ(texture_of(out + "/truth/classes.csv", c).rfind("photo:", 0), 0u) << c;
  }
  // Each tile is made from its photograph: the tile's mean colour is the photo's (its centre
  // square, the part used), channel by channel.
  std::uint64_t seed = 7;
  for (const char* c : {"gravel", "asphalt", "grass"}) {
    sim::ClassTexture t;
    std::string why;
    ASSERT_TRUE(sim::make_photo_texture(dir, c, seed++, t, &why)) << c << ": " << why;
    ASSERT_EQ(t.source.rfind("photo:", 0), 0u) << t.source;
    const cv::Mat photo = cv::imread(t.source.substr(6), cv::IMREAD_COLOR);
    ASSERT_FALSE(photo.empty()) << t.source;
    const int side = std::min(photo.cols, photo.rows);
    const cv::Scalar want = cv::mean(photo(cv::Rect((photo.cols - side) / 2, (photo.rows - side) / 2, side, side)));
    const sim::MipLevel& l0 = t.levels.front();
    const cv::Mat tile(l0.size, l0.size, CV_8UC3, const_cast<std::uint8_t*>(l0.bgr.data()));
    const cv::Scalar got = cv::mean(tile);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], want[ch], 2.0) << c << " channel " << ch << " of " << t.source;
  }
  const std::string procedural = run("lagr-offroad", "", "procedural-lagr");
  EXPECT_GT(left_image_difference(out, procedural), 5.0) << "grey levels, photo vs procedural rendering";
}
