// Patch-centred processing (MapCellIndex: project the map's cells into 9 panorama images, then cut
// and classify one patch per cell from its best view) against whole-image classification of the
// same 9 frames (every image tiled into 40 x 40 patches, each classified by the same stand-in
// classifier), as in thesis 2.7. Counters: pixels classified per run and images touched.
// Compare the two "pixels" counters and the times: ratio patch-centred / whole-image.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "components/map/test/TestHarness.hpp"
#include "components/patch_index/MapCellIndex.hpp"
#include "components/patch_index/test/MeanIntensityClassifier.hpp"
#include "components/patch_index/test/SyntheticPanorama.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav {
namespace {

constexpr std::int32_t kW = 320, kH = 240;

const std::vector<synth::PanoramaFrame>& frames() {
  static const auto f = synth::panorama(9, kW, kH, 70.0 * synth::kPi / 180.0);
  return f;
}

// A stand-in with the cost structure of the thesis's texton classifier (per pixel: nearest of 16
// textons over its 3 x 3 neighbourhood; patch = texton histogram; chi-square nearest class
// histogram). About 150 multiply-adds a pixel (the real 5 x 5, 180-texton dictionary is ~30x more).
class TextonLikeClassifier final : public PatchClassifier {
 public:
  TextonLikeClassifier() {
    std::uint32_t s = 7;
    for (auto& t : textons_) {
      for (float& v : t) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<float>(s >> 24);
      }
    }
    // Class histograms from top-down views of the two synthetic terrains.
    std::uint8_t img[32 * 32];
    for (int k = 0; k < 2; ++k) {
      for (int y = 0; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) img[y * 32 + x] = synth::texture(k == 0 ? 3.0 + 0.02 * x : -3.0 + 0.02 * x, 0.02 * y);
      }
      histogram(ConstImageU8(img, 32, 32, 32, 1), class_hist_[k]);
    }
  }
  Status classify(const ConstImageU8& patch, float, ClassDistribution& out) override {
    out = ClassDistribution{};
    if (!patch.valid() || patch.width < 3 || patch.height < 3) return Status::InvalidArgument;
    float h[16];
    histogram(patch, h);
    double d[2];
    for (int k = 0; k < 2; ++k) {
      d[k] = 0;
      for (int b = 0; b < 16; ++b) {
        const double sum = h[b] + class_hist_[k][b];
        if (sum > 0) d[k] += (h[b] - class_hist_[k][b]) * (h[b] - class_hist_[k][b]) / sum;
      }
    }
    out.class_count = 2;
    const double e0 = std::exp(-10 * d[0]), e1 = std::exp(-10 * d[1]);
    out.p[0] = static_cast<float>(e0 / (e0 + e1));
    out.p[1] = 1.0f - out.p[0];
    out.best = out.p[0] >= out.p[1] ? 0 : 1;
    out.confidence = out.p[out.best];
    pixels_ += static_cast<std::uint64_t>(patch.width) * patch.height;
    return Status::Ok;
  }
  std::int32_t class_count() const override { return 2; }
  const char* class_name(std::int32_t c) const override { return c == 0 ? "smooth" : "rough"; }
  std::uint64_t pixels() const { return pixels_; }

 private:
  void histogram(const ConstImageU8& p, float h[16]) const {
    std::uint32_t counts[16] = {};
    std::uint32_t n = 0;
    for (std::int32_t y = 1; y + 1 < p.height; ++y) {
      for (std::int32_t x = 1; x + 1 < p.width; ++x) {
        float v[9];
        for (int k = 0; k < 9; ++k) v[k] = p.row(y - 1 + k / 3)[(x - 1 + k % 3) * p.channels];
        int best = 0;
        float bd = 1e30f;
        for (int t = 0; t < 16; ++t) {
          float dd = 0;
          for (int k = 0; k < 9; ++k) dd += (v[k] - textons_[t][k]) * (v[k] - textons_[t][k]);
          if (dd < bd) {
            bd = dd;
            best = t;
          }
        }
        ++counts[best];
        ++n;
      }
    }
    for (int b = 0; b < 16; ++b) h[b] = n > 0 ? static_cast<float>(counts[b]) / n : 0.0f;
  }
  float textons_[16][9];
  float class_hist_[2][16];
  std::uint64_t pixels_ = 0;
};

// The real onboard texton classifier (components/terrain, "thesis" preset: raw 5 x 5 textons,
// 30 per class, chi-square 7-NN), trained once on top-down patches of the two synthetic terrains.
const std::vector<std::uint8_t>& texton_model() {
  static const std::vector<std::uint8_t> bytes = [] {
    std::vector<terrain_tools::TrainPatch> patches;
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 40; ++i) {
        terrain_tools::TrainPatch p;
        p.image = cv::Mat(32, 32, CV_8UC1);
        p.class_id = k;
        const double x0 = k == 0 ? 3.0 + 0.1 * i : -4.0 - 0.1 * i, y0 = k == 0 ? 0.1 * i : -0.1 * i;
        for (int y = 0; y < 32; ++y) {
          for (int x = 0; x < 32; ++x) p.image.at<std::uint8_t>(y, x) = synth::texture(x0 + 0.0125 * x, y0 + 0.0125 * y);
        }
        patches.push_back(p);
      }
    }
    terrain_tools::TrainConfig cfg;
    cfg.class_names = {"smooth", "rough"};
    (void)terrain_tools::preset_features("thesis", false, cfg.features);
    std::string err;
    return terrain_tools::train_from_patches(patches, cfg, &err);
  }();
  return bytes;
}

