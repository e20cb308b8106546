// VoStage: poses from the rover's stereo VO on the ray-cast test scene (0.15 m a frame forward),
// dead reckoning from the wheels when a pair is bad (black, saturated, repeated, a dropped right
// image, a stamp out of order, a size that does not match the calibration), VO-backed steps only
// between VO poses of one segment, and (label noheap) no allocation with the allocator armed.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "components/flight/PoseSource.hpp"
#include "components/flight/VoStage.hpp"
#include "components/framework/Topology.hpp"
#include "components/vo/test/VoTestScene.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr double kPitchRad = 0.44;   // the scene's camera, pitched down ~25 degrees
constexpr double kStepM = 0.15;      // a frame
constexpr std::int64_t kFrameNs = 500000000;

struct Sink final : PosedPairSink {
  std::vector<Pose3> poses;
  std::vector<bool> had_right;
  Status on_posed_pair(const Pose3& p, const ConstImageU8&, const ConstImageU8& right) override {
    if (poses.size() < poses.capacity()) {
      poses.push_back(p);
      had_right.push_back(right.data != nullptr);
    }
    return Status::Ok;
  }
};

struct Rig {
  vo::test::Scene scene;
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
  Topic<WheelState> wheels;
  Topic<ImuSample> imu;
  PoseSource poses;
  Sink sink;
  std::unique_ptr<VoStage> stage;
  std::int64_t now_ns = 0;
  double wheel_m = 0;
  bool wheels_on = true;        // false: the wheel state stops arriving
  bool imu_on = false;          // true: an IMU sample with imu_roll / imu_pitch every cycle
  double imu_roll = 0, imu_pitch = 0;

