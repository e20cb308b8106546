// SlipEstimator: recovers a known slip from synthetic encoder / pose data for both kinematic
// models (differential drive; six-wheel rocker-bogie on a slope with suspension angles), drops
// steps without commanded motion, averages, survives bad input, and allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "components/slip/Kinematics.hpp"
#include "components/slip/SlipEstimator.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {
namespace {

struct Harness {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  SlipEstimator est;
  explicit Harness(const SlipEstimatorConfig& c) : est(c) {
    EXPECT_TRUE(arena.reserve(4096));
    InitContext ctx{&arena, &events, &telemetry, &clock, 1};
    EXPECT_EQ(est.init(ctx), Status::Ok);
  }
};

// A synthetic drive: commanded (v, omega); the wheels turn exactly for the command (each wheel's
// ground-path travel equals the commanded travel of its side), the rover really moves with
// forward speed v (1 - slip_x), lateral speed -lat * v and yaw rate omega (1 - slip_yaw), on a
// plane pitched by `pitch_rad` (nose up), starting at heading `heading0`.
struct Drive {
  RoverModel model{};
  double v = 0.2, omega = 0.0;
  double slip_x = 0.3, slip_yaw = 0.0, lat = 0.0;
  double pitch_rad = 0.0, heading0 = 0.7;
  bool suspension = false;
  double rocker = 0.0, bogie_left = 0.0, bogie_right = 0.0;
  double frame_period_s = 0.5;
  int frames = 8;
  // The boundary (pose) reaches the estimator this many 10 ms wheel samples after its stamp, as on
  // the rover where VO poses and CAN arrive with different latencies.
  int boundary_delay_samples = 0;
  // Commanded speed alternates by +-this every 100 ms command (and the IMU's pitch ramps by
  // pitch_ramp_rad_s): what a step integrates then depends on exactly which commands and samples
  // fall inside it.
  double command_wobble_mps = 0.0;
  double pitch_ramp_rad_s = 0.0;
};

double inclination(const Drive& d, int i) {
  if (!d.suspension) return 0.0;
  const bool left = i < 3;
  const int pos = left ? i : i - 3;
  const double r = left ? d.rocker : -d.rocker;
  if (pos == 0) return r;
  return r + (left ? d.bogie_left : d.bogie_right);
}

// Runs the drive through the estimator; returns the measurements.
// A drive of the config's rover at 30 % forward slip.
Drive slipping_drive(const SlipEstimatorConfig& c) {
  Drive d;
  d.model = c.rover;
  d.slip_x = 0.30;
  return d;
}

std::vector<SlipMeasurement> run(Harness& h, const Drive& d) {
  std::vector<SlipMeasurement> out;
  const int n = d.model.wheel_count;
  const double half_track = 0.5 * d.model.track_width_m;
  const Eigen::Quaterniond plane = Eigen::Quaterniond(Eigen::AngleAxisd(d.heading0, Eigen::Vector3d::UnitZ())) *
                                   Eigen::Quaterniond(Eigen::AngleAxisd(-d.pitch_rad, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d t0(12.0, -3.0, 1.0);
  double px = 0, py = 0, yaw = 0;  // planar state in the slope plane
  double angles[kMaxWheels] = {};
  const std::int64_t dt_ns = 1000000;  // 1 ms integration, 10 ms wheel/IMU samples
  const int frame_every = static_cast<int>(std::lround(d.frame_period_s * 1000.0));
  const int total = frame_every * d.frames;
  const int delay_k = 10 * d.boundary_delay_samples;
  std::vector<std::pair<int, Pose3>> pending;  // (due step, pose)
  for (int k = 0; k <= total + delay_k; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * dt_ns;
    if (k % 100 == 0) {
      DriveCommand c;
      c.stamp_ns = t;
      c.forward_mps = d.v + ((k / 100) % 2 == 0 ? d.command_wobble_mps : -d.command_wobble_mps);
      c.yaw_rate_rad_s = d.omega;
      c.valid = true;
      EXPECT_EQ(h.est.on_command(c), Status::Ok);
    }
    if (k % 10 == 0) {
      WheelState w;
      w.stamp_ns = t;
      for (int i = 0; i < n; ++i) {
        w.angle_rad[i] = angles[i];
        w.valid[i] = true;
      }
      w.rocker_rad = d.rocker;
      w.bogie_left_rad = d.bogie_left;
      w.bogie_right_rad = d.bogie_right;
      w.suspension_valid = d.suspension;
      EXPECT_EQ(h.est.on_wheels(w), Status::Ok);
      ImuSample imu;
      imu.stamp_ns = t;
      imu.pitch_rad = d.pitch_rad + d.pitch_ramp_rad_s * static_cast<double>(t) * 1e-9;
      imu.valid = true;
      EXPECT_EQ(h.est.on_imu(imu), Status::Ok);
    }
    if (k % frame_every == 0 && k <= total) {
      Pose3 p;
      p.stamp_ns = t;
      p.q = plane * Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      p.t = t0 + plane * Eigen::Vector3d(px, py, 0.0);
      pending.emplace_back(k + delay_k, p);
    }
    while (!pending.empty() && pending.front().first <= k) {
      const Status s = h.est.on_step_boundary(pending.front().second);
      pending.erase(pending.begin());
      SlipMeasurement m;
      while (h.est.pop_measurement(m)) out.push_back(m);
      EXPECT_TRUE(s == Status::Ok || s == Status::Empty || (d.boundary_delay_samples > 30 && s == Status::Stale));
    }
    // Advance 1 ms: true body motion (midpoint heading) and wheel angles (commanded travel).
    const double dt = 1e-3;
    const double u = d.v * (1.0 - d.slip_x), vl = -d.lat * d.v, r = d.omega * (1.0 - d.slip_yaw);
    const double ym = yaw + 0.5 * r * dt;
    px += (u * std::cos(ym) - vl * std::sin(ym)) * dt;
    py += (u * std::sin(ym) + vl * std::cos(ym)) * dt;
    yaw += r * dt;
    for (int i = 0; i < n; ++i) {
      const bool left = i < n / 2;
      const double side_speed = d.v + (left ? -1.0 : 1.0) * d.omega * half_track;
      angles[i] += side_speed / (d.model.wheel_radius_m * std::cos(inclination(d, i))) * dt;
    }
  }
  return out;
}

RoverModel diff_drive() {
  RoverModel m;
  m.kind = RoverModel::Kind::DifferentialDrive;
  m.wheel_count = 2;
  m.wheel_radius_m = 0.12;
  m.track_width_m = 0.55;
  return m;
}

TEST(SlipEstimator, DifferentialDriveStraightRecoversSlipX) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  Harness h(c);
  Drive d = slipping_drive(c);
  const auto ms = run(h, d);
  ASSERT_EQ(ms.size(), 8u);
  for (const auto& m : ms) {
    ASSERT_TRUE(m.valid);
    EXPECT_NEAR(m.slip_pct[0], 30.0, 0.05);
    EXPECT_NEAR(m.slip_pct[1], 0.0, 0.05);
    EXPECT_NEAR(m.slip_pct[2], 0.0, 0.05);
    EXPECT_NEAR(m.commanded_forward_m, 0.1, 1e-9);
    EXPECT_EQ(m.end_ns - m.start_ns, 500000000);
    EXPECT_NEAR(m.heading_rad, d.heading0, 1e-9);  // the heading driven (slopes along it are learned)
  }
  EXPECT_EQ(h.est.steps_measured(), 8u);
}

TEST(SlipEstimator, LateBoundariesInterpolateInTheWheelHistory) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  Drive d = slipping_drive(c);
  for (int delay : {1, 8, 25}) {  // 10, 80, 250 ms late (the history keeps 320 ms)
    Harness h(c);
    d.boundary_delay_samples = delay;
    const auto ms = run(h, d);
    ASSERT_EQ(ms.size(), 8u) << delay;
    for (const auto& m : ms) {
      ASSERT_TRUE(m.valid);
      EXPECT_NEAR(m.slip_pct[0], 30.0, 0.05) << delay;
      EXPECT_EQ(m.end_ns - m.start_ns, 500000000);
    }
    EXPECT_EQ(h.est.steps_dropped_wheels(), 0u) << delay;
  }
  // Later than the history: no wheel angles at the stamp, the step is dropped and counted.
  Harness h(c);
  d.boundary_delay_samples = 40;
  EXPECT_TRUE(run(h, d).empty());
  EXPECT_GE(h.est.steps_dropped_wheels(), 7u);
}

// A VO pose reaches the estimator a varying tick or more after its stamp, when commands and IMU
// samples stamped after the boundary have already arrived: the step still integrates the commands
// and averages the IMU by stamp, so a late boundary gives the prompt one's measurement (socketcan
// run vs replay with VO poses: commanded 0.12 / 0.08 m on alternate steps for 0.10, and slip off
// by 2.6 pp median, when the step took whatever had arrived when it was handled).
TEST(SlipEstimator, LateBoundariesIntegrateCommandsAndImuByStamp) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  Drive d = slipping_drive(c);
  d.command_wobble_mps = 0.05;
  d.pitch_ramp_rad_s = 0.02;
  Harness prompt_h(c);
  const auto prompt = run(prompt_h, d);
  ASSERT_EQ(prompt.size(), 8u);
  for (int delay : {3, 12, 25}) {  // 30, 120, 250 ms late
    Harness h(c);
    d.boundary_delay_samples = delay;
    const auto late = run(h, d);
    ASSERT_EQ(late.size(), prompt.size()) << delay;
    for (std::size_t i = 0; i < late.size(); ++i) {
      EXPECT_NEAR(late[i].commanded_forward_m, prompt[i].commanded_forward_m, 1e-12) << delay << " step " << i;
      EXPECT_NEAR(late[i].slip_pct[0], prompt[i].slip_pct[0], 1e-9) << delay << " step " << i;
      EXPECT_NEAR(late[i].pitch_rad, prompt[i].pitch_rad, 1e-12) << delay << " step " << i;
    }
  }
}

