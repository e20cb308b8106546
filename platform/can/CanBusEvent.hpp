#pragma once
// CanBusEvent: what a backend observed about the bus itself (not frames): state changes, controller
// error frames, overflows, transmit drops, interface down/up, malformed log lines. Backends queue
// them in a fixed ring (oldest overwritten and counted); a component drains them with
// CanBus::poll_event() and turns them into framework events (components/can_monitor/CanBusMonitor
// does exactly that). Nothing here allocates.
#include <cstdint>

#include "platform/base/RingBuffer.hpp"

namespace slipnav {

enum class CanBusEventKind : std::uint8_t {
  StateChanged = 0,  // a0: new CanBusState, a1: previous CanBusState
  ErrorFrame,        // a0: error class bits (CAN_ERR_* of linux/can/error.h), a1: data[1] (controller)
  RxOverflow,        // a0: frames lost (this event), a1: total lost
  TxDropped,         // a0: frames refused (this event), a1: total refused
  InterfaceDown,     // a0: errno that revealed it (ENETDOWN, ENODEV...) or 0
  InterfaceUp,       // a0: 1 when the socket had to be reopened, 0 when the old one resumed
  Restarted,         // controller restarted after bus-off
  LogMalformedLine,  // a0: line number (1-based), a1: CandumpError
  LogTimeBackwards,  // a0: line number, a1: step back in ns (positive)
  LogUnsupported,    // a0: line number (CAN FD "##" frames and other valid-but-unsupported lines)
};

inline const char* to_string(CanBusEventKind kind) {
  switch (kind) {
    case CanBusEventKind::StateChanged: return "state-changed";
    case CanBusEventKind::ErrorFrame: return "error-frame";
    case CanBusEventKind::RxOverflow: return "rx-overflow";
    case CanBusEventKind::TxDropped: return "tx-dropped";
    case CanBusEventKind::InterfaceDown: return "interface-down";
    case CanBusEventKind::InterfaceUp: return "interface-up";
    case CanBusEventKind::Restarted: return "restarted";
    case CanBusEventKind::LogMalformedLine: return "log-malformed-line";
    case CanBusEventKind::LogTimeBackwards: return "log-time-backwards";
    case CanBusEventKind::LogUnsupported: return "log-unsupported";
  }
  return "unknown";
}

struct CanBusEvent {
  std::int64_t stamp_ns = 0;
  CanBusEventKind kind = CanBusEventKind::StateChanged;
  std::int64_t a0 = 0;
  std::int64_t a1 = 0;
};

// Fixed queue of bus events; when full the oldest is overwritten (counted in overwritten()).
class CanBusEventQueue {
 public:
  static constexpr std::size_t kCapacity = 64;
  void push(std::int64_t stamp_ns, CanBusEventKind kind, std::int64_t a0 = 0, std::int64_t a1 = 0) {
    CanBusEvent e;
    e.stamp_ns = stamp_ns;
    e.kind = kind;
    e.a0 = a0;
    e.a1 = a1;
    ring_.push(e);
  }
  bool pop(CanBusEvent& out) { return ring_.pop(out); }
  std::size_t size() const { return ring_.size(); }
  std::uint64_t overwritten() const { return ring_.overwritten(); }
  void clear() { ring_.clear(); }

 private:
  RingBuffer<CanBusEvent, kCapacity> ring_;
};

}  // namespace slipnav
