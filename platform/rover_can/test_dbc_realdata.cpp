// The DBC reader and the generic extractor on a real third-party ICD: the Nissan Leaf 2018 DBC and
// a real candump log of its wheel-speed frames (ID 0x285). Skips when ../shared/data is absent.
// Cross-checks three independent decodings of every frame: the generic bit-walking extractor, the
// codec's word-based helpers driven by a SignalSpec built from the parsed DBC, and the byte
// arithmetic a reader of the DBC would do by hand (Motorola 16-bit: data[0] << 8 | data[1]).
// Lines are parsed by a tiny test-local parser and cross-checked with platform/can's candump parser.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "platform/testing/RealData.hpp"
#include "platform/can/CandumpLog.hpp"
#include "platform/rover_can/DbcFile.hpp"
#include "platform/rover_can/RoverSignals.hpp"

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

bool file_exists(const std::string& p) { return std::ifstream(p).good(); }

struct LogFrame {
  double stamp_s = 0;
  std::uint32_t id = 0;
  bool extended = false;
  int dlc = 0;
  std::uint8_t data[8] = {};
};

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Test-local candump -L line parser (data frames only): "(sec.usec) iface ID#HEX".
bool parse_candump(const std::string& line, LogFrame& f) {
  char iface[32];
  char rest[128];
  if (std::sscanf(line.c_str(), "(%lf) %31s %127s", &f.stamp_s, iface, rest) != 3) return false;
  const std::string r(rest);
  const std::size_t hash = r.find('#');
  if (hash == std::string::npos || (hash != 3 && hash != 8)) return false;
  f.extended = hash == 8;
  f.id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int h = hex(r[i]);
    if (h < 0) return false;
    f.id = f.id * 16 + static_cast<std::uint32_t>(h);
  }
  const std::string d = r.substr(hash + 1);
  if (d.size() % 2 != 0 || d.size() > 16) return false;
  f.dlc = static_cast<int>(d.size() / 2);
  for (int i = 0; i < f.dlc; ++i) {
    const int hi = hex(d[2 * i]), lo = hex(d[2 * i + 1]);
    if (hi < 0 || lo < 0) return false;
    f.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return true;
}

rover_can::SignalSpec to_spec(const dbc::Signal& s) {
  return rover_can::SignalSpec{s.name.c_str(), static_cast<std::uint8_t>(s.start_bit), static_cast<std::uint8_t>(s.length),
                               s.little_endian ? rover_can::ByteOrder::Intel : rover_can::ByteOrder::Motorola,
                               s.is_signed, s.factor, s.offset, s.min, s.max, s.unit.c_str()};
}

TEST(NissanLeafDbc, ParsesCompletelyAndEverySignalFitsItsFrame) {
  const std::string path = data_dir() + "/can_logs/nissan_leaf_2018.dbc";
  if (!file_exists(path)) SLIPNAV_DATA_ABSENT() << "real data absent: " << path;
  dbc::Database db;
  std::string err;
  ASSERT_TRUE(dbc::load_dbc(path, db, &err)) << err;
  EXPECT_EQ(db.messages.size(), 18u);
  std::size_t signals = 0, motorola = 0;
  for (const auto& m : db.messages) {
    for (const auto& s : m.signals) {
      ++signals;
      motorola += s.little_endian ? 0 : 1;
      std::uint8_t zeros[8] = {};
      std::uint64_t raw = 1;
      EXPECT_TRUE(dbc::extract_raw(s, zeros, m.dlc, raw)) << m.name << "." << s.name;
      EXPECT_EQ(raw, 0u);
    }
  }
  EXPECT_GT(signals, 50u);
  EXPECT_GT(motorola, 0u);
  const dbc::Message* ws = db.find(0x285);
  ASSERT_NE(ws, nullptr);
  EXPECT_EQ(ws->name, "WHEEL_SPEEDS_REAR");
  ASSERT_NE(ws->find("WHEEL_SPEED_RR"), nullptr);
  EXPECT_EQ(ws->find("WHEEL_SPEED_RR")->unit, "KPH");
  EXPECT_FALSE(ws->find("WHEEL_SPEED_RR")->little_endian);
  EXPECT_FALSE(db.value_tables.empty());
}

