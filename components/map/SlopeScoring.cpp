#include "components/map/SlopeScoring.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace slipnav {

bool TruthHeightGrid::at(double x_m, double y_m, double& z_out) const {
  if (z == nullptr || width < 2 || height < 2 || !(resolution_m > 0)) return false;
  const double u = (x_m - origin_x_m) / resolution_m;
  const double v = (y_m - origin_y_m) / resolution_m;
  if (!(u >= 0 && v >= 0 && u <= width - 1 && v <= height - 1)) return false;
  std::int32_t c = static_cast<std::int32_t>(u);
  std::int32_t r = static_cast<std::int32_t>(v);
  if (c > width - 2) c = width - 2;
  if (r > height - 2) r = height - 2;
  const double fu = u - c, fv = v - r;
  const float* p = z + static_cast<std::int64_t>(r) * width + c;
  z_out = (1 - fv) * ((1 - fu) * p[0] + fu * p[1]) + fv * ((1 - fu) * p[width] + fu * p[width + 1]);
  return true;
}

bool truth_slope(const ElevationMap& map, std::int32_t index, const TruthHeightGrid& truth, double heading_rad,
                 double& pitch_rad, double& roll_rad) {
  double cx, cy;
  map.cell_centre(index, cx, cy);
  const std::int32_t r = map.config().neighbourhood_radius;
  const double h = map.cell_m();
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atz = Eigen::Vector3d::Zero();
  std::int32_t m = 0;
  for (std::int32_t dy = -r; dy <= r; ++dy) {
    for (std::int32_t dx = -r; dx <= r; ++dx) {
      double z;
      if (!truth.at(cx + dx * h, cy + dy * h, z)) continue;
      const Eigen::Vector3d a(dx * h, dy * h, 1.0);
      ata.noalias() += a * a.transpose();
      atz.noalias() += a * z;
      ++m;
    }
  }
  if (m < 3) return false;
  Eigen::Matrix3d inv;
  bool invertible = false;
  double det = 0;
  ata.computeInverseAndDetWithCheck(inv, det, invertible, 1e-12);
  if (!invertible) return false;
  Eigen::Vector3d coef;
  coef.noalias() = inv * atz;
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  pitch_rad = std::atan(coef.x() * ch + coef.y() * sh);
  roll_rad = std::atan(-coef.x() * sh + coef.y() * ch);
  return true;
}

namespace {
void add(SlopeErrorBand& b, double ep, double er) {
  ++b.known;
  b.mean_abs_pitch_deg += std::fabs(ep);
  b.rms_pitch_deg += ep * ep;
  b.mean_abs_roll_deg += std::fabs(er);
  b.rms_roll_deg += er * er;
  if (std::fabs(ep) > b.max_abs_pitch_deg) b.max_abs_pitch_deg = std::fabs(ep);
  if (std::fabs(er) > b.max_abs_roll_deg) b.max_abs_roll_deg = std::fabs(er);
}
void finish(SlopeErrorBand& b) {
  if (b.known == 0) return;
  b.mean_abs_pitch_deg /= b.known;
  b.mean_abs_roll_deg /= b.known;
  b.rms_pitch_deg = std::sqrt(b.rms_pitch_deg / b.known);
  b.rms_roll_deg = std::sqrt(b.rms_roll_deg / b.known);
}

struct CellTruth {
  double cx, cy;          // cell centre, m
  double pitch, roll;     // true slopes at the heading, rad
};

// One cell into its range band and the total: counted when truth exists, scored when the map
// knows its slope (and, with skip_obstacles, does not flag it).
void score_cell(const ElevationMap& map, std::int32_t i, const CellTruth& t, double rover_x_m, double rover_y_m,
                double heading_rad, bool skip_obstacles, SlopeScore& score) {
  constexpr double kDeg = 57.29577951308232;
  const float range = static_cast<float>(std::hypot(t.cx - rover_x_m, t.cy - rover_y_m));
  SlopeErrorBand& b = score.band[range_band(range)];
  ++b.cells;
  ++score.all.cells;
  if (skip_obstacles && map.slope(i).known && map.slope(i).obstacle) return;
  const SlopeSample s = map.slope_sample(i, heading_rad);
  if (!s.known) return;
  const double ep = (s.pitch_rad - t.pitch) * kDeg, er = (s.roll_rad - t.roll) * kDeg;
  add(b, ep, er);
  add(score.all, ep, er);
}
}  // namespace

SlopeScore score_slopes(const ElevationMap& map, const TruthHeightGrid& truth, double rover_x_m, double rover_y_m,
                        double heading_rad, bool skip_obstacles) {
  SlopeScore score;
  for (std::int32_t i = 0; i < map.cell_count(); ++i) {
    double tp, tr;
    if (!truth_slope(map, i, truth, heading_rad, tp, tr)) continue;
    double cx, cy;
    map.cell_centre(i, cx, cy);
    score_cell(map, i, CellTruth{cx, cy, tp, tr}, rover_x_m, rover_y_m, heading_rad, skip_obstacles, score);
  }
  for (auto& b : score.band) finish(b);
  finish(score.all);
  return score;
}

SlopeScore score_slopes_gradients(const ElevationMap& map, TruthGradientFn truth, const void* user,
                                  double rover_x_m, double rover_y_m, double heading_rad, bool skip_obstacles) {
  SlopeScore score;
  if (truth == nullptr) return score;
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  for (std::int32_t i = 0; i < map.cell_count(); ++i) {
    double cx, cy, gx, gy;
    map.cell_centre(i, cx, cy);
    if (!truth(user, cx, cy, gx, gy)) continue;
    const double tp = std::atan(gx * ch + gy * sh), tr = std::atan(-gx * sh + gy * ch);
    score_cell(map, i, CellTruth{cx, cy, tp, tr}, rover_x_m, rover_y_m, heading_rad, skip_obstacles, score);
  }
  for (auto& b : score.band) finish(b);
  finish(score.all);
  return score;
}

}  // namespace slipnav
