#pragma once
// Test support of the terrain tests (not flight code): synthetic patches of three textures and a
// small texton model built by hand from them, and a cascade around it (test_terrain,
// test_terrain_cascade, test_flight_setup).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <vector>

#include "components/terrain/TerrainCascade.hpp"
#include "components/terrain/TerrainFeatures.hpp"
#include "components/terrain/TerrainModel.hpp"

namespace slipnav::terrain {
namespace {

struct Rng {
  std::uint64_t s;
  std::uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(s >> 33);
  }
  int range(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint32_t>(hi - lo + 1)); }
};

// Class 0: smooth ramps; class 1: speckle noise; class 2: stripes.
inline std::vector<std::uint8_t> make_patch(int cls, int w, int h, std::uint64_t seed, int channels = 1) {
  Rng r{seed};
  std::vector<std::uint8_t> p(static_cast<std::size_t>(w) * h * channels);
  const int base = r.range(40, 200);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int v = base;
      if (cls == 0) v = base + (x + y) / 3 + r.range(-2, 2);
      if (cls == 1) v = base + r.range(-50, 50);
      if (cls == 2) v = base + (((x / 2) % 2) != 0 ? 40 : -40) + r.range(-3, 3);
      v = v < 0 ? 0 : (v > 255 ? 255 : v);
      for (int c = 0; c < channels; ++c) p[(static_cast<std::size_t>(y) * w + x) * channels + c] = static_cast<std::uint8_t>(v);
    }
  }
  return p;
}

inline ConstImageU8 view(const std::vector<std::uint8_t>& p, int w, int h, int channels = 1) {
  return ConstImageU8(p.data(), w, h, w * channels, channels);
}

// A small trained-by-hand model: textons are neighbourhood vectors picked from sample patches, the
// database the features of further patches (bands 0 and 2 filled, others empty).
struct SyntheticModel {
  ModelMeta meta;
  std::vector<std::int16_t> textons;
  std::vector<float> hist;
  std::vector<std::int32_t> labels;
  std::vector<std::uint8_t> bytes;

  explicit SyntheticModel(int per_band_per_class = 6) {
    meta.features.channels = 1;
    meta.features.normalise = Normalise::PatchMeanStd;
    meta.features.lbp = 1;
    meta.features.grad = 1;
    const int classes = 3;
    const int per_class = 8;
    meta.class_count = classes;
    std::snprintf(meta.class_names[0], kClassNameBytes, "smooth");
    std::snprintf(meta.class_names[1], kClassNameBytes, "speckle");
    std::snprintf(meta.class_names[2], kClassNameBytes, "stripes");
    std::vector<std::int16_t> plane(scratch_plane_elems(32 * 32));
    std::vector<std::uint8_t> gray(32 * 32);
    FeatureScratch scratch{plane.data(), gray.data(), 32 * 32};
    std::vector<std::int16_t> vecs(32 * 32 * 25);
    for (int c = 0; c < classes; ++c) {
      const auto p = make_patch(c, 32, 32, 100 + c);
      const int n = extract_texton_vectors(view(p, 32, 32), meta.features, scratch, vecs.data(), 32 * 32);
      for (int k = 0; k < per_class; ++k) {
        const int pick = (k * 97 + 13) % n;
        textons.insert(textons.end(), vecs.begin() + pick * 25, vecs.begin() + pick * 25 + 25);
      }
    }
    meta.features.texton_count = static_cast<std::uint32_t>(classes * per_class);
    meta.texton_count = classes * per_class;
    meta.dim = 25;
    meta.feature_length = meta.features.feature_length();
    std::vector<double> basis(index_basis_doubles(25));
    std::vector<double> proj(index_proj_doubles(meta.texton_count));
    TextonIndex index;
    build_texton_index(textons.data(), meta.texton_count, 25, basis.data(), proj.data(), index);
    std::vector<float> f(static_cast<std::size_t>(meta.feature_length));
    for (int b : {0, 2}) {
      for (int c = 0; c < classes; ++c) {
        for (int i = 0; i < per_band_per_class; ++i) {
          const auto p = make_patch(c, 32, 32, 1000 + 31 * i + 7 * c + b);
          EXPECT_EQ(compute_features(view(p, 32, 32), meta.features, index, scratch, f.data()), Status::Ok);
          hist.insert(hist.end(), f.begin(), f.end());
          labels.push_back(c);
        }
      }
      meta.band_n[b] = classes * per_band_per_class;
    }
    bytes.resize(model_file_bytes(meta));
    const std::size_t n = serialise_model(meta, textons.data(), hist.data(), labels.data(), bytes.data(), bytes.size());
    EXPECT_EQ(n, bytes.size());
  }
};