  explicit Rig(PoseSourceMode mode) {
    VoStageConfig c;
    c.mode = mode;
    c.vo.camera = scene.cam;
    c.channels = 1;
    // Camera → rover: z forward → x, x right → -y, y down → -z, pitched down about the camera's x.
    Eigen::Matrix3d base;
    base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    c.rover_from_left.q = Eigen::Quaterniond(base * Eigen::AngleAxisd(-kPitchRad, Eigen::Vector3d::UnitX()));
    c.rover_from_left.t = Eigen::Vector3d(0.2, 0.0, 1.3);
    stage = std::make_unique<VoStage>(wheels, imu, c);
    stage->connect(poses, sink);
    sink.poses.reserve(64);
    sink.had_right.reserve(64);
    EXPECT_EQ(topology.add(poses), Status::Ok);
    EXPECT_EQ(topology.add(*stage), Status::Ok);
    EXPECT_EQ(topology.init_all(32u << 20), Status::Ok);
  }
  // Events of the VO member in the log so far, by name (e.g. "vo.failed"); pops them.
  int drain_events(const char* name) {
    int count = 0;
    Event e;
    while (events.pop(e)) count += std::strcmp(events.code_name(e.code), name) == 0 ? 1 : 0;
    return count;
  }
  void render(int i, std::vector<std::uint8_t>* l, std::vector<std::uint8_t>* r) const {
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(-kPitchRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
    scene.render(rot, Eigen::Vector3d(0, 0, kStepM * i), false, l);
    scene.render(rot, Eigen::Vector3d(0, 0, kStepM * i), true, r);
  }
  ConstImageU8 view(const std::vector<std::uint8_t>& px) const {
    return ConstImageU8(px.data(), scene.cam.width, scene.cam.height, scene.cam.width, 1);
  }
  // Runs the stage for one frame period (20 ms cycles, 1400 units each) with the wheels turning
  // for kStepM a frame (no slip).
  void run_frame_period() {
    for (int k = 0; k < 25; ++k) {
      clock.set_ns(now_ns);
      WheelState w;
      w.stamp_ns = now_ns;
      for (int i = 0; i < 6; ++i) {
        w.angle_rad[i] = wheel_m / 0.10;
        w.valid[i] = true;
      }
      if (wheels_on) wheels.publish(w, now_ns);
      if (imu_on) {
        ImuSample m;
        m.stamp_ns = now_ns;
        m.roll_rad = imu_roll;
        m.pitch_rad = imu_pitch;
        m.valid = true;
        imu.publish(m, now_ns);
      }
      WorkBudget budget(1400);
      CycleContext ctx;
      ctx.tick = static_cast<std::uint64_t>(now_ns / 10000000);
      ctx.now_ns = now_ns;
      ctx.budget = &budget;
      poses.step(ctx);
      stage->step(ctx);
      now_ns += 20000000;
      wheel_m += kStepM / 25.0;
    }
  }
};

TEST(VoStage, PosesFromVoFollowTheMotionAndBadPairsAreDeadReckoned) {
  Rig rig(PoseSourceMode::Vo);
  std::vector<std::uint8_t> l[8], r[8];
  for (int i = 0; i < 8; ++i) rig.render(i, &l[i], &r[i]);
  const std::vector<std::uint8_t> black(l[0].size(), 0), white(l[0].size(), 255);
  std::vector<std::uint8_t> small(static_cast<std::size_t>(160 * 120), 100);
  std::uint64_t allocations = 0;
  std::int64_t stamp[16] = {};
  int n = 0;
  {
    heap::ScopedCount count;
    auto offer = [&](const ConstImageU8& a, const ConstImageU8& b, std::int64_t s) {
      stamp[n++] = s;
      rig.stage->offer(s, a, b);
      rig.run_frame_period();
    };
    // Frame i is taken at i * 500 ms (the wheels are at i * kStepM then: offered right away).
    auto at = [](int i) { return static_cast<std::int64_t>(i) * kFrameNs; };
    offer(rig.view(l[0]), rig.view(r[0]), at(0));
    offer(rig.view(l[1]), rig.view(r[1]), at(1));
    offer(rig.view(l[2]), rig.view(r[2]), at(2));
    offer(rig.view(black), rig.view(r[3]), at(3));      // black: rejected, dead reckoned
    offer(rig.view(l[4]), rig.view(r[4]), at(4));       // VO again (tracked from frame 2)
    offer(rig.view(l[5]), rig.view(r[5]), at(5));
    offer(rig.view(l[5]), rig.view(r[5]), at(6));       // repeated frame
    offer(rig.view(l[7]), ConstImageU8{}, at(7));       // right image dropped
    offer(rig.view(white), rig.view(white), at(8));     // saturated
    offer(ConstImageU8(small.data(), 160, 120, 160, 1), ConstImageU8(small.data(), 160, 120, 160, 1), at(9));
    allocations = count.allocations();
  }
  EXPECT_TRUE(heap::counting_works());
  EXPECT_EQ(allocations, 0u) << "the VO member allocated after init";
  // Posed: every pair but the size mismatch (refused at the door: no pose is made up for it).
  ASSERT_EQ(rig.sink.poses.size(), 9u);
  EXPECT_EQ(rig.stage->pairs_bad(), 1u);
  EXPECT_EQ(rig.stage->poses_vo(), 5u);             // frames 0, 1, 2, 4, 5
  EXPECT_EQ(rig.stage->poses_dead_reckoned(), 4u);  // black, repeated, no right, saturated
  // VO poses: forward along the rover's x by kStepM a frame.
  for (int i : {1, 2, 4, 5}) {
    const Pose3& p = rig.sink.poses[static_cast<std::size_t>(i)];
    EXPECT_NEAR(p.t.x(), kStepM * i, 0.015) << "frame " << i;
    EXPECT_NEAR(p.t.y(), 0.0, 0.015) << "frame " << i;
    EXPECT_NEAR(p.yaw_rad(), 0.0, 0.01) << "frame " << i;
  }
  // Dead-reckoned (black frame 3): the wheels' 0.15 m on from frame 2.
  EXPECT_NEAR(rig.sink.poses[3].t.x(), 3 * kStepM, 0.02);
  EXPECT_FALSE(rig.sink.had_right[7]);
  // Steps: backed only between VO poses of one segment.
  EXPECT_TRUE(rig.stage->backed(stamp[0], stamp[1]));
  EXPECT_TRUE(rig.stage->backed(stamp[1], stamp[2]));
  EXPECT_FALSE(rig.stage->backed(stamp[2], stamp[3]));
  EXPECT_FALSE(rig.stage->backed(stamp[3], stamp[4]));
  EXPECT_TRUE(rig.stage->backed(stamp[4], stamp[5]));
  EXPECT_FALSE(rig.stage->backed(stamp[5], stamp[6]));
  EXPECT_FALSE(rig.stage->backed(stamp[6], stamp[7]));
  // The VO's own uncertainty over a backed step: from its covariance, a few mm on this scene;
  // none (< 0) for a step it does not back.
  for (int i : {0, 1, 4}) {
    const double sigma_m = rig.stage->step_sigma_m(stamp[i], stamp[i + 1]);
    EXPECT_GT(sigma_m, 1e-5) << "step " << i;
    EXPECT_LT(sigma_m, 0.01) << "step " << i;
  }
  EXPECT_LT(rig.stage->step_sigma_m(stamp[2], stamp[3]), 0.0);
  EXPECT_LT(rig.stage->step_sigma_m(stamp[5], stamp[6]), 0.0);
  const vo::VoCounters& c = rig.stage->engine().counters();
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Black)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Repeated)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::MissingRight)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Saturated)], 1u);
  // Uncertainty grows faster while dead reckoning than under VO.
  EXPECT_GT(rig.stage->sigma_m(), 0.5 * kStepM);
  EXPECT_EQ(rig.poses.accepted(), 9u);
  // The ground writer's copy (a run's pose.txt): every pose made, VO or dead-reckoned, in order.
  Pose3 recorded;
  for (std::size_t i = 0; i < rig.sink.poses.size(); ++i) {
    ASSERT_TRUE(rig.stage->pose_records().pop(recorded)) << "pose record " << i << " missing";
    EXPECT_EQ(recorded.stamp_ns, rig.sink.poses[i].stamp_ns) << "record " << i;
    EXPECT_EQ(recorded.t.x(), rig.sink.poses[i].t.x()) << "record " << i;
  }
  EXPECT_FALSE(rig.stage->pose_records().pop(recorded)) << "a pose recorded that was not made";
  EXPECT_EQ(rig.stage->pose_records().dropped(), 0u);
}

