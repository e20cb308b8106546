#include "sim_io/slip_tools/Mlp.hpp"

#include <cmath>

#include "components/lwpr/CrossFunction.hpp"

namespace slipnav::ground {

double Mlp::train(const std::vector<double>& xv, const std::vector<double>& yv, int n_in) {
  n_in_ = n_in;
  const int n = static_cast<int>(yv.size());
  const int h = cfg_.hidden;
  Eigen::MatrixXd X(n_in, n);
  Eigen::RowVectorXd Y(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n_in; ++j) X(j, i) = xv[static_cast<std::size_t>(i * n_in + j)];
    Y(i) = yv[static_cast<std::size_t>(i)];
  }
  mean_ = X.rowwise().mean();
  scale_ = ((X.colwise() - mean_).array().square().rowwise().mean().sqrt() + 1e-9).matrix();
  X = (X.colwise() - mean_).array().colwise() / scale_.array();
  y_mean_ = Y.mean();
  y_scale_ = std::sqrt((Y.array() - y_mean_).square().mean()) + 1e-9;
  Y = (Y.array() - y_mean_) / y_scale_;

  cross::Rng rng(cfg_.seed);
  auto init = [&](Eigen::MatrixXd& m, int rows, int cols) {
    m.resize(rows, cols);
    const double s = std::sqrt(1.0 / cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) m(r, c) = s * rng.normal();
    }
  };
  init(w1_, h, n_in);
  init(w2_, h, h);
  Eigen::MatrixXd w3m;
  init(w3m, 1, h);
  w3_ = w3m.row(0).transpose();
  b1_ = Eigen::VectorXd::Zero(h);
  b2_ = Eigen::VectorXd::Zero(h);
  b3_ = 0.0;

  // Adam moments.
  Eigen::MatrixXd m1 = Eigen::MatrixXd::Zero(h, n_in), v1 = m1, m2 = Eigen::MatrixXd::Zero(h, h), v2 = m2;
  Eigen::VectorXd mb1 = Eigen::VectorXd::Zero(h), vb1 = mb1, mb2 = mb1, vb2 = mb1, m3 = mb1, v3 = mb1;
  double mb3 = 0, vb3 = 0;
  const double beta1 = 0.9, beta2 = 0.999, eps = 1e-8, lr = cfg_.learning_rate, wd = cfg_.weight_decay;
  double mse = 0.0;
  for (int it = 1; it <= cfg_.iterations; ++it) {
    const Eigen::MatrixXd A1 = ((w1_ * X).colwise() + b1_).array().tanh().matrix();
    const Eigen::MatrixXd A2 = ((w2_ * A1).colwise() + b2_).array().tanh().matrix();
    const Eigen::RowVectorXd out = (w3_.transpose() * A2).array() + b3_;
    const Eigen::RowVectorXd err = out - Y;
    mse = err.squaredNorm() / n;
    const Eigen::RowVectorXd d3 = 2.0 * err / n;
    const Eigen::VectorXd gw3 = A2 * d3.transpose() + wd * w3_;
    const double gb3 = d3.sum();
    const Eigen::MatrixXd d2 = ((w3_ * d3).array() * (1.0 - A2.array().square())).matrix();
    const Eigen::MatrixXd gw2 = d2 * A1.transpose() + wd * w2_;
    const Eigen::VectorXd gb2 = d2.rowwise().sum();
    const Eigen::MatrixXd d1 = ((w2_.transpose() * d2).array() * (1.0 - A1.array().square())).matrix();
    const Eigen::MatrixXd gw1 = d1 * X.transpose() + wd * w1_;
    const Eigen::VectorXd gb1 = d1.rowwise().sum();
    const double c1 = 1.0 - std::pow(beta1, it), c2 = 1.0 - std::pow(beta2, it);
    auto step = [&](auto& w, auto& m, auto& v, const auto& g) {
      m = beta1 * m + (1 - beta1) * g;
      v = beta2 * v + (1 - beta2) * g.cwiseAbs2();
      w.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
    };
    step(w1_, m1, v1, gw1);
    step(b1_, mb1, vb1, gb1);
    step(w2_, m2, v2, gw2);
    step(b2_, mb2, vb2, gb2);
    step(w3_, m3, v3, gw3);
    mb3 = beta1 * mb3 + (1 - beta1) * gb3;
    vb3 = beta2 * vb3 + (1 - beta2) * gb3 * gb3;
    b3_ -= lr * (mb3 / c1) / (std::sqrt(vb3 / c2) + eps);
  }
  return mse * y_scale_ * y_scale_;
}

double Mlp::predict(const double* x) const {
  Eigen::VectorXd in(n_in_);
  for (int j = 0; j < n_in_; ++j) in(j) = (x[j] - mean_(j)) / scale_(j);
  const Eigen::VectorXd a1 = (w1_ * in + b1_).array().tanh().matrix();
  const Eigen::VectorXd a2 = (w2_ * a1 + b2_).array().tanh().matrix();
  return (w3_.dot(a2) + b3_) * y_scale_ + y_mean_;
}

}  // namespace slipnav::ground
