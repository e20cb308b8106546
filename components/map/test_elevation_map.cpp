// ElevationMap: fusion statistics, ring scrolling, plane-fit slopes against analytic surfaces,
// unknown / obstacle flags, bad input, sliced slope updates, scoring against a truth field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "components/map/ElevationMap.hpp"
#include "components/map/SlopeScoring.hpp"
#include "components/map/test/TestHarness.hpp"

namespace slipnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Deterministic pseudo-random numbers in [-1, 1).
struct Lcg {
  std::uint32_t s = 12345u;
  double next() {
    s = s * 1664525u + 1013904223u;
    return static_cast<double>(s >> 8) / 8388608.0 - 1.0;
  }
};

// Points on z = f(x, y) over a square around (cx, cy), `per_cell` jittered points per 0.4 m cell.
std::vector<MapPoint> sample_surface(const std::function<double(double, double)>& f, double cx, double cy,
                                     double half, int per_side, double noise_m, Lcg& rng) {
  std::vector<MapPoint> pts;
  const double step = 0.4 / per_side;
  // Integer counters (cell centres c - half + (i + 0.5) * step < c + half: n = 2 * half / step,
  // half a step of margin); the coordinates are accumulated as before.
  const int n = static_cast<int>(std::lround(2.0 * half / step));
  double y = cy - half + step / 2;
  for (int iy = 0; iy < n; ++iy, y += step) {
    double x = cx - half + step / 2;
    for (int ix = 0; ix < n; ++ix, x += step) {
      const double jx = x + 0.3 * step * rng.next();
      const double jy = y + 0.3 * step * rng.next();
      pts.push_back({static_cast<float>(jx), static_cast<float>(jy),
                     static_cast<float>(f(jx, jy) + noise_m * rng.next())});
    }
  }
  return pts;
}

struct MapFixture {
  explicit MapFixture(const ElevationMapConfig& c = ElevationMapConfig{}) : map(c) {
    EXPECT_TRUE(h.ok);
    EXPECT_EQ(h.init(map), Status::Ok);
    h.seal();
  }
  void fill(const std::vector<MapPoint>& pts) {
    EXPECT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
    WorkBudget unlimited(0);
    EXPECT_TRUE(map.update_slopes(unlimited));
  }
  testing_support::InitHarness h{1 << 20};
  ElevationMap map;
};

TEST(ElevationMap, DefaultIs30By30AndFusesWelfordStatistics) {
  MapFixture f;
  EXPECT_EQ(f.map.cells_per_side(), 30);
  const float zs[] = {0.10f, 0.14f, 0.08f, 0.20f, 0.12f};
  std::vector<MapPoint> pts;
  for (float z : zs) pts.push_back({1.1f, -2.3f, z});
  EXPECT_EQ(f.map.insert(pts.data(), 3, Eigen::Vector3d(0, 0, 1)), Status::Ok);   // two frames
  EXPECT_EQ(f.map.insert(pts.data() + 3, 2, Eigen::Vector3d(0, 0, 1)), Status::Ok);
  const MapCell* c = f.map.cell_at(1.1, -2.3);
  ASSERT_NE(c, nullptr);
  double mean = 0;
  for (float z : zs) mean += z;
  mean /= 5;
  double var = 0;
  for (float z : zs) var += (z - mean) * (z - mean);
  var /= 4;
  EXPECT_EQ(c->count, 5u);
  EXPECT_NEAR(c->mean_z, mean, 1e-6);
  EXPECT_NEAR(c->variance(), var, 1e-6);
  EXPECT_FLOAT_EQ(c->min_z, 0.08f);
  EXPECT_FLOAT_EQ(c->max_z, 0.20f);
  EXPECT_NEAR(c->min_range_m, std::sqrt(1.1 * 1.1 + 2.3 * 2.3 + 0.8 * 0.8), 1e-3);
  // A neighbouring cell is untouched.
  EXPECT_EQ(f.map.cell_at(1.5, -2.3)->count, 0u);
  EXPECT_EQ(f.map.cell_at(7.0, 0.0), nullptr);  // outside the 12 m window centred on the origin
}

