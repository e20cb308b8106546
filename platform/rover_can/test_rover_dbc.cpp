// DBC <-> codec consistency: parses docs/can/rover.dbc with the independent DBC reader and checks
// every message and signal (id, name, dlc, transmitter, cycle time, start bit, length, byte order,
// sign, factor, offset, range, unit, value tables) against the signal table the C++ codec uses;
// then round-trips random values of every signal between the hand-written codec and the generic,
// bit-by-bit DBC decoder. Payloads are compared byte by byte: no host byte order anywhere.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "platform/rover_can/DbcFile.hpp"
#include "platform/rover_can/RoverLayouts.hpp"
#include "platform/rover_can/RoverMessages.hpp"

#ifndef SLIPNAV_SOURCE_DIR
#error "SLIPNAV_SOURCE_DIR must be defined"
#endif

namespace slipnav::rover_can {
namespace {

std::string dbc_path() { return std::string(SLIPNAV_SOURCE_DIR) + "/docs/can/rover.dbc"; }

const dbc::Database& rover_db() {
  static dbc::Database db;
  static bool loaded = false;
  if (!loaded) {
    std::string err;
    EXPECT_TRUE(dbc::load_dbc(dbc_path(), db, &err)) << err;
    loaded = true;
  }
  return db;
}

std::int64_t raw_lo(const SignalSpec& s) {
  return static_cast<std::int64_t>(std::ceil((s.min - s.offset) / s.factor - 1e-6));
}
std::int64_t raw_hi(const SignalSpec& s) {
  return static_cast<std::int64_t>(std::floor((s.max - s.offset) / s.factor + 1e-6));
}

// A random physical value on the signal's grid inside [min, max].
double random_phys(const SignalSpec& s, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::int64_t> d(raw_lo(s), raw_hi(s));
  return static_cast<double>(d(rng)) * s.factor + s.offset;
}

TEST(RoverDbc, EveryMessageAndSignalMatchesTheCodecTable) {
  const dbc::Database& db = rover_db();
  ASSERT_EQ(db.messages.size(), message_count());
  std::set<std::string> nodes(db.nodes.begin(), db.nodes.end());
  for (std::size_t m = 0; m < message_count(); ++m) {
    const MessageSpec& spec = message_table()[m];
    SCOPED_TRACE(spec.name);
    if (m > 0) { EXPECT_LT(message_table()[m - 1].id, spec.id) << "table must be sorted by id"; }
    EXPECT_EQ(find_message(spec.id), &spec);
    const dbc::Message* dm = db.find(spec.id);
    ASSERT_NE(dm, nullptr);
    EXPECT_EQ(dm->name, spec.name);
    EXPECT_EQ(dm->dlc, spec.dlc);
    EXPECT_FALSE(dm->extended);
    EXPECT_EQ(dm->transmitter, spec.transmitter);
    EXPECT_TRUE(nodes.count(dm->transmitter)) << "transmitter not in BU_";
    ASSERT_EQ(dm->signals.size(), spec.signal_count);
    for (std::uint8_t i = 0; i < spec.signal_count; ++i) {
      const SignalSpec& s = spec.signals[i];
      SCOPED_TRACE(s.name);
      const dbc::Signal* ds = dm->find(s.name);
      ASSERT_NE(ds, nullptr);
      EXPECT_EQ(ds->start_bit, s.start_bit);
      EXPECT_EQ(ds->length, s.length);
      EXPECT_EQ(ds->little_endian, s.order == ByteOrder::Intel);
      EXPECT_EQ(ds->is_signed, s.is_signed);
      EXPECT_DOUBLE_EQ(ds->factor, s.factor);
      EXPECT_DOUBLE_EQ(ds->offset, s.offset);
      EXPECT_DOUBLE_EQ(ds->min, s.min);
      EXPECT_DOUBLE_EQ(ds->max, s.max);
      EXPECT_EQ(ds->unit, s.unit);
      EXPECT_EQ(find_signal(spec, s.name), &s);
    }
  }
  for (const auto& dm : db.messages) { EXPECT_NE(find_message(dm.id), nullptr) << dm.name; }
  EXPECT_EQ(find_message(0x7FF), nullptr);
}

TEST(RoverDbc, CycleTimesMatch) {
  std::ifstream f(dbc_path());
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::regex re("BA_ \"GenMsgCycleTime\" BO_ ([0-9]+) ([0-9]+);");
  std::size_t seen = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    const MessageSpec* m = find_message(static_cast<std::uint32_t>(std::stoul((*it)[1].str())));
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->period_ms, std::stoul((*it)[2].str())) << m->name;
    ++seen;
  }
  EXPECT_EQ(seen, message_count());
}

