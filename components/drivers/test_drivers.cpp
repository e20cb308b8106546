// Driver tests on a SimClock: angles and rates from ticks with counter wrap-around (both rover
// models), rolling-counter gaps and repeats, malformed frames among good ones, staleness, fault
// status, tick glitches, suspension, IMU scaling/levelling/assembly/plausibility/staleness, the
// drive-command publisher and the router's heartbeat monitor and frame budget.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "components/drivers/DriverEvents.hpp"
#include "components/drivers/test/DriverTestRig.hpp"
#include "platform/rover_can/RoverLayouts.hpp"

namespace slipnav {
namespace {

using testrig::kPi;
using testrig::Rig;
using testrig::WheelNode;
namespace ev = driver_event;
constexpr std::int64_t kPeriod = 10000000;  // 10 ms
constexpr double kRadPerTick = 2 * kPi / 4096;

std::unique_ptr<Rig> make_rig(RoverModel::Kind kind = RoverModel::Kind::RockerBogie6,
                              const CanRouterConfig& rc = CanRouterConfig{}) {
  auto rig = std::make_unique<Rig>(kind, rc);
  EXPECT_EQ(rig->init(), Status::Ok);
  return rig;
}

// Drives the wheel nodes for n cycles starting at cycle k0 (frames stamped 1 ms before each tick).
void drive(Rig& rig, WheelNode* nodes, int count, int k0, int n) {
  for (int k = k0; k < k0 + n; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kPeriod;
    for (int i = 0; i < count; ++i) { ASSERT_TRUE(rig.bus.inject(nodes[i].frame(t - 1000000, 0.01))); }
    rig.cycle(t);
  }
}

TEST(WheelEncoderDriver, Rb6AnglesAndRatesAcrossTickWrap) {
  auto rig = make_rig();
  WheelNode nodes[6];
  for (int i = 0; i < 6; ++i) {
    nodes[i].wheel = i;
    nodes[i].rate_rad_s = (i < 3 ? 2.0 : -1.5);
    nodes[i].tick_offset = i < 3 ? 16777216.0 - 600 : 300;  // left side wraps up, right side wraps down
  }
  const double start[6] = {};
  (void)start;
  drive(*rig, nodes, 6, 1, 1);
  double a0[6];
  for (int i = 0; i < 6; ++i) a0[i] = rig->wheels.state().angle_rad[i];
  drive(*rig, nodes, 6, 2, 300);  // 3 s: 6 rad = 3911 ticks on the left, -4.5 rad on the right
  const WheelState& s = rig->wheels.state();
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(s.valid[i]);
    const double travelled = nodes[i].rate_rad_s * 3.0;
    EXPECT_NEAR(s.angle_rad[i] - a0[i], travelled, 2 * kRadPerTick);
    EXPECT_NEAR(s.rate_rad_s[i], nodes[i].rate_rad_s, 0.05);  // 1 tick over the 40 ms window
    EXPECT_EQ(rig->wheels.counters(i).frames, 301u);
    EXPECT_EQ(rig->wheels.counters(i).lost, 0u);
    EXPECT_NEAR(rig->wheels.reported_speed_rad_s(i), nodes[i].rate_rad_s, 1e-9);
  }
  EXPECT_FALSE(s.valid[0] && s.angle_rad[0] > 1e6) << "no spurious wrap jump";
  EXPECT_EQ(rig->router.stats().malformed, 0u);
  EXPECT_EQ(rig->router.stats().unknown_id, 0u);
  EXPECT_EQ(rig->count(ev::kStale), 0u);
}

TEST(WheelEncoderDriver, DifferentialDrive32BitWrapBackwards) {
  auto rig = make_rig(RoverModel::Kind::DifferentialDrive);
  WheelNode nodes[2];
  for (int i = 0; i < 2; ++i) {
    nodes[i].kind = RoverModel::Kind::DifferentialDrive;
    nodes[i].wheel = i;
    nodes[i].tick_offset = i == 0 ? 200.0 : 4294967296.0 - 200.0;
    nodes[i].rate_rad_s = i == 0 ? -3.0 : 3.0;
  }
  drive(*rig, nodes, 2, 1, 1);
  const double a0 = rig->wheels.state().angle_rad[0];
  const double b0 = rig->wheels.state().angle_rad[1];
  drive(*rig, nodes, 2, 2, 100);
  const WheelState& s = rig->wheels.state();
  EXPECT_NEAR(s.angle_rad[0] - a0, -3.0, 2 * kRadPerTick);
  EXPECT_NEAR(s.angle_rad[1] - b0, 3.0, 2 * kRadPerTick);
  EXPECT_NEAR(s.rate_rad_s[0], -3.0, 0.05);
  EXPECT_TRUE(s.valid[0] && s.valid[1]);
  for (int i = 2; i < kMaxWheels; ++i) { EXPECT_FALSE(s.valid[i]); }
  EXPECT_EQ(rig->wheels.wheel_count(), 2);
  // Rocker-bogie frames are not routed on a differential-drive rover.
  WheelNode rb;
  ASSERT_TRUE(rig->bus.inject(rb.frame(102 * kPeriod - 1, 0.01)));
  rig->cycle(102 * kPeriod);
  EXPECT_EQ(rig->router.stats().unknown_id, 1u);
}

TEST(WheelEncoderDriver, CounterJumpCountsLostFramesAndKeepsTheAngle) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 1.0;
  drive(*rig, &n, 1, 1, 10);
  const double a0 = rig->wheels.state().angle_rad[0];
  for (int lost = 0; lost < 3; ++lost) (void)n.frame(0, 0.01);  // three frames never reach the bus
  drive(*rig, &n, 1, 11, 10);
  EXPECT_EQ(rig->wheels.counters(0).lost, 3u);
  EXPECT_EQ(rig->count(ev::kCounterJump), 1u);
  const Event* e = rig->last(ev::kCounterJump);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->args[3], 3);
  EXPECT_NEAR(rig->wheels.state().angle_rad[0] - a0, 13 * 0.01, 2 * kRadPerTick);  // no motion lost
  EXPECT_TRUE(rig->wheels.state().valid[0]);
}

