// Decode throughput (frames/s) of the hand-written rover codec beside a generic, table-driven DBC
// decoder (the reference: rover.dbc parsed at start-up, every signal extracted bit by bit, the same
// CRC-8 check and range checks), and of the full driver path (CanRouter -> drivers) in one run.
// The frame mix is one rover second: 6 wheel frames and 3 IMU frames per 10 ms, the suspension
// frame per 20 ms, a heartbeat per 10 ms from one of the nodes.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <unordered_map>
#include <vector>

#include "components/drivers/test/DriverTestRig.hpp"
#include "platform/rover_can/DbcFile.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace {

using namespace slipnav;
using namespace slipnav::rover_can;

std::vector<CanFrame> make_mix() {
  std::vector<CanFrame> frames;
  testrig::WheelNode wheels[6];
  for (int i = 0; i < 6; ++i) {
    wheels[i].wheel = i;
    wheels[i].rate_rad_s = 1.0 + 0.2 * i;
  }
  for (int k = 0; k < 100; ++k) {
    const std::int64_t t = k * 10000000LL;
    for (auto& w : wheels) frames.push_back(w.frame(t, 0.01));
    CanFrame imu[3];
    testrig::imu_frames(0.05, -0.02, static_cast<std::uint8_t>(k & 15), t, imu);
    for (auto& f : imu) frames.push_back(f);
    if (k % 2 == 0) {
      SuspensionMsg s;
      s.rocker_rad = 0.01 * (k % 10);
      s.counter = static_cast<std::uint8_t>((k / 2) & 15);
      CanFrame f;
      (void)encode_suspension(s, f);
      f.stamp_ns = t;
      frames.push_back(f);
    }
    HeartbeatMsg hb;
    hb.node = static_cast<std::uint8_t>(0x10 + k % 6);
    hb.state = NodeState::Operational;
    hb.counter = static_cast<std::uint8_t>((k / 6) & 15);
    CanFrame f;
    (void)encode_heartbeat(hb, f);
    f.stamp_ns = t;
    frames.push_back(f);
  }
  return frames;
}

const std::vector<CanFrame>& mix() {
  static const std::vector<CanFrame> m = make_mix();
  return m;
}

// Hand-written codec: classify the id, call the message's decoder.
void BM_HandWrittenDecode(benchmark::State& state) {
  const auto& frames = mix();
  double sink = 0;
  std::uint64_t ok = 0;
  for ([[maybe_unused]] auto _ : state) {
    for (const CanFrame& f : frames) {
      switch (classify(f.id, f.extended)) {
        case MessageKind::WheelEncoderRb6:
        case MessageKind::WheelEncoderDd: {
          WheelEncoderMsg m;
          if (decode_wheel_encoder(f, m) == Status::Ok) { sink += m.speed_rad_s + m.ticks; ++ok; }
          break;
        }
        case MessageKind::Suspension: {
          SuspensionMsg m;
          if (decode_suspension(f, m) == Status::Ok) { sink += m.rocker_rad; ++ok; }
          break;
        }
        case MessageKind::ImuAccel: {
          ImuAccelMsg m;
          if (decode_imu_accel(f, m) == Status::Ok) { sink += m.accel_mps2[2]; ++ok; }
          break;
        }
        case MessageKind::ImuGyro: {
          ImuGyroMsg m;
          if (decode_imu_gyro(f, m) == Status::Ok) { sink += m.gyro_rad_s[2]; ++ok; }
          break;
        }
        case MessageKind::ImuGravity: {
          ImuGravityMsg m;
          if (decode_imu_gravity(f, m) == Status::Ok) { sink += m.gravity_dir[2]; ++ok; }
          break;
        }
        case MessageKind::Heartbeat: {
          HeartbeatMsg m;
          if (decode_heartbeat(f, m) == Status::Ok) { sink += m.uptime_s; ++ok; }
          break;
        }
        default: break;
      }
    }
    benchmark::DoNotOptimize(sink);
  }
  if (ok != static_cast<std::uint64_t>(state.iterations()) * frames.size()) state.SkipWithError("decode failed");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames.size()));
}
BENCHMARK(BM_HandWrittenDecode);

// Reference: generic DBC-table-driven decoding (rover.dbc parsed once).
void BM_GenericDbcDecode(benchmark::State& state) {
  dbc::Database db;
  std::string err;
  if (!dbc::load_dbc(std::string(SLIPNAV_SOURCE_DIR) + "/docs/can/rover.dbc", db, &err)) {
    state.SkipWithError(err.c_str());
    return;
  }
  std::unordered_map<std::uint32_t, const dbc::Message*> by_id;
  for (const auto& m : db.messages) by_id[m.id] = &m;
  const auto& frames = mix();
  double values[16] = {};  // read as values[0] even for a message without signals
  double sink = 0;
  std::uint64_t ok = 0;
  for ([[maybe_unused]] auto _ : state) {
    for (const CanFrame& f : frames) {
      auto it = by_id.find(f.id);
      if (it == by_id.end() || f.extended || f.dlc != it->second->dlc) continue;
      if (frame_checksum(f.id, f.data, f.dlc) != f.data[f.dlc - 1]) continue;
      bool good = true;
      std::size_t i = 0;
      for (const auto& s : it->second->signals) {
        double v = 0;
        good = good && dbc::extract_phys(s, f.data, f.dlc, v) && v >= s.min - s.factor * 1e-3 &&
               v <= s.max + s.factor * 1e-3;
        values[i++ & 15] = v;
      }
      if (good) {
        sink += values[0];
        ++ok;
      }
    }
    benchmark::DoNotOptimize(sink);
  }
  if (ok != static_cast<std::uint64_t>(state.iterations()) * frames.size()) state.SkipWithError("decode failed");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames.size()));
}
BENCHMARK(BM_GenericDbcDecode);

// The whole receive path: bus -> CanRouter -> wheel-encoder / IMU drivers (one rover second per
// iteration, 100 cycles).
void BM_DriverPath(benchmark::State& state) {
  const auto& frames = mix();
  auto rig = std::make_unique<testrig::Rig>();
  if (rig->init() != Status::Ok) {
    state.SkipWithError("init");
    return;
  }
  std::int64_t base = 0;
  for ([[maybe_unused]] auto _ : state) {
    std::size_t i = 0;
    for (int k = 0; k < 100; ++k) {
      const std::int64_t t = k * 10000000LL;
      while (i < frames.size() && frames[i].stamp_ns <= t) {
        CanFrame f = frames[i++];
        f.stamp_ns += base;
        (void)rig->bus.inject(f);
      }
      rig->cycle(base + t);
      rig->log_count = 0;
      rig->bus.clear_sent();
    }
    base += 1000000000LL;
  }
  if (rig->wheels.counters(0).frames == 0) state.SkipWithError("nothing decoded");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames.size()));
}
BENCHMARK(BM_DriverPath);

}  // namespace

BENCHMARK_MAIN();
