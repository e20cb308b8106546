// FlightSystem: initialises with the default (calibrated) budgets, refuses an index budget smaller
// than its largest patch, and ticks allocation-free with no input on the simulated clock; fed with
// stereo pairs and poses (armed: on_stereo_pair and every member's steps), it allocates nothing and
// overruns only when a budget does not fit the tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "components/flight/FlightSystem.hpp"
#include "components/patch_index/test/MeanIntensityClassifier.hpp"
#include "components/drivers/test/DriverTestRig.hpp"
#include "components/vo/test/VoTestScene.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

FlightConfig small_config() {
  FlightConfig c;
  c.camera.fx = c.camera.fy = 300.0;
  c.camera.cx = 160.0;
  c.camera.cy = 120.0;
  c.camera.width = 320;
  c.camera.height = 240;
  c.ring.max_width = 320;
  c.ring.max_height = 240;
  c.ring.max_channels = 3;
  c.index.patch_channels = 1;
  c.regressor.class_count = 2;
  return c;
}

// Navigation flying: the planner and path follower rows, commands through the publisher.
FlightConfig nav_config() {
  FlightConfig c = small_config();
  c.command_drive = true;
  c.navigation.enabled = true;
  c.navigation.planner.has_goal = true;
  c.navigation.planner.goal_x_m = 10.0;
  return c;
}

struct Rig {
  SimClock clock{0};
  LoopbackCanBus bus{&clock};
  MeanIntensityClassifier classifier;
  Rig() {
    EXPECT_TRUE(classifier.add_class("dark", 60.0f, 10.0f));
    EXPECT_TRUE(classifier.add_class("bright", 180.0f, 10.0f));
  }
};

// The flight topology fed with data: stereo pairs of the ray-cast test scene (textured ground
// 1.3 m below the camera, pitched down 25 degrees), a pose at every pair, 50 ticks a pair.
struct FedRun {
  std::uint64_t overruns = 0, allocations = 0;
  std::uint64_t perception_units = 0, perception_over_budget = 0, index_runs = 0;
  std::uint64_t drive_commands = 0, steps_measured = 0;
};

// The rover's bus for one 10 ms tick: six wheel encoders turning at 3 rad/s (0.3 m/s on 0.10 m
// wheels), an IMU sample (level), and a drive command every 10th tick (a new step every 50).
void inject_bus_tick(LoopbackCanBus& bus, std::int64_t t_ns, std::uint64_t tick, testrig::WheelNode (&wheels)[6]) {
  for (testrig::WheelNode& w : wheels) EXPECT_EQ(bus.inject(w.frame(t_ns, 0.01)), Status::Ok);
  CanFrame imu[3];
  testrig::imu_frames(0.0, 0.0, static_cast<std::uint8_t>(tick & 0x0F), t_ns, imu);
  for (const CanFrame& f : imu) EXPECT_EQ(bus.inject(f), Status::Ok);
  if (tick % 10 == 0) {
    rover_can::DriveCommandMsg m;
    m.forward_mps = 0.3;
    m.step_id = static_cast<std::uint16_t>(tick / 50);
    m.mode = rover_can::DriveMode::Drive;
    m.counter = static_cast<std::uint8_t>((tick / 10) & 0x0F);
    CanFrame f;
    EXPECT_EQ(rover_can::encode_drive_command(m, f), Status::Ok);
    f.stamp_ns = t_ns;
    EXPECT_EQ(bus.inject(f), Status::Ok);
  }
}

