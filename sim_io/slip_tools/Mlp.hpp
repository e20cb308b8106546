#pragma once
// A small multilayer perceptron (ground tool and tests only; Eigen, allocates): the neural-network
// baseline of the thesis's comparison (§2.9). Inputs are standardised with the training set's mean
// and standard deviation, two tanh hidden layers, a linear output; trained offline, full batch,
// with Adam on the mean squared error plus a small L2 weight decay. Deterministic for a seed.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace slipnav::ground {

struct MlpConfig {
  int hidden = 16;          // units per hidden layer (two layers)
  int iterations = 3000;    // full-batch Adam steps
  double learning_rate = 0.01;
  double weight_decay = 1e-5;
  std::uint64_t seed = 1;
};

class Mlp {
 public:
  explicit Mlp(const MlpConfig& c = MlpConfig{}) : cfg_(c) {}
  // x: n rows of n_in inputs (row-major), y: n outputs. Returns the final training MSE.
  double train(const std::vector<double>& x, const std::vector<double>& y, int n_in);
  double predict(const double* x) const;

 private:
  MlpConfig cfg_;
  int n_in_ = 0;
  Eigen::VectorXd mean_, scale_;
  double y_mean_ = 0.0, y_scale_ = 1.0;
  Eigen::MatrixXd w1_, w2_;
  Eigen::VectorXd b1_, b2_, w3_;
  double b3_ = 0.0;
};

}  // namespace slipnav::ground