TEST(VoStage, OutOfOrderStampIsRefusedWithoutAPose) {
  Rig rig(PoseSourceMode::Vo);
  std::vector<std::uint8_t> l[3], r[3];
  for (int i = 0; i < 3; ++i) rig.render(i, &l[i], &r[i]);
  rig.stage->offer(kFrameNs, rig.view(l[0]), rig.view(r[0]));
  rig.run_frame_period();
  rig.stage->offer(2 * kFrameNs, rig.view(l[1]), rig.view(r[1]));
  rig.run_frame_period();
  rig.stage->offer(kFrameNs / 2, rig.view(l[2]), rig.view(r[2]));  // before the last one
  rig.run_frame_period();
  EXPECT_EQ(rig.stage->engine().counters().reject_by_kind[static_cast<int>(vo::Reject::OutOfOrder)], 1u);
  // The pose source refuses time going backwards too: no pose for it in the history.
  EXPECT_EQ(rig.poses.accepted(), 2u);
  EXPECT_EQ(rig.poses.rejected_out_of_order(), 1u);
  EXPECT_FALSE(rig.stage->backed(2 * kFrameNs, kFrameNs / 2));
}

TEST(VoStage, WheelModeDeadReckonsEveryPairAndBacksNoStep) {
  Rig rig(PoseSourceMode::Wheel);
  std::vector<std::uint8_t> l[3], r[3];
  for (int i = 0; i < 3; ++i) rig.render(i, &l[i], &r[i]);
  for (int i = 0; i < 3; ++i) {
    rig.stage->offer(i * kFrameNs, rig.view(l[i]), rig.view(r[i]));
    rig.run_frame_period();
  }
  ASSERT_EQ(rig.sink.poses.size(), 3u);
  EXPECT_NEAR(rig.sink.poses[2].t.x(), 2 * kStepM, 0.01);
  EXPECT_EQ(rig.stage->poses_vo(), 0u);
  EXPECT_FALSE(rig.stage->backed(0, kFrameNs));
}

TEST(VoStage, PoseSourceNamesRoundTripAndUnknownOnesAreRefused) {
  for (PoseSourceMode m : {PoseSourceMode::Stream, PoseSourceMode::Vo, PoseSourceMode::Wheel}) {
    PoseSourceMode back = PoseSourceMode::Stream;
    ASSERT_TRUE(parse_pose_source(to_string(m), &back));
    EXPECT_EQ(back, m);
  }
  PoseSourceMode out = PoseSourceMode::Wheel;
  EXPECT_FALSE(parse_pose_source("truth", &out));
  EXPECT_FALSE(parse_pose_source(nullptr, &out));
  EXPECT_EQ(out, PoseSourceMode::Wheel);  // untouched
  EXPECT_STREQ(to_string(static_cast<PoseSourceMode>(7)), "?");
}