FedRun run_fed(const MemberBudget& perception) {
  constexpr double kPitchRad = 0.44;
  constexpr double kStepM = 0.15;
  constexpr std::int64_t kFrameNs = 500000000;
  vo::test::Scene scene;
  FlightConfig c = small_config();
  c.camera.fx = scene.cam.fx;
  c.camera.fy = scene.cam.fy;
  c.camera.cx = scene.cam.cx;
  c.camera.cy = scene.cam.cy;
  c.baseline_m = scene.cam.baseline_m;
  c.image_channels = 1;
  Eigen::Matrix3d base;  // camera z forward -> rover x, x right -> -y, y down -> -z; pitched down
  base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.rover_from_left.q = Eigen::Quaterniond(base * Eigen::AngleAxisd(-kPitchRad, Eigen::Vector3d::UnitX()));
  c.rover_from_left.t = Eigen::Vector3d(0.2, 0.0, 1.3);
  c.perception = perception;
  Rig r;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, c);
  EXPECT_EQ(sys->init(64u << 20), Status::Ok);
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(-kPitchRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  constexpr int kFrames = 4;
  std::vector<std::uint8_t> left[kFrames], right[kFrames];
  for (int i = 0; i < kFrames; ++i) {
    scene.render(rot, Eigen::Vector3d(0, 0, kStepM * i), false, &left[i]);
    scene.render(rot, Eigen::Vector3d(0, 0, kStepM * i), true, &right[i]);
  }
  const std::int32_t w = scene.cam.width, h = scene.cam.height;
  testrig::WheelNode wheels[6];
  for (int k = 0; k < 6; ++k) {
    wheels[k].wheel = k;
    wheels[k].rate_rad_s = 3.0;
  }
  sys->scheduler().start(0);
  FedRun out;
  {
    heap::ScopedCount count;
    for (int i = 0; i < kFrames; ++i) {
      Pose3 pose;
      pose.stamp_ns = static_cast<std::int64_t>(i) * kFrameNs;
      pose.t = Eigen::Vector3d(kStepM * i, 0.0, 0.0);
      EXPECT_TRUE(sys->pose_input().push(pose));
      EXPECT_EQ(sys->on_stereo_pair(pose.stamp_ns, ConstImageU8(left[i].data(), w, h, w, 1),
                                    ConstImageU8(right[i].data(), w, h, w, 1)),
                Status::Ok);
      for (int k = 0; k < 50; ++k) {
        inject_bus_tick(r.bus, sys->scheduler().next_tick_ns(), sys->scheduler().ticks(), wheels);
        sys->scheduler().run_next_tick();
      }
    }
    out.allocations = count.allocations();
  }
  out.overruns = sys->scheduler().deadline_overruns();
  out.drive_commands = sys->drive_monitor().commands();
  out.steps_measured = sys->learning().steps_measured();
  for (std::size_t g = 0; g < sys->scheduler().group_count(); ++g) {
    const RateGroup& group = sys->scheduler().group(g);
    for (std::size_t i = 0; i < group.member_count(); ++i) {
      const std::string name = group.member(i).name();
      if (name == "perception") {
        out.perception_units = group.member_stats(i).total_units;
        out.perception_over_budget = group.member_stats(i).over_budget;
      }
      if (name == "patch_index") out.index_runs = group.member_stats(i).runs;
    }
  }
  EXPECT_GT(sys->perception().frames_completed(), 0u);
  EXPECT_GT(sys->perception().points_inserted(), 1000u);  // the map was built from the images
  return out;
}

TEST(FlightSystem, FedWithImagesRunsWithoutHeapAndOverrunsOnlyWhenBudgetsDoNotFit) {
  ASSERT_TRUE(heap::counting_works());
  // The default budgets fit the tick: stereo runs on every pair, no overrun, no allocation.
  const FedRun fits = run_fed(FlightConfig{}.perception);
  EXPECT_EQ(fits.allocations, 0u);
  EXPECT_GT(fits.perception_units, 500u);  // the pairs were really processed
  EXPECT_GT(fits.index_runs, 0u);
  EXPECT_EQ(fits.drive_commands, 20u);  // every DRIVE_CMD on the bus reached the monitor
  EXPECT_GT(fits.steps_measured, 0u);   // wheels + poses made slip steps for SlipLearning
  EXPECT_EQ(fits.overruns, 0u);
  EXPECT_EQ(fits.perception_over_budget, 0u);
  // The same work at 450 us a unit: 24 units = 10.8 ms, more than the 10 ms tick by itself.
  const FedRun late = run_fed(MemberBudget{5000000, 24, 450000});
  EXPECT_EQ(late.allocations, 0u);
  EXPECT_GT(late.overruns, 0u);
  EXPECT_GT(late.perception_over_budget, 0u);
}

TEST(FlightSystem, DefaultBudgetsInitialiseAndTickWithoutHeap) {
  Rig r;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, small_config());
  ASSERT_EQ(sys->init(64u << 20), Status::Ok);
  sys->scheduler().start(0);
  heap::ScopedCount count;
  for (int i = 0; i < 200; ++i) sys->scheduler().run_next_tick();
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_EQ(sys->scheduler().ticks(), 200u);
  EXPECT_EQ(sys->scheduler().deadline_overruns(), 0u);
}