TEST(ElevationMap, FifteenDegreePlaneGivesPitchAlongFallLineAndRollAcross) {
  MapFixture f;
  Lcg rng;
  const double slope = std::tan(15 * kDeg);
  f.fill(sample_surface([&](double x, double) { return slope * x; }, 0, 0, 6.0, 4, 0.005, rng));
  int checked = 0;
  double y = -4.8;
  for (int iy = 0; iy < 13; ++iy, y += 0.8) {  // -4.8 .. 4.8 in 0.8 steps
    double x = -4.8;
    for (int ix = 0; ix < 13; ++ix, x += 0.8) {
      const SlopeSample s0 = f.map.slope_at(x, y, 0.0);
      ASSERT_TRUE(s0.known) << x << "," << y;
      EXPECT_FALSE(s0.obstacle);
      EXPECT_NEAR(s0.pitch_rad / kDeg, 15.0, 0.5);
      EXPECT_NEAR(s0.roll_rad / kDeg, 0.0, 0.5);
      const SlopeSample s90 = f.map.slope_at(x, y, kPi / 2);  // heading along +y: across the fall line
      EXPECT_NEAR(s90.pitch_rad / kDeg, 0.0, 0.5);
      EXPECT_NEAR(s90.roll_rad / kDeg, -15.0, 0.5);  // ground rises to the right (+x)
      const SlopeSample s180 = f.map.slope_at(x, y, kPi);  // downhill
      EXPECT_NEAR(s180.pitch_rad / kDeg, -15.0, 0.5);
      EXPECT_LT(s0.pitch_sigma_rad, 0.5 * kDeg);
      EXPECT_GT(s0.pitch_sigma_rad, 0.0);
      EXPECT_LT(s0.residual_m, 0.01);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 13 * 13);
}

TEST(ElevationMap, ObliqueFallLineAndFiveByFiveNeighbourhood) {
  ElevationMapConfig cfg;
  cfg.neighbourhood_radius = 2;
  cfg.min_cells_for_fit = 12;
  MapFixture f(cfg);
  Lcg rng;
  const double fall = 35 * kDeg, slope = std::tan(10 * kDeg);
  f.fill(sample_surface(
      [&](double x, double y) { return slope * (x * std::cos(fall) + y * std::sin(fall)) + 0.3; }, 0, 0, 6.0, 3,
      0.01, rng));
  const SlopeSample s = f.map.slope_at(1.0, -1.0, fall);
  ASSERT_TRUE(s.known);
  EXPECT_EQ(s.support_cells, 25);
  EXPECT_NEAR(s.pitch_rad / kDeg, 10.0, 0.5);
  EXPECT_NEAR(s.roll_rad / kDeg, 0.0, 0.5);
  const SlopeSample t = f.map.slope_at(1.0, -1.0, fall - kPi / 2);  // fall line to the left
  EXPECT_NEAR(t.pitch_rad / kDeg, 0.0, 0.5);
  EXPECT_NEAR(t.roll_rad / kDeg, 10.0, 0.5);
  // At the window's corner the neighbourhood is clipped to 9 cells (< 12): unknown; one cell in,
  // 16 cells support a correct fit.
  const SlopeSample corner = f.map.slope_at(-5.9, -5.9, fall);
  EXPECT_FALSE(corner.known);
  EXPECT_EQ(corner.support_cells, 9);
  const SlopeSample inner = f.map.slope_at(-5.5, -5.5, fall);
  ASSERT_TRUE(inner.known);
  EXPECT_EQ(inner.support_cells, 16);
  EXPECT_NEAR(inner.pitch_rad / kDeg, 10.0, 1.0);
}

TEST(ElevationMap, TooLittleSupportIsUnknownNeverGuessed) {
  MapFixture f;
  Lcg rng;
  // A single strip of cells (collinear support) and an isolated cell: no plane can be fitted.
  std::vector<MapPoint> pts;
  for (int i = 0; i < 10; ++i) {
    for (int k = 0; k < 5; ++k) pts.push_back({0.2f + 0.4f * i, 0.2f, 0.5f});
  }
  for (int k = 0; k < 5; ++k) pts.push_back({-3.0f, -3.0f, 0.1f});
  for (int k = 0; k < 2; ++k) pts.push_back({-4.0f, 3.0f, 0.1f});  // under min_points_per_cell
  f.fill(pts);
  const SlopeSample strip = f.map.slope_at(1.0, 0.2, 0.0);
  EXPECT_TRUE(strip.in_map);
  EXPECT_FALSE(strip.known);  // 3 cells, all in one row: min_cells_for_fit not met
  EXPECT_EQ(strip.support_cells, 3);
  EXPECT_FALSE(f.map.slope_at(-3.0, -3.0, 0.0).known);
  EXPECT_FALSE(f.map.slope_at(-4.0, 3.0, 0.0).known);
  EXPECT_FALSE(f.map.slope_at(2.0, 2.0, 0.0).known);  // never observed
  EXPECT_FALSE(f.map.slope_at(50.0, 2.0, 0.0).in_map);
}

TEST(ElevationMap, CollinearSupportIsRejectedEvenWithEnoughCells) {
  ElevationMapConfig cfg;
  cfg.neighbourhood_radius = 2;
  cfg.min_cells_for_fit = 5;
  MapFixture f(cfg);
  std::vector<MapPoint> pts;
  for (int i = -2; i <= 2; ++i) {
    for (int k = 0; k < 4; ++k) pts.push_back({0.2f + 0.4f * i, 0.2f, 0.1f * i});
  }
  f.fill(pts);
  const SlopeSample s = f.map.slope_at(0.2, 0.2, 0.0);
  EXPECT_EQ(s.support_cells, 5);
  EXPECT_FALSE(s.known);
}

TEST(ElevationMap, StepsAndRoughCellsAreFlaggedObstacles) {
  MapFixture f;
  Lcg rng;
  // Flat ground with a 0.5 m rock covering one cell.
  f.fill(sample_surface(
      [](double x, double y) { return (x > 2.0 && x < 2.4 && y > 0.0 && y < 0.4) ? 0.5 : 0.0; }, 0, 0, 6.0, 4,
      0.005, rng));
  const SlopeSample rock = f.map.slope_at(2.2, 0.2, 0.0);
  ASSERT_TRUE(rock.known);
  EXPECT_TRUE(rock.obstacle);
  const SlopeSample next = f.map.slope_at(2.6, 0.2, 0.0);  // plane fit over the rock: residual
  EXPECT_TRUE(next.obstacle);
  const SlopeSample away = f.map.slope_at(-2.0, -2.0, 0.0);
  ASSERT_TRUE(away.known);
  EXPECT_FALSE(away.obstacle);
  EXPECT_NEAR(away.pitch_rad, 0.0, 0.5 * kDeg);
  // A cell straddling a 0.3 m step edge (max - min within the cell).
  MapFixture g;
  g.fill(sample_surface([](double x, double) { return x > 1.0 ? 0.3 : 0.0; }, 0, 0, 6.0, 4, 0.0, rng));
  EXPECT_TRUE(g.map.slope_at(1.0, 0.0, 0.0).obstacle);
}

TEST(ElevationMap, RecentreScrollsWithoutMovingDataAndClearsOnlyLeavingCells) {
  MapFixture f;
  Lcg rng;
  f.fill(sample_surface([](double x, double y) { return 0.05 * x + 0.02 * y; }, 0, 0, 6.0, 2, 0.0, rng));
  const MapCell before = *f.map.cell_at(3.0, 1.0);
  const SlopeSample slope_before = f.map.slope_at(3.0, 1.0, 0.3);
  ASSERT_TRUE(slope_before.known);
  const std::uint64_t cleared0 = f.map.cells_cleared();
  f.map.recentre(0.85, 0.0);  // centre cell 2 columns to the right
  EXPECT_EQ(f.map.cells_cleared() - cleared0, 2u * 30u);  // two columns scrolled out
  const MapCell* after = f.map.cell_at(3.0, 1.0);
  ASSERT_NE(after, nullptr);
  EXPECT_EQ(after->count, before.count);
  EXPECT_DOUBLE_EQ(after->mean_z, before.mean_z);
  const SlopeSample slope_after = f.map.slope_at(3.0, 1.0, 0.3);
  EXPECT_TRUE(slope_after.known);
  EXPECT_DOUBLE_EQ(slope_after.pitch_rad, slope_before.pitch_rad);
  EXPECT_EQ(f.map.cell_at(-5.9, 0.0), nullptr);  // scrolled out
  const MapCell* entering = f.map.cell_at(6.5, 0.0);  // new column, reuses cleared storage
  ASSERT_NE(entering, nullptr);
  EXPECT_EQ(entering->count, 0u);
  EXPECT_FALSE(f.map.slope_at(6.5, 0.0, 0.0).known);
  // Border cells lost neighbours: they are refitted.
  EXPECT_GT(f.map.slopes_pending(), 0u);
  WorkBudget unlimited(0);
  EXPECT_TRUE(f.map.update_slopes(unlimited));
  EXPECT_EQ(f.map.slope_at(-5.0, 0.0, 0.0).support_cells, 6);  // left border column now
  // Moving far away clears everything; moving back does not resurrect data.
  f.map.recentre(100.0, -50.0);
  EXPECT_EQ(f.map.cell_at(100.0, -50.0)->count, 0u);
  f.map.recentre(0.0, 0.0);
  EXPECT_EQ(f.map.cell_at(3.0, 1.0)->count, 0u);
  // Negative coordinates index correctly (floor, not truncation).
  MapPoint p{-0.1f, -0.1f, 1.0f};
  EXPECT_EQ(f.map.insert(&p, 1, Eigen::Vector3d::Zero()), Status::Ok);
  EXPECT_EQ(f.map.cell_at(-0.2, -0.2)->count, 1u);
  EXPECT_EQ(f.map.cell_at(0.1, 0.1)->count, 0u);
}

TEST(ElevationMap, BadInputIsCountedAndReportedNotFused) {
  MapFixture f;
  std::vector<MapPoint> pts = {{0.1f, 0.1f, 0.0f}, {NAN, 0.1f, 0.0f}, {0.1f, INFINITY, 0.0f}, {50.f, 0.f, 0.f}};
  const std::uint64_t events0 = f.h.events.emitted();
  EXPECT_EQ(f.map.insert(pts.data(), pts.size(), Eigen::Vector3d::Zero()), Status::BadData);
  EXPECT_EQ(f.map.points_bad(), 2u);
  EXPECT_EQ(f.map.points_out_of_window(), 1u);
  EXPECT_EQ(f.map.points_fused(), 1u);
  EXPECT_GT(f.h.events.emitted(), events0);
  EXPECT_EQ(f.map.insert(nullptr, 3, Eigen::Vector3d::Zero()), Status::InvalidArgument);
  EXPECT_EQ(f.map.insert(pts.data(), 1, Eigen::Vector3d(NAN, 0, 0)), Status::BadData);
  EXPECT_FALSE(f.map.slope_at(0.1, 0.1, NAN).known);
  f.map.recentre(NAN, 0.0);  // ignored
  EXPECT_NE(f.map.cell_at(0.1, 0.1), nullptr);
}

TEST(ElevationMap, InvalidConfigurationFailsInit) {
  testing_support::InitHarness h(1 << 20);
  ElevationMapConfig bad;
  bad.cell_m = 0.0f;
  ElevationMap a(bad);
  EXPECT_EQ(h.init(a), Status::InvalidArgument);
  ElevationMapConfig big;
  big.size_m = 400.0f;
  ElevationMap b(big);
  EXPECT_EQ(h.init(b), Status::InvalidArgument);
  testing_support::InitHarness tiny(256);
  ElevationMap c;
  EXPECT_EQ(tiny.init(c), Status::CapacityExceeded);
}

TEST(ElevationMap, RangeFilterAndRoverFrameInsert) {
  ElevationMapConfig cfg;
  cfg.max_range_m = 3.0f;
  MapFixture f(cfg);
  Pose3 rover;
  rover.t = Eigen::Vector3d(1.0, 2.0, 0.0);
  rover.q = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  MapPoint pts[2] = {{1.0f, 0.0f, 0.2f}, {5.0f, 0.0f, 0.2f}};  // rover frame: 1 m and 5 m ahead
  EXPECT_EQ(f.map.insert(pts, 2, rover, rover.t), Status::Ok);
  EXPECT_EQ(f.map.points_out_of_range(), 1u);
  const MapCell* c = f.map.cell_at(1.0, 3.0);  // ahead of a rover heading +y
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->count, 1u);
  EXPECT_NEAR(c->mean_z, 0.2, 1e-6);
}

