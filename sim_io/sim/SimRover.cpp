#include "sim_io/sim/SimRover.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>

#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

Eigen::Matrix3d attitude(double yaw, double pitch_up, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch_up, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Ground contact: height averaged over the footprint, attitude from the rover-sized gradient.
void settle(const Terrain& t, RoverTruthState& s) {
  double gx, gy;
  t.gradient(s.x, s.y, 0.3, gx, gy);
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  s.pitch = std::atan(gx * c + gy * sn);
  s.roll = std::atan(-gx * sn + gy * c);
  const double z = 0.2 * (t.height_at(s.x, s.y) + t.height_at(s.x + 0.3, s.y) + t.height_at(s.x - 0.3, s.y) +
                          t.height_at(s.x, s.y + 0.3) + t.height_at(s.x, s.y - 0.3));
  s.p = Eigen::Vector3d(s.x, s.y, z);
  s.R = attitude(s.yaw, s.pitch, s.roll);
}
}  // namespace

SimRover::SimRover(const Scenario& scenario, const RoverModel& rover, std::uint64_t seed)
    : sc_(scenario),
      rover_(rover),
      wheels_(rover.wheel_count),
      rng_(seed ^ 0xA5A5A5A5DEADBEEFull),
      tick_rad_(2 * kPi / rover.ticks_per_rev) {
  // IMU biases (constant per run).
  for (int i = 0; i < 3; ++i) {
    accel_bias_[i] = rng_.normal(0, 0.03);
    gyro_bias_[i] = rng_.normal(0, 0.002);
  }
  st_.x = sc_.start_x;
  st_.y = sc_.start_y;
  st_.yaw = sc_.start_yaw;
  settle(sc_.terrain, st_);
  R_prev_ = st_.R;
}

std::int64_t SimRover::ticks_of(double angle) const { return static_cast<std::int64_t>(std::floor(angle / tick_rad_)); }

int SimRover::sensor_frames(std::int64_t k, std::int64_t t_ns, CanFrame* out) {
  int n = 0;
  // ---- wheel encoders (100 Hz), state at t_ns
  for (int wi = 0; wi < wheels_; ++wi) {
    rover_can::WheelEncoderMsg m;
    m.kind = rover_.kind;
    m.wheel = static_cast<std::uint8_t>(wi);
    const std::int64_t ticks = ticks_of(wheel_angle_[wi]);
    const std::uint64_t modulus = wheels_ == 2 ? (1ull << 32) : rover_can::kRb6TickModulus;
    m.ticks = static_cast<std::uint32_t>(static_cast<std::uint64_t>(ticks) % modulus);
    m.speed_rad_s = (v_cmd_ + (is_left(wi) ? -1 : 1) * w_cmd_ * rover_.track_width_m / 2) / rover_.wheel_radius_m;
    m.motor_current_a = wheels_ == 2 ? 0.0 : std::clamp(0.8 + 6.0 * std::max(0.0, std::sin(st_.pitch)), 0.0, 12.0);
    m.counter = enc_counter_[wi];
    enc_counter_[wi] = static_cast<std::uint8_t>((enc_counter_[wi] + 1) & 0x0F);
    CanFrame f;
    if (ok(rover_can::encode_wheel_encoder(m, f))) {
      f.stamp_ns = t_ns + 200000 + 50000 * wi;
      out[n++] = f;
    } else {
      ++enc_errors_;
    }
  }
  // ---- IMU (100 Hz)
  const Eigen::Matrix3d Rt = st_.R.transpose();
  const Eigen::Vector3d f_body = Rt * Eigen::Vector3d(0, 0, kG);
  const Eigen::AngleAxisd daa(R_prev_.transpose() * st_.R);
  const Eigen::Vector3d omega = k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(daa.axis() * daa.angle() / 0.01);
  const Eigen::Vector3d gdir = Rt * Eigen::Vector3d(0, 0, -1);
  rover_can::ImuMsg m;
  for (int i = 0; i < 3; ++i) {
    m.accel_mps2[i] = f_body[i] + accel_bias_[i] + rng_.normal(0, 0.02);
    m.gyro_rad_s[i] = omega[i] + gyro_bias_[i] + rng_.normal(0, 0.001);
    m.gravity_dir[i] = std::clamp(gdir[i] + rng_.normal(0, 0.002), -1.0, 1.0);
  }
  m.temperature_c = 20.0 + 0.5 * std::sin(static_cast<double>(k) * 0.0001);
  m.counter = imu_counter_;
  imu_counter_ = static_cast<std::uint8_t>((imu_counter_ + 1) & 0x0F);
  CanFrame fr[3];
  if (ok(rover_can::encode_imu(m, fr))) {
    for (int i = 0; i < 3; ++i) {
      fr[i].stamp_ns = t_ns + 600000 + 50000 * i;
      out[n++] = fr[i];
    }
  } else {
    ++enc_errors_;
  }
  return n;
}