TEST(WheelEncoderDriver, RepeatedFrameIsDiscarded) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 1.0;
  drive(*rig, &n, 1, 1, 5);
  CanFrame f = n.frame(6 * kPeriod - 2000000, 0.01);
  ASSERT_TRUE(rig->bus.inject(f));
  f.stamp_ns += 500000;
  ASSERT_TRUE(rig->bus.inject(f));  // the same frame again (a duplicate on the bus)
  rig->cycle(6 * kPeriod);
  EXPECT_EQ(rig->wheels.counters(0).repeats, 1u);
  EXPECT_EQ(rig->wheels.counters(0).frames, 6u);
  EXPECT_EQ(rig->router.stats().rejected, 1u);
  EXPECT_EQ(rig->count(ev::kCounterRepeat), 1u);
}

TEST(WheelEncoderDriver, MalformedFramesAmongGoodOnesAreCountedAndSkipped) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 2.0;
  drive(*rig, &n, 1, 1, 5);
  const std::int64_t t = 6 * kPeriod;
  CanFrame good1 = n.frame(t - 9000000, 0.01);
  CanFrame bad_crc = n.frame(t - 8000000, 0.01);
  bad_crc.data[0] ^= 0x01;
  CanFrame short_frame = n.frame(t - 7000000, 0.01);
  short_frame.dlc = 6;
  CanFrame unknown = good1;
  unknown.id = 0x555;
  unknown.stamp_ns = t - 6000000;
  CanFrame extended = good1;
  extended.extended = true;
  extended.stamp_ns = t - 5500000;
  CanFrame out_of_range = n.frame(t - 5000000, 0.01);
  out_of_range.data[6] = static_cast<std::uint8_t>((out_of_range.data[6] & 0xF0) | 0x0E);  // STATUS 14
  out_of_range.data[7] = rover_can::frame_checksum(out_of_range.id, out_of_range.data, 8);
  CanFrame good2 = n.frame(t - 4000000, 0.01);
  for (const CanFrame& f : {good1, bad_crc, short_frame, unknown, extended, out_of_range, good2}) {
    ASSERT_TRUE(rig->bus.inject(f));
  }
  rig->cycle(t);
  EXPECT_EQ(rig->router.stats().malformed, 3u);
  EXPECT_EQ(rig->router.stats().unknown_id, 2u);
  EXPECT_EQ(rig->wheels.counters(0).malformed, 3u);
  EXPECT_EQ(rig->wheels.counters(0).frames, 7u);  // 5 + good1 + good2
  // good2 followed good1 with three counters in between (the malformed frames): counted as lost.
  EXPECT_EQ(rig->wheels.counters(0).lost, 3u);
  EXPECT_EQ(rig->count(ev::kMalformed), 3u);
  EXPECT_EQ(rig->count(ev::kUnknownId), 1u);  // one summary event per cycle
  // good2 was decoded: the angle is the node's true angle (to a tick).
  const double expect = std::floor(n.angle_rad * 4096 / (2 * kPi)) * kRadPerTick;
  EXPECT_NEAR(rig->wheels.state().angle_rad[0], expect, 1e-9);
  EXPECT_TRUE(rig->wheels.state().valid[0]);
  // And the next cycles keep decoding.
  drive(*rig, &n, 1, 7, 5);
  EXPECT_EQ(rig->wheels.counters(0).frames, 12u);
}

