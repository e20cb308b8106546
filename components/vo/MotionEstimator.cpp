#include "components/vo/MotionEstimator.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

namespace slipnav::vo {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Jacobian of (u, v, ur) with respect to the camera-frame point p.
Eigen::Matrix3d projection_jacobian(const StereoCamera& cam, const Eigen::Vector3d& p) {
  const double iz = 1.0 / p.z(), iz2 = iz * iz;
  Eigen::Matrix3d j;
  j << cam.fx * iz, 0, -cam.fx * p.x() * iz2, 0, cam.fy * iz, -cam.fy * p.y() * iz2, cam.fx * iz, 0,
      -cam.fx * (p.x() - cam.baseline_m) * iz2;
  return j;
}

// Squared error of one observation set (ur used when has_ur), largest coordinate error in max_abs.
double obs_error(const StereoCamera& cam, const Eigen::Vector3d& p, float u, float v, float ur, bool has_ur,
                 double* max_abs) {
  double pu = 0, pv = 0, pur = 0;
  if (!project(cam, p, &pu, &pv, &pur)) {
    *max_abs = 1e9;
    return 1e18;
  }
  const double eu = pu - u, ev = pv - v, er = has_ur ? pur - ur : 0.0;
  *max_abs = std::fmax(std::fabs(eu), std::fmax(std::fabs(ev), std::fabs(er)));
  return eu * eu + ev * ev + er * er;
}

bool kabsch(const Eigen::Vector3d a[3], const Eigen::Vector3d b[3], Eigen::Matrix3d* r, Eigen::Vector3d* t) {
  const Eigen::Vector3d ca = (a[0] + a[1] + a[2]) / 3.0, cb = (b[0] + b[1] + b[2]) / 3.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) h.noalias() += (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1.0;
  r->noalias() = svd.matrixV() * d * svd.matrixU().transpose();
  *t = cb - (*r) * ca;
  return r->allFinite() && t->allFinite();
}

}  // namespace

const char* to_string(MotionVerdict v) {
  switch (v) {
    case MotionVerdict::Ok: return "ok";
    case MotionVerdict::TooFewPoints: return "too_few_points";
    case MotionVerdict::TooFewInliers: return "too_few_inliers";
    case MotionVerdict::Degenerate: return "degenerate";
    case MotionVerdict::Implausible: return "implausible";
  }
  return "?";
}

bool project(const StereoCamera& cam, const Eigen::Vector3d& p, double* u, double* v, double* ur) {
  if (!(p.z() > 0.05)) return false;
  const double iz = 1.0 / p.z();
  *u = cam.fx * p.x() * iz + cam.cx;
  *v = cam.fy * p.y() * iz + cam.cy;
  *ur = cam.fx * (p.x() - cam.baseline_m) * iz + cam.cx;
  return true;
}

Eigen::Vector3d triangulate(const StereoCamera& cam, double u, double v, double disparity) {
  const double z = cam.fx * cam.baseline_m / disparity;
  return Eigen::Vector3d((u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z);
}

void MotionEstimator::begin(const StereoCamera& cam, const MotionConfig& config, Correspondence* corr,
                            std::int32_t n, const Eigen::Matrix3d& prior_r, const Eigen::Vector3d& prior_t,
                            std::uint64_t frame_index) {
  cam_ = cam;
  config_ = config;
  corr_ = corr;
  n_ = n;
  n_stereo_ = 0;
  for (std::int32_t i = 0; i < n; ++i) n_stereo_ += corr[i].cur_stereo ? 1 : 0;
  done_ = 0;
  rng_ = (config.seed ^ (frame_index * 0x9E3779B97F4A7C15ULL)) | 1ULL;
  best_r_ = prior_r;
  best_t_ = prior_t;
  best_score_ = score(prior_r, prior_t);
}

std::uint64_t MotionEstimator::next_random() {
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 7;
  rng_ ^= rng_ << 17;
  return rng_;
}

double MotionEstimator::score(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) const {
  const double thr2 = config_.inlier_px * config_.inlier_px;
  double s = 0;
  for (std::int32_t i = 0; i < n_; ++i) {
    const Correspondence& c = corr_[i];
    double max_abs = 0;
    const double e2 = obs_error(cam_, r * c.x_kf + t, c.u, c.v, c.ur, c.cur_stereo, &max_abs);
    const double cap = (c.cur_stereo ? 3.0 : 2.0) * thr2;
    s += e2 < cap ? e2 : cap;
  }
  return s;
}

bool MotionEstimator::sample_hypothesis(Eigen::Matrix3d* r, Eigen::Vector3d* t) {
  std::int32_t idx[3] = {-1, -1, -1};
  const float min_sep = 0.05f * static_cast<float>(cam_.width);
  // Bounded draws: stereo points, distinct and apart in the image.
  for (int k = 0, tries = 0; k < 3 && tries < 64; ++tries) {
    const std::int32_t i = static_cast<std::int32_t>(next_random() % static_cast<std::uint64_t>(n_));
    if (!corr_[i].cur_stereo) continue;
    bool ok = true;
    for (int j = 0; j < k; ++j) {
      const float du = corr_[i].u - corr_[idx[j]].u, dv = corr_[i].v - corr_[idx[j]].v;
      ok = ok && du * du + dv * dv >= min_sep * min_sep;
    }
    if (ok) idx[k++] = i;
  }
  if (idx[2] < 0) return false;
  Eigen::Vector3d a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = corr_[idx[k]].x_kf;
    b[k] = corr_[idx[k]].x_cur;
  }
  if ((a[1] - a[0]).cross(a[2] - a[0]).norm() < 1e-6) return false;
  return kabsch(a, b, r, t);
}