// Init refuses a member that is not wired, a pixel format it cannot copy, and an arena too small
// for its slots (each a Status, never a crash).
TEST(VoStage, InitRefusesMissingWiringBadFormatsAndAShortArena) {
  const vo::test::Scene scene;
  struct Case {
    bool wired;
    std::int32_t channels;
    std::size_t arena_bytes;
  };
  const Case cases[] = {{false, 1, 32u << 20}, {true, 2, 32u << 20}, {true, 1, 64u << 10}};
  for (const Case& k : cases) {
    SimClock clock{0};
    EventLog events;
    TelemetryTable telemetry;
    Topology topology{clock, events, telemetry};
    Topic<WheelState> wheels;
    Topic<ImuSample> imu;
    PoseSource poses;
    Sink sink;
    VoStageConfig c;
    c.vo.camera = scene.cam;
    c.channels = k.channels;
    VoStage stage(wheels, imu, c);
    if (k.wired) stage.connect(poses, sink);
    ASSERT_EQ(topology.add(poses), Status::Ok);
    ASSERT_EQ(topology.add(stage), Status::Ok);
    EXPECT_NE(topology.init_all(k.arena_bytes), Status::Ok)
        << "wired " << k.wired << " channels " << k.channels << " arena " << k.arena_bytes;
  }
}

// Two pairs offered before the member ran: both wait; a third replaces the older waiting one
// (dropped, its stamp in the event), and the two newest are posed in order.
TEST(VoStage, APairArrivingWhileBothSlotsAreFullReplacesTheOlderWaitingOne) {
  Rig rig(PoseSourceMode::Vo);
  std::vector<std::uint8_t> l[3], r[3];
  for (int i = 0; i < 3; ++i) rig.render(i, &l[i], &r[i]);
  for (int i = 0; i < 3; ++i) rig.stage->offer(i * kFrameNs, rig.view(l[i]), rig.view(r[i]));
  EXPECT_EQ(rig.stage->pairs_offered(), 3u);
  EXPECT_EQ(rig.stage->pairs_dropped(), 1u);
  rig.now_ns = 2 * kFrameNs;
  rig.wheel_m = 2 * kStepM;
  rig.run_frame_period();
  rig.run_frame_period();
  ASSERT_EQ(rig.sink.poses.size(), 2u);
  EXPECT_EQ(rig.sink.poses[0].stamp_ns, kFrameNs);
  EXPECT_EQ(rig.sink.poses[1].stamp_ns, 2 * kFrameNs);
  EXPECT_EQ(rig.drain_events("vo.pair_dropped"), 1);
}

// A pair the VO cannot estimate (noise: nothing tracks) is a failure with its event, dead
// reckoned from the wheels; the next good pair starts a new segment there, so no step across the
// failure is VO-backed, and steps inside the new segment are again.
TEST(VoStage, AFailedFrameIsDeadReckonedAndStartsANewSegment) {
  Rig rig(PoseSourceMode::Vo);
  std::vector<std::uint8_t> l[7], r[7];
  for (int i = 0; i < 7; ++i) rig.render(i, &l[i], &r[i]);
  std::uint64_t s = 99;
  for (std::size_t k = 0; k < l[3].size(); ++k) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    l[3][k] = static_cast<std::uint8_t>(s);
    r[3][k] = static_cast<std::uint8_t>(s >> 8);
  }
  for (int i = 0; i < 7; ++i) {
    rig.stage->offer(i * kFrameNs, rig.view(l[i]), rig.view(r[i]));
    rig.run_frame_period();
  }
  ASSERT_EQ(rig.sink.poses.size(), 7u);
  EXPECT_GE(rig.stage->engine().counters().failures, 1u);
  EXPECT_EQ(rig.drain_events("vo.failed"), 1);
  EXPECT_EQ(rig.stage->poses_dead_reckoned(), 1u);
  EXPECT_TRUE(rig.stage->backed(kFrameNs, 2 * kFrameNs));
  EXPECT_FALSE(rig.stage->backed(2 * kFrameNs, 3 * kFrameNs));
  EXPECT_FALSE(rig.stage->backed(3 * kFrameNs, 4 * kFrameNs));
  EXPECT_FALSE(rig.stage->backed(2 * kFrameNs, 5 * kFrameNs));  // across the failure
  EXPECT_TRUE(rig.stage->backed(5 * kFrameNs, 6 * kFrameNs));   // inside the new segment
  // The failed frame: the wheels' kStepM on from frame 2; the new segment continues from there.
  EXPECT_NEAR(rig.sink.poses[3].t.x(), 3 * kStepM, 0.02);
  for (int i : {5, 6}) EXPECT_NEAR(rig.sink.poses[static_cast<std::size_t>(i)].t.x(), kStepM * i, 0.03) << i;
}

