// The simulator's path end to end: rover frames encoded with RoverMessages.hpp, written as a
// candump -L log (candump::format_line), replayed by CanLogReplayBus on the SimClock into the
// router and drivers. Decoded angles, rates and attitude must match what was encoded; a malformed
// line and a foreign frame in the log are counted and skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "components/drivers/test/DriverTestRig.hpp"
#include "components/framework/Topology.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/CandumpLog.hpp"

namespace slipnav {
namespace {

constexpr std::int64_t kPeriod = 10000000;
constexpr std::int64_t kEpochNs = 1700000000LL * 1000000000LL;

void append(std::string& log, const CanFrame& f) {
  char line[128];
  const std::size_t n = candump::format_line(f, "can0", line, sizeof(line));
  ASSERT_GT(n, 0u);
  log.append(line, n);
}

TEST(DriversReplay, EncodedLogReplaysIntoTheDrivers) {
  testrig::WheelNode nodes[6];
  for (int i = 0; i < 6; ++i) {
    nodes[i].wheel = i;
    nodes[i].rate_rad_s = 0.3 * (i + 1) * (i % 2 ? -1 : 1);
    nodes[i].tick_offset = 1000.0 * i;
  }
  std::string log;
  double first_angle[6] = {};
  const int cycles = 200;
  for (int k = 0; k < cycles; ++k) {
    const std::int64_t t = kEpochNs + k * kPeriod + 2000000;
    for (int i = 0; i < 6; ++i) {
      append(log, nodes[i].frame(t, 0.01));
      if (k == 0) first_angle[i] = nodes[i].angle_rad;
    }
    CanFrame imu[3];
    testrig::imu_frames(-0.15, 0.08, static_cast<std::uint8_t>(k & 15), t + 100000, imu);
    for (auto& f : imu) append(log, f);
    if (k % 10 == 0) {
      rover_can::HeartbeatMsg hb;
      hb.node = rover_can::node::kImu;
      hb.state = rover_can::NodeState::Operational;
      hb.counter = static_cast<std::uint8_t>((k / 10) & 15);
      CanFrame f;
      ASSERT_EQ(rover_can::encode_heartbeat(hb, f), Status::Ok);
      f.stamp_ns = t + 200000;
      append(log, f);
    }
    if (k == 50) log += "(1700000000.500000) can0 20G#00\n";  // malformed line
    if (k == 60) log += "(1700000000.600000) can0 6A1#0102\n";  // a foreign id
  }
  auto rig = std::make_unique<testrig::Rig>();
  ASSERT_EQ(rig->init(), Status::Ok);
  CanLogReplayBus replay;
  CanLogReplayConfig cfg;
  cfg.time_offset_ns = -kEpochNs;  // log second 1700000000 = simulated 0
  ASSERT_EQ(replay.open_memory(log.data(), log.size(), cfg), Status::Ok);
  CanRouter router(replay);
  WheelEncoderDriver wheels(testrig::Rig::make_wheel_config(RoverModel::Kind::RockerBogie6), "wheels_replay");
  ImuDriver imu(ImuConfig{}, "imu_replay");
  ASSERT_EQ(wheels.attach(router), Status::Ok);
  ASSERT_EQ(imu.attach(router), Status::Ok);
  ASSERT_EQ(router.watch_node(rover_can::node::kImu), Status::Ok);
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ASSERT_EQ(topology.add(router), Status::Ok);
  ASSERT_EQ(topology.add(wheels), Status::Ok);
  ASSERT_EQ(topology.add(imu), Status::Ok);
  ASSERT_EQ(topology.init_all(4096), Status::Ok);
  double a0[6] = {};
  for (int k = 1; k <= cycles; ++k) {
    const std::int64_t t = k * kPeriod;
    clock.set_ns(t);
    WorkBudget budget;
    CycleContext ctx{static_cast<std::uint64_t>(k), t, &budget};
    router.step(ctx);
    wheels.step(ctx);
    imu.step(ctx);
    if (k == 1) {
      for (int i = 0; i < 6; ++i) a0[i] = wheels.state().angle_rad[i];
    }
  }
  EXPECT_TRUE(replay.finished());
  EXPECT_EQ(replay.log_stats().malformed, 1u);
  EXPECT_EQ(router.stats().unknown_id, 1u);
  EXPECT_EQ(router.stats().malformed, 0u);
  EXPECT_EQ(router.stats().frames, static_cast<std::uint64_t>(cycles) * 9 + cycles / 10 + 1);
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(wheels.state().valid[i]);
    EXPECT_EQ(wheels.counters(i).frames, static_cast<std::uint64_t>(cycles));
    EXPECT_EQ(wheels.counters(i).lost, 0u);
    const double rad_per_tick = 2 * testrig::kPi / 4096;
    EXPECT_NEAR(wheels.state().angle_rad[i] - a0[i], nodes[i].angle_rad - first_angle[i], 2 * rad_per_tick);
    EXPECT_NEAR(wheels.state().rate_rad_s[i], nodes[i].rate_rad_s, 0.05);
  }
  EXPECT_TRUE(imu.sample().valid);
  EXPECT_NEAR(imu.sample().pitch_rad, -0.15, 0.001);
  EXPECT_NEAR(imu.sample().roll_rad, 0.08, 0.001);
  EXPECT_EQ(imu.counters().samples, static_cast<std::uint64_t>(cycles));
  EXPECT_TRUE(router.node_alive(rover_can::node::kImu));
}

}  // namespace
}  // namespace slipnav