TEST(WheelEncoderDriver, StaleAfterTimeoutThenRecovers) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 1.0;
  drive(*rig, &n, 1, 1, 10);  // last frame stamped 10 * 10 ms - 1 ms = 99 ms
  const std::int64_t last = 10 * kPeriod - 1000000;
  rig->cycle(last + 50000000);  // exactly at the timeout: still valid
  EXPECT_TRUE(rig->wheels.state().valid[0]);
  rig->cycle(last + 50000001);
  EXPECT_FALSE(rig->wheels.state().valid[0]);
  EXPECT_EQ(rig->count(ev::kStale), 1u);
  const double frozen = rig->wheels.state().angle_rad[0];
  for (int k = 0; k < 20; ++k) rig->cycle(last + 60000000 + k * kPeriod);
  EXPECT_FALSE(rig->wheels.state().valid[0]);
  EXPECT_EQ(rig->count(ev::kStale), 1u) << "edge-triggered";
  EXPECT_EQ(rig->wheels.state().angle_rad[0], frozen);
  EXPECT_EQ(rig->wheels.counters(0).stale_events, 1u);
  // The node comes back (it kept turning): angle continues from the ticks, valid again.
  for (int k = 0; k < 30; ++k) (void)n.frame(0, 0.01);
  drive(*rig, &n, 1, 40, 5);
  EXPECT_TRUE(rig->wheels.state().valid[0]);
  EXPECT_EQ(rig->count(ev::kRecovered), 1u);
  EXPECT_NEAR(rig->wheels.state().angle_rad[0] - frozen, 35 * 0.01, 2 * kRadPerTick);
  EXPECT_EQ(rig->wheels.counters(0).lost, 0u) << "no counter arithmetic across an outage";
  // Wheels that never reported are invalid.
  EXPECT_FALSE(rig->wheels.state().valid[1]);
}

TEST(WheelEncoderDriver, FaultStatusInvalidatesTheWheel) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 1.0;
  drive(*rig, &n, 1, 1, 3);
  EXPECT_TRUE(rig->wheels.state().valid[0]);
  n.status = rover_can::WheelStatus::EncoderFault;
  drive(*rig, &n, 1, 4, 2);
  EXPECT_FALSE(rig->wheels.state().valid[0]);
  EXPECT_EQ(rig->wheels.device_status(0), rover_can::WheelStatus::EncoderFault);
  EXPECT_EQ(rig->count(ev::kDeviceStatus), 1u);
  n.status = rover_can::WheelStatus::OverCurrent;  // a warning: data still usable
  drive(*rig, &n, 1, 6, 2);
  EXPECT_TRUE(rig->wheels.state().valid[0]);
  EXPECT_EQ(rig->count(ev::kDeviceStatus), 2u);
}

