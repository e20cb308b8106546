#pragma once
// DenseLwpr: the straightforward LWPR, written the way the MATLAB/Edinburgh reference reads:
// every receptive field holds Eigen dynamic vectors and matrices (heap blocks per field), a
// std::vector of fields grows as fields are created, projections and residuals are recomputed in
// temporaries on every call. Same algorithm and defaults as components/lwpr/Lwpr (diagonal D,
// two PLS projections, no meta learning), so the two agree to rounding: it is the reference for
// the flight implementation's benchmark (bench_lwpr) and an independent check of its arithmetic
// (test_slip_tools). Ground/test code only: it allocates freely.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <vector>

#include "components/lwpr/Lwpr.hpp"

namespace slipnav::ground {

class DenseLwpr {
 public:
  explicit DenseLwpr(const LwprConfig& c) : cfg_(c), n_(c.n_in), R_(c.n_in > 1 ? 2 : 1) {}

  struct Field {
    Eigen::VectorXd c, d, m, alpha, mean_x, var_x;
    double beta0 = 0;
    Eigen::VectorXd beta;
    Eigen::MatrixXd u, p, sxy, sxres;  // n x R
    Eigen::VectorXd sss2, ssyres, h, r, sum_w, sum_e_cv2, n_data, lambda, s;
    double sum_e2 = 0, ssp = 0;
    bool trustworthy = false;
  };

  std::size_t field_count() const { return rfs_.size(); }

  void update(const double* x_raw, double y_raw) {
    Eigen::VectorXd x(n_);
    for (int j = 0; j < n_; ++j) x(j) = x_raw[j] / cfg_.norm_in[j];
    const double y = y_raw / cfg_.norm_out;
    if (rfs_.empty()) {
      rfs_.push_back(make_field(x, y, nullptr));
      return;
    }
    double w1 = 0, w2 = 0;
    std::size_t i1 = 0, i2 = 0;
    for (std::size_t i = 0; i < rfs_.size(); ++i) {
      Field& f = rfs_[i];
      const Eigen::VectorXd dx = x - f.c;
      const double q = dx.cwiseProduct(f.d).dot(dx);
      const double w = std::exp(-0.5 * q);
      if (w > w1) {
        w2 = w1;
        i2 = i1;
        w1 = w;
        i1 = i;
      } else if (w > w2) {
        w2 = w;
        i2 = i;
      }
      if (w > cfg_.update_cutoff) update_field(f, x, y, w);
    }
    if (w1 <= cfg_.w_gen) {
      const Field* t = (w1 > 0.1 * cfg_.w_gen && rfs_[i1].trustworthy) ? &rfs_[i1] : nullptr;
      Field nf = make_field(x, y, t);
      rfs_.push_back(nf);
    }
    if (w2 > cfg_.w_prune) {
      const std::size_t victim = rfs_[i2].d.sum() > rfs_[i1].d.sum() ? i2 : i1;
      rfs_.erase(rfs_.begin() + static_cast<std::ptrdiff_t>(victim));
    }
  }

  LwprPrediction predict(const double* x_raw) const {
    LwprPrediction out;
    Eigen::VectorXd x(n_);
    for (int j = 0; j < n_; ++j) x(j) = x_raw[j] / cfg_.norm_in[j];
    double yp = 0, sw = 0, conf = 0, swyy = 0;
    for (const Field& f : rfs_) {
      const Eigen::VectorXd dx = x - f.c;
      const double w = std::exp(-0.5 * dx.cwiseProduct(f.d).dot(dx));
      out.max_w = std::max(out.max_w, w);
      if (!(w > cfg_.predict_cutoff) || !f.trustworthy) continue;
      Eigen::VectorXd s = project(x - f.mean_x, f.u, f.p);
      if (f.n_data(R_ - 1) <= 2.0 * n_) s(R_ - 1) = 0;
      const double yi = f.beta.dot(s) + f.beta0;
      const double sigma2 = f.sum_e_cv2(R_ - 1) / (f.sum_w(R_ - 1) - f.ssp) *
                            (1 + w * s.cwiseProduct(s).cwiseQuotient(f.sss2).sum());
      conf += w * sigma2;
      swyy += w * yi * yi;
      yp += w * yi;
      sw += w;
      ++out.fields_used;
    }
    if (sw > 0) {
      yp /= sw;
      out.value = yp * cfg_.norm_out;
      out.confidence = std::sqrt(std::fabs(conf + swyy - sw * yp * yp)) / sw * cfg_.norm_out;
      out.valid = true;
    }
    return out;
  }

