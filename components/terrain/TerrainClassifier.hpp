#pragma once
// TerrainClassifier: the onboard texton classifier (thesis 2.8), one k-NN database per range band.
//
// Inputs: a patch (8-bit gray or BGR view, at most max_patch_width x max_patch_height) and the range
// of its cell in metres. Output: ClassDistribution = P(terrain | appearance) as smoothed k-NN vote
// fractions p_c = (votes_c + alpha) / (k + C alpha) and the winner-take-all class (ties: the class of
// the nearest neighbour among the tied classes).
// Limits: capacities fixed at init (max textons, max training histograms, max patch size); the model
// is decoded into InitArena memory at init; classify() allocates nothing, never throws, and returns
// a Status for bad input (patch too small or too large, wrong channels), counted in rejected().
// Empty range bands in a model fall back to the nearest band that has examples.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Terrain.hpp"
#include "components/terrain/TerrainFeatures.hpp"
#include "components/terrain/TerrainModel.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav::terrain {

struct TerrainCapacities {
  std::int32_t max_textons = 256;
  std::int64_t max_train_histograms = 25000;  // over all bands (5 bands x 3 classes x 1500 = 22,500)
  std::int32_t max_patch_width = 128;
  std::int32_t max_patch_height = 128;
  std::size_t max_model_bytes = 64u << 20;  // init_from_file only
};

class TerrainClassifier final : public PatchClassifier {
 public:
  TerrainClassifier() = default;

  // Decodes a model image (validated: magic, version, size, CRC, consistency) into arena memory.
  // why (may be null) receives a message when the model is refused.
  Status init(InitArena& arena, const TerrainCapacities& caps, const std::uint8_t* model, std::size_t bytes,
              char* why = nullptr, std::size_t why_len = 0);
  // Reads the file into arena memory (the raw image stays resident), then init().
  Status init_from_file(InitArena& arena, const TerrainCapacities& caps, const char* path, char* why = nullptr,
                        std::size_t why_len = 0);
  // Arena bytes init() takes for a model of this metadata under these capacities (plus slack).
  static std::size_t arena_bytes(const TerrainCapacities& caps, const ModelMeta& meta);
  // Upper bound for any model within the capacities (75-value textons, every optional block),
  // plus the raw file image when with_file (init_from_file): for sizing the topology's arena
  // before the model is known.
  static std::size_t arena_bytes_max(const TerrainCapacities& caps, bool with_file);

  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override;
  // The same on an explicit band; SearchMode::Naive runs the naive texton search and the full
  // k-NN (every chi-square distance in full): the reference for tests and benchmarks.
  Status classify_band(const ConstImageU8& patch, std::int32_t band, ClassDistribution& out,
                       SearchMode mode = SearchMode::Fast);
  std::int32_t class_count() const override { return meta_.class_count; }
  const char* class_name(std::int32_t c) const override;

  bool initialized() const { return initialized_; }
  const ModelMeta& meta() const { return meta_; }
  std::int32_t band_of(float range_m) const { return meta_.band_of(range_m); }
  std::int32_t band_source(std::int32_t band) const { return band_source_[band]; }
  const float* last_features() const { return features_; }
  std::uint64_t classified() const { return classified_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t distance_evals() const { return distance_evals_; }
  // The last classify()'s work in the index's units (kPatchUnitInstructions), from what it counted
  // (texton search: projections, lower bounds and distances evaluated per pixel; k-NN: chi-square
  // terms evaluated; the other feature blocks per pixel) at instruction costs calibrated by
  // callgrind (docs/reliability.md). The cascade charges its texton stage this; flown alone the
  // model reports it as its PatchClassifier cost (last_cost_units()).
  std::uint32_t counted_cost_units() const { return last_work_units_; }
  std::uint32_t last_cost_units() const override { return last_work_units_; }
  // What a square patch of `pixels` at `range_m` will cost (units), by the same formula as
  // counted_cost_units() on an upper envelope of the work counted so far: texton distance
  // evaluations per texton pixel (the search does not depend on the band), k-NN chi-square terms
  // per range band's database (they follow its size: one envelope for all bands under-estimated
  // the larger ones, docs/reliability.md). Until kEnvelopeWarmupPatches patches (of the band)
  // were seen, the full-search bound: every texton's distance, every term of every histogram
  // (the envelope of a few patches under-estimated later ones by a cycle's slack). 0 before init.
  std::uint32_t estimate_cost_units(std::int32_t pixels, float range_m) const override;
  std::uint64_t knn_terms() const { return knn_terms_; }

 private:
  std::uint32_t work_units(std::int32_t width, std::int32_t height, std::uint64_t evals, std::uint64_t knn_terms) const;
  void update_envelopes(const ConstImageU8& patch, std::int32_t src, std::uint64_t evals, std::uint64_t terms);
  ModelMeta meta_;
  std::int16_t* textons_ = nullptr;
  double* basis_ = nullptr;
  double* proj_ = nullptr;
  TextonIndex index_;
  float* histograms_ = nullptr;
  std::int32_t* labels_ = nullptr;
  std::int64_t band_offset_[kRangeBands] = {};
  std::int32_t band_source_[kRangeBands] = {};
  FeatureScratch scratch_;
  float* features_ = nullptr;
  std::int32_t max_w_ = 0;
  std::int32_t max_h_ = 0;
  std::uint64_t classified_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t distance_evals_ = 0;
  std::uint64_t knn_terms_ = 0;
  std::uint32_t last_work_units_ = 0;
  // Envelopes of the fast search's counted work (estimate_cost_units()); deterministic: they
  // follow the patches classified, in order.
  static constexpr std::uint32_t kEnvelopeWarmupPatches = 8;
  double evals_per_texton_px_max_ = 0;
  std::uint32_t evals_seen_ = 0;
  std::uint64_t knn_terms_max_[kRangeBands] = {};  // per database (band_source_)
  std::uint32_t knn_seen_[kRangeBands] = {};
  bool initialized_ = false;
};

// Optional neighbourhood vote over a grid of cells (row-major, width x height): each valid cell's
// distribution becomes the average of the valid distributions in its (2 radius + 1)^2 window, with
// the centre weighted centre_weight; invalid cells stay invalid. No allocation.
Status neighbourhood_vote(const ClassDistribution* in, std::int32_t width, std::int32_t height, std::int32_t radius,
                          float centre_weight, ClassDistribution* out);

// Reads a model file into arena memory (at most max_bytes; the image stays resident). Init only.
Status read_model_image(InitArena& arena, std::size_t max_bytes, const char* path, const std::uint8_t** image,
                        std::size_t* bytes, char* why, std::size_t why_len);

// Fills best/confidence of a distribution from p (ties: lowest class index).
void finish_distribution(ClassDistribution& d);

}  // namespace slipnav::terrain
