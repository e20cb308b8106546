// libFuzzer target: the rover frame decoders and the drivers behind the CAN router.
// Input: records of 12 bytes [id_hi, id_lo, flags, dt, data0..7]. flags bits 0-3: dlc (clamped to
// 8 by the frame type's limit; values 9..15 make a wrong length), bit 4 extended, bit 5 remote,
// bit 6 "fix the checksum" (so inputs get past the CRC and reach the range checks and the driver
// state machines), bit 7 "use a rover id" (id_lo indexes the message table). dt: stamp step in ms
// (0 = same time; 255 = 1 ms backwards).
// Properties (a violation traps):
//   - nothing crashes, reads out of bounds or loops without bound;
//   - a frame a decoder accepts re-encodes, and the re-encoded frame decodes to the same message
//     and carries the same signal bits (decode is a left inverse of encode on valid frames);
//   - the drivers never report a valid wheel or IMU sample with non-finite values.
// No state survives from one input to the next (a fresh rig each time).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "components/drivers/test/DriverTestRig.hpp"
#include "platform/rover_can/RoverMessages.hpp"
#include "platform/rover_can/RoverSignals.hpp"

using namespace slipnav;
using namespace slipnav::rover_can;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

bool same_bytes(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.dlc != b.dlc) return false;
  for (int i = 0; i < a.dlc; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

// Re-encoding a decoded frame yields the frame again, except for reserved bits (always written 0);
// so compare the re-encoded frame's decode with the first decode, and re-encode once more: the
// second encoding must be byte-identical to the first.
template <typename Msg, typename Dec, typename Enc, typename Eq>
void round_trip(const CanFrame& f, Dec dec, Enc enc, Eq eq) {
  Msg m;
  if (dec(f, m) != Status::Ok) return;
  CanFrame g;
  check(enc(m, g) == Status::Ok);
  Msg m2;
  check(dec(g, m2) == Status::Ok);
  check(eq(m, m2));
  CanFrame h;
  check(enc(m2, h) == Status::Ok);
  check(same_bytes(g, h));
}

bool near(double a, double b) { return std::fabs(a - b) < 1e-9; }

void decoders(const CanFrame& f) {
  round_trip<WheelEncoderMsg>(f, decode_wheel_encoder, encode_wheel_encoder, [](const auto& a, const auto& b) {
    return a.ticks == b.ticks && near(a.speed_rad_s, b.speed_rad_s) && near(a.motor_current_a, b.motor_current_a) &&
           a.status == b.status && a.counter == b.counter && a.wheel == b.wheel && a.kind == b.kind;
  });
  round_trip<SuspensionMsg>(f, decode_suspension, encode_suspension, [](const auto& a, const auto& b) {
    return near(a.rocker_rad, b.rocker_rad) && near(a.bogie_left_rad, b.bogie_left_rad) &&
           near(a.bogie_right_rad, b.bogie_right_rad) && a.status == b.status && a.counter == b.counter;
  });
  round_trip<ImuAccelMsg>(f, decode_imu_accel, encode_imu_accel, [](const auto& a, const auto& b) {
    return near(a.accel_mps2[0], b.accel_mps2[0]) && near(a.accel_mps2[2], b.accel_mps2[2]) && a.counter == b.counter;
  });
  round_trip<ImuGyroMsg>(f, decode_imu_gyro, encode_imu_gyro, [](const auto& a, const auto& b) {
    return near(a.gyro_rad_s[1], b.gyro_rad_s[1]) && a.status == b.status;
  });
  round_trip<ImuGravityMsg>(f, decode_imu_gravity, encode_imu_gravity, [](const auto& a, const auto& b) {
    return near(a.gravity_dir[0], b.gravity_dir[0]) && near(a.temperature_c, b.temperature_c);
  });
  round_trip<DriveCommandMsg>(f, decode_drive_command, encode_drive_command, [](const auto& a, const auto& b) {
    return near(a.forward_mps, b.forward_mps) && near(a.yaw_rate_rad_s, b.yaw_rate_rad_s) && a.step_id == b.step_id &&
           a.mode == b.mode;
  });
  round_trip<DriveWheelCommandMsg>(f, decode_drive_wheel_command, encode_drive_wheel_command,
                                   [](const auto& a, const auto& b) {
                                     return a.group == b.group && near(a.wheel_rad_s[2], b.wheel_rad_s[2]);
                                   });
  round_trip<HeartbeatMsg>(f, decode_heartbeat, encode_heartbeat, [](const auto& a, const auto& b) {
    return a.node == b.node && a.state == b.state && a.uptime_s == b.uptime_s;
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A fresh rig and clock for every input: nothing one input did may change how the next one
  // runs (libFuzzer's crash reproducers replay a single input).
  const std::unique_ptr<testrig::Rig> owner = std::make_unique<testrig::Rig>();
  testrig::Rig& r = *owner;
  check(r.init() == Status::Ok);
  std::int64_t t_ns = 1000000000;
  const std::size_t records = size / 12 > 256 ? 256 : size / 12;
  for (std::size_t k = 0; k < records; ++k) {
    const std::uint8_t* p = data + 12 * k;
    CanFrame f;
    const std::uint8_t flags = p[2];
    if (flags & 0x80) {
      f.id = message_table()[p[1] % message_count()].id;
    } else {
      f.id = (static_cast<std::uint32_t>(p[0]) << 8 | p[1]) & 0x7FF;
    }
    f.dlc = static_cast<std::uint8_t>(flags & 0x0F);
    f.extended = (flags & 0x10) != 0;
    f.remote = (flags & 0x20) != 0;
    for (int i = 0; i < 8; ++i) f.data[i] = p[4 + i];
    if ((flags & 0x40) && f.dlc >= 1 && f.dlc <= 8) f.data[f.dlc - 1] = frame_checksum(f.id, f.data, f.dlc);
    t_ns += p[3] == 255 ? -1000000 : static_cast<std::int64_t>(p[3]) * 1000000;
    f.stamp_ns = t_ns;
    decoders(f);
    (void)r.bus.inject(f);
    if (k % 4 == 3 || k + 1 == records) {
      r.cycle(t_ns > 0 ? t_ns : 1);
      r.log_count = 0;  // keep the rig's event log and transmit log from filling up
      r.bus.clear_sent();
      const WheelState& w = r.wheels.state();
      for (int i = 0; i < kMaxWheels; ++i) {
        if (w.valid[i]) check(std::isfinite(w.angle_rad[i]) && std::isfinite(w.rate_rad_s[i]));
      }
      const ImuSample& s = r.imu.sample();
      if (s.valid) check(std::isfinite(s.roll_rad) && std::isfinite(s.pitch_rad));
    }
  }
  return 0;
}
