#include "components/slip/Kinematics.hpp"

#include <cmath>

namespace slipnav {

namespace {

double clamp1(double v) { return v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v); }

// Inclination of wheel i's ground path relative to the body (rocker-bogie, see header).
double wheel_inclination(int i, int per_side, const WheelState& a, const WheelState& b) {
  const double rocker = 0.5 * (a.rocker_rad + b.rocker_rad);
  const bool left = i < per_side;
  const int pos = left ? i : i - per_side;  // 0 front, 1 middle, 2 rear
  const double rocker_side = left ? rocker : -rocker;
  if (pos == 0) return rocker_side;
  const double bogie = left ? 0.5 * (a.bogie_left_rad + b.bogie_left_rad) : 0.5 * (a.bogie_right_rad + b.bogie_right_rad);
  return rocker_side + bogie;
}

}  // namespace

Status predict_wheel_motion(const RoverModel& model, const WheelState& start, const WheelState& end,
                            bool use_suspension, PlanarMotion& out) {
  out = PlanarMotion{};
  const int n = model.wheel_count;
  if (n < 2 || n > kMaxWheels || (n % 2) != 0) return Status::BadData;
  if (!(model.wheel_radius_m > 0.0) || !(model.track_width_m > 0.0)) return Status::BadData;
  const int per_side = n / 2;
  const bool project = use_suspension && model.kind == RoverModel::Kind::RockerBogie6 && n == 6 &&
                       start.suspension_valid && end.suspension_valid;
  double sum[2] = {0.0, 0.0};
  int count[2] = {0, 0};
  for (int i = 0; i < n; ++i) {
    if (!start.valid[i] || !end.valid[i]) continue;
    const double dtheta = end.angle_rad[i] - start.angle_rad[i];
    if (!std::isfinite(dtheta)) continue;
    double travel = model.wheel_radius_m * dtheta;
    if (project) {
      const double phi = wheel_inclination(i, per_side, start, end);
      if (!std::isfinite(phi)) return Status::BadData;
      travel *= std::cos(phi);
    }
    const int side = i < per_side ? 0 : 1;
    sum[side] += travel;
    ++count[side];
  }
  if (count[0] == 0 || count[1] == 0) return Status::BadData;
  const double dl = sum[0] / count[0];
  const double dr = sum[1] / count[1];
  const double s = 0.5 * (dl + dr);
  const double psi = (dr - dl) / model.track_width_m;
  out.dyaw_rad = psi;
  if (std::fabs(psi) < 1e-9) {
    out.dx_m = s;
    out.dy_m = 0.5 * s * psi;
  } else {
    out.dx_m = s * std::sin(psi) / psi;
    out.dy_m = s * (1.0 - std::cos(psi)) / psi;
  }
  return Status::Ok;
}

PlanarMotion pose_motion(const Pose3& start, const Pose3& end) {
  PlanarMotion m;
  const Eigen::Vector3d d = start.q.conjugate() * (end.t - start.t);
  m.dx_m = d.x();
  m.dy_m = d.y();
  const Eigen::Vector3d x = (start.q.conjugate() * end.q) * Eigen::Vector3d::UnitX();
  m.dyaw_rad = std::atan2(x.y(), x.x());
  return m;
}

void pose_attitude(const Pose3& pose, double& pitch_rad, double& roll_rad) {
  const Eigen::Vector3d x = pose.q * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = pose.q * Eigen::Vector3d::UnitY();
  pitch_rad = std::asin(clamp1(x.z()));
  roll_rad = std::asin(clamp1(y.z()));
}

WheelState interpolate_wheels(const WheelState& a, const WheelState& b, std::int64_t stamp_ns) {
  const double f = b.stamp_ns == a.stamp_ns
                       ? 0.0
                       : static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  WheelState out = b;
  out.stamp_ns = stamp_ns;
  for (int w = 0; w < kMaxWheels; ++w) {
    out.valid[w] = a.valid[w] && b.valid[w];
    out.angle_rad[w] = a.angle_rad[w] + f * (b.angle_rad[w] - a.angle_rad[w]);
  }
  out.suspension_valid = a.suspension_valid && b.suspension_valid;
  out.rocker_rad = a.rocker_rad + f * (b.rocker_rad - a.rocker_rad);
  out.bogie_left_rad = a.bogie_left_rad + f * (b.bogie_left_rad - a.bogie_left_rad);
  out.bogie_right_rad = a.bogie_right_rad + f * (b.bogie_right_rad - a.bogie_right_rad);
  return out;
}

}  // namespace slipnav