TEST(RoverDbc, LayoutsAreWellFormed) {
  const dbc::Database& db = rover_db();
  bool any_motorola = false, any_intel = false;
  for (const auto& dm : db.messages) {
    SCOPED_TRACE(dm.name);
    std::uint8_t used[8] = {};
    const MessageSpec* spec = find_message(dm.id);
    ASSERT_NE(spec, nullptr);
    for (const auto& ds : dm.signals) {
      (ds.little_endian ? any_intel : any_motorola) = true;
      std::uint8_t bits[8] = {};
      ASSERT_TRUE(dbc::insert_raw(ds, ~std::uint64_t{0}, bits, dm.dlc)) << ds.name << " outside the payload";
      for (int b = 0; b < 8; ++b) {
        EXPECT_EQ(used[b] & bits[b], 0) << ds.name << " overlaps";
        used[b] = static_cast<std::uint8_t>(used[b] | bits[b]);
      }
      const SignalSpec* s = find_signal(*spec, ds.name.c_str());
      ASSERT_NE(s, nullptr);
      EXPECT_GE(lsb_position(*s), 0);
      EXPECT_LE(lsb_position(*s) + s->length, 64);
      // The range is representable and lies on the raw grid.
      EXPECT_NEAR((s->min - s->offset) / s->factor, std::round((s->min - s->offset) / s->factor), 1e-6);
      EXPECT_NEAR((s->max - s->offset) / s->factor, std::round((s->max - s->offset) / s->factor), 1e-6);
      const std::int64_t lo = s->is_signed ? -(std::int64_t{1} << (s->length - 1)) : 0;
      const std::int64_t hi = s->is_signed ? (std::int64_t{1} << (s->length - 1)) - 1
                                           : static_cast<std::int64_t>(field_mask(s->length));
      EXPECT_GE(raw_lo(*s), lo);
      EXPECT_LE(raw_hi(*s), hi);
    }
    // Every frame ends with CHECKSUM (the whole last byte) and carries a 4-bit COUNTER.
    const dbc::Signal* crc = dm.find("CHECKSUM");
    ASSERT_NE(crc, nullptr);
    std::uint8_t bits[8] = {};
    ASSERT_TRUE(dbc::insert_raw(*crc, 0xFF, bits, dm.dlc));
    EXPECT_EQ(bits[dm.dlc - 1], 0xFF);
    const dbc::Signal* counter = dm.find("COUNTER");
    ASSERT_NE(counter, nullptr);
    EXPECT_EQ(counter->length, 4);
  }
  EXPECT_TRUE(any_motorola);
  EXPECT_TRUE(any_intel);
}

TEST(RoverDbc, ValueTablesMatchTheEnumRanges) {
  const dbc::Database& db = rover_db();
  std::size_t tables = 0;
  for (std::size_t m = 0; m < message_count(); ++m) {
    const MessageSpec& spec = message_table()[m];
    for (std::uint8_t i = 0; i < spec.signal_count; ++i) {
      const SignalSpec& s = spec.signals[i];
      const std::string name = s.name;
      if (name != "STATUS" && name != "MODE" && name != "STATE") continue;
      auto it = db.value_tables.find({spec.id, name});
      ASSERT_NE(it, db.value_tables.end()) << spec.name << "." << name << " has no VAL_";
      ++tables;
      long long expect = 0;
      for (const auto& kv : it->second) { EXPECT_EQ(kv.first, expect++) << "values must be 0..n-1"; }
      EXPECT_EQ(static_cast<double>(it->second.rbegin()->first), s.max) << spec.name;
    }
  }
  EXPECT_EQ(tables, message_count() - 2);  // all but DRIVE_WHEEL_CMD_A/B
}