TEST(SlipEstimator, DifferentialDriveTurningRecoversAllAxes) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  c.yaw_normalisation = SlipEstimatorConfig::YawNormalisation::CommandedYaw;
  Harness h(c);
  Drive d;
  d.model = c.rover;
  d.omega = 0.2;  // 0.1 rad per step: yaw normalised by the commanded yaw
  d.slip_x = 0.15;
  d.slip_yaw = 0.25;
  d.lat = 0.04;
  const auto ms = run(h, d);
  ASSERT_EQ(ms.size(), 8u);
  // Closed form over one step T: the wheels predict the commanded arc (s = v T, psi = omega T);
  // the rover moves with constant body velocities (u, vl, r).
  const double T = d.frame_period_s, u = d.v * (1 - d.slip_x), vl = -d.lat * d.v, r = d.omega * (1 - d.slip_yaw);
  const double s = d.v * T, psi = d.omega * T;
  const double pred_dx = s * std::sin(psi) / psi, pred_dy = s * (1 - std::cos(psi)) / psi;
  const double act_dx = (u * std::sin(r * T) + vl * (std::cos(r * T) - 1)) / r;
  const double act_dy = (u * (1 - std::cos(r * T)) + vl * std::sin(r * T)) / r;
  const double want_x = (pred_dx - act_dx) / s * 100, want_y = (pred_dy - act_dy) / s * 100;
  EXPECT_NEAR(want_x, 15.0, 0.5);  // sanity of the closed form
  for (const auto& m : ms) {
    EXPECT_NEAR(m.slip_pct[0], want_x, 0.01);
    EXPECT_NEAR(m.slip_pct[1], want_y, 0.01);
    EXPECT_NEAR(m.slip_pct[2], 25.0, 0.01);  // of the commanded yaw (0.1 rad per step)
  }
  // The step's heading is the mean of its start and end yaw: it advances by the true turn a step.
  for (std::size_t i = 1; i < ms.size(); ++i) EXPECT_NEAR(ms[i].heading_rad - ms[i - 1].heading_rad, r * T, 1e-6);
  // Default normalisation: per commanded forward distance, (0.1 - 0.075) rad / 0.1 m = 25 % rad/m
  // here too; with half the speed the two definitions part: 0.05 m per step -> 50 % rad/m.
  SlipEstimatorConfig c2;
  c2.rover = diff_drive();
  Harness h2(c2);
  Drive d2 = d;
  d2.v = 0.1;
  const auto ms2 = run(h2, d2);
  ASSERT_EQ(ms2.size(), 8u);
  for (const auto& m : ms2) EXPECT_NEAR(m.slip_pct[2], 100.0 * (0.1 - 0.075) / 0.05, 0.01);
}

