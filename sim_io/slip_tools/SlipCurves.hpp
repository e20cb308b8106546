#pragma once
// Slip curves (ground tool): per terrain class, learn slip X as a function of slope from a
// time-ordered sequence of (pitch, roll, slip) examples, train on the first part and test on the
// rest (in time order, as the thesis), with our SlipRegressor (LWPR) and the MLP baseline side by
// side; report held-out RMS errors, the behaviour on slopes never seen (steep downslopes), and plot
// the learned curves against the truth curve to PNG (OpenCV drawing; axes, labels, units).
// Sources of examples: a simulated stream's truth/steps.csv, or a synthetic traverse over the
// simulator's per-class slip-versus-slope truth curves (sim_io/sim/SlipModel.hpp).
//   slipnav slip-curves --out DIR [--scenario lagr-offroad] [--seed 1] [--steps 800]
//                       [--train-fraction 0.5] [--epochs 1] [--stream STREAM_DIR]
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "components/slip_regressor/SlipRegressor.hpp"
#include "sim_io/slip_tools/Mlp.hpp"

namespace slipnav::ground {

struct SlipSample {
  std::int32_t cls = 0;
  double pitch_deg = 0.0, roll_deg = 0.0;
  double slip_x_pct = 0.0;   // measured (noisy)
  double truth_x_pct = 0.0;  // the noiseless curve at this slope (NaN when unknown)
};

using TruthCurve = std::function<double(double pitch_deg, double roll_deg)>;  // slip X percent

struct SlipCurveOptions {
  double train_fraction = 0.5;
  int epochs = 1;               // LWPR passes over the training part (1 = online, as on the rover)
  MlpConfig mlp{};
  LwprConfig lwpr = SlipRegressorConfig::default_lwpr();  // per (class, axis) model
  double probe_pitch_deg = -20.0;  // a slope outside the training range (steep downslope)
  std::string png_dir;          // empty: no plots
};

struct SlipCurveResult {
  std::string name;
  std::int32_t cls = 0;
  std::size_t n_train = 0, n_test = 0;
  double train_pitch_min = 0, train_pitch_max = 0;
  double rms_lwpr = 0;          // over the held-out steps LWPR answered
  std::size_t lwpr_unanswered = 0;
  double rms_mlp = 0;           // over every held-out step
  double rms_lwpr_vs_truth = 0;  // learned curve vs noiseless truth on the answered held-out steps
  double rms_mlp_vs_truth = 0;
  std::size_t lwpr_fields = 0;
  // At probe_pitch_deg, roll 0:
  bool probe_lwpr_valid = false;
  double probe_lwpr = 0, probe_mlp = 0, probe_truth = 0;
  std::string png;
};

// samples: time-ordered; classes with fewer than 20 samples are skipped. truth[c] may be empty.
std::vector<SlipCurveResult> evaluate_slip_curves(const std::vector<SlipSample>& samples,
                                                  const std::vector<std::string>& class_names,
                                                  const std::vector<TruthCurve>& truth, const SlipCurveOptions& options);

// A synthetic traverse per class: pitch sweeps about [-5, 17] deg (LAGR-like), roll +-6 deg, slip =
// truth + slowly varying noise (AR(1), sigma noise_pct). Deterministic for a seed.
std::vector<SlipSample> synthetic_traverse(const std::vector<TruthCurve>& truth, const std::vector<double>& noise_pct,
                                           int steps_per_class, std::uint64_t seed);

// Reads a simulated stream's truth/steps.csv (valid steps only). False with a message on error.
bool read_truth_steps(const std::string& path, std::vector<SlipSample>& out, int& class_count, std::string* error);

}  // namespace slipnav::ground
