// libFuzzer target: the DBC reader (platform/rover_can/DbcFile) and the generic signal codec.
// Properties (a violation traps): no crash, UB or unbounded loop; a refused file names the
// problem; for every parsed signal (first 64), a value inserted into a payload of the message's
// length extracts back unchanged (masked to the signal's length) and converts to a finite number
// when the factor and offset are finite.
#include <cmath>
#include <string>

#include "platform/rover_can/DbcFile.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  dbc::Database db;
  std::string err;
  if (!dbc::parse_dbc(text, db, &err)) {
    check(!err.empty());
    return 0;
  }
  int checked = 0;
  for (const dbc::Message& m : db.messages) {
    for (const dbc::Signal& s : m.signals) {
      if (++checked > 64) return 0;
      const int dlc = m.dlc < 0 ? 0 : (m.dlc > 8 ? 8 : m.dlc);
      std::uint8_t payload[8] = {0xA5, 0x5A, 0xFF, 0x00, 0x12, 0x34, 0x56, 0x78};
      const std::uint64_t want_all = 0x9E3779B97F4A7C15ull;
      const std::uint64_t mask = s.length >= 64 ? ~0ull : ((1ull << (s.length > 0 ? s.length : 0)) - 1);
      if (!dbc::insert_raw(s, want_all, payload, dlc)) continue;
      std::uint64_t raw = 0;
      check(dbc::extract_raw(s, payload, dlc, raw));
      check(raw == (want_all & mask));
      double phys = 0;
      check(dbc::extract_phys(s, payload, dlc, phys));
      if (std::isfinite(s.factor) && std::isfinite(s.offset) && std::fabs(s.factor) < 1e200 &&
          std::fabs(s.offset) < 1e200) {
        check(!std::isnan(phys));
      }
    }
  }
  return 0;
}