TEST(SlipEstimator, YawSlipWithoutYawCommandIsNormalisedByDistance) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  c.yaw_normalisation = SlipEstimatorConfig::YawNormalisation::CommandedYaw;  // falls back to per distance
  Harness h(c);
  // Commanded straight at 0.2 m/s, wheels turn straight, but the rover yaws at -0.02 rad/s:
  // yaw error per step 0.01 rad over 0.1 m commanded: slip = 0.01 / 0.1 * 100 = 10 % (rad per m).
  WheelState w;
  w.valid[0] = w.valid[1] = true;
  DriveCommand cmd;
  cmd.valid = true;
  cmd.forward_mps = 0.2;
  ASSERT_EQ(h.est.on_command(cmd), Status::Ok);
  for (int i = 0; i <= 4; ++i) {
    const double t = 0.5 * i;
    w.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    w.angle_rad[0] = w.angle_rad[1] = 0.2 * t / c.rover.wheel_radius_m;
    ASSERT_EQ(h.est.on_wheels(w), Status::Ok);
    Pose3 p;
    p.stamp_ns = w.stamp_ns;
    p.q = Eigen::AngleAxisd(-0.02 * t, Eigen::Vector3d::UnitZ());
    p.t = Eigen::Vector3d(0.2 * t, 0, 0);  // along a straight line (the heading change alone)
    const Status st = h.est.on_step_boundary(p);
    EXPECT_EQ(st, i == 0 ? Status::Empty : Status::Ok);
    if (i > 0) {
      EXPECT_NEAR(h.est.last_measurement().slip_pct[2], 10.0, 1e-9);
    }
  }
}

