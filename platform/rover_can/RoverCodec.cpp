// Hand-written encoders and decoders of the rover CAN messages. Each reads its signal constants
// from RoverLayouts.hpp (the table checked against rover.dbc) and assembles the payload through
// FrameWords, built byte by byte: independent of the host's byte order.
#include <cmath>

#include "platform/rover_can/RoverLayouts.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav::rover_can {

namespace {

namespace L = layout;

void begin(CanFrame& out, std::uint32_t id, std::uint8_t dlc) {
  out.id = id;
  out.extended = false;
  out.remote = false;
  out.error = false;
  out.dlc = dlc;
  for (auto& b : out.data) b = 0;
}

void finish(CanFrame& out, const FrameWords& w) {
  store_words(w, out.data);
  out.data[out.dlc - 1] = frame_checksum(out.id, out.data, out.dlc);
}

Status check_frame(const CanFrame& f, std::uint8_t dlc) {
  if (f.extended || f.remote || f.error || f.dlc != dlc) return Status::BadData;
  if (frame_checksum(f.id, f.data, f.dlc) != f.data[dlc - 1]) return Status::ChecksumMismatch;
  return Status::Ok;
}

// Raw unsigned field that must not exceed the spec's max (status enums, counters).
bool get_enum(const FrameWords& w, const SignalSpec& s, std::uint8_t& out) {
  const std::uint64_t raw = get_raw(w, s);
  if (static_cast<double>(raw) > s.max) return false;
  out = static_cast<std::uint8_t>(raw);
  return true;
}

bool put_enum(FrameWords& w, const SignalSpec& s, unsigned value) {
  if (static_cast<double>(value) > s.max) return false;
  put_raw(w, s, value);
  return true;
}

bool get_checked(const FrameWords& w, const SignalSpec& s, double& out) {
  const double v = get_phys(w, s);
  if (!in_range(s, v)) return false;
  out = v;
  return true;
}

}  // namespace

namespace {

// CRC-8/SAE-J1850 byte table (polynomial 0x1D, MSB first), built at compile time.
struct Crc8Table {
  std::uint8_t v[256];
  constexpr Crc8Table() : v() {
    for (int i = 0; i < 256; ++i) {
      std::uint8_t c = static_cast<std::uint8_t>(i);
      for (int b = 0; b < 8; ++b) c = (c & 0x80u) ? static_cast<std::uint8_t>((c << 1) ^ 0x1Du) : static_cast<std::uint8_t>(c << 1);
      v[i] = c;
    }
  }
};
constexpr Crc8Table kCrc8;

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* bytes, std::size_t n, std::uint8_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = kCrc8.v[crc ^ bytes[i]];
  return crc;
}

std::uint8_t frame_checksum(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(id & 0xFFu), static_cast<std::uint8_t>((id >> 8) & 0xFFu)};
  std::uint8_t crc = crc8_sae_j1850(id_bytes, 2, 0xFF);
  if (dlc > 1) crc = crc8_sae_j1850(data, static_cast<std::size_t>(dlc > 8 ? 7 : dlc - 1), crc);
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

std::uint32_t wheel_encoder_id(RoverKind kind, int wheel) {
  if (kind == RoverKind::RockerBogie6) {
    return wheel >= 0 && wheel < kRb6Wheels ? can_id::kWheelEncoderRb6Base + static_cast<std::uint32_t>(wheel) : 0;
  }
  return wheel >= 0 && wheel < kDdWheels ? can_id::kWheelEncoderDdBase + static_cast<std::uint32_t>(wheel) : 0;
}

MessageKind classify(std::uint32_t id, bool extended) {
  if (extended) return MessageKind::Unknown;
  if (id >= can_id::kWheelEncoderRb6Base && id < can_id::kWheelEncoderRb6Base + kRb6Wheels) {
    return MessageKind::WheelEncoderRb6;
  }
  if (id >= can_id::kWheelEncoderDdBase && id < can_id::kWheelEncoderDdBase + kDdWheels) {
    return MessageKind::WheelEncoderDd;
  }
  switch (id) {
    case can_id::kSuspension: return MessageKind::Suspension;
    case can_id::kImuAccel: return MessageKind::ImuAccel;
    case can_id::kImuGyro: return MessageKind::ImuGyro;
    case can_id::kImuGravity: return MessageKind::ImuGravity;
    case can_id::kDriveCommand: return MessageKind::DriveCommand;
    case can_id::kDriveWheelCommandA:
    case can_id::kDriveWheelCommandB: return MessageKind::DriveWheelCommand;
    default: break;
  }
  if (id > can_id::kHeartbeatBase && id < can_id::kHeartbeatBase + 0x80) return MessageKind::Heartbeat;
  return MessageKind::Unknown;
}

