#pragma once
// A classic CAN frame as every backend, codec and driver sees it. Host-independent: payload bytes
// are in bus order; codecs assemble signals bit by bit, never by casting.
#include <cstdint>
#include <cstring>

namespace slipnav {

struct CanFrame {
  std::uint32_t id = 0;         // 11-bit standard or 29-bit extended identifier (no flag bits)
  bool extended = false;
  bool remote = false;          // RTR
  bool error = false;           // an error frame reported by the controller (id holds the class)
  std::uint8_t dlc = 0;         // 0..8
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::int64_t stamp_ns = 0;    // reception time (kernel stamp / log stamp / simulated clock)

  bool operator==(const CanFrame& o) const {
    return id == o.id && extended == o.extended && remote == o.remote && error == o.error && dlc == o.dlc &&
           std::memcmp(data, o.data, 8) == 0 && stamp_ns == o.stamp_ns;
  }
};

}  // namespace slipnav
