// Codec unit tests: fixed byte layouts (hand-computed, host-order independent), round trips,
// checksum, rejection of malformed frames.
#include <gtest/gtest.h>

#include <cmath>

#include "platform/rover_can/RoverLayouts.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav::rover_can {
namespace {

TEST(RoverCodec, Crc8SaeJ1850CheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8_sae_j1850(check, 9, 0xFF) ^ 0xFF, 0x4B);
}

TEST(RoverCodec, WheelRb6ByteLayoutIsIntel) {
  WheelEncoderMsg m;
  m.wheel = 2;
  m.ticks = 0x123456;
  m.speed_rad_s = -1.0;  // raw -1000 = 0xFC18
  m.motor_current_a = 2.5;  // raw 25
  m.status = WheelStatus::OverCurrent;
  m.counter = 9;
  CanFrame f;
  ASSERT_EQ(encode_wheel_encoder(m, f), Status::Ok);
  EXPECT_EQ(f.id, 0x202u);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[0], 0x56);
  EXPECT_EQ(f.data[1], 0x34);
  EXPECT_EQ(f.data[2], 0x12);
  EXPECT_EQ(f.data[3], 0x18);
  EXPECT_EQ(f.data[4], 0xFC);
  EXPECT_EQ(f.data[5], 25);
  EXPECT_EQ(f.data[6], 0x91);
  EXPECT_EQ(f.data[7], frame_checksum(0x202, f.data, 8));
  WheelEncoderMsg d;
  ASSERT_EQ(decode_wheel_encoder(f, d), Status::Ok);
  EXPECT_EQ(d.ticks, m.ticks);
  EXPECT_EQ(d.wheel, 2);
  EXPECT_DOUBLE_EQ(d.speed_rad_s, -1.0);
  EXPECT_NEAR(d.motor_current_a, 2.5, 1e-12);
  EXPECT_EQ(d.status, WheelStatus::OverCurrent);
  EXPECT_EQ(d.counter, 9);
}

TEST(RoverCodec, WheelDdByteLayoutIsMotorola) {
  WheelEncoderMsg m;
  m.kind = RoverKind::DifferentialDrive;
  m.wheel = 1;
  m.ticks = 0xDEADBEEF;
  m.speed_rad_s = 0.258;  // raw 0x0102
  m.status = WheelStatus::MotorFault;
  m.counter = 0xA;
  CanFrame f;
  ASSERT_EQ(encode_wheel_encoder(m, f), Status::Ok);
  EXPECT_EQ(f.id, 0x211u);
  const std::uint8_t expect[7] = {0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x3A};
  for (int i = 0; i < 7; ++i) { EXPECT_EQ(f.data[i], expect[i]) << i; }
  WheelEncoderMsg d;
  ASSERT_EQ(decode_wheel_encoder(f, d), Status::Ok);
  EXPECT_EQ(d.ticks, 0xDEADBEEFu);
  EXPECT_EQ(d.kind, RoverKind::DifferentialDrive);
  EXPECT_NEAR(d.speed_rad_s, 0.258, 1e-12);
  EXPECT_EQ(d.status, WheelStatus::MotorFault);
  EXPECT_EQ(d.counter, 0xA);
}

TEST(RoverCodec, SuspensionMotorolaAcrossBytes) {
  SuspensionMsg m;
  m.rocker_rad = -0.0002;       // raw -1 = 0x3FFF (14 bits)
  m.bogie_left_rad = 0.0002;    // raw 1
  m.bogie_right_rad = 1.6382;   // raw 8191 = 0x1FFF
  m.status = SuspensionStatus::NotCalibrated;
  m.counter = 5;
  CanFrame f;
  ASSERT_EQ(encode_suspension(m, f), Status::Ok);
  // BE word bits 63..50 rocker, 49..36 bogie L, 35..22 bogie R, 21..18 status, counter byte 6 low.
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[1], 0xFC);  // rocker low 6 bits (111111) then bogie L bits 13..12 (00)
  EXPECT_EQ(f.data[2], 0x00);
  EXPECT_EQ(f.data[3], 0x17);  // bogie L low nibble 0001, bogie R bits 13..10 = 0111
  EXPECT_EQ(f.data[4], 0xFF);
  EXPECT_EQ(f.data[5], 0xC8);  // bogie R bits 1..0 = 11, status 0010 at bits 5..2, 00
  EXPECT_EQ(f.data[6], 0x05);
  SuspensionMsg d;
  ASSERT_EQ(decode_suspension(f, d), Status::Ok);
  EXPECT_NEAR(d.rocker_rad, -0.0002, 1e-12);
  EXPECT_NEAR(d.bogie_left_rad, 0.0002, 1e-12);
  EXPECT_NEAR(d.bogie_right_rad, 1.6382, 1e-12);
  EXPECT_EQ(d.status, SuspensionStatus::NotCalibrated);
}

TEST(RoverCodec, RejectsMalformedFrames) {
  ImuMsg m;
  m.accel_mps2[2] = -9.81;
  m.gravity_dir[2] = -1.0;
  m.temperature_c = 21.5;
  m.counter = 3;
  CanFrame f[3];
  ASSERT_EQ(encode_imu(m, f), Status::Ok);
  ImuAccelMsg a;
  ASSERT_EQ(decode_imu_accel(f[0], a), Status::Ok);
  EXPECT_NEAR(a.accel_mps2[2], -9.81, 1e-9);
  CanFrame bad = f[0];
  bad.data[1] ^= 0x04;
  EXPECT_EQ(decode_imu_accel(bad, a), Status::ChecksumMismatch);
  bad = f[0];
  bad.dlc = 7;
  EXPECT_EQ(decode_imu_accel(bad, a), Status::BadData);
  bad = f[0];
  bad.extended = true;
  EXPECT_EQ(decode_imu_accel(bad, a), Status::BadData);
  EXPECT_EQ(decode_imu_accel(f[1], a), Status::BadData);  // wrong id for this decoder
  // Same payload re-sent with another id fails the id-seeded checksum.
  bad = f[0];
  bad.id = can_id::kImuGyro;
  ImuGyroMsg g;
  EXPECT_EQ(decode_imu_gyro(bad, g), Status::ChecksumMismatch);
  // Out-of-range status with a valid checksum.
  bad = f[2];
  bad.data[6] = static_cast<std::uint8_t>((bad.data[6] & 0xF0) | 0x0F);
  bad.data[7] = frame_checksum(bad.id, bad.data, 8);
  ImuGravityMsg v;
  EXPECT_EQ(decode_imu_gravity(bad, v), Status::BadData);
  // Encoders refuse out-of-range values.
  DriveCommandMsg dc;
  dc.forward_mps = 2.5;
  CanFrame out;
  EXPECT_EQ(encode_drive_command(dc, out), Status::InvalidArgument);
  dc.forward_mps = std::nan("");
  EXPECT_EQ(encode_drive_command(dc, out), Status::InvalidArgument);
}

}  // namespace
}  // namespace slipnav::rover_can