bool MotionEstimator::run_ransac(std::int32_t iterations) {
  if (n_stereo_ < 3) {
    done_ = config_.ransac_iterations;
    return true;
  }
  for (std::int32_t k = 0; k < iterations && done_ < config_.ransac_iterations; ++k, ++done_) {
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    if (!sample_hypothesis(&r, &t)) continue;
    const double s = score(r, t);
    if (s < best_score_) {
      best_score_ = s;
      best_r_ = r;
      best_t_ = t;
    }
  }
  return done_ >= config_.ransac_iterations;
}

std::int32_t MotionEstimator::mark_inliers(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  std::int32_t count = 0;
  const Eigen::Matrix3d rt = r.transpose();
  for (std::int32_t i = 0; i < n_; ++i) {
    Correspondence& c = corr_[i];
    double fwd = 0, back = 0;
    (void)obs_error(cam_, r * c.x_kf + t, c.u, c.v, c.ur, c.cur_stereo, &fwd);
    if (c.cur_stereo) (void)obs_error(cam_, rt * (c.x_cur - t), c.kf_u, c.kf_v, c.kf_ur, true, &back);
    c.inlier = fwd <= config_.inlier_px && back <= config_.inlier_px;
    count += c.inlier ? 1 : 0;
  }
  return count;
}

double MotionEstimator::gauss_newton(Eigen::Matrix3d* r, Eigen::Vector3d* t, Mat6* info, double* sq) {
  std::int32_t m = 0;
  for (std::int32_t it = 0; it < config_.gn_iterations; ++it) {
    Mat6 h = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    double s = 0;
    m = 0;
    const Eigen::Matrix3d rt = r->transpose();
    for (std::int32_t i = 0; i < n_; ++i) {
      const Correspondence& c = corr_[i];
      if (!c.inlier) continue;
      for (int dir = 0; dir < (c.cur_stereo ? 2 : 1); ++dir) {
        Eigen::Vector3d p;
        Mat36 jp;
        Eigen::Vector3d obs;
        if (dir == 0) {
          p.noalias() = (*r) * c.x_kf + *t;
          jp.leftCols<3>() = -skew(p);
          jp.rightCols<3>() = Eigen::Matrix3d::Identity();
          obs = Eigen::Vector3d(c.u, c.v, c.ur);
        } else {
          p.noalias() = rt * (c.x_cur - *t);
          jp.leftCols<3>().noalias() = rt * skew(c.x_cur);
          jp.rightCols<3>() = -rt;
          obs = Eigen::Vector3d(c.kf_u, c.kf_v, c.kf_ur);
        }
        double pu = 0, pv = 0, pur = 0;
        if (!project(cam_, p, &pu, &pv, &pur)) continue;
        const int rows = (dir == 0 && !c.cur_stereo) ? 2 : 3;
        Eigen::Vector3d e(pu - obs.x(), pv - obs.y(), pur - obs.z());
        Mat36 j;
        j.noalias() = projection_jacobian(cam_, p) * jp;
        if (rows == 2) {
          e.z() = 0;
          j.row(2).setZero();
        }
        const double en = e.norm();
        const double w = en <= config_.huber_px ? 1.0 : config_.huber_px / en;
        h.noalias() += w * j.transpose() * j;
        g.noalias() += w * j.transpose() * e;
        s += w * e.squaredNorm();
        m += rows;
      }
    }
    *info = h;
    *sq = s;
    if (m < 12) return -1.0;
    const Vec6 delta = -h.ldlt().solve(g);
    if (!delta.allFinite()) return -1.0;
    const Eigen::Vector3d w = delta.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dr =
        angle > 1e-12 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    *r = dr * (*r);
    *t = dr * (*t) + delta.tail<3>();
    if (delta.squaredNorm() < 1e-16) break;
  }
  return static_cast<double>(m);
}

