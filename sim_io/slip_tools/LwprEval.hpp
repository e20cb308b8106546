#pragma once
// Ground-side LWPR evaluation: CSV data sets, training in shuffled epochs, test nMSE and mean
// update/predict time (steady clock, ground tool only), the LWPR paper's "cross" data set.
//   slipnav lwpr-eval --train TRAIN.csv --test TEST.csv --out DIR [--epochs E] [--init-d D]
//                     [--init-alpha A] [--w-gen W] [--penalty P] [--max-fields N] [--seed S]
//   slipnav lwpr-eval --cross --out DIR [...]   writes DIR/cross_train.csv, DIR/cross_test.csv
//                                               (2000 noisy samples, sigma 0.1; 41x41 noiseless
//                                               grid on [-1,1]^2) and evaluates them
// CSV: one header line, then rows of n_in input columns followed by one output column.
#include <cstdint>
#include <string>
#include <vector>

#include "components/lwpr/Lwpr.hpp"

namespace slipnav::ground {

struct Dataset {
  int n_in = 0;
  std::vector<double> x;  // row-major, n_in per sample
  std::vector<double> y;
  std::size_t size() const { return y.size(); }
};

// Reads a CSV data set. False (with a message in *error) on a missing file, a bad number, a row
// with the wrong column count, or more than kLwprMaxInputs inputs.
bool read_csv_dataset(const std::string& path, Dataset& out, std::string* error);
bool write_csv_dataset(const std::string& path, const Dataset& d, const std::vector<std::string>& header);

// The cross data sets (portable PRNG; identical on every platform for a seed).
Dataset make_cross_training(std::uint64_t seed, int n = 2000, double sigma = 0.1);
Dataset make_cross_test();

struct LwprEvalResult {
  double nmse = 0.0;  // mean squared error / variance of the test outputs (invalid -> predicted 0)
  double mse = 0.0;
  std::size_t receptive_fields = 0;
  std::size_t invalid_predictions = 0;
  double update_ns = 0.0;   // mean per update call
  double predict_ns = 0.0;  // mean per predict call
  std::uint64_t fields_refused = 0;
};

// Trains `model` (already initialised) for `epochs` shuffled passes over train, then tests.
LwprEvalResult evaluate_lwpr(Lwpr& model, const Dataset& train, const Dataset& test, int epochs,
                             std::uint64_t shuffle_seed);

}  // namespace slipnav::ground
