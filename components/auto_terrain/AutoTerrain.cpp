#include "components/auto_terrain/AutoTerrain.hpp"

#include <cmath>

namespace slipnav::auto_terrain {

Status AutoTerrainClassifier::check() const {
  if (!features_.initialized() || model_.components < 1) return Status::NotInitialized;
  if (features_.meta().feature_length != model_.feature_length) return Status::InvalidArgument;
  return Status::Ok;
}

Status AutoTerrainClassifier::classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) {
  out = ClassDistribution{};
  ClassDistribution knn;
  const Status s = features_.classify(patch, range_m, knn);
  if (s != Status::Ok) {
    ++rejected_;
    return s;
  }
  double colour[3];
  double x[kMaxAutoInputDims];  // 4 kB: the factor kind works on the full feature vector
  patch_mean_colour(patch, colour);
  project_features(model_, features_.last_features(), colour, x);
  if (!vision_posterior(model_, x, out)) {
    ++rejected_;
    return Status::BadData;
  }
  return Status::Ok;
}

const char* AutoTerrainClassifier::class_name(std::int32_t c) const {
  if (c >= 0 && c < features_.class_count()) return features_.class_name(c);
  return "auto";
}

bool AutoSlipModel::predict(std::int32_t j, SlipAxis axis, double pitch_rad, double /*roll_rad*/, double& slip_pct,
                            double& sigma_pct) const {
  if (axis != SlipAxis::X || j < 0 || j >= model_.components || !std::isfinite(pitch_rad)) return false;
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const double pitch_deg = pitch_rad * kDeg;
  const AutoComponent& c = model_.c[j];
  // Data support, as the LWPR regressor's guard: no answer beyond the learned slopes + margin.
  if (pitch_deg < c.pitch_lo_deg - kSupportMarginDeg || pitch_deg > c.pitch_hi_deg + kSupportMarginDeg) return false;
  slip_pct = component_slip(c, pitch_deg);
  sigma_pct = model_.c[j].sigma_pct;
  return std::isfinite(slip_pct);
}

}  // namespace slipnav::auto_terrain
