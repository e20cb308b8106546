// libFuzzer target: the slip model file (SNSR, components/slip_regressor SlipRegressor::decode,
// with the LWPR records inside, components/lwpr).
// Input: [u8 flags][model bytes]. flags bit 0 "fix the header": writes the payload byte count and
// the trailing CRC-32 before decoding, so mutations get past the checksum and reach the record
// checks behind it; bit 1: two terrain classes instead of one (the file must match the
// configuration, as on the rover).
// Properties (a violation traps): no crash, UB or unbounded loop; a refusal names why; an accepted
// file re-encodes, and the re-encoding decodes and re-encodes to identical bytes; every
// prediction of the decoded model is finite or marked invalid.
// A fresh regressor (and arena) per input: no state survives from one input to the next.
#include <cmath>
#include <cstring>
#include <vector>

#include "platform/base/LeBytes.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "platform/os/Clock.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

namespace {
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

struct Harness {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  SlipRegressor reg;
  explicit Harness(const SlipRegressorConfig& c) : reg(c) {
    check(arena.reserve(1 << 20));
    InitContext ctx{&arena, &events, &telemetry, &clock, 3};
    check(reg.init(ctx) == Status::Ok);
  }
};
}  // namespace

// Used by the seed writer too (tests/fuzz/seeds/README.md): the configuration a flags byte selects.
SlipRegressorConfig fuzz_slip_config(std::uint8_t flags) {
  SlipRegressorConfig c;
  c.class_count = (flags & 2) ? 2 : 1;
  c.max_fields = 8;
  return c;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t flags = data[0];
  std::vector<std::uint8_t> file(data + 1, data + size);
  if ((flags & 1) && file.size() >= 20) {
    put_u32(file.data() + 8, static_cast<std::uint32_t>(file.size() - 20));
    put_u32(file.data() + file.size() - 4, crc32_ieee(file.data(), file.size() - 4));
  }
  const SlipRegressorConfig cfg = fuzz_slip_config(flags);
  Harness a(cfg);
  if (a.reg.decode(file.data(), file.size()) != Status::Ok) {
    check(a.reg.last_error()[0] != '\0');
    return 0;
  }
  std::vector<std::uint8_t> enc(a.reg.max_file_bytes());
  std::size_t n = 0;
  check(a.reg.encode(enc.data(), enc.size(), n) == Status::Ok);
  Harness b(cfg);
  check(b.reg.decode(enc.data(), n) == Status::Ok);
  std::vector<std::uint8_t> enc2(b.reg.max_file_bytes());
  std::size_t n2 = 0;
  check(b.reg.encode(enc2.data(), enc2.size(), n2) == Status::Ok);
  check(n2 == n && std::memcmp(enc.data(), enc2.data(), n) == 0);
  for (std::int32_t c = 0; c < cfg.class_count; ++c) {
    for (double pitch : {-10.0, 0.0, 5.0, 20.0}) {
      const SlipAxisPrediction p = a.reg.predict(c, pitch, 1.0, SlipAxis::X);
      if (p.valid) check(std::isfinite(p.slip_pct) && std::isfinite(p.sigma_pct));
    }
  }
  return 0;
}