 private:
  Field make_field(const Eigen::VectorXd& x, double y, const Field* t) const {
    Field f;
    f.c = x;
    if (t != nullptr) {
      f.d = t->d;
      f.m = t->m;
      f.alpha = t->alpha;
    } else {
      f.d = Eigen::VectorXd::Constant(n_, cfg_.init_d);
      f.m = Eigen::VectorXd::Constant(n_, std::sqrt(cfg_.init_d));
      f.alpha = Eigen::VectorXd::Constant(n_, cfg_.init_alpha);
    }
    f.mean_x = Eigen::VectorXd::Zero(n_);
    f.var_x = Eigen::VectorXd::Zero(n_);
    f.beta0 = y;
    f.beta = Eigen::VectorXd::Zero(R_);
    f.u = Eigen::MatrixXd::Identity(n_, R_);
    f.p = Eigen::MatrixXd::Identity(n_, R_);
    f.sxy = Eigen::MatrixXd::Zero(n_, R_);
    f.sxres = Eigen::MatrixXd::Zero(n_, R_);
    f.sss2 = Eigen::VectorXd::Constant(R_, cfg_.init_s2);
    f.ssyres = Eigen::VectorXd::Zero(R_);
    f.h = Eigen::VectorXd::Zero(R_);
    f.r = Eigen::VectorXd::Zero(R_);
    f.sum_w = Eigen::VectorXd::Constant(R_, 1e-10);
    f.sum_e_cv2 = Eigen::VectorXd::Zero(R_);
    f.n_data = Eigen::VectorXd::Constant(R_, 1e-10);
    f.lambda = Eigen::VectorXd::Constant(R_, cfg_.init_lambda);
    f.s = Eigen::VectorXd::Zero(R_);
    return f;
  }

  Eigen::VectorXd project(Eigen::VectorXd x, const Eigen::MatrixXd& u, const Eigen::MatrixXd& p,
                          Eigen::MatrixXd* xres = nullptr) const {
    Eigen::VectorXd s(R_);
    for (int k = 0; k < R_; ++k) {
      if (xres != nullptr) xres->col(k) = x;
      s(k) = u.col(k).dot(x);
      x -= p.col(k) * s(k);
    }
    return s;
  }