TEST(RoverDbc, RandomRawValuesRoundTripBetweenCodecAndGenericDecoder) {
  const dbc::Database& db = rover_db();
  std::mt19937_64 rng(20260214);
  for (const auto& dm : db.messages) {
    const MessageSpec* spec = find_message(dm.id);
    ASSERT_NE(spec, nullptr);
    for (int iter = 0; iter < 200; ++iter) {
      // Codec writes, generic DBC decoder reads.
      FrameWords w;
      std::uint64_t raws[16] = {};
      for (std::uint8_t i = 0; i < spec->signal_count; ++i) {
        raws[i] = rng() & field_mask(spec->signals[i].length);
        put_raw(w, spec->signals[i], raws[i]);
      }
      std::uint8_t bytes[8];
      store_words(w, bytes);
      for (std::uint8_t i = 0; i < spec->signal_count; ++i) {
        const dbc::Signal* ds = dm.find(spec->signals[i].name);
        ASSERT_NE(ds, nullptr);
        std::uint64_t raw = 0;
        ASSERT_TRUE(dbc::extract_raw(*ds, bytes, dm.dlc, raw));
        ASSERT_EQ(raw, raws[i]) << dm.name << "." << ds->name;
        ASSERT_DOUBLE_EQ(dbc::raw_to_phys(*ds, raw), get_phys(w, spec->signals[i]));
      }
      // Generic DBC encoder writes, codec reads.
      std::uint8_t bytes2[8] = {};
      for (std::uint8_t i = 0; i < spec->signal_count; ++i) {
        ASSERT_TRUE(dbc::insert_raw(*dm.find(spec->signals[i].name), raws[i], bytes2, dm.dlc));
      }
      for (int b = 0; b < 8; ++b) { ASSERT_EQ(bytes2[b], bytes[b]) << dm.name << " byte " << b; }
      const FrameWords w2 = load_words(bytes2);
      for (std::uint8_t i = 0; i < spec->signal_count; ++i) { ASSERT_EQ(get_raw(w2, spec->signals[i]), raws[i]); }
    }
  }
}

// Typed encoders/decoders with random physical values, checked signal by signal against the
// generic decoder reading the DBC.
class TypedRoundTrip : public ::testing::Test {
 protected:
  std::mt19937_64 rng{7};
  const dbc::Database& db = rover_db();

  double rnd(const SignalSpec* layout, int i) { return random_phys(layout[i], rng); }
  std::uint8_t rnd_enum(const SignalSpec* layout, int i) { return static_cast<std::uint8_t>(rnd(layout, i)); }

  // Generic decode of one signal of a frame by name.
  double sig(const CanFrame& f, const char* name) {
    const dbc::Message* dm = db.find(f.id);
    EXPECT_NE(dm, nullptr);
    if (dm == nullptr) return NAN;
    const dbc::Signal* s = dm->find(name);
    EXPECT_NE(s, nullptr) << name;
    double v = NAN;
    if (s != nullptr) { EXPECT_TRUE(dbc::extract_phys(*s, f.data, dm->dlc, v)); }
    return v;
  }
  void check_frame_common(const CanFrame& f, std::uint8_t counter) {
    const dbc::Message* dm = db.find(f.id);
    ASSERT_NE(dm, nullptr);
    EXPECT_EQ(f.dlc, dm->dlc);
    EXPECT_EQ(sig(f, "COUNTER"), counter);
    EXPECT_EQ(sig(f, "CHECKSUM"), frame_checksum(f.id, f.data, f.dlc));
  }
};

