// PosePropagator: between the PoseSource's low-rate poses the pose moves with the wheels (turned
// by the IMU's yaw rate when it is fresh), its added uncertainty grows with the distance, the next
// source pose resets it (replaying the wheels after its stamp), the propagated pose never enters
// the PoseSource, bad wheel states hold it, it stops after its span, and (label noheap) nothing
// is allocated with the allocator armed.
#include <gtest/gtest.h>

#include <cmath>

#include "components/flight/PosePropagator.hpp"
#include "components/flight/PoseSource.hpp"
#include "components/map/test/TestHarness.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr std::int64_t kTickNs = 10000000;  // 100 Hz
constexpr double kRadiusM = 0.10;           // RoverModel's default wheel radius

struct Rig {
  testing_support::InitHarness h{1u << 20};
  Topic<WheelState> wheels;
  Topic<ImuSample> imu;
  PoseSource poses;
  PosePropagator propagator;
  std::int64_t now_ns = 0;
  double left_m = 0, right_m = 0;
  bool wheels_valid = true;
  bool imu_valid = false;
  double gyro_z = 0;

  explicit Rig(const PosePropagatorConfig& c = PosePropagatorConfig{}) : propagator(poses, wheels, imu, c) {
    EXPECT_TRUE(h.ok);
    EXPECT_EQ(h.init(poses), Status::Ok);
    EXPECT_EQ(h.init(propagator), Status::Ok);
    h.seal();
  }
  void source_pose(std::int64_t stamp_ns, double x, double y, double yaw) {
    Pose3 p;
    p.stamp_ns = stamp_ns;
    p.t = Eigen::Vector3d(x, y, 0);
    p.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    EXPECT_TRUE(poses.push(p));
  }
  // One 100 Hz tick: the wheels move by the given travel (left, right), then both members step.
  void tick(double left_step_m, double right_step_m) {
    now_ns += kTickNs;
    left_m += left_step_m;
    right_m += right_step_m;
    h.clock.set_ns(now_ns);
    WheelState w;
    w.stamp_ns = now_ns;
    for (int i = 0; i < 6; ++i) {
      w.angle_rad[i] = (i < 3 ? left_m : right_m) / kRadiusM;
      w.valid[i] = wheels_valid;
    }
    wheels.publish(w, now_ns);
    ImuSample s;
    s.stamp_ns = now_ns;
    s.valid = imu_valid;
    s.gyro_rad_s[2] = gyro_z;
    imu.publish(s, now_ns);
    WorkBudget budget;
    CycleContext ctx;
    ctx.tick = static_cast<std::uint64_t>(now_ns / kTickNs);
    ctx.now_ns = now_ns;
    ctx.budget = &budget;
    poses.step(ctx);
    propagator.step(ctx);
  }
  void drive(int ticks, double step_m) {
    for (int k = 0; k < ticks; ++k) tick(step_m, step_m);
  }
};

TEST(PosePropagator, MovesWithTheWheelsBetweenSourcePosesAndResetsOnTheNext) {
  Rig rig;
  rig.tick(0, 0);
  rig.source_pose(rig.now_ns, 1.0, 2.0, 0.5);
  rig.tick(0.002, 0.002);  // 0.2 m/s
  ASSERT_TRUE(rig.propagator.has_pose());
  rig.drive(99, 0.002);
  // 100 intervals of 2 mm along the heading 0.5 rad, stamped with the newest wheel state.
  const Pose3& p = rig.propagator.latest();
  EXPECT_EQ(p.stamp_ns, rig.now_ns);
  EXPECT_NEAR(p.t.x(), 1.0 + 0.2 * std::cos(0.5), 1e-9);
  EXPECT_NEAR(p.t.y(), 2.0 + 0.2 * std::sin(0.5), 1e-9);
  EXPECT_NEAR(p.yaw_rad(), 0.5, 1e-9);
  EXPECT_NEAR(rig.propagator.added_sigma_m(), 0.5 * 0.2, 1e-9);
  // The VO pose of 0.1 s ago (arriving late) says the rover slipped: it made only 0.15 m.
  const std::int64_t late_ns = rig.now_ns - 10 * kTickNs;
  rig.source_pose(late_ns, 1.0 + 0.15 * std::cos(0.5), 2.0 + 0.15 * std::sin(0.5), 0.5);
  rig.tick(0.002, 0.002);
  // Reset to it, then the 11 wheel intervals after its stamp replayed.
  EXPECT_EQ(rig.propagator.source_stamp_ns(), late_ns);
  EXPECT_NEAR(rig.propagator.latest().t.x(), 1.0 + (0.15 + 0.022) * std::cos(0.5), 1e-9);
  EXPECT_NEAR(rig.propagator.added_sigma_m(), 0.5 * 0.022, 1e-9);
  EXPECT_EQ(rig.propagator.resets(), 2u);
  // The propagated pose never enters the PoseSource: its history holds the two source poses only.
  EXPECT_EQ(rig.poses.accepted(), 2u);
  EXPECT_EQ(rig.poses.latest().stamp_ns, late_ns);
  Pose3 past;
  ASSERT_TRUE(rig.propagator.pose_at(late_ns, past));
  EXPECT_NEAR(past.t.x(), 1.0 + 0.15 * std::cos(0.5), 1e-9);
  EXPECT_EQ(rig.propagator.pose_topic().stamp_ns(), rig.now_ns);
}

