// VoStage: poses from the rover's stereo VO on the ray-cast test scene (0.15 m a frame forward),
// dead reckoning from the wheels when a pair is bad (black, saturated, repeated, a dropped right
// image, a stamp out of order, a size that does not match the calibration), VO-backed steps only
// between VO poses of one segment, and (label noheap) no allocation with the allocator armed.
#include <gtest/gtest.h>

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
      wheels.publish(w, now_ns);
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
  const vo::VoCounters& c = rig.stage->engine().counters();
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Black)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Repeated)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::MissingRight)], 1u);
  EXPECT_EQ(c.reject_by_kind[static_cast<int>(vo::Reject::Saturated)], 1u);
  // Uncertainty grows faster while dead reckoning than under VO.
  EXPECT_GT(rig.stage->sigma_m(), 0.5 * kStepM);
  EXPECT_EQ(rig.poses.accepted(), 9u);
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

}  // namespace
}  // namespace slipnav
