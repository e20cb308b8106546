#pragma once
// Rover CAN messages (docs/can/rover.dbc, docs/can/interface.md): plain structs in physical units
// and their hand-written encoders/decoders. Stable API: the simulator writes can.log with the
// encode_* functions, the drivers (components/drivers/) read the bus with the decode_* functions.
//
// Every frame is a standard 11-bit frame. Every rover frame carries a 4-bit rolling counter and
// ends with a CRC-8 (SAE J1850: poly 0x1D, init 0xFF, xor-out 0xFF) computed over the
// two identifier bytes (id & 0xFF, id >> 8) followed by the payload bytes before the checksum byte.
// Codecs assemble every signal bit by bit from the payload bytes in bus order (never a memcpy or a
// cast of a multi-byte integer), so they work on any host byte order.
//
// encode_*: fills id, dlc, data, clears extended/remote/error; leaves stamp_ns untouched.
//   InvalidArgument when a value is outside the signal's [min, max] (nothing is saturated) or an
//   index (wheel, node, group) is out of range; the frame is then unspecified.
// decode_*: Ok, or BadData (wrong id for this decoder, wrong dlc, RTR/error/extended frame,
//   physical value outside [min, max], reserved enum value), or ChecksumMismatch. The output struct
//   is only written on Ok.
// No heap, no exceptions, no static state: safe on the periodic path.
#include <cstddef>
#include <cstdint>

#include "platform/base/Status.hpp"
#include "platform/can/CanFrame.hpp"
#include "platform/rover_can/RoverKind.hpp"

