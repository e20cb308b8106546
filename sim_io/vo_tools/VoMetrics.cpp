#include "sim_io/vo_tools/VoMetrics.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace slipnav::voeval {

double path_length_m(const std::vector<PoseSample>& truth) {
  double d = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) d += (truth[i].t - truth[i - 1].t).norm();
  return d;
}

namespace {

// Relative motion a^-1 b.
void relative(const PoseSample& a, const PoseSample& b, Eigen::Matrix3d* r, Eigen::Vector3d* t) {
  *r = a.r.transpose() * b.r;
  *t = a.r.transpose() * (b.t - a.t);
}

}  // namespace

TrajectoryScore score_trajectory(const std::vector<PoseSample>& truth, const std::vector<PoseSample>& estimate,
                                 const std::vector<double>& lengths_m) {
  TrajectoryScore s;
  const std::size_t n = truth.size() < estimate.size() ? truth.size() : estimate.size();
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) dist[i] = dist[i - 1] + (truth[i].t - truth[i - 1].t).norm();
  double t_sum = 0, r_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const double len : lengths_m) {
      std::size_t j = i;
      while (j < n && dist[j] - dist[i] < len) ++j;
      if (j >= n) continue;
      Eigen::Matrix3d rg, re;
      Eigen::Vector3d tg, te;
      relative(truth[i], truth[j], &rg, &tg);
      relative(estimate[i], estimate[j], &re, &te);
      // Error pose: gt^-1 * est.
      const Eigen::Matrix3d r_err = rg.transpose() * re;
      const Eigen::Vector3d t_err = rg.transpose() * (te - tg);
      t_sum += t_err.norm() / len;
      r_sum += Eigen::AngleAxisd(r_err).angle() * 180.0 / M_PI / len;
      ++s.segments;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.translation_error_pct = s.segments > 0 ? 100.0 * t_sum / static_cast<double>(s.segments) : nan;
  s.rotation_error_deg_per_m = s.segments > 0 ? r_sum / static_cast<double>(s.segments) : nan;
  const double total = n > 0 ? dist[n - 1] : 0.0;
  s.endpoint_drift_pct = n > 1 && total > 0 ? 100.0 * (estimate[n - 1].t - truth[n - 1].t).norm() / total : nan;
  return s;
}

bool write_tum(const std::string& path, const std::vector<PoseSample>& poses) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "# timestamp tx ty tz qx qy qz qw\n");
  for (const PoseSample& p : poses) {
    const Eigen::Quaterniond q(p.r);
    std::fprintf(f, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p.t_s, p.t.x(), p.t.y(), p.t.z(), q.x(), q.y(), q.z(),
                 q.w());
  }
  return std::fclose(f) == 0;
}

}  // namespace slipnav::voeval
