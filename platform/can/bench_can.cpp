// CAN throughput on the host: candump -L parsing and formatting (frames/s) against a reference
// written the way can-utils' tools do it (sscanf + strtoul, snprintf), and loopback bus send+receive.
#include <benchmark/benchmark.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "platform/can/CandumpLog.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

std::string make_log(int n) {
  std::string log;
  char line[candump::kMaxLineChars];
  std::uint32_t x = 1;
  for (int i = 0; i < n; ++i) {
    x = x * 1664525u + 1013904223u;
    CanFrame f;
    f.extended = (x >> 5) % 4 == 0;
    f.id = f.extended ? (x >> 3) & 0x1FFFFFFF : (x >> 7) & 0x7FF;
    f.dlc = 8;
    for (int k = 0; k < 8; ++k) f.data[k] = static_cast<std::uint8_t>(x >> (k * 3));
    f.stamp_ns = 1696758378000000000LL + i * 125000LL;
    log.append(line, candump::format_line(f, "can0", line, sizeof(line)));
  }
  return log;
}

const std::string& sample_log() {
  static const std::string log = make_log(10000);
  return log;
}

// Reference parser: the can-utils way (sscanf the line, then parse the frame text by hand).
bool reference_parse(const char* line, CanFrame& f, char* iface) {
  long long sec = 0, usec = 0;
  char frame[64];
  if (std::sscanf(line, "(%lld.%lld) %15s %63s", &sec, &usec, iface, frame) != 4) return false;
  char* hash = std::strchr(frame, '#');
  if (hash == nullptr) return false;
  const std::size_t id_len = static_cast<std::size_t>(hash - frame);
  *hash = '\0';
  f = CanFrame{};
  f.id = static_cast<std::uint32_t>(std::strtoul(frame, nullptr, 16));
  f.extended = id_len == 8;
  const char* d = hash + 1;
  if (*d == 'R') {
    f.remote = true;
  } else {
    std::uint8_t n = 0;
    while (d[0] != '\0' && d[1] != '\0' && n < 8) {
      const char byte[3] = {d[0], d[1], '\0'};
      f.data[n++] = static_cast<std::uint8_t>(std::strtoul(byte, nullptr, 16));
      d += 2;
    }
    f.dlc = n;
  }
  f.stamp_ns = sec * 1000000000LL + usec * 1000LL;
  return true;
}

void BM_ParseCandump(benchmark::State& state) {
  const std::string& log = sample_log();
  std::uint64_t frames = 0;
  for ([[maybe_unused]] auto _ : state) {
    candump::CandumpReader reader;
    reader.reset(log.data(), log.size());
    candump::Record r;
    while (reader.next(r) == Status::Ok) {
      benchmark::DoNotOptimize(r.frame.data[0]);
      ++frames;
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseCandump);

void BM_ParseCandumpReference(benchmark::State& state) {
  const std::string& log = sample_log();
  std::uint64_t frames = 0;
  std::vector<char> line(256);
  for ([[maybe_unused]] auto _ : state) {
    const char* p = log.data();
    const char* end = p + log.size();
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const std::size_t len = nl == nullptr ? static_cast<std::size_t>(end - p) : static_cast<std::size_t>(nl - p);
      std::memcpy(line.data(), p, len);
      line[len] = '\0';
      CanFrame f;
      char iface[16];
      if (reference_parse(line.data(), f, iface)) ++frames;
      benchmark::DoNotOptimize(f.data[0]);
      p += len + 1;
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseCandumpReference);

std::vector<CanFrame> sample_frames() {
  std::vector<CanFrame> frames;
  candump::CandumpReader reader;
  reader.reset(sample_log().data(), sample_log().size());
  candump::Record r;
  while (reader.next(r) == Status::Ok) frames.push_back(r.frame);
  return frames;
}

void BM_FormatCandump(benchmark::State& state) {
  const std::vector<CanFrame> frames = sample_frames();
  char line[candump::kMaxLineChars];
  std::uint64_t n = 0;
  for ([[maybe_unused]] auto _ : state) {
    for (const CanFrame& f : frames) {
      benchmark::DoNotOptimize(candump::format_line(f, "can0", line, sizeof(line)));
      ++n;
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FormatCandump);

void BM_FormatCandumpReference(benchmark::State& state) {
  const std::vector<CanFrame> frames = sample_frames();
  char line[candump::kMaxLineChars];
  std::uint64_t n = 0;
  for ([[maybe_unused]] auto _ : state) {
    for (const CanFrame& f : frames) {
      int k = std::snprintf(line, sizeof(line), "(%010lld.%06lld) %s ", static_cast<long long>(f.stamp_ns / 1000000000LL),
                            static_cast<long long>(f.stamp_ns % 1000000000LL / 1000), "can0");
      k += std::snprintf(line + k, sizeof(line) - static_cast<std::size_t>(k), f.extended ? "%08" PRIX32 "#" : "%03" PRIX32 "#", f.id);
      for (int b = 0; b < f.dlc; ++b) k += std::snprintf(line + k, sizeof(line) - static_cast<std::size_t>(k), "%02X", f.data[b]);
      benchmark::DoNotOptimize(k);
      ++n;
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FormatCandumpReference);

void BM_LoopbackSendReceive(benchmark::State& state) {
  LoopbackCanBus a, b;
  a.connect(&b);
  CanFrame f;
  f.dlc = 8;
  CanFrame out, sent;
  std::uint64_t n = 0;
  for ([[maybe_unused]] auto _ : state) {
    (void)a.send(f);
    (void)a.pop_sent(sent);
    if (b.receive(out, 1) == Status::Ok) ++n;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LoopbackSendReceive);

}  // namespace
}  // namespace slipnav

BENCHMARK_MAIN();
