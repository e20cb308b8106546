// setup::load_flight_terrain: the flight topology's terrain model is a plain texton model or a
// cascade, told by the file's magic; a damaged file of either kind is refused naming why.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "components/terrain/test/TerrainTestModel.hpp"
#include "sim_io/flight_setup/FlightSetup.hpp"

namespace slipnav::terrain {
namespace {

std::string write_temp(const std::vector<std::uint8_t>& bytes, const char* name) {
  const std::string path = ::testing::TempDir() + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  EXPECT_NE(f, nullptr);
  if (f != nullptr) {
    EXPECT_EQ(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
    std::fclose(f);
  }
  return path;
}

TEST(FlightSetup, LoadsATextonModelOrACascade) {
  SyntheticCascade sc(0.3f, 0.2f, 0.1f);
  const std::string plain_path = write_temp(sc.texton.bytes, "slipnav_plain.model");
  const std::string cascade_path = write_temp(sc.bytes, "slipnav_cascade.model");
  std::string why;
  setup::FlightTerrain plain;
  ASSERT_TRUE(setup::load_flight_terrain(plain_path, plain, why)) << why;
  EXPECT_FALSE(plain.is_cascade);
  EXPECT_EQ(&plain.flown(), static_cast<PatchClassifier*>(&plain.plain));
  auto cascade = std::make_unique<setup::FlightTerrain>();
  ASSERT_TRUE(setup::load_flight_terrain(cascade_path, *cascade, why)) << why;
  EXPECT_TRUE(cascade->is_cascade);
  EXPECT_STREQ(cascade->kind(), "cascade");
  EXPECT_EQ(&cascade->flown(), static_cast<PatchClassifier*>(&cascade->cascade));
  EXPECT_STREQ(cascade->texton().class_name(2), "stripes");
  const auto p = make_patch(1, 20, 20, 42);
  ClassDistribution d;
  ASSERT_EQ(cascade->flown().classify(view(p, 20, 20), 2.0f, d), Status::Ok);
  EXPECT_TRUE(d.valid());
  EXPECT_GT(cascade->flown().last_cost_units(), 0u);  // the index charges what it reports
  EXPECT_GT(cascade->flown().min_cost_units(400), 0u);
  EXPECT_EQ(plain.flown().min_cost_units(400), 0u);   // not reported: the index's own estimate
  // A damaged cascade is refused, naming the cascade.
  std::vector<std::uint8_t> bad = sc.bytes;
  bad[bad.size() / 3] ^= 0x10;
  const std::string bad_path = write_temp(bad, "slipnav_bad_cascade.model");
  auto refused = std::make_unique<setup::FlightTerrain>();
  EXPECT_FALSE(setup::load_flight_terrain(bad_path, *refused, why));
  EXPECT_NE(why.find("cascade"), std::string::npos) << why;
  std::remove(plain_path.c_str());
  std::remove(cascade_path.c_str());
  std::remove(bad_path.c_str());
}

}  // namespace
}  // namespace slipnav::terrain