// ---- wheel encoder ------------------------------------------------------------------------------
Status encode_wheel_encoder(const WheelEncoderMsg& m, CanFrame& out) {
  const std::uint32_t id = wheel_encoder_id(m.kind, m.wheel);
  if (id == 0 || m.counter > 15) return Status::InvalidArgument;
  begin(out, id, 8);
  FrameWords w;
  bool good = true;
  if (m.kind == RoverKind::RockerBogie6) {
    if (m.ticks >= kRb6TickModulus) return Status::InvalidArgument;
    put_raw(w, L::kWheelRb6[L::wheel_rb6::kTicks], m.ticks);
    good = good && put_phys(w, L::kWheelRb6[L::wheel_rb6::kSpeed], m.speed_rad_s);
    good = good && put_phys(w, L::kWheelRb6[L::wheel_rb6::kCurrent], m.motor_current_a);
    good = good && put_enum(w, L::kWheelRb6[L::wheel_rb6::kStatus], static_cast<unsigned>(m.status));
    put_raw(w, L::kWheelRb6[L::wheel_rb6::kCounter], m.counter);
  } else {
    put_raw(w, L::kWheelDd[L::wheel_dd::kTicks], m.ticks);
    good = good && put_phys(w, L::kWheelDd[L::wheel_dd::kSpeed], m.speed_rad_s);
    good = good && put_enum(w, L::kWheelDd[L::wheel_dd::kStatus], static_cast<unsigned>(m.status));
    put_raw(w, L::kWheelDd[L::wheel_dd::kCounter], m.counter);
  }
  if (!good) return Status::InvalidArgument;
  finish(out, w);
  return Status::Ok;
}

Status decode_wheel_encoder(const CanFrame& f, WheelEncoderMsg& out) {
  const MessageKind kind = classify(f.id, f.extended);
  if (kind != MessageKind::WheelEncoderRb6 && kind != MessageKind::WheelEncoderDd) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  WheelEncoderMsg m;
  std::uint8_t status = 0;
  if (kind == MessageKind::WheelEncoderRb6) {
    m.kind = RoverKind::RockerBogie6;
    m.wheel = static_cast<std::uint8_t>(f.id - can_id::kWheelEncoderRb6Base);
    m.ticks = static_cast<std::uint32_t>(get_raw(w, L::kWheelRb6[L::wheel_rb6::kTicks]));
    if (!get_checked(w, L::kWheelRb6[L::wheel_rb6::kSpeed], m.speed_rad_s) ||
        !get_checked(w, L::kWheelRb6[L::wheel_rb6::kCurrent], m.motor_current_a) ||
        !get_enum(w, L::kWheelRb6[L::wheel_rb6::kStatus], status)) {
      return Status::BadData;
    }
    m.counter = static_cast<std::uint8_t>(get_raw(w, L::kWheelRb6[L::wheel_rb6::kCounter]));
  } else {
    m.kind = RoverKind::DifferentialDrive;
    m.wheel = static_cast<std::uint8_t>(f.id - can_id::kWheelEncoderDdBase);
    m.ticks = static_cast<std::uint32_t>(get_raw(w, L::kWheelDd[L::wheel_dd::kTicks]));
    m.motor_current_a = 0;
    if (!get_checked(w, L::kWheelDd[L::wheel_dd::kSpeed], m.speed_rad_s) ||
        !get_enum(w, L::kWheelDd[L::wheel_dd::kStatus], status)) {
      return Status::BadData;
    }
    m.counter = static_cast<std::uint8_t>(get_raw(w, L::kWheelDd[L::wheel_dd::kCounter]));
  }
  m.status = static_cast<WheelStatus>(status);
  out = m;
  return Status::Ok;
}

