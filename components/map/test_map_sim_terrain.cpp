// Slope error per range band against the simulator's terrain (sim_io/sim): the map is fed points
// sampled from the scenario's height field with a stereo-like error model (error along the
// viewing ray, sigma = 0.009 r^2 m: f = 230 px, baseline 0.12 m, 0.25 px disparity noise; point
// density falling as 1/r^2), then its slopes are scored (1) against the same plane fit of the
// truth heights (estimation error only) and (2) against the truth gradient over the
// neighbourhood's scale (central differences over +-0.6 m). Label integration (links a ground lib).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "components/map/ElevationMap.hpp"
#include "components/map/SlopeScoring.hpp"
#include "components/map/test/TestHarness.hpp"
#include "sim_io/sim/Terrain.hpp"

namespace slipnav {
namespace {

struct Gauss {
  std::uint64_t s;
  double uniform() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(s >> 11) + 0.5) / 9007199254740992.0;
  }
  double normal() {
    const double u = uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
};

std::vector<MapPoint> stereo_like_points(const sim::Terrain& t, double rx, double ry, double mast_m, Gauss& g) {
  std::vector<MapPoint> pts;
  // 30 x 30 cell centres r - 5.8 .. r + 5.8 (integer counters, coordinates accumulated as before).
  double cy = ry - 6.0 + 0.2;
  for (int iy = 0; iy < 30; ++iy, cy += 0.4) {
    double cx = rx - 6.0 + 0.2;
    for (int ix = 0; ix < 30; ++ix, cx += 0.4) {
      const double r = std::hypot(cx - rx, cy - ry);
      if (r < 0.8) continue;  // under the mast: not seen
      const int n = static_cast<int>(std::fmin(60.0, std::fmax(3.0, 150.0 / (r * r))));
      for (int k = 0; k < n; ++k) {
        const double x = cx + 0.4 * (g.uniform() - 0.5), y = cy + 0.4 * (g.uniform() - 0.5);
        const Eigen::Vector3d p(x, y, t.height_at(x, y));
        const Eigen::Vector3d cam(rx, ry, t.height_at(rx, ry) + mast_m);
        const Eigen::Vector3d ray = p - cam;
        const double range = ray.norm();
        const Eigen::Vector3d q = p + ray / range * (0.009 * range * range * g.normal());
        pts.push_back({static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())});
      }
    }
  }
  return pts;
}

void score_scenario(const char* name, double max_band0_deg, double max_far_deg) {
  sim::Scenario sc;
  ASSERT_TRUE(sim::make_scenario(name, 3, sc));
  const sim::Terrain& t = sc.terrain;
  testing_support::InitHarness h(1 << 20);
  ElevationMap map;
  ASSERT_EQ(h.init(map), Status::Ok);
  const double rx = sc.start_x, ry = sc.start_y;
  map.recentre(rx, ry);
  Gauss g{42};
  for (int frame = 0; frame < 3; ++frame) {  // three frames fused
    const auto pts = stereo_like_points(t, rx, ry, 1.5, g);
    ASSERT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(rx, ry, t.height_at(rx, ry) + 1.5)), Status::Ok);
  }
  WorkBudget unlimited(0);
  ASSERT_TRUE(map.update_slopes(unlimited));
  TruthHeightGrid grid;
  grid.z = t.height.data();
  grid.width = t.nx;
  grid.height = t.ny;
  grid.origin_x_m = t.origin_x + 0.5 * t.res_m;
  grid.origin_y_m = t.origin_y + 0.5 * t.res_m;
  grid.resolution_m = t.res_m;
  const SlopeScore est = score_slopes(map, grid, rx, ry, sc.start_yaw, true);
  auto fn = [](const void* user, double x, double y, double& gx, double& gy) {
    const auto* terrain = static_cast<const sim::Terrain*>(user);
    if (!terrain->inside(x, y)) return false;
    terrain->gradient(x, y, 0.6, gx, gy);
    return true;
  };
  const SlopeScore grad = score_slopes_gradients(map, fn, &t, rx, ry, sc.start_yaw, true);
  std::printf("%s: slope error (deg, rms pitch / roll; non-obstacle known cells / cells)\n", name);
  const char* bands[kRangeBands] = {"<2 m", "2-3 m", "3-4 m", "4-5 m", ">=5 m"};
  for (int b = 0; b < kRangeBands; ++b) {
    std::printf("  %-6s vs truth plane fit %5.2f / %5.2f   vs truth gradient %5.2f / %5.2f   (%u / %u)\n", bands[b],
                est.band[b].rms_pitch_deg, est.band[b].rms_roll_deg, grad.band[b].rms_pitch_deg,
                grad.band[b].rms_roll_deg, est.band[b].known, est.band[b].cells);
  }
  std::printf("  all    vs truth plane fit %5.2f / %5.2f   vs truth gradient %5.2f / %5.2f   (%u / %u)\n",
              est.all.rms_pitch_deg, est.all.rms_roll_deg, grad.all.rms_pitch_deg, grad.all.rms_roll_deg,
              est.all.known, est.all.cells);
  EXPECT_GT(est.all.known, est.all.cells * 8 / 10);
  EXPECT_LT(est.band[0].rms_pitch_deg, max_band0_deg);
  EXPECT_LT(est.band[0].rms_roll_deg, max_band0_deg);
  EXPECT_LT(est.band[4].rms_pitch_deg, max_far_deg);
  EXPECT_LT(est.band[4].rms_roll_deg, max_far_deg);
  // Errors grow with range (stereo noise grows as r^2).
  EXPECT_LT(est.band[0].rms_pitch_deg, est.band[4].rms_pitch_deg);
}

TEST(MapSimTerrain, SandySlopeSlopeErrorPerRangeBand) { score_scenario("sandy-slope", 1.0, 4.0); }
TEST(MapSimTerrain, MarsYardSlopeErrorPerRangeBand) { score_scenario("mars-yard", 1.0, 4.0); }

}  // namespace
}  // namespace slipnav
