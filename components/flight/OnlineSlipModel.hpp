#pragma once
// OnlineSlipModel: per-terrain slip regressors that answer the predictor (SlipModel) and learn
// from the rover's own associated experience (TrainingExample: evidence seen from afar + slip
// measured on arrival). Implemented over the LWPR SlipRegressor (components/slip_regressor).
#include "components/interfaces/Slip.hpp"
#include "components/slip/TrainingAssociator.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

class OnlineSlipModel : public SlipModel {
 public:
  virtual Status learn(const TrainingExample& example) = 0;
};

}  // namespace slipnav
