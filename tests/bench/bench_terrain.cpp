// Terrain classification benchmarks, side by side in one binary:
//   - our classifier (fast exact nearest-texton search, early-terminating k-NN) against the naive
//     implementation (all 180 textons of 75 values per pixel: the thesis configuration, 6 classes x
//     30 textons, 5x5 BGR; every chi-square distance of the 1500-histogram database in full), per
//     patch and per full map of 900 cells (patch sizes of the five range bands);
//   - the thesis's chapter-5 baselines over the same k-NN database: average intensity, average
//     colour, 32-bin intensity histogram, 64-bin colour histogram (k-NN, k = 7).
// Textures are procedural (deterministic), so the binary needs no data.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace {

using slipnav::ClassDistribution;
using slipnav::ConstImageU8;
using slipnav::Status;
using namespace slipnav::terrain;
using namespace slipnav::terrain_tools;

constexpr int kClasses = 6;

cv::Mat texture(int cls, int size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m(size, size, CV_8UC3);
  const int base = rng.uniform(60, 170);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      int v = base;
      switch (cls) {
        case 0: v += (x + y) / 4 + rng.uniform(-3, 4); break;                   // smooth
        case 1: v += rng.uniform(-50, 51); break;                               // speckle
        case 2: v += ((x / 3) % 2 ? 30 : -30) + rng.uniform(-5, 6); break;      // stripes
        case 3: v += ((x / 4 + y / 4) % 2 ? 40 : -40) + rng.uniform(-8, 9); break;  // blocks
        case 4: v += static_cast<int>(30 * std::sin(0.7 * x) * std::cos(0.5 * y)); break;
        default: v += rng.uniform(-15, 16); break;
      }
      cv::Vec3b& p = m.at<cv::Vec3b>(y, x);
      p[0] = cv::saturate_cast<std::uint8_t>(v + 10 * cls - 25);
      p[1] = cv::saturate_cast<std::uint8_t>(v);
      p[2] = cv::saturate_cast<std::uint8_t>(v - 8 * cls + 20);
    }
  }
  return m;
}

ConstImageU8 view(const cv::Mat& m) {
  return ConstImageU8(m.data, m.cols, m.rows, static_cast<std::int32_t>(m.step[0]), m.channels());
}

struct Fixture {
  GroundClassifier gc;
  std::vector<cv::Mat> patches;  // 32 x 32 test patches
  std::vector<cv::Mat> map;      // 900 cells, sizes of the five bands
  std::vector<float> map_range;
  // Baseline databases (features of the same training patches).
  std::vector<float> avg_gray, avg_bgr, hist_gray, hist_bgr;
  std::vector<std::int32_t> labels;

