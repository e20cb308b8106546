// A real foreign bus into the rover receive path: vehicle_candump.log (22k frames of a car's bus,
// ../shared/data/can_logs) replayed through CanLogReplayBus into the router and drivers. Its ids
// 0x201, 0x301 and 0x302 collide with rover ids (wheel LM, IMU gyro, IMU gravity): those frames
// must be rejected (length, checksum, range, plausibility), everything else counted as unknown,
// nothing crashes, and no foreign data is ever reported as a valid wheel or IMU sample.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "components/drivers/test/DriverTestRig.hpp"
#include "components/framework/Topology.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/testing/RealData.hpp"

#ifndef SLIPNAV_SOURCE_DIR
#error "SLIPNAV_SOURCE_DIR must be defined"
#endif

namespace slipnav {
namespace {

std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}

TEST(DriversRealData, ForeignVehicleBusIsRejectedNeverTrusted) {
  const std::string path = data_dir() + "/can_logs/vehicle_candump.log";
  std::ifstream in(path, std::ios::binary);
  if (!in) SLIPNAV_DATA_ABSENT() << "real data absent: " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string log = ss.str();

  CanLogReplayBus replay;
  CanLogReplayConfig cfg;
  cfg.align_first_frame = true;
  cfg.first_frame_ns = 1000000;
  ASSERT_EQ(replay.open_memory(log.data(), log.size(), cfg), Status::Ok);
  CanRouterConfig rc;
  rc.frames_per_cycle = 256;
  CanRouter router(replay, rc);
  WheelEncoderDriver wheels(testrig::Rig::make_wheel_config(RoverModel::Kind::RockerBogie6));
  ImuDriver imu;
  ASSERT_EQ(wheels.attach(router), Status::Ok);
  ASSERT_EQ(imu.attach(router), Status::Ok);
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ASSERT_EQ(topology.add(router), Status::Ok);
  ASSERT_EQ(topology.add(wheels), Status::Ok);
  ASSERT_EQ(topology.add(imu), Status::Ok);
  ASSERT_EQ(topology.init_all(4096), Status::Ok);
  std::uint64_t valid_wheel_cycles = 0, valid_imu_cycles = 0;
  std::int64_t t = 0;
  for (std::uint64_t k = 0; k < 2000000 && !replay.finished(); ++k) {
    t = static_cast<std::int64_t>(k) * 10000000;
    clock.set_ns(t);
    WorkBudget budget;
    CycleContext ctx{k, t, &budget};
    router.step(ctx);
    wheels.step(ctx);
    imu.step(ctx);
    valid_wheel_cycles += wheels.state().valid[1] ? 1 : 0;
    valid_imu_cycles += imu.sample().valid ? 1 : 0;
    Event e;
    while (events.pop(e)) {
    }
  }
  ASSERT_TRUE(replay.finished());
  const CanRouterStats& s = router.stats();
  const std::uint64_t colliding = s.frames - s.unknown_id;
  std::printf("vehicle log: %llu frames, %llu unknown ids, %llu on rover ids: %llu malformed, %llu rejected, "
              "%llu accepted; wheel LM glitches %llu; IMU samples %llu (implausible %llu); valid cycles wheel %llu imu %llu\n",
              static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.unknown_id),
              static_cast<unsigned long long>(colliding), static_cast<unsigned long long>(s.malformed),
              static_cast<unsigned long long>(s.rejected), static_cast<unsigned long long>(s.accepted),
              static_cast<unsigned long long>(wheels.counters(1).glitches),
              static_cast<unsigned long long>(imu.counters().samples),
              static_cast<unsigned long long>(imu.counters().implausible),
              static_cast<unsigned long long>(valid_wheel_cycles), static_cast<unsigned long long>(valid_imu_cycles));
  EXPECT_EQ(replay.log_stats().malformed, 0u);
  EXPECT_GT(s.frames, 22000u);
  EXPECT_EQ(colliding, 510u + 380u + 255u);  // 0x201, 0x301, 0x302 in this log
  EXPECT_EQ(s.malformed + s.rejected + s.accepted, colliding);
  // CRC-8 lets ~1/256 of random frames through; the range and plausibility checks behind it must
  // keep every one of them from becoming valid data.
  EXPECT_LE(s.accepted, colliding / 50);
  EXPECT_EQ(imu.counters().samples, 0u);
  EXPECT_EQ(valid_imu_cycles, 0u);
  EXPECT_EQ(valid_wheel_cycles, 0u) << "a foreign frame was trusted as wheel data";
}

}  // namespace
}  // namespace slipnav