TEST(SlipEstimator, RockerBogieOnSlopeWithSuspensionRecoversSlip) {
  SlipEstimatorConfig c;  // default model: six-wheel rocker-bogie
  Harness h(c);
  Drive d;
  d.model = c.rover;
  d.slip_x = 0.42;
  d.pitch_rad = 10.0 * M_PI / 180.0;
  d.suspension = true;
  d.rocker = 0.25;
  d.bogie_left = -0.45;
  d.bogie_right = 0.35;
  d.omega = 0.1;
  d.slip_yaw = 0.1;
  const auto ms = run(h, d);
  ASSERT_EQ(ms.size(), 8u);
  for (const auto& m : ms) {
    EXPECT_NEAR(m.slip_pct[0], 42.0, 0.5);
    EXPECT_NEAR(m.slip_pct[2], 100.0 * d.omega * d.slip_yaw / d.v, 0.1);  // 5 % rad per m commanded
    EXPECT_NEAR(m.pitch_rad, d.pitch_rad, 1e-12);  // IMU attitude over the step
  }
  // Without the suspension projection the wheels over-report travel: the slip is overestimated.
  SlipEstimatorConfig c2 = c;
  c2.use_suspension = false;
  Harness h2(c2);
  const auto raw = run(h2, d);
  ASSERT_EQ(raw.size(), 8u);
  EXPECT_GT(raw[0].slip_pct[0], 43.0);
}

TEST(SlipEstimator, ZeroCommandStepsAreDropped) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  Harness h(c);
  Drive d;
  d.model = c.rover;
  d.v = 0.0;
  d.omega = 0.3;  // turning on the spot: no commanded forward motion
  const auto ms = run(h, d);
  EXPECT_TRUE(ms.empty());
  EXPECT_EQ(h.est.steps_dropped_no_motion(), 8u);
  EXPECT_EQ(h.est.steps_measured(), 0u);
}

TEST(SlipEstimator, AveragesOverConsecutiveSteps) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  c.average_steps = 3;
  Harness h(c);
  Drive d;
  d.model = c.rover;
  d.slip_x = 0.2;
  const auto ms = run(h, d);
  ASSERT_EQ(ms.size(), 8u);
  for (const auto& m : ms) EXPECT_NEAR(m.slip_pct[0], 20.0, 0.05);  // constant slip: mean unchanged
  // Alternating slips average: feed steps by hand.
  Harness h2(c);
  WheelState w;
  w.valid[0] = w.valid[1] = true;
  DriveCommand cmd;
  cmd.valid = true;
  cmd.forward_mps = 1.0;
  ASSERT_EQ(h2.est.on_command(cmd), Status::Ok);
  ASSERT_EQ(h2.est.on_wheels(w), Status::Ok);
  Pose3 p;
  EXPECT_EQ(h2.est.on_step_boundary(p), Status::Empty);  // first boundary starts the first step
  const double slips[3] = {0.1, 0.2, 0.6};
  double x = 0.0;
  std::vector<double> got;
  for (int i = 0; i < 3; ++i) {
    const std::int64_t t = (i + 1) * 1000000000LL;
    w.stamp_ns = t;
    w.angle_rad[0] = w.angle_rad[1] = (i + 1) * 1.0 / c.rover.wheel_radius_m;  // 1 m per step
    ASSERT_EQ(h2.est.on_wheels(w), Status::Ok);
    x += 1.0 - slips[i];
    p.stamp_ns = t;
    p.t = Eigen::Vector3d(x, 0, 0);
    ASSERT_EQ(h2.est.on_step_boundary(p), Status::Ok);
    got.push_back(h2.est.last_measurement().slip_pct[0]);
  }
  EXPECT_NEAR(got[0], 10.0, 1e-9);
  EXPECT_NEAR(got[1], 15.0, 1e-9);
  EXPECT_NEAR(got[2], 30.0, 1e-9);
}