TEST(WheelEncoderDriver, ImplausibleTickJumpIsRejectedAndRebaselined) {
  auto rig = make_rig();
  WheelNode n;
  n.rate_rad_s = 1.0;
  drive(*rig, &n, 1, 1, 5);
  const double before = rig->wheels.state().angle_rad[0];
  n.tick_offset += 100000;  // the node's count jumps by 100000 ticks (153 rad) in 10 ms
  drive(*rig, &n, 1, 6, 1);
  EXPECT_EQ(rig->wheels.counters(0).glitches, 1u);
  EXPECT_EQ(rig->router.stats().malformed, 1u);
  EXPECT_EQ(rig->count(ev::kTickJump), 1u);
  drive(*rig, &n, 1, 7, 10);  // the count really jumped: continues from the rejected frame
  EXPECT_NEAR(rig->wheels.state().angle_rad[0] - before, 10 * 0.01, 2 * kRadPerTick);  // one interval lost
  EXPECT_EQ(rig->wheels.counters(0).glitches, 1u);
  // A one-off corrupt count (with a valid checksum): rejected, and no motion is lost.
  const double before2 = rig->wheels.state().angle_rad[0];
  CanFrame f = n.frame(17 * kPeriod - 1000000, 0.01);
  rover_can::FrameWords w = rover_can::load_words(f.data);
  rover_can::put_raw(w, rover_can::layout::kWheelRb6[rover_can::layout::wheel_rb6::kTicks], 12345);
  rover_can::store_words(w, f.data);
  f.data[7] = rover_can::frame_checksum(f.id, f.data, 8);
  ASSERT_TRUE(rig->bus.inject(f));
  rig->cycle(17 * kPeriod);
  EXPECT_EQ(rig->wheels.counters(0).glitches, 2u);
  EXPECT_FALSE(rig->wheels.state().valid[0]) << "a wheel in doubt is not valid";
  drive(*rig, &n, 1, 18, 5);
  EXPECT_NEAR(rig->wheels.state().angle_rad[0] - before2, 6 * 0.01, 2 * kRadPerTick);
  EXPECT_EQ(rig->wheels.counters(0).glitches, 2u);
  EXPECT_TRUE(rig->wheels.state().valid[0]);
}

TEST(WheelEncoderDriver, TimeGoingBackwardsIsRejected) {
  auto rig = make_rig();
  WheelNode n;
  drive(*rig, &n, 1, 1, 3);
  CanFrame f = n.frame(5000000, 0.01);  // stamped before the previous frame
  ASSERT_TRUE(rig->bus.inject(f));
  rig->cycle(4 * kPeriod);
  EXPECT_EQ(rig->wheels.counters(0).time_backwards, 1u);
  EXPECT_EQ(rig->count(ev::kTimeBackwards), 1u);
}

TEST(WheelEncoderDriver, SuspensionAnglesAndTheirStaleness) {
  auto rig = make_rig();
  rover_can::SuspensionMsg m;
  m.rocker_rad = 0.1;
  m.bogie_left_rad = -0.2;
  m.bogie_right_rad = 0.25;
  for (int k = 1; k <= 4; ++k) {
    CanFrame f;
    m.counter = static_cast<std::uint8_t>(k & 15);
    ASSERT_EQ(rover_can::encode_suspension(m, f), Status::Ok);
    f.stamp_ns = k * 2 * kPeriod - 1000;
    ASSERT_TRUE(rig->bus.inject(f));
    rig->cycle(k * 2 * kPeriod);
  }
  const WheelState& s = rig->wheels.state();
  EXPECT_TRUE(s.suspension_valid);
  EXPECT_NEAR(s.rocker_rad, 0.1, 1e-4);
  EXPECT_NEAR(s.bogie_left_rad, -0.2, 1e-4);
  EXPECT_NEAR(s.bogie_right_rad, 0.25, 1e-4);
  EXPECT_EQ(rig->wheels.suspension_frames(), 4u);
  rig->cycle(8 * kPeriod + 100000000 + 1000);
  EXPECT_FALSE(rig->wheels.state().suspension_valid);
  EXPECT_EQ(rig->count(ev::kStale), 1u);
}