// No wheel state for a pair's stamp: it waits wheel_wait_ns for it, then (wheel mode: no VO to
// fall back on) the pose is held where it was, with its event; never a made-up motion.
TEST(VoStage, NoWheelStateHoldsThePoseAfterTheWaitWithItsEvent) {
  Rig rig(PoseSourceMode::Wheel);
  std::vector<std::uint8_t> l[3], r[3];
  for (int i = 0; i < 3; ++i) rig.render(i, &l[i], &r[i]);
  rig.stage->offer(0, rig.view(l[0]), rig.view(r[0]));
  rig.run_frame_period();
  rig.stage->offer(kFrameNs, rig.view(l[1]), rig.view(r[1]));
  rig.run_frame_period();
  rig.wheels_on = false;
  rig.stage->offer(2 * kFrameNs, rig.view(l[2]), rig.view(r[2]));
  // Not before the wait is over (300 ms at 20 ms cycles: the 15th cycle after the stamp).
  for (int k = 0; k < 10; ++k) {
    WorkBudget budget(1400);
    CycleContext ctx;
    rig.now_ns = 2 * kFrameNs + k * 20000000;
    rig.clock.set_ns(rig.now_ns);
    ctx.tick = static_cast<std::uint64_t>(rig.now_ns / 10000000);
    ctx.now_ns = rig.now_ns;
    ctx.budget = &budget;
    rig.stage->step(ctx);
  }
  EXPECT_EQ(rig.sink.poses.size(), 2u) << "posed before the wheel state could arrive";
  rig.run_frame_period();
  ASSERT_EQ(rig.sink.poses.size(), 3u);
  EXPECT_NEAR(rig.sink.poses[2].t.x(), rig.sink.poses[1].t.x(), 1e-9);
  EXPECT_EQ(rig.drain_events("vo.no_wheels"), 1);
}

// A fresh IMU sample sets roll and pitch (the VO keeps heading and position); one older than
// imu_max_age_ns is not used.
TEST(VoStage, AFreshImuLevelsTheAttitudeAStaleOneIsIgnored) {
  Rig rig(PoseSourceMode::Wheel);
  std::vector<std::uint8_t> l[3], r[3];
  for (int i = 0; i < 3; ++i) rig.render(i, &l[i], &r[i]);
  rig.imu_on = true;
  rig.imu_roll = 0.10;
  rig.imu_pitch = 0.05;
  rig.stage->offer(0, rig.view(l[0]), rig.view(r[0]));
  rig.run_frame_period();
  rig.stage->offer(kFrameNs, rig.view(l[1]), rig.view(r[1]));
  rig.run_frame_period();
  ASSERT_EQ(rig.sink.poses.size(), 2u);
  const Eigen::Matrix3d want = (Eigen::AngleAxisd(rig.sink.poses[1].yaw_rad(), Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(0.10, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  EXPECT_LT((rig.sink.poses[1].q.toRotationMatrix() - want).norm(), 1e-9);
  // The IMU's last sample (another attitude) is 0.5 s old when the next pair is posed, then stops.
  rig.imu_on = false;
  ImuSample last;
  last.stamp_ns = rig.now_ns;
  last.roll_rad = 0.30;
  last.pitch_rad = -0.20;
  last.valid = true;
  rig.imu.publish(last, rig.now_ns);
  rig.now_ns += kFrameNs;
  rig.stage->offer(3 * kFrameNs, rig.view(l[2]), rig.view(r[2]));
  rig.run_frame_period();
  ASSERT_EQ(rig.sink.poses.size(), 3u);
  // Dead reckoning carries the last attitude (heading only changes): roll and pitch stay as they
  // were, not levelled to the stale sample's.
  const Eigen::Matrix3d r2 = rig.sink.poses[2].q.toRotationMatrix();
  const Eigen::Matrix3d r1 = rig.sink.poses[1].q.toRotationMatrix();
  EXPECT_NEAR(r2(2, 0), r1(2, 0), 1e-6);
  EXPECT_NEAR(r2(2, 1), r1(2, 1), 1e-6);
}

}  // namespace
}  // namespace slipnav
