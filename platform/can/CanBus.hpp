#pragma once
// CanBus: the one interface every CAN backend implements (SocketCAN, loopback with fault
// injection, candump-log replay, recording wrapper). Non-blocking by design; no heap after init.
#include <cstddef>
#include <cstdint>

#include "platform/base/Status.hpp"
#include "platform/can/CanBusEvent.hpp"
#include "platform/can/CanFrame.hpp"

namespace slipnav {

enum class CanBusState : std::uint8_t { ErrorActive = 0, ErrorPassive, BusOff, Down };

struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  // a frame passes when (frame.id & mask) == (id & mask)
  bool extended = false;
};

struct CanBusStats {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_errors = 0;     // malformed / unreadable frames or log lines
  std::uint64_t tx_errors = 0;
  std::uint64_t rx_dropped = 0;    // lost on reception (overflow, kernel drop counter)
  std::uint64_t tx_dropped = 0;    // refused on transmit (ENOBUFS, queue full)
  std::uint64_t error_frames = 0;  // controller error frames seen
  std::uint64_t bus_off_events = 0;
  std::uint64_t filtered = 0;      // frames rejected by acceptance filters
};

class CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 16;
  virtual ~CanBus() = default;
  // Queues a frame for transmission without blocking. CapacityExceeded when the transmit queue is
  // full (ENOBUFS on SocketCAN): the frame is counted as dropped; IoError when the bus is down.
  virtual Status send(const CanFrame& frame) = 0;
  // Next received frame that passes the filters, if one is available by deadline_ns (absolute
  // time on the bus's clock). Empty when none arrived by then. Replay backends return only frames
  // whose log stamp <= deadline_ns, never later ones, so replay is deterministic.
  virtual Status receive(CanFrame& out, std::int64_t deadline_ns) = 0;
  // Replaces the acceptance filters (0 filters = accept all). InvalidArgument beyond kMaxFilters.
  virtual Status set_filters(const CanFilter* filters, std::size_t count) = 0;
  virtual CanBusState state() const = 0;
  virtual const CanBusStats& stats() const = 0;
  // Oldest pending bus event (state change, error frame, overflow, interface down/up, malformed
  // log line); false when none. Backends that observe nothing keep this default.
  virtual bool poll_event(CanBusEvent& out) {
    (void)out;
    return false;
  }
};

inline const char* to_string(CanBusState state) {
  switch (state) {
    case CanBusState::ErrorActive: return "error-active";
    case CanBusState::ErrorPassive: return "error-passive";
    case CanBusState::BusOff: return "bus-off";
    case CanBusState::Down: return "down";
  }
  return "unknown";
}

// True when frame passes filter (same frame format, identifier bits under the mask equal).
inline bool can_filter_matches(const CanFilter& filter, const CanFrame& frame) {
  if (filter.extended != frame.extended) return false;
  return (frame.id & filter.mask) == (filter.id & filter.mask);
}

}  // namespace slipnav