// ---- IMU ----------------------------------------------------------------------------------------
void imu_cycle(Rig& rig, int k, double pitch, double roll, std::uint8_t counter,
               rover_can::ImuStatus st = rover_can::ImuStatus::Ok) {
  CanFrame f[3];
  testrig::imu_frames(pitch, roll, counter, k * kPeriod - 500000, f, st);
  for (auto& fr : f) { ASSERT_TRUE(rig.bus.inject(fr)); }
  rig.cycle(k * kPeriod);
}

TEST(ImuDriver, UnitsScalingAndLevellingAngles) {
  auto rig = make_rig();
  const double pitch = 10.0 * kPi / 180, roll = -5.0 * kPi / 180;
  imu_cycle(*rig, 1, pitch, roll, 0);
  const ImuSample& s = rig->imu.sample();
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.pitch_rad, pitch, 0.001);  // 12-bit gravity components: < 0.06 degree
  EXPECT_NEAR(s.roll_rad, roll, 0.001);
  EXPECT_NEAR(s.accel_mps2[0], 9.80665 * std::sin(pitch), 0.0006);
  EXPECT_NEAR(s.accel_mps2[2], 9.80665 * std::cos(roll) * std::cos(pitch), 0.0006);
  EXPECT_NEAR(s.gyro_rad_s[2], 0.3, 0.0006);
  EXPECT_NEAR(s.gyro_rad_s[1], -0.02, 0.0006);
  EXPECT_NEAR(s.temperature_c, 24.5, 0.04);
  const double norm = std::sqrt(s.gravity_dir[0] * s.gravity_dir[0] + s.gravity_dir[1] * s.gravity_dir[1] +
                                s.gravity_dir[2] * s.gravity_dir[2]);
  EXPECT_NEAR(norm, 1.0, 1e-12);
  EXPECT_EQ(s.stamp_ns, kPeriod - 500000);
  // Level: zero roll and pitch; nose down: negative pitch.
  imu_cycle(*rig, 2, 0, 0, 1);
  EXPECT_NEAR(rig->imu.sample().pitch_rad, 0, 1e-9);
  EXPECT_NEAR(rig->imu.sample().roll_rad, 0, 1e-9);
  imu_cycle(*rig, 3, -0.3, 0.2, 2);
  EXPECT_NEAR(rig->imu.sample().pitch_rad, -0.3, 0.001);
  EXPECT_NEAR(rig->imu.sample().roll_rad, 0.2, 0.001);
  EXPECT_EQ(rig->imu.counters().samples, 3u);
  EXPECT_EQ(rig->imu.counters().lost, 0u);
}

TEST(ImuDriver, IncompleteSampleIsAbandonedAndLostFramesCounted) {
  auto rig = make_rig();
  imu_cycle(*rig, 1, 0, 0, 0);
  CanFrame f[3];
  testrig::imu_frames(0.1, 0, 1, 2 * kPeriod - 500000, f);
  ASSERT_TRUE(rig->bus.inject(f[0]));  // accel and gyro of sample 1; its gravity frame is lost
  ASSERT_TRUE(rig->bus.inject(f[1]));
  rig->cycle(2 * kPeriod);
  EXPECT_EQ(rig->imu.counters().samples, 1u);
  imu_cycle(*rig, 3, 0.2, 0, 2);
  EXPECT_EQ(rig->imu.counters().incomplete, 1u);
  EXPECT_EQ(rig->imu.counters().samples, 2u);
  EXPECT_EQ(rig->imu.counters().lost, 1u);  // the gravity frame's counter jumped 0 -> 2
  EXPECT_NEAR(rig->imu.sample().pitch_rad, 0.2, 0.001);
  EXPECT_EQ(rig->count(ev::kImuIncomplete), 1u);
}

