// Fault injection end to end: simulated rover nodes -> LoopbackCanBus (drop / corrupt / duplicate /
// reorder / delay with a fixed seed) -> CanRouter -> drivers. The drivers' counters must account
// for exactly the faults the bus injected, and the wheel angles stay exact (ticks are absolute).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "components/drivers/CanRouter.hpp"
#include "components/drivers/ImuDriver.hpp"
#include "components/drivers/WheelEncoderDriver.hpp"
#include "components/drivers/test/DriverTestRig.hpp"
#include "components/framework/Topology.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

constexpr std::int64_t kPeriod = 10000000;
constexpr double kRadPerTick = 2 * testrig::kPi / 4096;

struct FaultRig {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
  LoopbackCanBus bus{&clock};
  CanRouter router{bus};
  WheelEncoderDriver wheels{testrig::Rig::make_wheel_config(RoverModel::Kind::RockerBogie6)};
  ImuDriver imu;
  testrig::WheelNode nodes[6];
  std::uint64_t tick = 0;

  FaultRig() {
    for (int i = 0; i < 6; ++i) {
      nodes[i].wheel = i;
      nodes[i].rate_rad_s = 0.5 + 0.5 * i;
      nodes[i].tick_offset = 16777216.0 - 2000;  // every wheel wraps during the run
    }
  }
  Status init() {
    Status s = wheels.attach(router);
    if (s == Status::Ok) s = imu.attach(router);
    if (s == Status::Ok) s = topology.add(router);
    if (s == Status::Ok) s = topology.add(wheels);
    if (s == Status::Ok) s = topology.add(imu);
    if (s == Status::Ok) s = topology.init_all(4096);
    return s;
  }
  void run(int cycles) {
    for (int k = 0; k < cycles; ++k) {
      const std::int64_t t = static_cast<std::int64_t>(tick + 1) * kPeriod;
      for (auto& n : nodes) (void)bus.inject(n.frame(t - 2000000, 0.01));
      CanFrame f[3];
      testrig::imu_frames(0.1, 0.05, static_cast<std::uint8_t>(tick & 15), t - 1500000, f);
      for (auto& fr : f) (void)bus.inject(fr);
      clock.set_ns(t);
      WorkBudget budget;
      CycleContext ctx{tick++, t, &budget};
      router.step(ctx);
      wheels.step(ctx);
      imu.step(ctx);
      Event e;
      while (events.pop(e)) {
      }
    }
  }
  std::uint64_t sum(std::uint64_t WheelCounters::*field) const {
    std::uint64_t n = 0;
    for (int i = 0; i < 6; ++i) n += wheels.counters(i).*field;
    return n;
  }
  void expect_angles_exact(double a0[6], int cycles) const {
    for (int i = 0; i < 6; ++i) {
      EXPECT_TRUE(wheels.state().valid[i]) << i;
      EXPECT_NEAR(wheels.state().angle_rad[i] - a0[i], nodes[i].rate_rad_s * 0.01 * cycles, 2 * kRadPerTick) << i;
    }
  }
};

std::unique_ptr<FaultRig> start(const LoopbackFaults& faults, double a0[6]) {
  auto rig = std::make_unique<FaultRig>();
  EXPECT_EQ(rig->init(), Status::Ok);
  rig->run(1);  // one clean cycle: the angle baseline
  for (int i = 0; i < 6; ++i) a0[i] = rig->wheels.state().angle_rad[i];
  rig->bus.set_faults(faults);
  return rig;
}

