#include "components/slip_map/SlipPredictor.hpp"

#include <cmath>

namespace slipnav {

namespace {

bool predict_axis_wta(const ClassDistribution& classes, SlipAxis axis, double pitch, double roll,
                      const SlipModel& model, double& mean, double& sigma) {
  double mu_best = 0.0;
  double sigma_best = 0.0;
  if (!model.predict(classes.best, axis, pitch, roll, mu_best, sigma_best)) return false;
  double var = sigma_best * sigma_best;
  for (std::int32_t c = 0; c < classes.class_count && c < kMaxTerrainClasses; ++c) {
    if (c == classes.best || classes.p[c] <= 0.0f) continue;
    double mu = 0.0;
    double s = 0.0;
    if (model.predict(c, axis, pitch, roll, mu, s)) {
      const double d = mu - mu_best;
      var += static_cast<double>(classes.p[c]) * d * d;
    }
  }
  mean = mu_best;
  sigma = std::sqrt(var);
  return true;
}

bool predict_axis_mixture(const ClassDistribution& classes, SlipAxis axis, double pitch, double roll,
                          const SlipModel& model, double min_mass, double& mean, double& sigma) {
  double mass = 0.0;
  double sum_mu = 0.0;
  double sum_second = 0.0;
  for (std::int32_t c = 0; c < classes.class_count && c < kMaxTerrainClasses; ++c) {
    const double p = classes.p[c];
    if (p <= 0.0) continue;
    double mu = 0.0;
    double s = 0.0;
    if (!model.predict(c, axis, pitch, roll, mu, s)) continue;
    mass += p;
    sum_mu += p * mu;
    sum_second += p * (s * s + mu * mu);
  }
  if (mass < min_mass || mass <= 0.0) return false;
  mean = sum_mu / mass;
  double var = sum_second / mass - mean * mean;
  if (var < 0.0) var = 0.0;  // rounding
  sigma = std::sqrt(var / mass);
  return true;
}

}  // namespace

ClassDistribution vote_with_neighbours(const ClassDistribution& own, const ClassDistribution* const* neighbours,
                                       int count, float centre_weight) {
  if (!(centre_weight > 0.0f) || !own.valid() || neighbours == nullptr) return own;
  ClassDistribution out = own;
  float wsum = centre_weight;
  for (std::int32_t c = 0; c < own.class_count; ++c) out.p[c] = own.p[c] * centre_weight;
  int used = 0;
  for (int i = 0; i < count; ++i) {
    const ClassDistribution* n = neighbours[i];
    if (n == nullptr || !n->valid() || n->class_count != own.class_count) continue;
    for (std::int32_t c = 0; c < own.class_count; ++c) out.p[c] += n->p[c];
    wsum += 1.0f;
    ++used;
  }
  if (used == 0) return own;
  out.best = kNoClass;
  out.confidence = 0.0f;
  for (std::int32_t c = 0; c < own.class_count; ++c) {
    out.p[c] /= wsum;
    if (out.best == kNoClass || out.p[c] > out.confidence) {
      out.best = c;
      out.confidence = out.p[c];
    }
  }
  return out;
}

bool predict_cell_slip(const ClassDistribution& classes, double pitch_rad, double roll_rad, const SlipModel& model,
                       const SlipPredictorConfig& config, SlipPrediction& out) {
  out = SlipPrediction{};
  if (!classes.valid() || !std::isfinite(pitch_rad) || !std::isfinite(roll_rad)) return false;
  if (classes.confidence < config.min_class_confidence) return false;
  bool any = false;
  bool x_known = false;
  for (int a = 0; a < kSlipAxes; ++a) {
    const auto axis = static_cast<SlipAxis>(a);
    double mean = 0.0;
    double sigma = 0.0;
    const bool valid = config.mode == SlipMixMode::WinnerTakeAll
                           ? predict_axis_wta(classes, axis, pitch_rad, roll_rad, model, mean, sigma)
                           : predict_axis_mixture(classes, axis, pitch_rad, roll_rad, model,
                                                  config.min_valid_mass, mean, sigma);
    if (valid) {
      // Forward and lateral slip are bounded by physics: 100% is no progress at all, -100% is
      // moving twice as far as commanded (downhill skid). A local linear model extrapolated to a
      // field's edge can exceed that; the bound is applied, its σ kept.
      if (axis != SlipAxis::Yaw) mean = mean > kMaxSlipPct ? kMaxSlipPct : (mean < -kMaxSlipPct ? -kMaxSlipPct : mean);
      out.slip_pct[a] = mean;
      out.sigma_pct[a] = sigma;
      any = true;
      if (axis == SlipAxis::X) x_known = true;
    }
  }
  // A cell is known only when forward slip (what the planner and the rover care about) is known.
  out.known = any && x_known;
  return out.known;
}

}  // namespace slipnav
