#pragma once
// SlipPredictor: f(Z | A, G) = Σ_T P(T | A) f(Z | T, G) for one map cell (thesis 2.6).
// Inputs: the cell's class distribution P(T | A) (from the map-cell index), its slopes along the
// query heading (pitch, roll), and the per-terrain slip models f(Z | T, G) (learned LWPR).
// Output: predicted slip per axis with an uncertainty, or "unknown" — never a silent zero.
//  - WinnerTakeAll: the most probable class's model. σ² = σ_T*² + Σ_{T≠T*} P(T) (μ_T − μ_T*)²:
//    the regressor's own confidence plus the spread the class doubt could cause.
//  - SoftMixture: the mixture mean over classes whose model has a valid answer, renormalised by
//    their probability mass m; σ² = mixture variance (Σ P(T)(σ_T² + μ_T²)/m − μ²), inflated by 1/m.
//    Unknown when m < min_valid_mass (the classes we cannot answer for are too likely).
// Predicted X and Y slip are bounded to ±kMaxSlipPct.
#include <cstdint>

#include "components/interfaces/Slip.hpp"
#include "components/interfaces/Terrain.hpp"

namespace slipnav {

constexpr double kMaxSlipPct = 100.0;  // |slip X|, |slip Y| bound of a prediction

enum class SlipMixMode : std::uint8_t { WinnerTakeAll = 0, SoftMixture = 1 };

struct SlipPredictorConfig {
  SlipMixMode mode = SlipMixMode::SoftMixture;
  double min_valid_mass = 0.5;  // SoftMixture: probability mass that must have valid answers
  double min_class_confidence = 0.0;  // below this P(best) the cell is unknown (0 = accept all)
};

// Predicts slip for every axis the model answers. Returns out.known.
// Terrain evidence of a cell voted with its neighbours': p = (w·own + Σ valid neighbours) / (w + n),
// best and confidence recomputed. Neighbours that are null, invalid or of another class count are
// skipped; with centre_weight <= 0 (or no usable neighbour) `own` is returned unchanged.
ClassDistribution vote_with_neighbours(const ClassDistribution& own, const ClassDistribution* const* neighbours,
                                       int count, float centre_weight);

bool predict_cell_slip(const ClassDistribution& classes, double pitch_rad, double roll_rad, const SlipModel& model,
                       const SlipPredictorConfig& config, SlipPrediction& out);

}  // namespace slipnav