// Cheap features of a patch with a throw-away plane.
inline std::vector<float> cheap_of(const std::vector<std::uint8_t>& p, int w, int h, std::uint32_t blocks,
                            std::uint32_t channels = 1, int ch = 1) {
  std::vector<std::uint8_t> plane(static_cast<std::size_t>(w + 4) * (h + 4));
  CheapFeatures f;
  f.attach(plane.data(), static_cast<std::int32_t>(plane.size()));
  EXPECT_EQ(f.begin(view(p, w, h, ch), channels), Status::Ok);
  const std::int32_t n = f.compute(blocks);
  return std::vector<float>(f.vector(), f.vector() + n);
}

// A cascade over SyntheticModel: stage s (blocks mean, +hist, +texture) is a nearest-centroid
// linear discriminant (W_c = beta mu_c, b_c = -beta |mu_c|^2 / 2) over training patches.
struct SyntheticCascade {
  SyntheticModel texton;
  CascadeMeta meta;
  std::vector<std::uint8_t> bytes;

  explicit SyntheticCascade(float t0 = 0.2f, float t1 = 0.2f, float t2 = 0.2f) {
    meta.channels = 1;
    meta.class_count = 3;
    meta.stage_count = 3;
    const std::uint32_t masks[3] = {kBlockMean, kBlockMean | kBlockHist, kAllCheapBlocks};
    const float thresholds[3] = {t0, t1, t2};
    for (int s = 0; s < 3; ++s) {
      CascadeStage& st = meta.stages[s];
      st.blocks = masks[s];
      st.length = cheap_length(masks[s], 1);
      st.threshold = thresholds[s];
      st.cost_fixed_units = 1.0f + static_cast<float>(s);
      st.cost_units_per_pixel = 0.0625f * static_cast<float>(s + 1);  // exact in binary
      for (int c = 0; c < 3; ++c) {
        std::vector<double> mu(static_cast<std::size_t>(st.length), 0.0);
        for (int i = 0; i < 8; ++i) {
          const auto f = cheap_of(make_patch(c, 32, 32, 5000 + 17 * i + c), 32, 32, masks[s]);
          for (int j = 0; j < st.length; ++j) mu[static_cast<std::size_t>(j)] += f[static_cast<std::size_t>(j)] / 8.0;
        }
        double norm2 = 0.0;
        for (int j = 0; j < st.length; ++j) {
          st.inv_scale[j] = 1.0f;
          st.weight[c * st.length + j] = static_cast<float>(40.0 * mu[static_cast<std::size_t>(j)]);
          norm2 += mu[static_cast<std::size_t>(j)] * mu[static_cast<std::size_t>(j)];
        }
        st.bias[c] = static_cast<float>(-20.0 * norm2);
      }
    }
    bytes.resize(cascade_file_bytes(meta, texton.bytes.size()));
    EXPECT_EQ(serialise_cascade(meta, texton.bytes.data(), texton.bytes.size(), bytes.data(), bytes.size()),
              bytes.size());
  }
};

}  // namespace
}  // namespace slipnav::terrain