double MotionEstimator::spread() const {
  float u0 = 1e9f, u1 = -1e9f, v0 = 1e9f, v1 = -1e9f;
  for (std::int32_t i = 0; i < n_; ++i) {
    if (!corr_[i].inlier) continue;
    u0 = std::fmin(u0, corr_[i].u);
    u1 = std::fmax(u1, corr_[i].u);
    v0 = std::fmin(v0, corr_[i].v);
    v1 = std::fmax(v1, corr_[i].v);
  }
  if (u1 < u0) return 0.0;
  return static_cast<double>((u1 - u0) * (v1 - v0)) / (static_cast<double>(cam_.width) * cam_.height);
}

MotionResult MotionEstimator::finish() {
  MotionResult res;
  res.hypotheses = done_;
  if (n_stereo_ < 3 || n_ < config_.min_inliers) {
    res.verdict = MotionVerdict::TooFewPoints;
    return res;
  }
  Eigen::Matrix3d r = best_r_;
  Eigen::Vector3d t = best_t_;
  Mat6 info = Mat6::Zero();
  double sq = 0, m = 0;
  // Two rounds: refine on the hypothesis' inliers, then on the refined motion's inliers.
  for (int round = 0; round < 2; ++round) {
    if (mark_inliers(r, t) < config_.min_inliers) {
      res.verdict = MotionVerdict::TooFewInliers;
      res.inliers = mark_inliers(r, t);
      return res;
    }
    m = gauss_newton(&r, &t, &info, &sq);
    if (m < 0) {
      res.verdict = MotionVerdict::Degenerate;
      return res;
    }
  }
  res.inliers = mark_inliers(r, t);
  res.r_cur_kf = r;
  res.t_cur_kf = t;
  res.rms_px = m > 6 ? std::sqrt(sq / m) : 0.0;
  res.spread = spread();
  // Conditioning with translation in units of the scene's mean depth (a rotation of 1 rad moves a
  // point at that depth as far as a translation of that depth).
  double depth = 0;
  for (std::int32_t i = 0; i < n_; ++i) depth += corr_[i].inlier ? corr_[i].x_kf.z() : 0.0;
  depth = res.inliers > 0 ? depth / res.inliers : 1.0;
  Vec6 d;
  d << 1, 1, 1, depth, depth, depth;
  const Mat6 scaled = d.asDiagonal() * info * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(scaled, Eigen::EigenvaluesOnly);
  const double lmin = eig.eigenvalues()(0), lmax = eig.eigenvalues()(5);
  const double sigma2 = m > 6 ? sq / (m - 6) : 1.0;
  res.covariance = sigma2 * info.ldlt().solve(Mat6::Identity());
  const double angle = Eigen::AngleAxisd(r).angle();
  if (res.inliers < config_.min_inliers) {
    res.verdict = MotionVerdict::TooFewInliers;
  } else if (res.spread < config_.min_spread || !(lmin > 0) || lmax / lmin > config_.max_condition ||
             !res.covariance.allFinite()) {
    res.verdict = MotionVerdict::Degenerate;
  } else if (t.norm() > config_.max_translation_m || angle > config_.max_rotation_rad) {
    res.verdict = MotionVerdict::Implausible;
  } else {
    res.verdict = MotionVerdict::Ok;
  }
  return res;
}

std::uint32_t MotionEstimator::hypothesis_cost_units() const {
  // Kabsch + ~45 instructions a correspondence for the score.
  return static_cast<std::uint32_t>(n_) * 45u / 1000u + 2u;
}

std::uint32_t MotionEstimator::refine_cost_units() const {
  // Two rounds of up to gn_iterations passes, ~900 instructions a correspondence and pass.
  return static_cast<std::uint32_t>(n_) * static_cast<std::uint32_t>(config_.gn_iterations) * 2u * 900u / 1000u + 5u;
}

}  // namespace slipnav::vo