TEST(DriverFaults, DroppedFramesAreCountedByTheRollingCounters) {
  LoopbackFaults faults;
  faults.drop_ppm = 50000;  // 5 %
  faults.seed = 11;
  double a0[6];
  auto rig = start(faults, a0);
  rig->run(1000);
  const auto& fs = rig->bus.fault_stats();
  ASSERT_GT(fs.dropped, 200u);
  // Frames lost at the end of the run are not yet visible to a counter: allow the last frame per id.
  const std::uint64_t lost = rig->sum(&WheelCounters::lost) + rig->imu.counters().lost;
  EXPECT_LE(lost, fs.dropped);
  EXPECT_GE(lost + 9, fs.dropped);
  EXPECT_GT(rig->imu.counters().incomplete, 50u);
  std::printf("dropped %llu, lost by counters %llu, imu incomplete %llu\n", static_cast<unsigned long long>(fs.dropped),
              static_cast<unsigned long long>(lost), static_cast<unsigned long long>(rig->imu.counters().incomplete));
  EXPECT_EQ(rig->router.stats().malformed, 0u);
  rig->bus.set_faults(LoopbackFaults{});
  rig->run(2);
  rig->expect_angles_exact(a0, 1002);
}

TEST(DriverFaults, CorruptedFramesAreAllCaughtByTheChecksum) {
  LoopbackFaults faults;
  faults.corrupt_ppm = 50000;
  faults.seed = 12;
  double a0[6];
  auto rig = start(faults, a0);
  rig->run(1000);
  const auto& fs = rig->bus.fault_stats();
  ASSERT_GT(fs.corrupted, 200u);
  // CRC-8/SAE-J1850 detects every single-bit error: each corrupted frame is malformed, none used.
  EXPECT_EQ(rig->router.stats().malformed, fs.corrupted);
  std::printf("corrupted %llu, malformed %llu\n", static_cast<unsigned long long>(fs.corrupted),
              static_cast<unsigned long long>(rig->router.stats().malformed));
  EXPECT_EQ(rig->sum(&WheelCounters::malformed) + rig->imu.counters().malformed, fs.corrupted);
  EXPECT_EQ(rig->router.stats().unknown_id + rig->router.stats().malformed + rig->router.stats().accepted,
            rig->router.stats().frames);
  rig->bus.set_faults(LoopbackFaults{});
  rig->run(2);
  rig->expect_angles_exact(a0, 1002);
}

TEST(DriverFaults, DuplicatesAreDiscardedAndDelaysTolerated) {
  LoopbackFaults faults;
  faults.duplicate_ppm = 30000;
  faults.delay_ns = 3000000;
  faults.jitter_ns = 1000000;
  faults.seed = 13;
  double a0[6];
  auto rig = start(faults, a0);
  rig->run(1000);
  const auto& fs = rig->bus.fault_stats();
  ASSERT_GT(fs.duplicated, 100u);
  const auto repeats = rig->sum(&WheelCounters::repeats) + rig->imu.counters().repeats;
  EXPECT_EQ(repeats, fs.duplicated);
  std::printf("duplicated %llu, repeats discarded %llu\n", static_cast<unsigned long long>(fs.duplicated),
              static_cast<unsigned long long>(repeats));
  EXPECT_EQ(rig->sum(&WheelCounters::lost) + rig->imu.counters().lost, 0u);
  EXPECT_EQ(rig->router.stats().malformed, 0u);
  EXPECT_EQ(rig->imu.counters().samples, 1000u);
  rig->bus.set_faults(LoopbackFaults{});
  rig->run(2);
  rig->expect_angles_exact(a0, 1002);
  EXPECT_NEAR(rig->imu.sample().pitch_rad, 0.1, 0.001);
}

TEST(DriverFaults, AllFaultsTogetherNeverCorruptTheState) {
  LoopbackFaults faults;
  faults.drop_ppm = 20000;
  faults.corrupt_ppm = 20000;
  faults.duplicate_ppm = 20000;
  faults.reorder_ppm = 20000;
  faults.seed = 14;
  double a0[6];
  auto rig = start(faults, a0);
  rig->run(1000);
  EXPECT_GT(rig->router.stats().malformed, 50u);
  EXPECT_GT(rig->router.stats().rejected + rig->sum(&WheelCounters::lost), 50u);
  rig->bus.set_faults(LoopbackFaults{});
  rig->run(2);
  rig->expect_angles_exact(a0, 1002);  // ticks are absolute: no fault loses motion
  EXPECT_TRUE(rig->imu.sample().valid);
}

}  // namespace
}  // namespace slipnav
