// ElevationMap: fusing a frame of points and fitting every cell's slope plane (fixed-size Eigen
// normal equations, 3 x 3 neighbourhood, 30 x 30 map) against the textbook reference: the same
// least-squares plane per cell solved by OpenCV (cv::solve with DECOMP_QR on an m x 3 cv::Mat,
// allocating per cell). Both fit the same cell means; the benchmark checks they agree.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "components/map/ElevationMap.hpp"
#include "components/map/test/TestHarness.hpp"

namespace slipnav {
namespace {

std::vector<MapPoint> hill_points() {
  std::vector<MapPoint> pts;
  std::uint32_t s = 1;
  for (double y = -5.95; y < 6.0; y += 0.1) {
    for (double x = -5.95; x < 6.0; x += 0.1) {
      s = s * 1664525u + 1013904223u;
      const double n = (static_cast<double>(s >> 8) / 16777216.0 - 0.5) * 0.02;
      pts.push_back({static_cast<float>(x), static_cast<float>(y),
                     static_cast<float>(0.8 * std::exp(-((x - 1) * (x - 1) + y * y) / 5.0) + n)});
    }
  }
  return pts;
}

struct MapRig {
  MapRig() {
    (void)h.init(map);
    h.seal();
  }
  testing_support::InitHarness h{1 << 20};
  ElevationMap map;
};

void BM_MapInsertFrame(benchmark::State& state) {
  MapRig rig;
  const auto pts = hill_points();
  for (auto _ : state) {
    benchmark::DoNotOptimize(rig.map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pts.size()));
}
BENCHMARK(BM_MapInsertFrame)->Unit(benchmark::kMicrosecond);

void BM_SlopesFixedEigen(benchmark::State& state) {
  MapRig rig;
  const auto pts = hill_points();
  (void)rig.map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5));
  WorkBudget all(0);
  (void)rig.map.update_slopes(all);
  for (auto _ : state) {
    state.PauseTiming();
    MapPoint p{0.2f, 0.2f, 0.3f};
    for (double y = -5.8; y < 6; y += 0.4) {  // dirty every cell again (one point each)
      for (double x = -5.8; x < 6; x += 0.4) {
        p.x = static_cast<float>(x);
        p.y = static_cast<float>(y);
        p.z = static_cast<float>(rig.map.cell_at(x, y)->mean_z);
        (void)rig.map.insert(&p, 1, Eigen::Vector3d(0, 0, 1.5));
      }
    }
    state.ResumeTiming();
    WorkBudget b(0);
    benchmark::DoNotOptimize(rig.map.update_slopes(b));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 900));
}
BENCHMARK(BM_SlopesFixedEigen)->Unit(benchmark::kMicrosecond);

// Reference: same fits with cv::solve (QR) per cell.
void BM_SlopesOpenCvSolve(benchmark::State& state) {
  MapRig rig;
  const auto pts = hill_points();
  (void)rig.map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5));
  WorkBudget all(0);
  (void)rig.map.update_slopes(all);
  const ElevationMap& m = rig.map;
  const std::int32_t n = m.cells_per_side();
  double max_diff = 0;
  for (auto _ : state) {
    for (std::int32_t i = 0; i < m.cell_count(); ++i) {
      double cx, cy;
      m.cell_centre(i, cx, cy);
      if (!m.has_height(i)) continue;
      cv::Mat a(0, 3, CV_64F), b(0, 1, CV_64F);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int32_t j = m.index_of(cx + dx * 0.4, cy + dy * 0.4);
          if (j < 0 || !m.has_height(j)) continue;
          const double row[3] = {dx * 0.4, dy * 0.4, 1.0};
          a.push_back(cv::Mat(1, 3, CV_64F, const_cast<double*>(row)).clone());
          const double z = m.cell(j).mean_z - m.cell(i).mean_z;
          b.push_back(z);
        }
      }
      if (a.rows < 5) continue;
      cv::Mat x;
      cv::solve(a, b, x, cv::DECOMP_QR);
      const double d = std::fabs(x.at<double>(0) - m.slope(i).gx);
      if (d > max_diff) max_diff = d;
      benchmark::DoNotOptimize(x.data);
    }
  }
  (void)n;
  state.counters["max_gradient_diff_vs_ours"] = max_diff;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 900));
}
BENCHMARK(BM_SlopesOpenCvSolve)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slipnav

BENCHMARK_MAIN();