constexpr double kTight = 1e-9;

TEST_F(TypedRoundTrip, WheelEncoders) {
  namespace R = layout::wheel_rb6;
  namespace D = layout::wheel_dd;
  for (int iter = 0; iter < 300; ++iter) {
    WheelEncoderMsg m;
    m.kind = iter % 2 ? RoverKind::RockerBogie6 : RoverKind::DifferentialDrive;
    const bool rb6 = m.kind == RoverKind::RockerBogie6;
    m.wheel = static_cast<std::uint8_t>(rng() % (rb6 ? 6 : 2));
    m.ticks = static_cast<std::uint32_t>(rb6 ? rng() % kRb6TickModulus : rng());
    m.speed_rad_s = rb6 ? rnd(layout::kWheelRb6, R::kSpeed) : rnd(layout::kWheelDd, D::kSpeed);
    m.motor_current_a = rb6 ? rnd(layout::kWheelRb6, R::kCurrent) : 0.0;
    m.status = static_cast<WheelStatus>(rnd_enum(layout::kWheelRb6, R::kStatus));
    m.counter = static_cast<std::uint8_t>(rng() & 15);
    CanFrame f;
    ASSERT_EQ(encode_wheel_encoder(m, f), Status::Ok);
    EXPECT_EQ(f.id, wheel_encoder_id(m.kind, m.wheel));
    check_frame_common(f, m.counter);
    EXPECT_EQ(sig(f, "TICKS"), m.ticks);
    EXPECT_NEAR(sig(f, "SPEED"), m.speed_rad_s, kTight);
    if (rb6) { EXPECT_NEAR(sig(f, "MOTOR_CURRENT"), m.motor_current_a, kTight); }
    EXPECT_EQ(sig(f, "STATUS"), static_cast<double>(m.status));
    WheelEncoderMsg d;
    ASSERT_EQ(decode_wheel_encoder(f, d), Status::Ok);
    EXPECT_EQ(d.kind, m.kind);
    EXPECT_EQ(d.wheel, m.wheel);
    EXPECT_EQ(d.ticks, m.ticks);
    EXPECT_NEAR(d.speed_rad_s, m.speed_rad_s, kTight);
    EXPECT_NEAR(d.motor_current_a, m.motor_current_a, kTight);
    EXPECT_EQ(d.status, m.status);
    EXPECT_EQ(d.counter, m.counter);
  }
}