class TrainedTexton final : public PatchClassifier {
 public:
  TrainedTexton() {
    terrain::TerrainCapacities caps;
    caps.max_patch_width = 64;
    caps.max_patch_height = 64;
    ok_ = arena_.reserve(32u << 20) && !texton_model().empty() &&
          slipnav::ok(clf_.init(arena_, caps, texton_model().data(), texton_model().size()));
  }
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    if (!ok_) return Status::NotInitialized;
    const Status s = clf_.classify(patch, range_m, out);
    if (slipnav::ok(s)) pixels_ += static_cast<std::uint64_t>(patch.width) * patch.height;
    return s;
  }
  std::int32_t class_count() const override { return clf_.class_count(); }
  const char* class_name(std::int32_t c) const override { return clf_.class_name(c); }
  std::uint64_t pixels() const { return pixels_; }
  bool ready() const { return ok_; }

 private:
  InitArena arena_;
  terrain::TerrainClassifier clf_;
  bool ok_ = false;
  std::uint64_t pixels_ = 0;
};
void classes(TrainedTexton&) {}

void classes(MeanIntensityClassifier& c) {
  (void)c.add_class("smooth", 185, 6);
  (void)c.add_class("rough", 85, 30);
}

void classes(TextonLikeClassifier&) {}

template <typename Classifier>
struct Rig {
  Rig() : ring(cfg()), index(map, ring, classifier) {
    classes(classifier);
    (void)h.init(map);
    (void)h.init(ring);
    (void)h.init(index);
    h.seal();
    const auto pts = synth::plane_points(0, 0, 6.0, 3);
    (void)map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5));
    WorkBudget unlimited(0);
    (void)map.update_slopes(unlimited);
    for (const auto& f : frames()) (void)ring.write(ConstImageU8(f.pixels.data(), kW, kH, kW, 1), f.meta);
  }
  static ImageRingConfig cfg() {
    ImageRingConfig c;
    c.slots = 16;
    c.max_width = kW;
    c.max_height = kH;
    c.max_channels = 1;
    return c;
  }
  testing_support::InitHarness h{1 << 23};
  ElevationMap map;
  ImageRing ring;
  Classifier classifier;
  MapCellIndex index;
};

template <typename Classifier>
void BM_PatchCentred(benchmark::State& state) {
  std::uint64_t pixels = 0, images = 0, patches = 0, failures = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto rig = std::make_unique<Rig<Classifier>>();  // fresh index: nothing cached
    state.ResumeTiming();
    ImageHandle h;
    while (rig->ring.poll(h)) (void)rig->index.add_view(h);
    rig->index.query_region(-6, -6, 6, 6);
    WorkBudget unlimited(0);
    benchmark::DoNotOptimize(rig->index.process(unlimited));
    pixels = rig->index.pixels_classified();
    images = rig->index.images_processed();
    patches = rig->index.patches_classified();
    failures = rig->index.classifier_failures();
    state.PauseTiming();
    rig.reset();
    state.ResumeTiming();
  }
  state.counters["pixels"] = static_cast<double>(pixels);
  state.counters["images_processed"] = static_cast<double>(images);
  state.counters["patches"] = static_cast<double>(patches);
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK_TEMPLATE(BM_PatchCentred, MeanIntensityClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PatchCentred, TextonLikeClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PatchCentred, TrainedTexton)->Unit(benchmark::kMillisecond);

// Only the classification part of the patch-centred path (projections done beforehand).
template <typename Classifier>
void BM_PatchCentredClassifyOnly(benchmark::State& state) {
  std::uint64_t pixels = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto rig = std::make_unique<Rig<Classifier>>();
    ImageHandle h;
    while (rig->ring.poll(h)) (void)rig->index.add_view(h);
    WorkBudget all(0);
    (void)rig->index.process(all);
    state.ResumeTiming();
    rig->index.query_region(-6, -6, 6, 6);
    WorkBudget unlimited(0);
    benchmark::DoNotOptimize(rig->index.process(unlimited));
    pixels = rig->index.pixels_classified();
    state.PauseTiming();
    rig.reset();
    state.ResumeTiming();
  }
  state.counters["pixels"] = static_cast<double>(pixels);
}
BENCHMARK_TEMPLATE(BM_PatchCentredClassifyOnly, MeanIntensityClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PatchCentredClassifyOnly, TextonLikeClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PatchCentredClassifyOnly, TrainedTexton)->Unit(benchmark::kMillisecond);

// Reference: pixel-centred processing, every image classified whole in 40 x 40 tiles.
template <typename Classifier>
void BM_WholeImage(benchmark::State& state) {
  Classifier c;
  classes(c);
  std::uint64_t pixels = 0;
  for (auto _ : state) {
    const std::uint64_t before = c.pixels();
    for (const auto& f : frames()) {
      for (std::int32_t y = 0; y + 40 <= kH; y += 40) {
        for (std::int32_t x = 0; x + 40 <= kW; x += 40) {
          ClassDistribution d;
          const ConstImageU8 tile(f.pixels.data() + static_cast<std::size_t>(y) * kW + x, 40, 40, kW, 1);
          benchmark::DoNotOptimize(c.classify(tile, 3.0f, d));
        }
      }
    }
    pixels = c.pixels() - before;
  }
  state.counters["pixels"] = static_cast<double>(pixels);
  state.counters["images_processed"] = 9;
}
BENCHMARK_TEMPLATE(BM_WholeImage, MeanIntensityClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_WholeImage, TextonLikeClassifier)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_WholeImage, TrainedTexton)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slipnav

BENCHMARK_MAIN();