// pose.source vo: the VoStage is a member (its own group on the even ticks) and the system still
// ticks allocation-free with no overrun; stream mode has no such member.
TEST(FlightSystem, VoPoseSourceAddsTheVoMember) {
  Rig r;
  FlightConfig c = small_config();
  c.baseline_m = 0.25;
  c.pose_source = PoseSourceMode::Vo;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, c);
  ASSERT_EQ(sys->init(64u << 20), Status::Ok);
  bool found = false;
  for (std::size_t i = 0; i < sys->topology().component_count(); ++i) {
    found = found || std::string(sys->topology().component(i).name()) == "vo";
  }
  EXPECT_TRUE(found);
  sys->scheduler().start(0);
  heap::ScopedCount count;
  for (int i = 0; i < 200; ++i) sys->scheduler().run_next_tick();
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_EQ(sys->scheduler().deadline_overruns(), 0u);
  auto stream_sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, small_config());
  ASSERT_EQ(stream_sys->init(64u << 20), Status::Ok);
  for (std::size_t i = 0; i < stream_sys->topology().component_count(); ++i) {
    EXPECT_STRNE(stream_sys->topology().component(i).name(), "vo");
  }
}

// Every event the flight topology can raise has one name and one 16-bit id: each component's table
// is valid (named, no local id twice), the bases the topology gave are distinct, and no full id
// repeats across the framework's table and all components'.
TEST(FlightSystem, EventIdsAreUniqueAndNamed) {
  Rig r;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, nav_config());
  ASSERT_EQ(sys->init(64u << 20), Status::Ok);
  const Topology& topo = sys->topology();
  std::vector<std::uint16_t> ids;
  auto collect = [&](std::uint16_t base, EventTable t, const char* who) {
    std::size_t bad = 0;
    EXPECT_TRUE(t.valid(&bad)) << who << ": entry " << bad << " is unnamed or repeats a local id";
    for (std::size_t i = 0; i < t.count; ++i) {
      ids.push_back(event_id(base, t.specs[i].local_id));
      EXPECT_STREQ(sys->events().code_name(ids.back()), t.specs[i].name) << who;
    }
  };
  collect(0, framework_events(), "framework");
  std::size_t with_events = 0;
  for (std::size_t i = 0; i < topo.component_count(); ++i) {
    const Component& c = topo.component(i);
    EXPECT_EQ(c.event_base(), static_cast<std::uint16_t>((i + 1) << 8)) << c.name();
    with_events += c.event_table().count > 0 ? 1 : 0;
    collect(c.event_base(), c.event_table(), c.name());
  }
  EXPECT_GE(with_events, 12u);
  std::vector<std::uint16_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "an event id is used twice";
  EXPECT_STREQ(sys->events().code_name(0xEEEE), "unnamed");
}

TEST(FlightSystem, RefusesAnIndexBudgetSmallerThanItsLargestPatch) {
  Rig r;
  FlightConfig c = small_config();
  c.index_work.work_units =
      static_cast<std::uint32_t>(c.index.patch_max_px * c.index.patch_max_px) + c.index.patch_fixed_cost_units - 1;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, c);
  EXPECT_EQ(sys->init(64u << 20), Status::InvalidArgument);
  c.index_work.work_units += 1;  // exactly the largest patch: accepted
  auto ok_sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, c);
  EXPECT_EQ(ok_sys->init(64u << 20), Status::Ok);
}

// The navigation rows fly (planner in its own group, follower -> publisher): init, tick without
// heap, STOP on the bus while there is no pose; navigation without command_drive is refused.
TEST(FlightSystem, NavigationFliesAndRefusesToRunWithoutTheDrivePublisher) {
  Rig r;
  auto sys = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, nav_config());
  ASSERT_EQ(sys->init(64u << 20), Status::Ok);
  sys->scheduler().start(0);
  heap::ScopedCount count;
  for (int i = 0; i < 200; ++i) sys->scheduler().run_next_tick();
  EXPECT_EQ(count.allocations(), 0u);
  EXPECT_EQ(sys->scheduler().deadline_overruns(), 0u);
  EXPECT_GT(sys->planner().steps(), 15u);
  EXPECT_EQ(sys->follower().stop_reason(), StopReason::NoPlanYet);
  EXPECT_GE(sys->drive_publisher().stats().commands_sent, 39u);
  EXPECT_EQ(sys->drive_publisher().mode(), rover_can::DriveMode::Stop);
  FlightConfig c = nav_config();
  c.command_drive = false;
  auto refused = std::make_unique<FlightSystem>(r.clock, r.bus, r.classifier, c);
  EXPECT_EQ(refused->init(64u << 20), Status::InvalidArgument);
}

}  // namespace
}  // namespace slipnav