  void update_field(Field& f, const Eigen::VectorXd& x, double y, double w) const {
    const double swl = f.sum_w(0) * f.lambda(0);
    f.mean_x = (swl * f.mean_x + w * x) / (swl + w);
    f.var_x = (swl * f.var_x + w * (x - f.mean_x).cwiseAbs2()) / (swl + w);
    f.beta0 = (swl * f.beta0 + w * y) / (swl + w);
    const Eigen::VectorXd xmz = x - f.mean_x;
    const double ymz = y - f.beta0;
    Eigen::MatrixXd xres(n_, R_);
    const Eigen::VectorXd s = project(xmz, f.u, f.p, &xres);
    Eigen::VectorXd yres = f.beta.cwiseProduct(s);
    for (int k = 1; k < R_; ++k) yres(k) += yres(k - 1);
    yres = Eigen::VectorXd::Constant(R_, ymz) - yres;
    const Eigen::VectorXd e_cv = yres;
    // yt = (ymz, yres(0..R-2)); built by block assignment (element writes into a fresh dynamic
    // vector trip GCC's -Wnull-dereference on armhf).
    Eigen::VectorXd yt = Eigen::VectorXd::Constant(R_, ymz);
    if (R_ > 1) yt.tail(R_ - 1) = yres.head(R_ - 1);
    const Eigen::VectorXd lambda_slow = (0.9 + 0.1 * f.lambda.array()).matrix();
    f.sxy = f.sxy * lambda_slow.asDiagonal() + w * xres * yt.asDiagonal();
    const Eigen::VectorXd unorm = f.sxy.colwise().norm().transpose();
    if ((unorm.array() > 1e-12).all()) f.u = f.sxy * unorm.cwiseInverse().asDiagonal();
    f.sss2 = f.lambda.cwiseProduct(f.sss2) + w * s.cwiseAbs2();
    f.ssyres = f.lambda.cwiseProduct(f.ssyres) + w * yt.cwiseProduct(s);
    f.sxres = f.sxres * f.lambda.asDiagonal() + w * xres * s.asDiagonal();
    const Eigen::VectorXd inv_s2 = f.sss2.cwiseInverse();
    f.beta = f.ssyres.cwiseQuotient((f.sss2.array() + cfg_.ridge).matrix());  // LwprConfig::ridge
    f.p = f.sxres * inv_s2.asDiagonal();
    f.ssp = f.lambda(R_ - 1) * f.ssp + w * w * s.cwiseAbs2().cwiseProduct(inv_s2).sum();
    f.s = project(xmz, f.u, f.p);
    if (f.n_data(R_ - 1) <= 2.0 * n_) f.s(R_ - 1) = 0;
    const double e = ymz - f.beta.dot(f.s);
    if (f.n_data(0) * (1 - f.lambda(0)) > 0.1) {
      f.sum_e_cv2 = f.lambda.cwiseProduct(f.sum_e_cv2) + w * e_cv.cwiseAbs2();
      f.sum_e2 = f.sum_e2 * f.lambda(R_ - 1) + w * e * e;
    }
    const double ecv = e_cv(R_ - 1);
    if ((f.n_data.array() > 2.0 * n_).all()) f.trustworthy = true;
    if (cfg_.update_d && f.n_data(0) > 0.1 / (1 - f.lambda(0))) {
      Eigen::VectorXd ok(R_);
      for (int k = 0; k < R_; ++k) ok(k) = f.n_data(k) > 0.1 / (1 - f.lambda(k)) ? 1.0 : 0.0;
      const Eigen::VectorXd ps = f.s.cwiseQuotient(f.sss2).cwiseProduct(ok);
      const double h = w * ps.dot(f.s);
      const double W = f.sum_w(0) * f.lambda(0) + w;
      const double E = f.sum_e_cv2(R_ - 1);
      const double tm = std::min(1.0, std::pow(f.sum_e2 / (E + 1e-10), 4));
      const double dj1dw = -E / (W * W) + 1 / W * (ecv * ecv - (2 * ps * e).dot(f.h) - (2 * ps.cwiseAbs2()).dot(f.r));
      const Eigen::VectorXd dx = x - f.c;
      const Eigen::VectorXd dwdm = (dx.cwiseAbs2().cwiseProduct(2 * f.m)) * (-0.5 * w);
      const Eigen::VectorXd dj2dm = 2 * (cfg_.penalty / n_) * f.d.cwiseProduct(2 * f.m);
      const Eigen::VectorXd djdm = dwdm * dj1dw + w / W * dj2dm;
      const double max_m = f.m.cwiseAbs().maxCoeff();
      Eigen::VectorXd delta = f.alpha.cwiseProduct(djdm) * tm;
      for (int j = 0; j < n_; ++j) {
        if (delta(j) > 0.1 * max_m) {
          f.alpha(j) *= 0.5;  // step too large: slow down and skip it
        } else {
          f.m(j) -= delta(j);
          f.d(j) = f.m(j) * f.m(j);
        }
      }
      const double omh = 1 - h;
      if (omh != 0.0) {
        for (int k = 0; k < R_; ++k) {
          if (ok(k) == 0.0) continue;
          f.h(k) = f.lambda(k) * f.h(k) + (w / omh) * f.s(k) * ecv * tm;
          f.r(k) = f.lambda(k) * f.r(k) + (w * w * ecv * ecv / omh) * f.s(k) * f.s(k) * tm;
        }
      }
    }
    f.sum_w = f.sum_w.cwiseProduct(f.lambda) + Eigen::VectorXd::Constant(R_, w);
    f.n_data = f.n_data.cwiseProduct(f.lambda) + Eigen::VectorXd::Ones(R_);
    f.lambda = cfg_.tau_lambda * f.lambda + Eigen::VectorXd::Constant(R_, cfg_.final_lambda * (1 - cfg_.tau_lambda));
  }

  LwprConfig cfg_;
  int n_, R_;
  std::vector<Field> rfs_;
};

}  // namespace slipnav::ground
