#pragma once
// The flight side of terrain learned from automatic supervision (thesis chapter 3):
//  - AutoTerrainClassifier (PatchClassifier): the texton classifier computes the patch's feature
//    vector (its own k-NN answer is not used), the AutoTerrainModel projects it with the patch's
//    mean colour and answers P(j | x) — vision only, as slip is not known ahead.
//  - AutoSlipModel (OnlineSlipModel): slip X of component j is f(pitch; θ_j) ± σ_j; the slip
//    predictor's soft mixture then gives Σ_j P(j | x) f(y; θ_j) and its spread. Y and Yaw have no
//    model here (unknown). Beyond its learned pitch range by more than kSupportMarginDeg a component
//    has no answer (as the LWPR regressor's data-support guard: the predictor then leaves the cell
//    unknown unless the components that answer hold enough probability); within the margin the
//    curve is held at the edge. The model was fitted on the ground: learn() refuses (Unsupported).
// Inputs: patches as the MapCellIndex cuts them; outputs: ClassDistribution / slip in percent.
// Limits: the model object is the caller's (AutoTerrainModel, ~80 kB); nothing allocates.
#include <cstdint>

#include "components/auto_terrain/AutoTerrainModel.hpp"
#include "components/flight/OnlineSlipModel.hpp"
#include "components/terrain/TerrainClassifier.hpp"

namespace slipnav::auto_terrain {

class AutoTerrainClassifier final : public PatchClassifier {
 public:
  // features: an initialised classifier whose feature_length equals the model's.
  AutoTerrainClassifier(terrain::TerrainClassifier& features, const AutoTerrainModel& model)
      : features_(features), model_(model) {}
  // InvalidArgument when the feature classifier and the model disagree on the feature length.
  Status check() const;
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override;
  std::int32_t class_count() const override { return model_.components; }
  const char* class_name(std::int32_t c) const override;
  std::uint64_t rejected() const { return rejected_; }

 private:
  terrain::TerrainClassifier& features_;
  const AutoTerrainModel& model_;
  std::uint64_t rejected_ = 0;
};

class AutoSlipModel final : public OnlineSlipModel {
 public:
  static constexpr double kSupportMarginDeg = 3.0;
  explicit AutoSlipModel(const AutoTerrainModel& model) : model_(model) {}
  Status learn(const TrainingExample&) override { return Status::Unsupported; }
  bool predict(std::int32_t terrain_class, SlipAxis axis, double pitch_rad, double roll_rad, double& slip_pct,
               double& sigma_pct) const override;

 private:
  const AutoTerrainModel& model_;
};

}  // namespace slipnav::auto_terrain
