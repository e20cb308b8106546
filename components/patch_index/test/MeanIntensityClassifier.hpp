#pragma once
// MeanIntensityClassifier: a simple stand-in PatchClassifier (for tests, benchmarks and bring-up
// before the texton classifier is trained). It builds a 16-bin intensity histogram of the patch
// (grey, or the mean of B, G, R) and compares its mean and standard deviation with per-class
// prototypes; P(class) is a softmax of the negative normalised distances. Allocation-free.
// range_m selects nothing here (all bands share the prototypes) but is counted per band.
#include <cmath>
#include <cstdint>

#include "components/interfaces/Terrain.hpp"

namespace slipnav {

class MeanIntensityClassifier final : public PatchClassifier {
 public:
  struct Prototype {
    float mean = 0, stddev = 0;
    const char* name = "";
  };
  static constexpr std::int32_t kBins = 16;

  MeanIntensityClassifier() = default;
  // Up to kMaxTerrainClasses prototypes; returns false when there are too many.
  bool add_class(const char* name, float mean, float stddev) {
    if (count_ >= kMaxTerrainClasses) return false;
    protos_[count_++] = Prototype{mean, stddev, name};
    return true;
  }
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    out = ClassDistribution{};
    if (!patch.valid() || count_ == 0) return Status::InvalidArgument;
    ++calls_per_band_[range_band(range_m)];
    std::uint32_t hist[kBins] = {};
    for (std::int32_t y = 0; y < patch.height; ++y) {
      const std::uint8_t* r = patch.row(y);
      for (std::int32_t x = 0; x < patch.width; ++x) {
        std::uint32_t v = r[x * patch.channels];
        if (patch.channels == 3) v = (v + r[x * 3 + 1] + r[x * 3 + 2]) / 3;
        ++hist[v >> 4];
      }
    }
    double n = 0, sum = 0, sum2 = 0;
    for (std::int32_t b = 0; b < kBins; ++b) {
      const double centre = 16.0 * b + 8.0;
      n += hist[b];
      sum += hist[b] * centre;
      sum2 += hist[b] * centre * centre;
    }
    const double mean = sum / n;
    const double var = sum2 / n - mean * mean;
    const double sd = std::sqrt(var > 0 ? var : 0);
    double score[kMaxTerrainClasses];
    double best = -1e300, total = 0;
    for (std::int32_t c = 0; c < count_; ++c) {
      const double dm = (mean - protos_[c].mean) / 16.0, ds = (sd - protos_[c].stddev) / 8.0;
      score[c] = -(dm * dm + ds * ds);
      if (score[c] > best) best = score[c];
    }
    for (std::int32_t c = 0; c < count_; ++c) {
      score[c] = std::exp(score[c] - best);
      total += score[c];
    }
    out.class_count = count_;
    for (std::int32_t c = 0; c < count_; ++c) {
      out.p[c] = static_cast<float>(score[c] / total);
      if (out.best == kNoClass || out.p[c] > out.p[out.best]) out.best = c;
    }
    out.confidence = out.p[out.best];
    ++calls_;
    pixels_ += static_cast<std::uint64_t>(patch.width) * static_cast<std::uint64_t>(patch.height);
    return Status::Ok;
  }
  std::int32_t class_count() const override { return count_; }
  const char* class_name(std::int32_t c) const override { return c >= 0 && c < count_ ? protos_[c].name : "?"; }
  std::uint64_t calls() const { return calls_; }
  std::uint64_t pixels() const { return pixels_; }
  std::uint64_t calls_in_band(int band) const { return calls_per_band_[band]; }

 private:
  Prototype protos_[kMaxTerrainClasses];
  std::int32_t count_ = 0;
  std::uint64_t calls_ = 0, pixels_ = 0;
  std::uint64_t calls_per_band_[kRangeBands] = {};
};

}  // namespace slipnav