TEST(PosePropagator, TurnsByTheImuYawRateWhenFreshElseByTheWheels) {
  // The wheels say a turn in place of (dR - dL) / track = 0.004 / 0.5 rad a tick; the IMU says less.
  for (bool imu : {false, true}) {
    Rig rig;
    rig.imu_valid = imu;
    rig.gyro_z = 0.2;  // rad/s: 0.002 rad a tick
    rig.tick(0, 0);
    rig.source_pose(rig.now_ns, 0, 0, 0);
    for (int k = 0; k < 50; ++k) rig.tick(-0.001, 0.001);
    const double expected = imu ? 50 * 0.002 : 50 * 0.004;
    EXPECT_NEAR(rig.propagator.latest().yaw_rad(), expected, 1e-9) << (imu ? "imu" : "wheels");
    EXPECT_NEAR(rig.propagator.latest().t.norm(), 0.0, 1e-9);
    EXPECT_EQ(rig.propagator.steps_imu_yaw(), imu ? 50u : 0u);
  }
}

TEST(PosePropagator, WaitsForWheelsAfterASourcePoseNewerThanThem) {
  Rig rig;
  rig.drive(3, 0.002);
  // A pose 5 ms after the newest wheel state: anchored at the next one, by interpolation.
  rig.source_pose(rig.now_ns + kTickNs / 2, 0, 0, 0);
  PoseSource& src = rig.poses;
  src.drain();
  WorkBudget budget;
  rig.propagator.step(CycleContext{0, rig.now_ns, &budget});
  EXPECT_EQ(rig.propagator.latest().stamp_ns, rig.now_ns + kTickNs / 2);
  rig.tick(0.002, 0.002);
  EXPECT_NEAR(rig.propagator.latest().t.x(), 0.001, 1e-9);  // half a tick's travel
  EXPECT_EQ(rig.propagator.latest().stamp_ns, rig.now_ns);
}

TEST(PosePropagator, BadWheelsHoldThePoseAndTheSpanEndsThePropagation) {
  PosePropagatorConfig c;
  c.max_span_ns = 500000000;
  Rig rig(c);
  rig.tick(0, 0);
  rig.source_pose(rig.now_ns, 0, 0, 0);
  rig.drive(10, 0.002);
  rig.wheels_valid = false;
  rig.drive(5, 0.002);
  // Held at the last good state: neither moved nor newer.
  EXPECT_NEAR(rig.propagator.latest().t.x(), 0.02, 1e-9);
  EXPECT_EQ(rig.propagator.latest().stamp_ns, rig.now_ns - 5 * kTickNs);
  EXPECT_GE(rig.propagator.bad_wheel_states(), 4u);
  rig.wheels_valid = true;
  rig.drive(100, 0.002);
  // 0.5 s past the source pose the stamp stops advancing: a pose timeout stops the rover.
  EXPECT_LE(rig.propagator.latest().stamp_ns, rig.propagator.source_stamp_ns() + c.max_span_ns);
  EXPECT_LT(rig.propagator.latest().stamp_ns, rig.now_ns - 40 * kTickNs);
  int bad = 0, span = 0;
  Event e;
  while (rig.h.events.pop(e)) {
    if (e.code == rig.propagator.event_id(propagator_event::kBadWheels)) ++bad;
    if (e.code == rig.propagator.event_id(propagator_event::kSpanExceeded)) ++span;
  }
  EXPECT_EQ(bad, 1);   // on onset only
  EXPECT_EQ(span, 1);
  // A new source pose starts it again.
  rig.source_pose(rig.now_ns, 5.0, 0, 0);
  rig.drive(2, 0.002);
  EXPECT_NEAR(rig.propagator.latest().t.x(), 5.004, 1e-9);
  EXPECT_EQ(rig.propagator.latest().stamp_ns, rig.now_ns);
}

TEST(PosePropagator, NoHeapAfterInit) {
  Rig rig;
  rig.imu_valid = true;
  rig.gyro_z = 0.05;
  rig.tick(0, 0);
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int s = 0; s < 5; ++s) {
      rig.source_pose(rig.now_ns - 12 * kTickNs, 0.1 * s, 0, 0);
      rig.drive(100, 0.002);
    }
    allocations = count.allocations();
  }
  EXPECT_TRUE(heap::counting_works());
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.propagator.resets(), 5u);
}

}  // namespace
}  // namespace slipnav