TEST(ImuDriver, ImplausibleGravityAndBadStatusAreNotUsed) {
  auto rig = make_rig();
  imu_cycle(*rig, 1, 0.1, 0, 0);
  rover_can::ImuGravityMsg g;
  g.gravity_dir[0] = 0.5;
  g.gravity_dir[1] = 0;
  g.gravity_dir[2] = -0.5;  // |g| = 0.707
  g.counter = 1;
  CanFrame f[3];
  testrig::imu_frames(0, 0, 1, 2 * kPeriod - 500000, f);
  ASSERT_EQ(rover_can::encode_imu_gravity(g, f[2]), Status::Ok);
  f[2].stamp_ns = 2 * kPeriod - 500000;
  for (auto& fr : f) { ASSERT_TRUE(rig->bus.inject(fr)); }
  rig->cycle(2 * kPeriod);
  EXPECT_EQ(rig->imu.counters().implausible, 1u);
  EXPECT_EQ(rig->imu.counters().samples, 1u);
  EXPECT_NEAR(rig->imu.sample().pitch_rad, 0.1, 0.001) << "previous sample kept";
  EXPECT_FALSE(rig->imu.sample().valid) << "but not trusted";
  imu_cycle(*rig, 3, 0.05, 0, 2, rover_can::ImuStatus::Saturated);
  EXPECT_FALSE(rig->imu.sample().valid);
  EXPECT_EQ(rig->imu.device_status(), rover_can::ImuStatus::Saturated);
  imu_cycle(*rig, 4, 0.05, 0, 3);
  EXPECT_TRUE(rig->imu.sample().valid);
  EXPECT_EQ(rig->count(ev::kDeviceStatus), 2u);
  // Out-of-range values in a frame with a good checksum: BadData, counted as malformed.
  CanFrame bad[3];
  testrig::imu_frames(0, 0, 4, 5 * kPeriod - 500000, bad);
  bad[2].data[6] = static_cast<std::uint8_t>((bad[2].data[6] & 0xF0) | 0x09);  // STATUS 9: no such value
  bad[2].data[7] = rover_can::frame_checksum(bad[2].id, bad[2].data, 8);
  for (auto& fr : bad) { ASSERT_TRUE(rig->bus.inject(fr)); }
  rig->cycle(5 * kPeriod);
  EXPECT_EQ(rig->imu.counters().malformed, 1u);
  EXPECT_EQ(rig->router.stats().malformed, 1u);
}

TEST(ImuDriver, StaleAfterTimeout) {
  auto rig = make_rig();
  for (int k = 1; k <= 5; ++k) imu_cycle(*rig, k, 0, 0, static_cast<std::uint8_t>(k));
  EXPECT_TRUE(rig->imu.sample().valid);
  const std::int64_t last = 5 * kPeriod - 500000;
  rig->cycle(last + 50000000);
  EXPECT_TRUE(rig->imu.sample().valid);
  rig->cycle(last + 60000000);
  EXPECT_FALSE(rig->imu.sample().valid);
  EXPECT_EQ(rig->count(ev::kStale), 1u);
  imu_cycle(*rig, 20, 0, 0, 9);
  EXPECT_TRUE(rig->imu.sample().valid);
  EXPECT_EQ(rig->count(ev::kRecovered), 1u);
  EXPECT_EQ(rig->imu.counters().lost, 0u);
}