void SimRover::image_boundary(std::int64_t t_ns, std::FILE* steps) {
  if (step_open_) {
    const Eigen::Vector3d d = step_.state.R.transpose() * (st_.p - step_.state.p);
    const double act_yaw = wrap_pi(yaw_of(st_.R) - yaw_of(step_.state.R));
    const double cmd = cmd_cum_ - step_.cmd_forward_m;
    const bool valid = cmd > 1e-3;
    double sx = 0, sy = 0, syaw = 0;
    if (valid) {
      sx = 100.0 * (step_.pred_x - d.x()) / cmd;
      sy = 100.0 * (step_.pred_y - d.y()) / cmd;
      syaw = 100.0 * (step_.pred_yaw - act_yaw) / cmd;
      slip_sum_ += sx;
      ++slip_n_;
      max_slip_ = std::max(max_slip_, sx);
    }
    const double wsum = step_.w_sum > 0 ? step_.w_sum : 1;
    if (steps != nullptr) {
      std::fprintf(steps,
                   "%zu,%" PRId64 ",%" PRId64 ",%d,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,"
                   "%.6f,%.6f,%.6f,%.6f\n",
                   step_index_, step_.stamp_ns, t_ns, valid ? 1 : 0, st_.x, st_.y, st_.yaw,
                   0.5 * (step_.state.pitch + st_.pitch), 0.5 * (step_.state.roll + st_.roll), step_.cls, cmd,
                   step_.pred_x, step_.pred_y, step_.pred_yaw, d.x(), d.y(), act_yaw, sx, sy, syaw,
                   step_.sx_sum / wsum, step_.sy_sum / wsum, step_.syaw_sum / wsum);
    }
    ++step_index_;
  }
  step_ = StepStart{};
  step_.stamp_ns = t_ns;
  step_.state = st_;
  step_.cmd_forward_m = cmd_cum_;
  step_.cls = sc_.terrain.class_at(st_.x, st_.y);
  step_open_ = true;
}

Pose3 SimRover::true_pose(std::int64_t stamp_ns) const {
  Pose3 p;
  p.stamp_ns = stamp_ns;
  p.q = Eigen::Quaterniond(st_.R);
  p.t = st_.p;
  return p;
}

Pose3 SimRover::drifted_pose(std::int64_t stamp_ns) const {
  Pose3 p = true_pose(stamp_ns);
  p.t = st_.p + drift_;
  return p;
}

void SimRover::advance(double vo_drift_pct) {
  const double ar = std::exp(-0.01 / 0.5);
  const double ar_s = std::sqrt(1 - ar * ar);
  const double dt = 0.01;
  const int cls = sc_.terrain.class_at(st_.x, st_.y);
  const ClassSlip& cs = sc_.terrain.classes[static_cast<std::size_t>(cls)].slip;
  // Slip follows the slope along the direction of travel: a rover backing down the slope it
  // climbed (a negative command) slips as one driving down it, not up.
  const bool reversing = v_cmd_ < 0.0;
  const SlipPct ms = model_slip(cs, reversing ? -st_.pitch : st_.pitch, reversing ? -st_.roll : st_.roll);
  noise_x_ = ar * noise_x_ + ar_s * rng_.normal(0, cs.noise_pct);
  noise_y_ = ar * noise_y_ + ar_s * rng_.normal(0, 0.5 * cs.noise_pct);
  noise_yaw_ = ar * noise_yaw_ + ar_s * rng_.normal(0, 0.5 * cs.noise_pct);
  const double sx = std::clamp(ms.x + noise_x_, -40.0, 100.0) / 100.0;
  const double sy = (ms.y + noise_y_) / 100.0;
  const double syaw = (ms.yaw + noise_yaw_) / 100.0;
  const double ds_cmd = v_cmd_ * dt;
  const double fwd = ds_cmd * (1 - sx);
  const double lat = -ds_cmd * sy;
  const double dyaw = w_cmd_ * dt - syaw * ds_cmd;
  const double ym = st_.yaw + 0.5 * dyaw;
  const double hf = fwd * std::cos(st_.pitch), hl = lat * std::cos(st_.roll);
  st_.x += hf * std::cos(ym) - hl * std::sin(ym);
  st_.y += hf * std::sin(ym) + hl * std::cos(ym);
  st_.yaw = wrap_pi(st_.yaw + dyaw);
  R_prev_ = st_.R;
  settle(sc_.terrain, st_);
  distance_m_ += std::fabs(fwd);
  last_slip_x_pct_ = 100.0 * sx;
  last_cmd_m_ = ds_cmd;
  if (vo_drift_pct > 0) {
    for (int i = 0; i < 2; ++i) drift_[i] += rng_.normal(0, vo_drift_pct / 100.0 * std::sqrt(std::fabs(fwd) * 0.1));
  }
  cmd_cum_ += ds_cmd;
  stuck_cmd_ = stuck_cmd_ * (1 - 0.01 / 5.0) + ds_cmd;
  stuck_act_ = stuck_act_ * (1 - 0.01 / 5.0) + std::fabs(fwd);
  step_.w_sum += ds_cmd;
  step_.sx_sum += (ms.x + noise_x_) * ds_cmd;
  step_.sy_sum += (ms.y + noise_y_) * ds_cmd;
  step_.syaw_sum += (ms.yaw + noise_yaw_) * ds_cmd;
  // wheels turn as commanded; the encoder odometry of the step integrates the tick counts
  double dl = 0, dr = 0;
  int nl = 0, nr = 0;
  for (int wi = 0; wi < wheels_; ++wi) {
    const double rate = (v_cmd_ + (is_left(wi) ? -1 : 1) * w_cmd_ * rover_.track_width_m / 2) / rover_.wheel_radius_m;
    wheel_angle_[wi] += rate * dt;
    const std::int64_t tk = ticks_of(wheel_angle_[wi]);
    const double dist = static_cast<double>(tk - ticks_prev_[wi]) * tick_rad_ * rover_.wheel_radius_m;
    ticks_prev_[wi] = tk;
    if (is_left(wi)) {
      dl += dist;
      ++nl;
    } else {
      dr += dist;
      ++nr;
    }
  }
  dl /= nl;
  dr /= nr;
  const double ds = 0.5 * (dl + dr), dpsi = (dr - dl) / rover_.track_width_m;
  step_.pred_x += ds * std::cos(step_.pred_yaw + 0.5 * dpsi);
  step_.pred_y += ds * std::sin(step_.pred_yaw + 0.5 * dpsi);
  step_.pred_yaw += dpsi;
}

}  // namespace slipnav::sim
