#pragma once
// Signal layouts of the rover CAN messages (the codec's half of docs/can/rover.dbc). Messages that
// share a layout (the six rocker-bogie wheels, the two differential-drive wheels, the two
// wheel-command groups, every heartbeat) share one array. Index constants name each signal.
#include "platform/rover_can/RoverSignals.hpp"

namespace slipnav::rover_can::layout {

constexpr ByteOrder I = ByteOrder::Intel;
constexpr ByteOrder M = ByteOrder::Motorola;

// Rocker-bogie wheel node, Intel.
inline constexpr SignalSpec kWheelRb6[] = {
    {"TICKS", 0, 24, I, false, 1, 0, 0, 16777215, "tick"},
    {"SPEED", 24, 16, I, true, 0.001, 0, -32.768, 32.767, "rad/s"},
    {"MOTOR_CURRENT", 40, 8, I, true, 0.1, 0, -12.8, 12.7, "A"},
    {"STATUS", 48, 4, I, false, 1, 0, 0, 5, ""},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
namespace wheel_rb6 { enum : int { kTicks, kSpeed, kCurrent, kStatus, kCounter, kChecksum }; }

// Differential-drive motor controller, Motorola (big-endian).
inline constexpr SignalSpec kWheelDd[] = {
    {"TICKS", 7, 32, M, false, 1, 0, 0, 4294967295.0, "tick"},
    {"SPEED", 39, 16, M, true, 0.001, 0, -32.768, 32.767, "rad/s"},
    {"STATUS", 55, 4, M, false, 1, 0, 0, 5, ""},
    {"COUNTER", 51, 4, M, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 63, 8, M, false, 1, 0, 0, 255, ""},
};
namespace wheel_dd { enum : int { kTicks, kSpeed, kStatus, kCounter, kChecksum }; }

// Rocker and bogie angles, Motorola, 14-bit fields across byte boundaries.
inline constexpr SignalSpec kSuspension[] = {
    {"ROCKER_ANGLE", 7, 14, M, true, 0.0002, 0, -1.6384, 1.6382, "rad"},
    {"BOGIE_LEFT_ANGLE", 9, 14, M, true, 0.0002, 0, -1.6384, 1.6382, "rad"},
    {"BOGIE_RIGHT_ANGLE", 27, 14, M, true, 0.0002, 0, -1.6384, 1.6382, "rad"},
    {"STATUS", 45, 4, M, false, 1, 0, 0, 2, ""},
    {"COUNTER", 51, 4, M, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 63, 8, M, false, 1, 0, 0, 255, ""},
};
namespace suspension { enum : int { kRocker, kBogieLeft, kBogieRight, kStatus, kCounter, kChecksum }; }

inline constexpr SignalSpec kImuAccel[] = {
    {"ACCEL_X", 0, 16, I, true, 0.001, 0, -32.768, 32.767, "m/s^2"},
    {"ACCEL_Y", 16, 16, I, true, 0.001, 0, -32.768, 32.767, "m/s^2"},
    {"ACCEL_Z", 32, 16, I, true, 0.001, 0, -32.768, 32.767, "m/s^2"},
    {"STATUS", 48, 4, I, false, 1, 0, 0, 4, ""},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
inline constexpr SignalSpec kImuGyro[] = {
    {"GYRO_X", 0, 16, I, true, 0.001, 0, -32.768, 32.767, "rad/s"},
    {"GYRO_Y", 16, 16, I, true, 0.001, 0, -32.768, 32.767, "rad/s"},
    {"GYRO_Z", 32, 16, I, true, 0.001, 0, -32.768, 32.767, "rad/s"},
    {"STATUS", 48, 4, I, false, 1, 0, 0, 4, ""},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
namespace imu3 { enum : int { kX, kY, kZ, kStatus, kCounter, kChecksum }; }

// Gravity direction (unit vector, 12-bit signed) and temperature: odd widths, sign extension.
inline constexpr SignalSpec kImuGravity[] = {
    {"GRAVITY_X", 0, 12, I, true, 0.0005, 0, -1.024, 1.0235, ""},
    {"GRAVITY_Y", 12, 12, I, true, 0.0005, 0, -1.024, 1.0235, ""},
    {"GRAVITY_Z", 24, 12, I, true, 0.0005, 0, -1.024, 1.0235, ""},
    {"TEMPERATURE", 36, 12, I, true, 0.0625, 0, -128, 127.9375, "degC"},
    {"STATUS", 48, 4, I, false, 1, 0, 0, 4, ""},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
namespace imu_gravity { enum : int { kX, kY, kZ, kTemperature, kStatus, kCounter, kChecksum }; }

inline constexpr SignalSpec kDriveCommand[] = {
    {"FORWARD_VELOCITY", 0, 16, I, true, 0.0005, 0, -2, 2, "m/s"},
    {"YAW_RATE", 16, 16, I, true, 0.0005, 0, -2, 2, "rad/s"},
    {"STEP_ID", 32, 16, I, false, 1, 0, 0, 65535, ""},
    {"MODE", 48, 4, I, false, 1, 0, 0, 2, ""},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
namespace drive_cmd { enum : int { kForward, kYawRate, kStepId, kMode, kCounter, kChecksum }; }

inline constexpr SignalSpec kDriveWheelCommand[] = {
    {"WHEEL_SPEED_0", 0, 16, I, true, 0.001, 0, -30, 30, "rad/s"},
    {"WHEEL_SPEED_1", 16, 16, I, true, 0.001, 0, -30, 30, "rad/s"},
    {"WHEEL_SPEED_2", 32, 16, I, true, 0.001, 0, -30, 30, "rad/s"},
    {"COUNTER", 52, 4, I, false, 1, 0, 0, 15, ""},
    {"CHECKSUM", 56, 8, I, false, 1, 0, 0, 255, ""},
};
namespace drive_wheel_cmd { enum : int { kSpeed0, kSpeed1, kSpeed2, kCounter, kChecksum }; }

inline constexpr SignalSpec kHeartbeat[] = {
    {"STATE", 0, 4, I, false, 1, 0, 0, 4, ""},
    {"COUNTER", 4, 4, I, false, 1, 0, 0, 15, ""},
    {"UPTIME", 8, 16, I, false, 1, 0, 0, 65535, "s"},
    {"CHECKSUM", 24, 8, I, false, 1, 0, 0, 255, ""},
};
namespace heartbeat { enum : int { kState, kCounter, kUptime, kChecksum }; }

}  // namespace slipnav::rover_can::layout