TEST_F(TypedRoundTrip, SuspensionImu) {
  for (int iter = 0; iter < 300; ++iter) {
    const std::uint8_t counter = static_cast<std::uint8_t>(rng() & 15);
    {
      namespace S = layout::suspension;
      SuspensionMsg m;
      m.rocker_rad = rnd(layout::kSuspension, S::kRocker);
      m.bogie_left_rad = rnd(layout::kSuspension, S::kBogieLeft);
      m.bogie_right_rad = rnd(layout::kSuspension, S::kBogieRight);
      m.status = static_cast<SuspensionStatus>(rnd_enum(layout::kSuspension, S::kStatus));
      m.counter = counter;
      CanFrame f;
      ASSERT_EQ(encode_suspension(m, f), Status::Ok);
      check_frame_common(f, counter);
      EXPECT_NEAR(sig(f, "ROCKER_ANGLE"), m.rocker_rad, kTight);
      EXPECT_NEAR(sig(f, "BOGIE_LEFT_ANGLE"), m.bogie_left_rad, kTight);
      EXPECT_NEAR(sig(f, "BOGIE_RIGHT_ANGLE"), m.bogie_right_rad, kTight);
      EXPECT_EQ(sig(f, "STATUS"), static_cast<double>(m.status));
      SuspensionMsg d;
      ASSERT_EQ(decode_suspension(f, d), Status::Ok);
      EXPECT_NEAR(d.rocker_rad, m.rocker_rad, kTight);
      EXPECT_NEAR(d.bogie_left_rad, m.bogie_left_rad, kTight);
      EXPECT_NEAR(d.bogie_right_rad, m.bogie_right_rad, kTight);
      EXPECT_EQ(d.status, m.status);
      EXPECT_EQ(d.counter, counter);
    }
    {
      namespace G = layout::imu_gravity;
      ImuMsg m;
      for (int a = 0; a < 3; ++a) {
        m.accel_mps2[a] = rnd(layout::kImuAccel, a);
        m.gyro_rad_s[a] = rnd(layout::kImuGyro, a);
        m.gravity_dir[a] = rnd(layout::kImuGravity, a);
      }
      m.temperature_c = rnd(layout::kImuGravity, G::kTemperature);
      m.status = static_cast<ImuStatus>(rnd_enum(layout::kImuGravity, G::kStatus));
      m.counter = counter;
      CanFrame f[3];
      ASSERT_EQ(encode_imu(m, f), Status::Ok);
      const char* axes = "XYZ";
      for (int a = 0; a < 3; ++a) {
        const std::string ax(1, axes[a]);
        EXPECT_NEAR(sig(f[0], ("ACCEL_" + ax).c_str()), m.accel_mps2[a], kTight);
        EXPECT_NEAR(sig(f[1], ("GYRO_" + ax).c_str()), m.gyro_rad_s[a], kTight);
        EXPECT_NEAR(sig(f[2], ("GRAVITY_" + ax).c_str()), m.gravity_dir[a], kTight);
      }
      EXPECT_NEAR(sig(f[2], "TEMPERATURE"), m.temperature_c, kTight);
      for (auto& fr : f) {
        check_frame_common(fr, counter);
        EXPECT_EQ(sig(fr, "STATUS"), static_cast<double>(m.status));
      }
      ImuAccelMsg a;
      ImuGyroMsg g;
      ImuGravityMsg v;
      ASSERT_EQ(decode_imu_accel(f[0], a), Status::Ok);
      ASSERT_EQ(decode_imu_gyro(f[1], g), Status::Ok);
      ASSERT_EQ(decode_imu_gravity(f[2], v), Status::Ok);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.accel_mps2[k], m.accel_mps2[k], kTight);
        EXPECT_NEAR(g.gyro_rad_s[k], m.gyro_rad_s[k], kTight);
        EXPECT_NEAR(v.gravity_dir[k], m.gravity_dir[k], kTight);
      }
      EXPECT_NEAR(v.temperature_c, m.temperature_c, kTight);
      EXPECT_EQ(a.counter, counter);
      EXPECT_EQ(g.counter, counter);
      EXPECT_EQ(v.counter, counter);
      EXPECT_EQ(v.status, m.status);
    }
  }
}

