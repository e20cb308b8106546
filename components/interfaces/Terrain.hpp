#pragma once
// Terrain-class evidence shared by the classifier, the map-cell index and the slip predictor.
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

constexpr int kMaxTerrainClasses = 8;
constexpr int kNoClass = -1;

// P(terrain | appearance) over the model's classes (probabilities sum to 1 when valid).
struct ClassDistribution {
  std::int32_t class_count = 0;
  float p[kMaxTerrainClasses] = {};
  std::int32_t best = kNoClass;  // winner-take-all class, kNoClass when invalid
  float confidence = 0.0f;       // p[best]
  bool valid() const { return best != kNoClass && class_count > 0; }
};

// Range bands of the classifiers (thesis 2.8): < 2, 2-3, 3-4, 4-5, >= 5 m.
constexpr int kRangeBands = 5;
inline int range_band(float range_m) {
  if (!(range_m >= 0.0f)) return kRangeBands - 1;  // NaN / negative: treat as farthest (least trust)
  if (range_m < 2.0f) return 0;
  if (range_m < 3.0f) return 1;
  if (range_m < 4.0f) return 2;
  if (range_m < 5.0f) return 3;
  return 4;
}

// Instructions of one MapCellIndex work unit (one pixel of the texton classifier): the scale of
// PatchClassifier::last_cost_units(), and FlightConfig::index_work's ns per unit at 1 instruction
// per ns.
constexpr std::uint32_t kPatchUnitInstructions = 2200;

// What the map-cell index calls to classify a patch it cut (no allocation: the implementation
// owns fixed scratch buffers taken at init).
class PatchClassifier {
 public:
  virtual ~PatchClassifier() = default;
  virtual Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) = 0;
  virtual std::int32_t class_count() const = 0;
  virtual const char* class_name(std::int32_t c) const = 0;
  // Classifiers whose cost depends on the patch (the cascade) report it in the caller's work units
  // (1 unit = one pixel of the texton classifier, the unit MapCellIndex charges): the least a patch
  // of `pixels` costs, and what the last classify() used. 0: not reported, the caller charges its
  // own estimate.
  virtual std::uint32_t min_cost_units(std::int32_t pixels) const {
    (void)pixels;
    return 0;
  }
  virtual std::uint32_t last_cost_units() const { return 0; }
  // A classifier whose cost is known only after it ran and that has no cheaper stage to decide
  // at (the texton model flown alone) estimates what a patch of `pixels` at `range_m` will cost
  // (an upper envelope of what it counted before, per range band); the caller admits the patch
  // on the estimate, cuts it smaller when even a whole cycle cannot hold it, and settles on
  // last_cost_units() after. 0: no estimate (min_cost_units() or the caller's own figure).
  virtual std::uint32_t estimate_cost_units(std::int32_t pixels, float range_m) const {
    (void)pixels;
    (void)range_m;
    return 0;
  }
  // The most the next classify() may use (a reporting classifier that can decide more cheaply
  // skips work that would not fit: the cascade then decides at its last cheap stage). 0: no limit.
  virtual void limit_next_cost_units(std::uint32_t units) { (void)units; }
  // The last decision was taken early (a cheap stage of the cascade): a nearer, larger view may
  // change it, so the index looks again when one exists, whatever the confidence.
  virtual bool last_provisional() const { return false; }
};

}  // namespace slipnav