void decode_log(const std::string& name, std::size_t min_wheel_frames) {
  const std::string dbc_path = data_dir() + "/can_logs/nissan_leaf_2018.dbc";
  const std::string log_path = data_dir() + "/can_logs/" + name;
  if (!file_exists(dbc_path) || !file_exists(log_path)) SLIPNAV_DATA_ABSENT() << "real data absent: " << log_path;
  dbc::Database db;
  std::string err;
  ASSERT_TRUE(dbc::load_dbc(dbc_path, db, &err)) << err;
  const dbc::Message* ws = db.find(0x285);
  ASSERT_NE(ws, nullptr);
  const dbc::Signal* rr = ws->find("WHEEL_SPEED_RR");
  const dbc::Signal* rl = ws->find("WHEEL_SPEED_RL");
  ASSERT_TRUE(rr && rl);

  std::ifstream in(log_path);
  std::string line;
  std::size_t lines = 0, frames = 0, wheel_frames = 0, other_known = 0;
  double sum_kph = 0, max_kph = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    ++lines;
    LogFrame f;
    ASSERT_TRUE(parse_candump(line, f)) << "line " << lines << ": " << line;
    ++frames;
    // Cross-check with the platform's candump parser (platform/can/CandumpLog.hpp).
    candump::Record rec;
    ASSERT_EQ(candump::parse_line(line.c_str(), line.size(), rec), candump::LineKind::Frame) << line;
    EXPECT_EQ(rec.frame.id, f.id);
    EXPECT_EQ(rec.frame.extended, f.extended);
    EXPECT_EQ(static_cast<int>(rec.frame.dlc), f.dlc);
    for (int i = 0; i < f.dlc; ++i) { EXPECT_EQ(rec.frame.data[i], f.data[i]); }
    EXPECT_NEAR(static_cast<double>(rec.frame.stamp_ns) * 1e-9, f.stamp_s, 1e-6);
    const dbc::Message* m = db.find(f.id);
    if (m == nullptr) continue;
    // Every signal of every known frame: the generic extractor and the codec helpers agree.
    std::uint8_t padded[8] = {};
    for (int i = 0; i < f.dlc; ++i) padded[i] = f.data[i];
    const rover_can::FrameWords w = rover_can::load_words(padded);
    for (const auto& s : m->signals) {
      std::uint64_t raw = 0;
      if (!dbc::extract_raw(s, f.data, f.dlc, raw)) continue;  // frame shorter than the DBC says
      const rover_can::SignalSpec spec = to_spec(s);
      if (rover_can::lsb_position(spec) < 0) continue;
      EXPECT_EQ(rover_can::get_raw(w, spec), raw) << m->name << "." << s.name;
    }
    if (f.id != 0x285) {
      ++other_known;
      continue;
    }
    ++wheel_frames;
    ASSERT_GE(f.dlc, 4);
    double v_rr = 0, v_rl = 0;
    ASSERT_TRUE(dbc::extract_phys(*rr, f.data, f.dlc, v_rr));
    ASSERT_TRUE(dbc::extract_phys(*rl, f.data, f.dlc, v_rl));
    const double by_hand_rr = ((f.data[0] << 8) | f.data[1]) * 0.005;
    const double by_hand_rl = ((f.data[2] << 8) | f.data[3]) * 0.005;
    EXPECT_DOUBLE_EQ(v_rr, by_hand_rr);
    EXPECT_DOUBLE_EQ(v_rl, by_hand_rl);
    EXPECT_GE(v_rr, 0.0);
    EXPECT_LE(v_rr, 200.0) << "implausible wheel speed";
    sum_kph += v_rr;
    if (v_rr > max_kph) max_kph = v_rr;
  }
  EXPECT_EQ(frames, lines) << "every line parses";
  EXPECT_GE(wheel_frames, min_wheel_frames);
  EXPECT_GT(max_kph, 1.0) << "the car moves in this log";
  std::printf("%s: %zu frames, %zu wheel-speed frames (mean RR %.2f km/h, max %.2f), %zu other DBC frames\n",
              name.c_str(), frames, wheel_frames, sum_kph / static_cast<double>(wheel_frames ? wheel_frames : 1),
              max_kph, other_known);
}

TEST(NissanLeafDbc, DecodesWheelSpeedsFromTheDemoLog) { decode_log("nissan_leaf_demo.log", 400); }
TEST(NissanLeafDbc, DecodesWheelSpeedsFromTheMeetLog) { decode_log("nissan_leaf_demo_meet.log", 100); }

}  // namespace
}  // namespace slipnav