// ---- suspension ---------------------------------------------------------------------------------
Status encode_suspension(const SuspensionMsg& m, CanFrame& out) {
  if (m.counter > 15) return Status::InvalidArgument;
  begin(out, can_id::kSuspension, 8);
  FrameWords w;
  const bool good = put_phys(w, L::kSuspension[L::suspension::kRocker], m.rocker_rad) &&
                    put_phys(w, L::kSuspension[L::suspension::kBogieLeft], m.bogie_left_rad) &&
                    put_phys(w, L::kSuspension[L::suspension::kBogieRight], m.bogie_right_rad) &&
                    put_enum(w, L::kSuspension[L::suspension::kStatus], static_cast<unsigned>(m.status));
  if (!good) return Status::InvalidArgument;
  put_raw(w, L::kSuspension[L::suspension::kCounter], m.counter);
  finish(out, w);
  return Status::Ok;
}

Status decode_suspension(const CanFrame& f, SuspensionMsg& out) {
  if (f.id != can_id::kSuspension) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  SuspensionMsg m;
  std::uint8_t status = 0;
  if (!get_checked(w, L::kSuspension[L::suspension::kRocker], m.rocker_rad) ||
      !get_checked(w, L::kSuspension[L::suspension::kBogieLeft], m.bogie_left_rad) ||
      !get_checked(w, L::kSuspension[L::suspension::kBogieRight], m.bogie_right_rad) ||
      !get_enum(w, L::kSuspension[L::suspension::kStatus], status)) {
    return Status::BadData;
  }
  m.status = static_cast<SuspensionStatus>(status);
  m.counter = static_cast<std::uint8_t>(get_raw(w, L::kSuspension[L::suspension::kCounter]));
  out = m;
  return Status::Ok;
}

// ---- IMU ----------------------------------------------------------------------------------------
namespace {

Status encode_imu3(std::uint32_t id, const SignalSpec* spec, const double (&v)[3], ImuStatus st,
                   std::uint8_t counter, CanFrame& out) {
  if (counter > 15) return Status::InvalidArgument;
  begin(out, id, 8);
  FrameWords w;
  const bool good = put_phys(w, spec[L::imu3::kX], v[0]) && put_phys(w, spec[L::imu3::kY], v[1]) &&
                    put_phys(w, spec[L::imu3::kZ], v[2]) &&
                    put_enum(w, spec[L::imu3::kStatus], static_cast<unsigned>(st));
  if (!good) return Status::InvalidArgument;
  put_raw(w, spec[L::imu3::kCounter], counter);
  finish(out, w);
  return Status::Ok;
}

Status decode_imu3(const CanFrame& f, std::uint32_t id, const SignalSpec* spec, double (&v)[3], ImuStatus& st,
                   std::uint8_t& counter) {
  if (f.id != id) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  double tmp[3];
  std::uint8_t status = 0;
  if (!get_checked(w, spec[L::imu3::kX], tmp[0]) || !get_checked(w, spec[L::imu3::kY], tmp[1]) ||
      !get_checked(w, spec[L::imu3::kZ], tmp[2]) || !get_enum(w, spec[L::imu3::kStatus], status)) {
    return Status::BadData;
  }
  for (int i = 0; i < 3; ++i) v[i] = tmp[i];
  st = static_cast<ImuStatus>(status);
  counter = static_cast<std::uint8_t>(get_raw(w, spec[L::imu3::kCounter]));
  return Status::Ok;
}

}  // namespace

Status encode_imu_accel(const ImuAccelMsg& m, CanFrame& out) {
  return encode_imu3(can_id::kImuAccel, L::kImuAccel, m.accel_mps2, m.status, m.counter, out);
}
Status decode_imu_accel(const CanFrame& f, ImuAccelMsg& out) {
  return decode_imu3(f, can_id::kImuAccel, L::kImuAccel, out.accel_mps2, out.status, out.counter);
}
Status encode_imu_gyro(const ImuGyroMsg& m, CanFrame& out) {
  return encode_imu3(can_id::kImuGyro, L::kImuGyro, m.gyro_rad_s, m.status, m.counter, out);
}
Status decode_imu_gyro(const CanFrame& f, ImuGyroMsg& out) {
  return decode_imu3(f, can_id::kImuGyro, L::kImuGyro, out.gyro_rad_s, out.status, out.counter);
}