namespace slipnav::rover_can {

// ---- identifiers ------------------------------------------------------------------------------
namespace can_id {
constexpr std::uint32_t kDriveCommand = 0x100;        // flight computer -> drive controller, 20 Hz
constexpr std::uint32_t kDriveWheelCommandA = 0x101;  // wheels 0..2 commanded speeds (optional)
constexpr std::uint32_t kDriveWheelCommandB = 0x102;  // wheels 3..5 commanded speeds (optional)
constexpr std::uint32_t kWheelEncoderRb6Base = 0x200;  // + wheel 0..5: rocker-bogie wheel nodes, 100 Hz
constexpr std::uint32_t kWheelEncoderDdBase = 0x210;   // + wheel 0..1: differential-drive controller, 100 Hz
constexpr std::uint32_t kSuspension = 0x220;           // rocker/bogie angles (rocker-bogie), 50 Hz
constexpr std::uint32_t kImuAccel = 0x300;             // 100 Hz, the three IMU frames of one sample
constexpr std::uint32_t kImuGyro = 0x301;              //   carry the same counter value
constexpr std::uint32_t kImuGravity = 0x302;
constexpr std::uint32_t kHeartbeatBase = 0x700;        // + node id, 10 Hz
}  // namespace can_id

// Node ids (heartbeat id = kHeartbeatBase + node).
namespace node {
constexpr std::uint8_t kFlightComputer = 0x01;
constexpr std::uint8_t kDriveController = 0x02;
constexpr std::uint8_t kImu = 0x03;
constexpr std::uint8_t kSuspension = 0x04;
constexpr std::uint8_t kWheelRb6Base = 0x10;  // + wheel 0..5
constexpr std::uint8_t kDdController = 0x18;  // the differential-drive motor controller (both wheels)
}  // namespace node

constexpr int kRb6Wheels = 6;
constexpr int kDdWheels = 2;
constexpr std::uint32_t kRb6TickModulus = 1u << 24;  // rocker-bogie tick counter: 24 bits, wraps
// differential-drive tick counter: 32 bits, wraps at 2^32

// ---- status enumerations (VAL_ tables) --------------------------------------------------------
enum class WheelStatus : std::uint8_t {
  Ok = 0, OverCurrent = 1, EncoderFault = 2, MotorFault = 3, OverTemperature = 4, Disabled = 5
};
enum class SuspensionStatus : std::uint8_t { Ok = 0, SensorFault = 1, NotCalibrated = 2 };
enum class ImuStatus : std::uint8_t {
  Ok = 0, Saturated = 1, NotAligned = 2, SelfTestFail = 3, OverTemperature = 4
};
enum class DriveMode : std::uint8_t { Stop = 0, Drive = 1, EmergencyStop = 2 };
enum class NodeState : std::uint8_t { Boot = 0, Operational = 1, Degraded = 2, Fault = 3, Safe = 4 };

// ---- messages ---------------------------------------------------------------------------------
// Wheel encoder, one frame per wheel. Rocker-bogie nodes (0x200+wheel, Intel layout, 24-bit ticks)
// or the differential-drive controller (0x210+wheel, Motorola layout, 32-bit ticks).
struct WheelEncoderMsg {
  RoverKind kind = RoverKind::RockerBogie6;
  std::uint8_t wheel = 0;          // 0..5 rocker-bogie, 0..1 differential drive (RoverState order)
  std::uint32_t ticks = 0;         // free-running count, wraps at 2^24 (RB6) / 2^32 (DD)
  double speed_rad_s = 0;          // controller-measured wheel speed, [-32.768, 32.767]
  double motor_current_a = 0;      // RB6 only, [-12.8, 12.7]; DD frames carry none (decodes 0)
  WheelStatus status = WheelStatus::Ok;
  std::uint8_t counter = 0;        // 0..15, +1 per frame of this id
};

// Rocker and bogie angles (rocker-bogie only; Motorola layout, 14-bit signed angles).
struct SuspensionMsg {
  double rocker_rad = 0;        // [-1.6384, 1.6382]
  double bogie_left_rad = 0;
  double bogie_right_rad = 0;
  SuspensionStatus status = SuspensionStatus::Ok;
  std::uint8_t counter = 0;
};

struct ImuAccelMsg {
  double accel_mps2[3] = {};  // rover frame x fwd, y left, z up, [-32.768, 32.767]
  ImuStatus status = ImuStatus::Ok;
  std::uint8_t counter = 0;   // sample counter, equal in the three frames of one sample
};
struct ImuGyroMsg {
  double gyro_rad_s[3] = {};  // [-32.768, 32.767]
  ImuStatus status = ImuStatus::Ok;
  std::uint8_t counter = 0;
};
struct ImuGravityMsg {
  double gravity_dir[3] = {0, 0, -1};  // unit vector of gravity in the rover frame, each [-1.024, 1.0235]
  double temperature_c = 0;            // [-128, 127.9375]
  ImuStatus status = ImuStatus::Ok;
  std::uint8_t counter = 0;
};
// One IMU sample = the three frames above with the same counter (encode_imu writes all three).
struct ImuMsg {
  double accel_mps2[3] = {};
  double gyro_rad_s[3] = {};
  double gravity_dir[3] = {0, 0, -1};
  double temperature_c = 0;
  ImuStatus status = ImuStatus::Ok;
  std::uint8_t counter = 0;
};

// Commanded body motion: slip is normalised by it.
struct DriveCommandMsg {
  double forward_mps = 0;      // [-2, 2]
  double yaw_rate_rad_s = 0;   // [-2, 2]
  std::uint16_t step_id = 0;   // drive step this command belongs to (0..65535, wraps)
  DriveMode mode = DriveMode::Stop;
  std::uint8_t counter = 0;
};

// Optional commanded wheel speeds: group 0 carries wheels 0..2 (id 0x101), group 1 wheels 3..5 (0x102).
// Differential drive uses group 0, wheels 0 (left) and 1 (right).
struct DriveWheelCommandMsg {
  std::uint8_t group = 0;
  double wheel_rad_s[3] = {};  // [-30, 30]
  std::uint8_t counter = 0;
};

struct HeartbeatMsg {
  std::uint8_t node = 0;       // node id (see namespace node), 1..0x7F
  NodeState state = NodeState::Boot;
  std::uint16_t uptime_s = 0;  // wraps at 65536 s
  std::uint8_t counter = 0;
};

// ---- codec ------------------------------------------------------------------------------------
Status encode_wheel_encoder(const WheelEncoderMsg& msg, CanFrame& out);
Status decode_wheel_encoder(const CanFrame& frame, WheelEncoderMsg& out);
Status encode_suspension(const SuspensionMsg& msg, CanFrame& out);
Status decode_suspension(const CanFrame& frame, SuspensionMsg& out);
Status encode_imu_accel(const ImuAccelMsg& msg, CanFrame& out);
Status decode_imu_accel(const CanFrame& frame, ImuAccelMsg& out);
Status encode_imu_gyro(const ImuGyroMsg& msg, CanFrame& out);
Status decode_imu_gyro(const CanFrame& frame, ImuGyroMsg& out);
Status encode_imu_gravity(const ImuGravityMsg& msg, CanFrame& out);
Status decode_imu_gravity(const CanFrame& frame, ImuGravityMsg& out);
// Writes the three frames of one sample: out[0] accel (0x300), out[1] gyro (0x301), out[2] gravity (0x302).
Status encode_imu(const ImuMsg& msg, CanFrame (&out)[3]);
Status encode_drive_command(const DriveCommandMsg& msg, CanFrame& out);
Status decode_drive_command(const CanFrame& frame, DriveCommandMsg& out);
Status encode_drive_wheel_command(const DriveWheelCommandMsg& msg, CanFrame& out);
Status decode_drive_wheel_command(const CanFrame& frame, DriveWheelCommandMsg& out);
Status encode_heartbeat(const HeartbeatMsg& msg, CanFrame& out);
Status decode_heartbeat(const CanFrame& frame, HeartbeatMsg& out);

// Identifier helpers.
std::uint32_t wheel_encoder_id(RoverKind kind, int wheel);  // 0 when wheel out of range
enum class MessageKind : std::uint8_t {
  Unknown = 0, WheelEncoderRb6, WheelEncoderDd, Suspension, ImuAccel, ImuGyro, ImuGravity,
  DriveCommand, DriveWheelCommand, Heartbeat
};
MessageKind classify(std::uint32_t id, bool extended = false);

// CRC-8/SAE-J1850 over the id bytes and payload bytes [0, dlc-1) (the last byte holds the checksum).
std::uint8_t frame_checksum(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc);
// Plain CRC-8/SAE-J1850 (check value of "123456789" is 0x4B).
std::uint8_t crc8_sae_j1850(const std::uint8_t* bytes, std::size_t n, std::uint8_t crc = 0xFF);

// Rolling counter: frames between two counters; 1 = consecutive, 0 = repeated, k > 1 = k-1 lost.
inline std::uint8_t counter_step(std::uint8_t previous, std::uint8_t current) {
  return static_cast<std::uint8_t>((current - previous) & 0x0F);
}

}  // namespace slipnav::rover_can