// ---- drive commands, heartbeats, router ----------------------------------------------------------
TEST(DriveCommandPublisher, SendsCommandsAndHeartbeatsAndStopsOnTimeout) {
  auto rig = make_rig();
  DriveCommand cmd;
  cmd.forward_mps = 0.25;
  cmd.yaw_rate_rad_s = -0.1;
  cmd.valid = true;
  cmd.stamp_ns = 0;
  ASSERT_EQ(rig->publisher.set_command(cmd, 42), Status::Ok);
  for (int k = 0; k < 20; ++k) rig->cycle(k * kPeriod);  // ticks 0..19: 200 ms, within the 250 ms timeout
  int commands = 0, heartbeats = 0;
  std::uint8_t expect_counter = 0;
  for (std::size_t i = 0; i < rig->bus.sent_count(); ++i) {
    const CanFrame& f = rig->bus.sent(i);
    if (f.id == rover_can::can_id::kDriveCommand) {
      rover_can::DriveCommandMsg m;
      ASSERT_EQ(rover_can::decode_drive_command(f, m), Status::Ok);
      EXPECT_NEAR(m.forward_mps, 0.25, 0.0003);
      EXPECT_NEAR(m.yaw_rate_rad_s, -0.1, 0.0003);
      EXPECT_EQ(m.step_id, 42);
      EXPECT_EQ(m.mode, rover_can::DriveMode::Drive);
      EXPECT_EQ(m.counter, expect_counter);
      expect_counter = static_cast<std::uint8_t>((expect_counter + 1) & 15);
      ++commands;
    } else if (f.id == rover_can::can_id::kHeartbeatBase + rover_can::node::kFlightComputer) {
      rover_can::HeartbeatMsg hb;
      ASSERT_EQ(rover_can::decode_heartbeat(f, hb), Status::Ok);
      EXPECT_EQ(hb.state, rover_can::NodeState::Operational);
      ++heartbeats;
    }
  }
  EXPECT_EQ(commands, 4);  // every 5th tick
  EXPECT_EQ(heartbeats, 2);  // every 10th tick
  EXPECT_TRUE(rig->publisher.state().valid);
  EXPECT_NEAR(rig->publisher.state().forward_mps, 0.25, 1e-12);
  rig->bus.clear_sent();
  for (int k = 20; k < 40; ++k) rig->cycle(k * kPeriod);  // the command expires at 250 ms
  EXPECT_EQ(rig->count(ev::kCommandTimeout), 1u);
  EXPECT_EQ(rig->publisher.mode(), rover_can::DriveMode::Stop);
  EXPECT_FALSE(rig->publisher.state().valid);
  const CanFrame& last = rig->bus.sent(rig->bus.sent_count() - 1 - 0);
  (void)last;
  rover_can::DriveCommandMsg m;
  bool saw_stop = false;
  for (std::size_t i = 0; i < rig->bus.sent_count(); ++i) {
    if (rig->bus.sent(i).id != rover_can::can_id::kDriveCommand) continue;
    ASSERT_EQ(rover_can::decode_drive_command(rig->bus.sent(i), m), Status::Ok);
    if (m.mode == rover_can::DriveMode::Stop) {
      saw_stop = true;
      EXPECT_EQ(m.forward_mps, 0.0);
      EXPECT_EQ(m.yaw_rate_rad_s, 0.0);
    }
  }
  EXPECT_TRUE(saw_stop);
  // Out of range: refused, previous command kept; bus refusals counted.
  cmd.forward_mps = 5.0;
  EXPECT_EQ(rig->publisher.set_command(cmd), Status::InvalidArgument);
  EXPECT_EQ(rig->publisher.stats().rejected_commands, 1u);
  rig->bus.set_fail_sends(true);
  rig->cycle(40 * kPeriod);
  EXPECT_EQ(rig->publisher.stats().send_failures, 2u);  // command and heartbeat at tick 40
  EXPECT_EQ(rig->count(ev::kSendFailed), 2u);
}

// Wired to a DriveCommand topic (a planner's requests), the publisher commands each new value.
TEST(DriveCommandPublisher, CommandsWhatItsTopicRequests) {
  auto rig = make_rig();
  Topic<DriveCommand> requests;
  rig->publisher.connect(requests);
  for (int k = 0; k < 5; ++k) rig->cycle(k * kPeriod);
  EXPECT_FALSE(rig->publisher.state().valid);  // nothing requested yet: STOP
  DriveCommand cmd;
  cmd.forward_mps = 0.2;
  cmd.valid = true;
  cmd.stamp_ns = 5 * kPeriod;
  requests.publish(cmd, cmd.stamp_ns);
  rig->bus.clear_sent();
  for (int k = 5; k < 10; ++k) rig->cycle(k * kPeriod);
  EXPECT_TRUE(rig->publisher.state().valid);
  EXPECT_NEAR(rig->publisher.state().forward_mps, 0.2, 1e-12);
  cmd.forward_mps = 9.0;  // out of rover.dbc's range: refused, the previous command stays
  cmd.stamp_ns = 10 * kPeriod;
  requests.publish(cmd, cmd.stamp_ns);
  rig->cycle(10 * kPeriod);
  EXPECT_EQ(rig->publisher.stats().rejected_commands, 1u);
  EXPECT_NEAR(rig->publisher.state().forward_mps, 0.2, 1e-12);
}