Status encode_imu_gravity(const ImuGravityMsg& m, CanFrame& out) {
  if (m.counter > 15) return Status::InvalidArgument;
  begin(out, can_id::kImuGravity, 8);
  FrameWords w;
  namespace G = L::imu_gravity;
  const bool good = put_phys(w, L::kImuGravity[G::kX], m.gravity_dir[0]) &&
                    put_phys(w, L::kImuGravity[G::kY], m.gravity_dir[1]) &&
                    put_phys(w, L::kImuGravity[G::kZ], m.gravity_dir[2]) &&
                    put_phys(w, L::kImuGravity[G::kTemperature], m.temperature_c) &&
                    put_enum(w, L::kImuGravity[G::kStatus], static_cast<unsigned>(m.status));
  if (!good) return Status::InvalidArgument;
  put_raw(w, L::kImuGravity[G::kCounter], m.counter);
  finish(out, w);
  return Status::Ok;
}

Status decode_imu_gravity(const CanFrame& f, ImuGravityMsg& out) {
  if (f.id != can_id::kImuGravity) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  namespace G = L::imu_gravity;
  ImuGravityMsg m;
  std::uint8_t status = 0;
  if (!get_checked(w, L::kImuGravity[G::kX], m.gravity_dir[0]) ||
      !get_checked(w, L::kImuGravity[G::kY], m.gravity_dir[1]) ||
      !get_checked(w, L::kImuGravity[G::kZ], m.gravity_dir[2]) ||
      !get_checked(w, L::kImuGravity[G::kTemperature], m.temperature_c) ||
      !get_enum(w, L::kImuGravity[G::kStatus], status)) {
    return Status::BadData;
  }
  m.status = static_cast<ImuStatus>(status);
  m.counter = static_cast<std::uint8_t>(get_raw(w, L::kImuGravity[G::kCounter]));
  out = m;
  return Status::Ok;
}

Status encode_imu(const ImuMsg& m, CanFrame (&out)[3]) {
  ImuAccelMsg a;
  ImuGyroMsg g;
  ImuGravityMsg v;
  for (int i = 0; i < 3; ++i) {
    a.accel_mps2[i] = m.accel_mps2[i];
    g.gyro_rad_s[i] = m.gyro_rad_s[i];
    v.gravity_dir[i] = m.gravity_dir[i];
  }
  a.status = g.status = v.status = m.status;
  a.counter = g.counter = v.counter = m.counter;
  v.temperature_c = m.temperature_c;
  Status s = encode_imu_accel(a, out[0]);
  if (s == Status::Ok) s = encode_imu_gyro(g, out[1]);
  if (s == Status::Ok) s = encode_imu_gravity(v, out[2]);
  return s;
}

// ---- drive commands -----------------------------------------------------------------------------
Status encode_drive_command(const DriveCommandMsg& m, CanFrame& out) {
  if (m.counter > 15) return Status::InvalidArgument;
  begin(out, can_id::kDriveCommand, 8);
  FrameWords w;
  namespace D = L::drive_cmd;
  const bool good = put_phys(w, L::kDriveCommand[D::kForward], m.forward_mps) &&
                    put_phys(w, L::kDriveCommand[D::kYawRate], m.yaw_rate_rad_s) &&
                    put_enum(w, L::kDriveCommand[D::kMode], static_cast<unsigned>(m.mode));
  if (!good) return Status::InvalidArgument;
  put_raw(w, L::kDriveCommand[D::kStepId], m.step_id);
  put_raw(w, L::kDriveCommand[D::kCounter], m.counter);
  finish(out, w);
  return Status::Ok;
}

