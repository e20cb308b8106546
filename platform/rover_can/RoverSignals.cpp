#include "platform/rover_can/RoverSignals.hpp"

#include <cmath>
#include <cstring>

#include "platform/rover_can/RoverLayouts.hpp"

namespace slipnav::rover_can {

namespace {

#define SLIPNAV_MSG(name, id, dlc, tx, period, layout) \
  MessageSpec { name, id, dlc, tx, period, layout, static_cast<std::uint8_t>(sizeof(layout) / sizeof((layout)[0])) }

// In id order (find_message relies on it).
const MessageSpec kMessages[] = {
    SLIPNAV_MSG("DRIVE_CMD", 0x100, 8, "FC", 50, layout::kDriveCommand),
    SLIPNAV_MSG("DRIVE_WHEEL_CMD_A", 0x101, 8, "FC", 50, layout::kDriveWheelCommand),
    SLIPNAV_MSG("DRIVE_WHEEL_CMD_B", 0x102, 8, "FC", 50, layout::kDriveWheelCommand),
    SLIPNAV_MSG("WHEEL_ENC_LF", 0x200, 8, "WHL_LF", 10, layout::kWheelRb6),
    SLIPNAV_MSG("WHEEL_ENC_LM", 0x201, 8, "WHL_LM", 10, layout::kWheelRb6),
    SLIPNAV_MSG("WHEEL_ENC_LR", 0x202, 8, "WHL_LR", 10, layout::kWheelRb6),
    SLIPNAV_MSG("WHEEL_ENC_RF", 0x203, 8, "WHL_RF", 10, layout::kWheelRb6),
    SLIPNAV_MSG("WHEEL_ENC_RM", 0x204, 8, "WHL_RM", 10, layout::kWheelRb6),
    SLIPNAV_MSG("WHEEL_ENC_RR", 0x205, 8, "WHL_RR", 10, layout::kWheelRb6),
    SLIPNAV_MSG("DD_WHEEL_ENC_L", 0x210, 8, "DDC", 10, layout::kWheelDd),
    SLIPNAV_MSG("DD_WHEEL_ENC_R", 0x211, 8, "DDC", 10, layout::kWheelDd),
    SLIPNAV_MSG("SUSPENSION_ANGLES", 0x220, 8, "SUSP", 20, layout::kSuspension),
    SLIPNAV_MSG("IMU_ACCEL", 0x300, 8, "IMU", 10, layout::kImuAccel),
    SLIPNAV_MSG("IMU_GYRO", 0x301, 8, "IMU", 10, layout::kImuGyro),
    SLIPNAV_MSG("IMU_GRAVITY", 0x302, 8, "IMU", 10, layout::kImuGravity),
    SLIPNAV_MSG("HB_FC", 0x701, 4, "FC", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_DRIVE", 0x702, 4, "DRIVE", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_IMU", 0x703, 4, "IMU", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_SUSP", 0x704, 4, "SUSP", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_LF", 0x710, 4, "WHL_LF", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_LM", 0x711, 4, "WHL_LM", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_LR", 0x712, 4, "WHL_LR", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_RF", 0x713, 4, "WHL_RF", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_RM", 0x714, 4, "WHL_RM", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_WHL_RR", 0x715, 4, "WHL_RR", 100, layout::kHeartbeat),
    SLIPNAV_MSG("HB_DDC", 0x718, 4, "DDC", 100, layout::kHeartbeat),
};

#undef SLIPNAV_MSG

constexpr std::size_t kMessageCount = sizeof(kMessages) / sizeof(kMessages[0]);

}  // namespace

const MessageSpec* message_table() { return kMessages; }
std::size_t message_count() { return kMessageCount; }

const MessageSpec* find_message(std::uint32_t id) {
  std::size_t lo = 0;
  std::size_t hi = kMessageCount;
  while (lo < hi) {  // binary search: at most log2(26) + 1 iterations
    const std::size_t mid = lo + (hi - lo) / 2;
    if (kMessages[mid].id == id) return &kMessages[mid];
    if (kMessages[mid].id < id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return nullptr;
}

const SignalSpec* find_signal(const MessageSpec& msg, const char* name) {
  for (std::uint8_t i = 0; i < msg.signal_count; ++i) {
    if (std::strcmp(msg.signals[i].name, name) == 0) return &msg.signals[i];
  }
  return nullptr;
}

bool put_phys(FrameWords& w, const SignalSpec& s, double value) {
  if (!in_range(s, value)) return false;
  const double r = std::nearbyint((value - s.offset) / s.factor);
  std::int64_t lo = 0;
  std::int64_t hi = static_cast<std::int64_t>(field_mask(s.length > 63 ? 63 : s.length));
  if (s.is_signed) {
    lo = -(std::int64_t{1} << (s.length - 1));
    hi = (std::int64_t{1} << (s.length - 1)) - 1;
  }
  if (!(r >= static_cast<double>(lo) && r <= static_cast<double>(hi))) return false;
  const std::int64_t raw = static_cast<std::int64_t>(r);
  put_raw(w, s, static_cast<std::uint64_t>(raw));
  return true;
}

}  // namespace slipnav::rover_can
