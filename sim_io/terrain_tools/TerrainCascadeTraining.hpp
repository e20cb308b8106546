#pragma once
// Ground-side training of the terrain cascade (thesis chapter 5, components/terrain/TerrainCascade):
//   1. the training patches are split by group (AI4Mars site, photo file) into a fitting part and
//      a validation part (never the test split: that is the caller's held-out data);
//   2. the texton model (the last stage) is trained on the fitting part (train_from_patches);
//   3. each cheap stage's softmax (standardised features, L2, full-batch gradient descent with
//      momentum, deterministic) is fitted on the fitting part;
//   4. every stage and the texton model classify the validation part; the exit thresholds are the
//      grid point minimising validation error with the mean cost per patch within the cost limit
//      (ties: the cheaper).
// The stage costs (index work units, 1 unit = one texton pixel) are fixed figures calibrated from
// measured times (docs/terrain.md "Cascade"), so the same data gives the same model bytes.
#include <cstdint>
#include <string>
#include <vector>

#include "components/terrain/TerrainCascade.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::terrain_tools {

struct CascadeTrainConfig {
  double cost_limit_units = 0.0;      // mean units per validation patch; 0: limit_fraction x the full classifier's
  double limit_fraction = 0.2;
  double validation_fraction = 0.25;  // share of the training groups held out to learn the thresholds
  std::uint64_t validation_seed = 17;
  std::int32_t softmax_iterations = 400;
  float softmax_l2 = 1e-4f;
  std::int32_t max_softmax_samples = 40000;
  std::int32_t stages = 3;  // cheap stages: 1 mean; 2 + histogram; 3 + texture
  // Costs (index units of 2.2 k instructions): fixed + per pixel, from callgrind over eval-terrain
  // (docs/terrain.md "Cascade": about 32, 16 and 330 instructions a pixel for the three stages).
  float cost_fixed[terrain::kMaxCheapStages] = {0.2f, 0.1f, 0.2f};
  float cost_per_pixel[terrain::kMaxCheapStages] = {0.015f, 0.0075f, 0.15f};
  float final_cost_fixed = 300.0f;
  float final_cost_per_pixel = 1.0f;
};

struct CascadeTrainReport {
  TrainReport texton;
  std::int32_t fit_patches = 0;
  std::int32_t validation_patches = 0;
  double stage_accuracy[terrain::kMaxCheapStages + 1] = {};  // validation, each stage alone
  double stage_cost[terrain::kMaxCheapStages + 1] = {};      // validation mean units, up to that stage
  float thresholds[terrain::kMaxCheapStages] = {};
  double cascade_accuracy = 0.0;
  double cascade_cost = 0.0;
  double cost_limit = 0.0;
  double exit_fraction[terrain::kMaxCheapStages + 1] = {};
  std::size_t model_bytes = 0;
};

// Trains a cascade; empty vector and err on failure.
std::vector<std::uint8_t> train_cascade(const std::vector<TrainPatch>& patches, const TrainConfig& cfg,
                                        const CascadeTrainConfig& cc, std::string* err,
                                        CascadeTrainReport* report = nullptr);

// Cheap-feature channels a texton feature configuration implies (3 when it uses colour).
std::uint32_t cascade_channels(const terrain::FeatureConfig& f);

// A CascadeClassifier with its own arena (ground side).
struct GroundCascade {
  InitArena arena;
  terrain::CascadeClassifier classifier;
  bool load(const std::vector<std::uint8_t>& bytes, std::string* err, int max_patch_side = 256);
};

}  // namespace slipnav::terrain_tools
