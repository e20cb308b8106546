#pragma once
// RegressorSlipModel: the OnlineSlipModel over the LWPR SlipRegressor (inputs in degrees there,
// radians here). Learning is refused while frozen (a held-out replay evaluates a trained model).
// Answers without a confidence (a field with one example) are not answers.
#include <cmath>

#include "components/flight/OnlineSlipModel.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"

namespace slipnav {

class RegressorSlipModel final : public OnlineSlipModel {
 public:
  explicit RegressorSlipModel(SlipRegressor& regressor) : regressor_(regressor) {}
  void set_frozen(bool frozen) { frozen_ = frozen; }
  bool frozen() const { return frozen_; }
  Status learn(const TrainingExample& example) override {
    if (frozen_) return Status::Unsupported;
    return regressor_.learn(example);
  }
  bool predict(std::int32_t terrain_class, SlipAxis axis, double pitch_rad, double roll_rad, double& slip_pct,
               double& sigma_pct) const override {
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    const SlipAxisPrediction p = regressor_.predict(terrain_class, pitch_rad * kDeg, roll_rad * kDeg, axis);
    // A field fitted to a single example has no variance estimate (confidence bound 0): its
    // answer is a guess, not a prediction — the cell stays unknown until more data arrive.
    if (!p.valid || !(p.sigma_pct > 0.0)) return false;
    slip_pct = p.slip_pct;
    sigma_pct = p.sigma_pct;
    return true;
  }

 private:
  SlipRegressor& regressor_;
  bool frozen_ = false;
};

}  // namespace slipnav