  Fixture() {
    std::vector<TrainPatch> train;
    for (int i = 0; i < 250; ++i) {  // 1500 training histograms per band, as a real model
      for (int c = 0; c < kClasses; ++c) train.push_back({texture(c, 32, 1000 + 7 * i + c), c, NAN, ""});
    }
    TrainConfig cfg;
    for (int c = 0; c < kClasses; ++c) cfg.class_names.push_back("class" + std::to_string(c));
    cfg.features.channels = 3;  // 75-value neighbourhoods, 180 textons: the thesis setting
    cfg.features.normalise = Normalise::PatchMeanStd;
    cfg.kmeans_samples_per_class = 5000;
    cfg.kmeans_iterations = 10;
    cfg.max_histograms_per_class_per_band = 250;
    std::string err;
    const auto model = train_from_patches(train, cfg, &err);
    if (model.empty() || !gc.load(model, &err)) std::abort();
    for (int i = 0; i < 60; ++i) patches.push_back(texture(i % kClasses, 32, 50000 + i));
    const float ranges[5] = {1.5f, 2.5f, 3.5f, 4.5f, 6.0f};
    for (int i = 0; i < 900; ++i) {
      const float r = ranges[(i / 30) % 5];
      map.push_back(emulate_range(texture(i % kClasses, 32, 90000 + i), r, cfg.focal_px, cfg.cell_m));
      map_range.push_back(r);
    }
    for (const TrainPatch& p : train) {
      add_baselines(p.image);
      labels.push_back(p.class_id);
    }
  }
  void add_baselines(const cv::Mat& m) {
    float g[1], c[3], hg[32], hc[64];
    baseline_features(m, g, c, hg, hc);
    avg_gray.insert(avg_gray.end(), g, g + 1);
    avg_bgr.insert(avg_bgr.end(), c, c + 3);
    hist_gray.insert(hist_gray.end(), hg, hg + 32);
    hist_bgr.insert(hist_bgr.end(), hc, hc + 64);
  }
  static void baseline_features(const cv::Mat& m, float* g, float* c, float* hg, float* hc) {
    double sb = 0, sg = 0, sr = 0, sy = 0;
    for (int i = 0; i < 32; ++i) hg[i] = 0.0f;
    for (int i = 0; i < 64; ++i) hc[i] = 0.0f;
    const float n = static_cast<float>(m.rows * m.cols);
    for (int y = 0; y < m.rows; ++y) {
      const std::uint8_t* p = m.ptr<std::uint8_t>(y);
      for (int x = 0; x < m.cols; ++x) {
        const std::uint8_t b = p[3 * x], gg = p[3 * x + 1], r = p[3 * x + 2];
        const std::uint8_t yv = gray_of_bgr(b, gg, r);
        sb += b;
        sg += gg;
        sr += r;
        sy += yv;
        hg[yv >> 3] += 1.0f / n;
        hc[((b >> 6) << 4) | ((gg >> 6) << 2) | (r >> 6)] += 1.0f / n;
      }
    }
    g[0] = static_cast<float>(sy / n);
    c[0] = static_cast<float>(sb / n);
    c[1] = static_cast<float>(sg / n);
    c[2] = static_cast<float>(sr / n);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_TextonClassifyPatch(benchmark::State& state, SearchMode mode) {
  Fixture& f = fixture();
  std::size_t i = 0;
  ClassDistribution d;
  const std::uint64_t e0 = f.gc.classifier.distance_evals();
  std::uint64_t n = 0;
  for (auto _ : state) {
    const Status s = f.gc.classifier.classify_band(view(f.patches[i]), 0, d, mode);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(d.best);
    i = (i + 1) % f.patches.size();
    ++n;
  }
  state.counters["distances_per_pixel"] =
      static_cast<double>(f.gc.classifier.distance_evals() - e0) / static_cast<double>(n * 28 * 28);
}
BENCHMARK_CAPTURE(BM_TextonClassifyPatch, naive, SearchMode::Naive)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TextonClassifyPatch, fast, SearchMode::Fast)->Unit(benchmark::kMicrosecond);

void BM_TextonClassifyMap900(benchmark::State& state, SearchMode mode) {
  Fixture& f = fixture();
  ClassDistribution d;
  for (auto _ : state) {
    for (std::size_t i = 0; i < f.map.size(); ++i) {
      const Status s = f.gc.classifier.classify_band(view(f.map[i]), f.gc.classifier.band_of(f.map_range[i]), d, mode);
      benchmark::DoNotOptimize(s);
      benchmark::DoNotOptimize(d.best);
    }
  }
}
BENCHMARK_CAPTURE(BM_TextonClassifyMap900, naive, SearchMode::Naive)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TextonClassifyMap900, fast, SearchMode::Fast)->Unit(benchmark::kMillisecond);

// Chapter-5 baselines: feature of the patch, then k-NN (k = 7) over the same training patches.
enum class Baseline { AvgIntensity, AvgColour, IntensityHist, ColourHist };

void BM_Baseline(benchmark::State& state, Baseline which) {
  Fixture& f = fixture();
  std::size_t i = 0;
  float g[1], c[3], hg[32], hc[64];
  for (auto _ : state) {
    Fixture::baseline_features(f.patches[i], g, c, hg, hc);
    KnnResult r;
    Status s = Status::Ok;
    const std::int32_t n = static_cast<std::int32_t>(f.labels.size());
    switch (which) {
      case Baseline::AvgIntensity: s = knn_vote(g, f.avg_gray.data(), f.labels.data(), n, 1, kClasses, 7, r); break;
      case Baseline::AvgColour: s = knn_vote(c, f.avg_bgr.data(), f.labels.data(), n, 3, kClasses, 7, r); break;
      case Baseline::IntensityHist: s = knn_vote(hg, f.hist_gray.data(), f.labels.data(), n, 32, kClasses, 7, r); break;
      case Baseline::ColourHist: s = knn_vote(hc, f.hist_bgr.data(), f.labels.data(), n, 64, kClasses, 7, r); break;
    }
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(r.votes[0]);
    i = (i + 1) % f.patches.size();
  }
}
BENCHMARK_CAPTURE(BM_Baseline, average_intensity, Baseline::AvgIntensity)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Baseline, average_colour, Baseline::AvgColour)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Baseline, intensity_histogram32, Baseline::IntensityHist)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Baseline, colour_histogram64, Baseline::ColourHist)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
