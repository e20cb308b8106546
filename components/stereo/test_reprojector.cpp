// Reprojector: a flat ground seen by a down-tilted camera comes back on z = 0 when level, and on
// the slope plane z = x tan(theta) when the gravity direction says the rover is pitched.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/stereo/Reprojector.hpp"

namespace slipnav {
namespace {

constexpr int kW = 160, kH = 120;
constexpr double kFx = 200, kCx = 80, kCy = 60, kB = 0.2, kHeight = 1.0, kTilt = 20.0 * M_PI / 180.0;

Pose3 camera_pose() {
  Eigen::Matrix3d base;
  base << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: camera x -> -y, camera y -> -z, camera z -> x
  Pose3 p;
  p.q = Eigen::Quaterniond(Eigen::AngleAxisd(kTilt, Eigen::Vector3d::UnitY()).toRotationMatrix() * base);
  p.t = Eigen::Vector3d(0.3, 0.05, kHeight);
  return p;
}

// Disparity of the rover-frame ground plane z = 0.
std::vector<float> ground_disparity() {
  const Pose3 pose = camera_pose();
  std::vector<float> d(kW * kH, -1.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d ray((u - kCx) / kFx, (v - kCy) / kFx, 1.0);
      const double rz = (pose.q * ray).z();
      if (rz >= -1e-3) continue;  // sky
      const double depth = -kHeight / rz;
      const int i = v * kW + u;
      if (depth < 40) d[static_cast<std::size_t>(i)] = static_cast<float>(kFx * kB / depth);
    }
  return d;
}

struct Fixture {
  InitArena arena;
  Reprojector rep;
  std::vector<float> disp = ground_disparity();
  ImageF32 img{disp.data(), kW, kH, kW};
  explicit Fixture(ReprojectConfig c = ReprojectConfig{}) {
    EXPECT_TRUE(arena.reserve(c.capacity * sizeof(StereoPoint) + 128));
    EXPECT_EQ(rep.init(arena, c), Status::Ok);
    PinholeCamera cam{kFx, kFx, kCx, kCy, kW, kH};
    EXPECT_EQ(rep.set_geometry(cam, kB, camera_pose()), Status::Ok);
  }
};

TEST(Reprojector, LevelGroundComesBackFlat) {
  Fixture f;
  const double down[3] = {0, 0, -9.81};
  ASSERT_EQ(f.rep.begin_frame(down), Status::Ok);
  ASSERT_EQ(f.rep.reproject_rows(f.img, 0, 50), Status::Ok);
  ASSERT_EQ(f.rep.reproject_rows(f.img, 50, kH), Status::Ok);
  ASSERT_GT(f.rep.size(), 1000u);
  double max_z = 0, min_x = 1e9;
  for (std::size_t i = 0; i < f.rep.size(); ++i) {
    const StereoPoint& p = f.rep.points()[i];
    max_z = std::max(max_z, std::fabs(static_cast<double>(p.z_m)));
    min_x = std::min(min_x, static_cast<double>(p.x_m));
    EXPECT_EQ(p.u % 2, 0);
    EXPECT_EQ(p.v % 2, 0);
    // Range is the distance from the camera centre.
    const Eigen::Vector3d c = camera_pose().t;
    const double r = (Eigen::Vector3d(p.x_m, p.y_m, p.z_m) - c).norm();
    EXPECT_NEAR(p.range_m, r, 1e-3 * r + 1e-3);
  }
  EXPECT_LT(max_z, 1e-3);
  EXPECT_GT(min_x, 0.3);  // all in front of the camera
  // The image centre column looks straight ahead: y is about the camera's lateral offset.
  for (std::size_t i = 0; i < f.rep.size(); ++i) {
    const StereoPoint& p = f.rep.points()[i];
    if (p.u == 80) {
      EXPECT_NEAR(p.y_m, 0.05, 1e-3);
    }
  }
}

TEST(Reprojector, PitchedRoverSeesTheSlopeLevelled) {
  Fixture f;
  const double theta = 10.0 * M_PI / 180.0;  // nose up on a 10 degree slope
  const double g[3] = {-std::sin(theta), 0, -std::cos(theta)};
  ASSERT_EQ(f.rep.begin_frame(g), Status::Ok);
  ASSERT_EQ(f.rep.reproject_rows(f.img, 0, kH), Status::Ok);
  ASSERT_GT(f.rep.size(), 1000u);
  for (std::size_t i = 0; i < f.rep.size(); ++i) {
    const StereoPoint& p = f.rep.points()[i];
    ASSERT_NEAR(p.z_m, p.x_m * std::tan(theta), 2e-3 * (1 + std::fabs(p.x_m))) << i;
  }
  // Rolled left side up (right side down): the ground rises to the left (+y).
  const double phi = 5.0 * M_PI / 180.0;
  const double g2[3] = {0, -std::sin(phi), -std::cos(phi)};
  ASSERT_EQ(f.rep.begin_frame(g2), Status::Ok);
  ASSERT_EQ(f.rep.reproject_rows(f.img, 0, kH), Status::Ok);
  for (std::size_t i = 0; i < f.rep.size(); ++i) {
    const StereoPoint& p = f.rep.points()[i];
    ASSERT_NEAR(p.z_m, p.y_m * std::tan(phi), 2e-3 * (1 + std::fabs(p.y_m))) << i;
  }
}

TEST(Reprojector, CapacityStrideAndBadInput) {
  ReprojectConfig c;
  c.capacity = 100;
  c.stride = 4;
  Fixture f(c);
  const double down[3] = {0, 0, -1};
  ASSERT_EQ(f.rep.begin_frame(down), Status::Ok);
  ASSERT_EQ(f.rep.reproject_rows(f.img, 0, kH), Status::Ok);
  EXPECT_EQ(f.rep.size(), 100u);
  EXPECT_GT(f.rep.dropped(), 0u);
  for (std::size_t i = 0; i < f.rep.size(); ++i) EXPECT_EQ(f.rep.points()[i].u % 4, 0);
  const double zero[3] = {0, 0, 0};
  const double nan[3] = {NAN, 0, -1};
  EXPECT_EQ(f.rep.begin_frame(zero), Status::BadData);
  EXPECT_EQ(f.rep.begin_frame(nan), Status::BadData);
  ImageF32 wrong{f.disp.data(), 80, kH, 80};
  EXPECT_EQ(f.rep.reproject_rows(wrong, 0, kH), Status::InvalidArgument);
  EXPECT_EQ(f.rep.reproject_rows(f.img, 10, 5), Status::InvalidArgument);
  EXPECT_EQ(f.rep.rejected_calls(), 4u);
  PinholeCamera bad{0, 0, 0, 0, kW, kH};
  EXPECT_EQ(f.rep.set_geometry(bad, kB, camera_pose()), Status::InvalidArgument);
}

}  // namespace
}  // namespace slipnav
