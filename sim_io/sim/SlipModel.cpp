#include "sim_io/sim/SlipModel.hpp"

#include <algorithm>
#include <cmath>

namespace slipnav::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Anchor: dry sand (§9: φ 28°, c 1.04 kPa, K 17.5 mm) → p50 13.75°, width 2.70° (sigmoid through
// 20% at 10° and 91% at 20°), for the reference wheel load and contact area below.
constexpr double kRefLoadN = 30.0 * 9.81 / 6.0;  // 30 kg rover on six wheels, Earth gravity
constexpr double kRefAreaM2 = 0.10 * 0.05;       // wheel width 0.10 m x contact length 0.05 m
constexpr double kSandP50 = 13.75, kSandWidth = 2.70, kSandK = 17.5;

double traction_angle_deg(double phi_deg, double c_kpa, double load_n, double area_m2) {
  double mu = std::tan(phi_deg * kDeg) + c_kpa * 1000.0 * area_m2 / load_n;
  mu = std::min(mu, 1.2);  // rubber/metal wheel friction limit on rigid ground
  return std::atan(mu) / kDeg;
}
double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }
}  // namespace

ClassSlip derive_class_slip(const SoilParams& soil, double flat_pct, double noise_pct, double wheel_load_n,
                            double contact_area_m2) {
  const double sand = traction_angle_deg(28.0, 1.04, kRefLoadN, kRefAreaM2);
  const double mine = traction_angle_deg(soil.phi_deg, soil.c_kpa, wheel_load_n, contact_area_m2);
  ClassSlip c;
  // Deformable soils (K of several mm) lose traction well below the Mohr-Coulomb sliding angle (the
  // sand anchor gives p50 = 0.40 of its traction angle); rigid ground (K -> 0) slips only near it.
  const double sand_ratio = kSandP50 / sand;
  const double ratio = sand_ratio + (0.85 - sand_ratio) * std::exp(-soil.K_mm / 3.0);
  c.p50_deg = ratio * mine;
  c.width_deg = kSandWidth * (c.p50_deg / kSandP50) * std::sqrt(std::max(soil.K_mm, 1.0) / kSandK);
  c.flat_pct = flat_pct;
  c.noise_pct = noise_pct;
  // Looser material (lower traction angle) slides more sideways and yaws more on cross slopes.
  const double looseness = kSandP50 / c.p50_deg;
  c.lat_k = 1.2 * looseness;
  c.yaw_k = 0.2 * looseness;
  c.down_k = 0.5 * looseness;
  return c;
}

SlipPct model_slip(const ClassSlip& c, double pitch_rad, double roll_rad) {
  const double p = pitch_rad / kDeg;
  const double r = roll_rad / kDeg;
  SlipPct s;
  if (p >= 0) {
    const double s0 = sigmoid(-c.p50_deg / c.width_deg);
    const double f = (sigmoid((p - c.p50_deg) / c.width_deg) - s0) / (1.0 - s0);
    s.x = c.flat_pct + (c.smax_pct - c.flat_pct) * f;
  } else {
    s.x = c.flat_pct + c.down_k * p;
  }
  s.x = std::clamp(s.x, -40.0, 100.0);
  s.y = c.lat_k * r * (1.0 + std::max(s.x, 0.0) / 100.0);
  s.yaw = c.yaw_k * r;
  return s;
}

}  // namespace slipnav::sim