TEST(CanRouter, HeartbeatMonitorAndFrameBudget) {
  CanRouterConfig rc;
  rc.frames_per_cycle = 16;
  auto rig = make_rig(RoverModel::Kind::RockerBogie6, rc);
  rover_can::HeartbeatMsg hb;
  hb.node = rover_can::node::kImu;
  hb.state = rover_can::NodeState::Operational;
  for (int k = 1; k <= 5; ++k) {
    CanFrame f;
    hb.counter = static_cast<std::uint8_t>(k);
    ASSERT_EQ(rover_can::encode_heartbeat(hb, f), Status::Ok);
    f.stamp_ns = k * 10 * kPeriod - 1;
    ASSERT_TRUE(rig->bus.inject(f));
    rig->cycle(k * 10 * kPeriod);
  }
  EXPECT_TRUE(rig->router.node_alive(rover_can::node::kImu));
  EXPECT_EQ(rig->router.node_state(rover_can::node::kImu), rover_can::NodeState::Operational);
  rig->cycle(50 * kPeriod + 340000000);
  EXPECT_TRUE(rig->router.node_alive(rover_can::node::kImu));
  rig->cycle(50 * kPeriod + 360000000);
  EXPECT_FALSE(rig->router.node_alive(rover_can::node::kImu));
  EXPECT_EQ(rig->count(ev::kHeartbeatLost), 1u);
  // Budget: 40 frames available at once, 16 per cycle.
  WheelNode n;
  const std::int64_t t0 = 100 * kPeriod;
  for (int i = 0; i < 40; ++i) { ASSERT_TRUE(rig->bus.inject(n.frame(t0 - 40000 + i * 1000, 0.0001))); }
  rig->cycle(t0);
  EXPECT_EQ(rig->bus.pending(), 24u);
  rig->cycle(t0 + kPeriod);
  rig->cycle(t0 + 2 * kPeriod);
  EXPECT_EQ(rig->bus.pending(), 0u);
  EXPECT_EQ(rig->router.stats().budget_limited_cycles, 2u);
  EXPECT_EQ(rig->wheels.counters(0).frames, 40u);
  // The cycle's WorkBudget limits too (one unit per frame).
  for (int i = 0; i < 10; ++i) { ASSERT_TRUE(rig->bus.inject(n.frame(t0 + 3 * kPeriod - 20000 + i * 1000, 0.0001))); }
  rig->cycle(t0 + 3 * kPeriod, 4);
  EXPECT_EQ(rig->bus.pending(), 6u);
}

TEST(CanRouter, FramesWithoutStampAreStampedWithTheCycleTime) {
  auto rig = make_rig();
  WheelNode n;
  CanFrame f = n.frame(0, 0.01);
  ASSERT_TRUE(rig->bus.inject(f));
  rig->cycle(7 * kPeriod);
  EXPECT_EQ(rig->wheels.state().stamp_ns, 7 * kPeriod);
}

TEST(Drivers, RejectBadConfiguration) {
  SimClock clock;
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  WheelEncoderConfig wc;
  wc.model.wheel_count = 4;  // rocker-bogie needs 6
  WheelEncoderDriver w(wc);
  ASSERT_EQ(topology.add(w), Status::Ok);
  EXPECT_EQ(topology.init_all(1024), Status::InvalidArgument);
  // A frame before init is refused, not used.
  WheelNode n;
  EXPECT_EQ(w.on_frame(n.frame(0, 0.01)), Status::NotInitialized);
}

}  // namespace
}  // namespace slipnav