Status decode_drive_command(const CanFrame& f, DriveCommandMsg& out) {
  if (f.id != can_id::kDriveCommand) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  namespace D = L::drive_cmd;
  DriveCommandMsg m;
  std::uint8_t mode = 0;
  if (!get_checked(w, L::kDriveCommand[D::kForward], m.forward_mps) ||
      !get_checked(w, L::kDriveCommand[D::kYawRate], m.yaw_rate_rad_s) ||
      !get_enum(w, L::kDriveCommand[D::kMode], mode)) {
    return Status::BadData;
  }
  m.mode = static_cast<DriveMode>(mode);
  m.step_id = static_cast<std::uint16_t>(get_raw(w, L::kDriveCommand[D::kStepId]));
  m.counter = static_cast<std::uint8_t>(get_raw(w, L::kDriveCommand[D::kCounter]));
  out = m;
  return Status::Ok;
}

Status encode_drive_wheel_command(const DriveWheelCommandMsg& m, CanFrame& out) {
  if (m.counter > 15 || m.group > 1) return Status::InvalidArgument;
  begin(out, m.group == 0 ? can_id::kDriveWheelCommandA : can_id::kDriveWheelCommandB, 8);
  FrameWords w;
  namespace D = L::drive_wheel_cmd;
  const bool good = put_phys(w, L::kDriveWheelCommand[D::kSpeed0], m.wheel_rad_s[0]) &&
                    put_phys(w, L::kDriveWheelCommand[D::kSpeed1], m.wheel_rad_s[1]) &&
                    put_phys(w, L::kDriveWheelCommand[D::kSpeed2], m.wheel_rad_s[2]);
  if (!good) return Status::InvalidArgument;
  put_raw(w, L::kDriveWheelCommand[D::kCounter], m.counter);
  finish(out, w);
  return Status::Ok;
}

Status decode_drive_wheel_command(const CanFrame& f, DriveWheelCommandMsg& out) {
  if (f.id != can_id::kDriveWheelCommandA && f.id != can_id::kDriveWheelCommandB) return Status::BadData;
  const Status s = check_frame(f, 8);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  namespace D = L::drive_wheel_cmd;
  DriveWheelCommandMsg m;
  m.group = f.id == can_id::kDriveWheelCommandA ? 0 : 1;
  if (!get_checked(w, L::kDriveWheelCommand[D::kSpeed0], m.wheel_rad_s[0]) ||
      !get_checked(w, L::kDriveWheelCommand[D::kSpeed1], m.wheel_rad_s[1]) ||
      !get_checked(w, L::kDriveWheelCommand[D::kSpeed2], m.wheel_rad_s[2])) {
    return Status::BadData;
  }
  m.counter = static_cast<std::uint8_t>(get_raw(w, L::kDriveWheelCommand[D::kCounter]));
  out = m;
  return Status::Ok;
}

// ---- heartbeat ----------------------------------------------------------------------------------
Status encode_heartbeat(const HeartbeatMsg& m, CanFrame& out) {
  if (m.counter > 15 || m.node == 0 || m.node > 0x7F) return Status::InvalidArgument;
  begin(out, can_id::kHeartbeatBase + m.node, 4);
  FrameWords w;
  namespace H = L::heartbeat;
  if (!put_enum(w, L::kHeartbeat[H::kState], static_cast<unsigned>(m.state))) return Status::InvalidArgument;
  put_raw(w, L::kHeartbeat[H::kCounter], m.counter);
  put_raw(w, L::kHeartbeat[H::kUptime], m.uptime_s);
  finish(out, w);
  return Status::Ok;
}

Status decode_heartbeat(const CanFrame& f, HeartbeatMsg& out) {
  if (classify(f.id, f.extended) != MessageKind::Heartbeat) return Status::BadData;
  const Status s = check_frame(f, 4);
  if (s != Status::Ok) return s;
  const FrameWords w = load_words(f.data);
  namespace H = L::heartbeat;
  HeartbeatMsg m;
  std::uint8_t state = 0;
  if (!get_enum(w, L::kHeartbeat[H::kState], state)) return Status::BadData;
  m.node = static_cast<std::uint8_t>(f.id - can_id::kHeartbeatBase);
  m.state = static_cast<NodeState>(state);
  m.counter = static_cast<std::uint8_t>(get_raw(w, L::kHeartbeat[H::kCounter]));
  m.uptime_s = static_cast<std::uint16_t>(get_raw(w, L::kHeartbeat[H::kUptime]));
  out = m;
  return Status::Ok;
}

}  // namespace slipnav::rover_can