TEST(ElevationMap, SlicedSlopeUpdateResumesAndMatchesOneShot) {
  MapFixture sliced, whole;
  Lcg a, b;
  auto hill = [](double x, double y) { return 0.8 * std::exp(-((x - 1) * (x - 1) + y * y) / 4.0); };
  const auto pa = sample_surface(hill, 0, 0, 6.0, 3, 0.01, a);
  const auto pb = sample_surface(hill, 0, 0, 6.0, 3, 0.01, b);
  whole.fill(pb);
  ASSERT_EQ(sliced.map.insert(pa.data(), pa.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  EXPECT_EQ(sliced.map.slopes_pending(), 900u);
  int cycles = 0;
  for (;;) {
    WorkBudget budget(100);
    const bool done = sliced.map.update_slopes(budget);
    ++cycles;
    EXPECT_LE(budget.used(), 100u);
    if (done) break;
    ASSERT_LT(cycles, 20);
  }
  EXPECT_EQ(cycles, 9);
  for (std::int32_t i = 0; i < 900; ++i) {
    const SlopeSample s = sliced.map.slope_sample(i, 0.7), t = whole.map.slope_sample(i, 0.7);
    EXPECT_EQ(s.known, t.known);
    EXPECT_DOUBLE_EQ(s.pitch_rad, t.pitch_rad);
    EXPECT_DOUBLE_EQ(s.roll_rad, t.roll_rad);
  }
  // A new frame touching one cell dirties only its neighbourhood.
  MapPoint p{0.2f, 0.2f, 0.8f};
  ASSERT_EQ(sliced.map.insert(&p, 1, Eigen::Vector3d::Zero()), Status::Ok);
  EXPECT_EQ(sliced.map.slopes_pending(), 9u);
}

TEST(ElevationMap, SlicedInsertFusesExactlyWhatOneShotInsertDoes) {
  MapFixture sliced, whole;
  Lcg a;
  const auto pts = sample_surface([](double x, double y) { return 0.1 * x - 0.05 * y; }, 0, 0, 6.0, 3, 0.02, a);
  ASSERT_EQ(whole.map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  std::size_t next = 0;
  int cycles = 0;
  while (next < pts.size()) {
    WorkBudget b(1000);
    Status st = Status::Ok;
    next = sliced.map.insert_some(pts.data(), pts.size(), next, Eigen::Vector3d(0, 0, 1.5), b, &st);
    EXPECT_EQ(st, Status::Ok);
    EXPECT_LE(b.used(), 1000u);
    ASSERT_LT(++cycles, 100);
  }
  EXPECT_EQ(cycles, static_cast<int>((pts.size() + 999) / 1000));
  EXPECT_EQ(sliced.map.frames(), 1u);
  EXPECT_EQ(sliced.map.points_fused(), whole.map.points_fused());
  EXPECT_EQ(sliced.map.slopes_pending(), whole.map.slopes_pending());
  for (std::int32_t i = 0; i < 900; ++i) {
    EXPECT_EQ(sliced.map.cell(i).count, whole.map.cell(i).count);
    EXPECT_DOUBLE_EQ(sliced.map.cell(i).mean_z, whole.map.cell(i).mean_z);
    EXPECT_DOUBLE_EQ(sliced.map.cell(i).m2, whole.map.cell(i).m2);
  }
  // Bad slices are reported, and an invalid call ends the frame.
  MapPoint bad[2] = {{0.1f, 0.1f, NAN}, {0.1f, 0.1f, 0.0f}};
  WorkBudget b(0);
  Status st = Status::Ok;
  EXPECT_EQ(sliced.map.insert_some(bad, 2, 0, Eigen::Vector3d::Zero(), b, &st), 2u);
  EXPECT_EQ(st, Status::BadData);
  EXPECT_EQ(sliced.map.insert_some(nullptr, 5, 0, Eigen::Vector3d::Zero(), b, &st), 5u);
  EXPECT_EQ(st, Status::InvalidArgument);
}

TEST(ElevationMap, NoisierPointsGiveLargerUncertainty) {
  MapFixture quiet, noisy;
  Lcg a, b;
  auto plane = [](double x, double) { return 0.1 * x; };
  quiet.fill(sample_surface(plane, 0, 0, 6.0, 3, 0.005, a));
  noisy.fill(sample_surface(plane, 0, 0, 6.0, 3, 0.12, b));
  const SlopeSample q = quiet.map.slope_at(0.5, 0.5, 0.0), n = noisy.map.slope_at(0.5, 0.5, 0.0);
  ASSERT_TRUE(q.known && n.known);
  EXPECT_GT(n.pitch_sigma_rad, 2.0 * q.pitch_sigma_rad);
  EXPECT_GT(n.roll_sigma_rad, 2.0 * q.roll_sigma_rad);
}

TEST(SlopeScoring, HillAgainstTruthFieldPerRangeBand) {
  MapFixture f;
  Lcg rng;
  auto hill = [](double x, double y) { return 0.9 * std::exp(-((x - 2) * (x - 2) + (y + 1) * (y + 1)) / 6.0); };
  f.fill(sample_surface(hill, 0, 0, 6.0, 3, 0.01, rng));
  // Truth grid at 0.1 m from the same analytic function.
  const int w = 141, hgt = 141;
  std::vector<float> truth(static_cast<std::size_t>(w) * hgt);
  for (int r = 0; r < hgt; ++r) {
    for (int c = 0; c < w; ++c) truth[static_cast<std::size_t>(r) * w + c] = static_cast<float>(hill(-7 + 0.1 * c, -7 + 0.1 * r));
  }
  TruthHeightGrid grid;
  grid.z = truth.data();
  grid.width = w;
  grid.height = hgt;
  grid.origin_x_m = -7;
  grid.origin_y_m = -7;
  grid.resolution_m = 0.1;
  const SlopeScore s = score_slopes(f.map, grid, 0, 0, 0.4);
  EXPECT_EQ(s.all.cells, 900u);
  EXPECT_EQ(s.all.known, 896u);  // the 4 window corners have 4 support cells (< 5): unknown
  EXPECT_LT(s.all.rms_pitch_deg, 0.5);
  EXPECT_LT(s.all.rms_roll_deg, 0.5);
  for (int b = 0; b < kRangeBands; ++b) EXPECT_GT(s.band[b].known, 0u) << b;
  // The scoring notices a wrong map: a tilted truth field gives large errors.
  for (int r = 0; r < hgt; ++r) {
    for (int c = 0; c < w; ++c) truth[static_cast<std::size_t>(r) * w + c] += static_cast<float>(0.2 * (0.1 * c));
  }
  const SlopeScore wrong = score_slopes(f.map, grid, 0, 0, 0.0);
  EXPECT_GT(wrong.all.mean_abs_pitch_deg, 8.0);  // about atan(0.2) = 11.3 deg off
}

TEST(SlopeScoring, AgainstPerCellTruthGradients) {
  MapFixture f;
  Lcg rng;
  const double slope = std::tan(12 * kDeg);
  f.fill(sample_surface([&](double x, double y) { return slope * y + 0.01 * x; }, 0, 0, 6.0, 3, 0.01, rng));
  struct Truth {
    double gx, gy;
  } truth{0.01, slope};
  auto fn = [](const void* user, double x, double, double& gx, double& gy) {
    if (x > 5.0) return false;  // no truth in the last column band
    const Truth* t = static_cast<const Truth*>(user);
    gx = t->gx;
    gy = t->gy;
    return true;
  };
  const SlopeScore s = score_slopes_gradients(f.map, fn, &truth, 0, 0, kPi / 2);
  EXPECT_EQ(s.all.cells, 30u * 27u);
  EXPECT_LT(s.all.rms_pitch_deg, 0.5);
  EXPECT_LT(s.all.rms_roll_deg, 0.5);
  truth.gy = 0;  // a wrong truth: the error shows up as the full 12 degrees
  const SlopeScore w = score_slopes_gradients(f.map, fn, &truth, 0, 0, kPi / 2);
  EXPECT_NEAR(w.all.mean_abs_pitch_deg, 12.0, 0.5);
  EXPECT_EQ(score_slopes_gradients(f.map, nullptr, nullptr, 0, 0, 0).all.cells, 0u);
}

}  // namespace
}  // namespace slipnav