TEST(SlipEstimator, BadAndMissingInputIsRefusedAndCounted) {
  SlipEstimatorConfig c;
  c.rover = diff_drive();
  Harness h(c);
  WheelState w;
  w.stamp_ns = 100;
  w.valid[0] = w.valid[1] = true;
  ASSERT_EQ(h.est.on_wheels(w), Status::Ok);
  EXPECT_EQ(h.est.on_wheels(w), Status::BadData);  // not newer
  w.stamp_ns = 200;
  w.angle_rad[0] = std::nan("");
  EXPECT_EQ(h.est.on_wheels(w), Status::BadData);
  DriveCommand cmd;
  cmd.valid = true;
  cmd.forward_mps = INFINITY;
  EXPECT_EQ(h.est.on_command(cmd), Status::BadData);
  ImuSample imu;
  imu.valid = true;
  imu.pitch_rad = std::nan("");
  EXPECT_EQ(h.est.on_imu(imu), Status::BadData);
  Pose3 p;
  p.t.x() = std::nan("");
  EXPECT_EQ(h.est.on_step_boundary(p), Status::BadData);
  EXPECT_EQ(h.est.bad_inputs(), 5u);
  // A step whose end has no fresh wheel data is dropped as stale.
  cmd.forward_mps = 0.5;
  cmd.stamp_ns = 100;
  ASSERT_EQ(h.est.on_command(cmd), Status::Ok);
  Pose3 a;
  a.stamp_ns = 150;
  EXPECT_EQ(h.est.on_step_boundary(a), Status::Empty);
  Pose3 b;
  b.stamp_ns = 2000000000;
  b.t.x() = 0.5;
  EXPECT_EQ(h.est.on_step_boundary(b), Status::Stale);
  EXPECT_EQ(h.est.steps_dropped_wheels(), 1u);
  EXPECT_GE(h.events.emitted(), 6u);
}

TEST(Kinematics, RejectsInconsistentModels) {
  RoverModel m = diff_drive();
  WheelState a, b;
  a.valid[0] = b.valid[0] = true;  // only the left wheel
  PlanarMotion out;
  EXPECT_EQ(predict_wheel_motion(m, a, b, true, out), Status::BadData);
  m.wheel_count = 3;
  EXPECT_EQ(predict_wheel_motion(m, a, b, true, out), Status::BadData);
}

TEST(SlipEstimatorNoHeap, MeasuringMakesNoAllocation) {
  ASSERT_TRUE(heap::counting_works());
  SlipEstimatorConfig c;
  Harness h(c);
  h.arena.seal();
  Drive d;
  d.model = c.rover;
  d.frames = 4;
  std::vector<SlipMeasurement> sink;
  sink.reserve(64);
  // run() itself allocates only through the vector it returns; count the estimator calls alone.
  WheelState w;
  for (int i = 0; i < 6; ++i) w.valid[i] = true;
  DriveCommand cmd;
  cmd.valid = true;
  cmd.forward_mps = 0.3;
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int k = 0; k < 400; ++k) {
      const std::int64_t t = k * 10000000LL;
      w.stamp_ns = t;
      for (int i = 0; i < 6; ++i) w.angle_rad[i] = 0.3 * t * 1e-9 / c.rover.wheel_radius_m;
      if (k % 10 == 0) {
        cmd.stamp_ns = t;
        (void)h.est.on_command(cmd);
      }
      (void)h.est.on_wheels(w);
      if (k % 50 == 0) {
        Pose3 p;
        p.stamp_ns = t;
        p.t.x() = 0.2 * t * 1e-9;
        (void)h.est.on_step_boundary(p);
      }
      CycleContext ctx;
      WorkBudget budget;
      ctx.budget = &budget;
      h.est.step(ctx);
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(h.est.steps_measured(), 7u);
  EXPECT_NEAR(h.est.last_measurement().slip_pct[0], 100.0 * (0.3 - 0.2) / 0.3, 1e-6);
}

}  // namespace
}  // namespace slipnav