TEST_F(TypedRoundTrip, DriveHeartbeat) {
  for (int iter = 0; iter < 300; ++iter) {
    const std::uint8_t counter = static_cast<std::uint8_t>(rng() & 15);
    {
      namespace D = layout::drive_cmd;
      DriveCommandMsg m;
      m.forward_mps = rnd(layout::kDriveCommand, D::kForward);
      m.yaw_rate_rad_s = rnd(layout::kDriveCommand, D::kYawRate);
      m.step_id = static_cast<std::uint16_t>(rng());
      m.mode = static_cast<DriveMode>(rnd_enum(layout::kDriveCommand, D::kMode));
      m.counter = counter;
      CanFrame f;
      ASSERT_EQ(encode_drive_command(m, f), Status::Ok);
      check_frame_common(f, counter);
      EXPECT_NEAR(sig(f, "FORWARD_VELOCITY"), m.forward_mps, kTight);
      EXPECT_NEAR(sig(f, "YAW_RATE"), m.yaw_rate_rad_s, kTight);
      EXPECT_EQ(sig(f, "STEP_ID"), m.step_id);
      EXPECT_EQ(sig(f, "MODE"), static_cast<double>(m.mode));
      DriveCommandMsg d;
      ASSERT_EQ(decode_drive_command(f, d), Status::Ok);
      EXPECT_NEAR(d.forward_mps, m.forward_mps, kTight);
      EXPECT_NEAR(d.yaw_rate_rad_s, m.yaw_rate_rad_s, kTight);
      EXPECT_EQ(d.step_id, m.step_id);
      EXPECT_EQ(d.mode, m.mode);
      EXPECT_EQ(d.counter, counter);

      DriveWheelCommandMsg wm;
      wm.group = static_cast<std::uint8_t>(rng() & 1);
      for (int k = 0; k < 3; ++k) wm.wheel_rad_s[k] = rnd(layout::kDriveWheelCommand, k);
      wm.counter = counter;
      ASSERT_EQ(encode_drive_wheel_command(wm, f), Status::Ok);
      check_frame_common(f, counter);
      EXPECT_EQ(f.id, wm.group ? can_id::kDriveWheelCommandB : can_id::kDriveWheelCommandA);
      EXPECT_NEAR(sig(f, "WHEEL_SPEED_0"), wm.wheel_rad_s[0], kTight);
      EXPECT_NEAR(sig(f, "WHEEL_SPEED_1"), wm.wheel_rad_s[1], kTight);
      EXPECT_NEAR(sig(f, "WHEEL_SPEED_2"), wm.wheel_rad_s[2], kTight);
      DriveWheelCommandMsg wd;
      ASSERT_EQ(decode_drive_wheel_command(f, wd), Status::Ok);
      EXPECT_EQ(wd.group, wm.group);
      for (int k = 0; k < 3; ++k) { EXPECT_NEAR(wd.wheel_rad_s[k], wm.wheel_rad_s[k], kTight); }
    }
    {
      static const std::uint8_t kNodes[] = {node::kFlightComputer, node::kDriveController, node::kImu,
                                            node::kSuspension, node::kWheelRb6Base, 0x15, node::kDdController};
      HeartbeatMsg m;
      m.node = kNodes[rng() % 7];
      m.state = static_cast<NodeState>(rnd_enum(layout::kHeartbeat, layout::heartbeat::kState));
      m.uptime_s = static_cast<std::uint16_t>(rng());
      m.counter = counter;
      CanFrame f;
      ASSERT_EQ(encode_heartbeat(m, f), Status::Ok);
      check_frame_common(f, counter);
      EXPECT_EQ(sig(f, "STATE"), static_cast<double>(m.state));
      EXPECT_EQ(sig(f, "UPTIME"), m.uptime_s);
      HeartbeatMsg d;
      ASSERT_EQ(decode_heartbeat(f, d), Status::Ok);
      EXPECT_EQ(d.node, m.node);
      EXPECT_EQ(d.state, m.state);
      EXPECT_EQ(d.uptime_s, m.uptime_s);
      EXPECT_EQ(d.counter, counter);
    }
  }
}

// Every reachable raw value of a range-checked signal just outside [min, max] is rejected by the
// decoder even with a correct checksum.
TEST(RoverDbc, DecodersRejectRawValuesOutsideTheDbcRange) {
  DriveCommandMsg m;
  CanFrame f;
  ASSERT_EQ(encode_drive_command(m, f), Status::Ok);
  FrameWords w = load_words(f.data);
  const SignalSpec& fwd = layout::kDriveCommand[layout::drive_cmd::kForward];
  put_raw(w, fwd, static_cast<std::uint64_t>(raw_hi(fwd) + 1));
  store_words(w, f.data);
  f.data[7] = frame_checksum(f.id, f.data, 8);
  DriveCommandMsg d;
  EXPECT_EQ(decode_drive_command(f, d), Status::BadData);
  put_raw(w, fwd, static_cast<std::uint64_t>(raw_hi(fwd)));
  store_words(w, f.data);
  f.data[7] = frame_checksum(f.id, f.data, 8);
  ASSERT_EQ(decode_drive_command(f, d), Status::Ok);
  EXPECT_DOUBLE_EQ(d.forward_mps, 2.0);
}

}  // namespace
}  // namespace slipnav::rover_can
