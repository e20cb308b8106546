#pragma once
// Pieces every backend shares: the acceptance-filter set, the controller error-frame classes (the
// values of linux/can/error.h, so logs, loopback and SocketCAN agree) and the state tracker that
// turns error frames into CanBusState, counters and CanBusEvents. No heap.
#include <cstddef>
#include <cstdint>

#include "platform/can/CanBus.hpp"
#include "platform/can/CanBusEvent.hpp"
#include "platform/can/CanFrame.hpp"

namespace slipnav {

// Error-frame classes (CanFrame::id of an error frame) and controller status (data[1]).
namespace can_err {
constexpr std::uint32_t kTxTimeout = 0x001;
constexpr std::uint32_t kLostArbitration = 0x002;
constexpr std::uint32_t kController = 0x004;
constexpr std::uint32_t kProtocol = 0x008;
constexpr std::uint32_t kTransceiver = 0x010;
constexpr std::uint32_t kNoAck = 0x020;
constexpr std::uint32_t kBusOff = 0x040;
constexpr std::uint32_t kBusError = 0x080;
constexpr std::uint32_t kRestarted = 0x100;
constexpr std::uint32_t kAllClasses = 0x1FFFFFFF;
// data[1] when kController is set
constexpr std::uint8_t kCtrlRxOverflow = 0x01;
constexpr std::uint8_t kCtrlTxOverflow = 0x02;
constexpr std::uint8_t kCtrlRxWarning = 0x04;
constexpr std::uint8_t kCtrlTxWarning = 0x08;
constexpr std::uint8_t kCtrlRxPassive = 0x10;
constexpr std::uint8_t kCtrlTxPassive = 0x20;
constexpr std::uint8_t kCtrlActive = 0x40;  // back to error-active (Linux >= 5.x)
}  // namespace can_err

// Up to CanBus::kMaxFilters acceptance filters; an empty set accepts every frame. Error frames
// are never filtered here (their reporting is governed by the error mask).
class CanFilterSet {
 public:
  Status set(const CanFilter* filters, std::size_t count) {
    if (count > CanBus::kMaxFilters || (count > 0 && filters == nullptr)) return Status::InvalidArgument;
    for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
    count_ = count;
    return Status::Ok;
  }
  bool accepts(const CanFrame& frame) const {
    if (count_ == 0 || frame.error) return true;
    for (std::size_t i = 0; i < count_; ++i) {
      if (can_filter_matches(filters_[i], frame)) return true;
    }
    return false;
  }
  std::size_t size() const { return count_; }
  const CanFilter& operator[](std::size_t i) const { return filters_[i]; }

 private:
  CanFilter filters_[CanBus::kMaxFilters] = {};
  std::size_t count_ = 0;
};

// Bus state machine fed by error frames and explicit transitions; keeps stats and queues events.
class CanStateTracker {
 public:
  CanBusState state() const { return state_; }
  // Moves to s (no-op when already there), queueing StateChanged; entering BusOff counts a bus-off.
  void set_state(CanBusState s, std::int64_t stamp_ns, CanBusStats& stats, CanBusEventQueue& events) {
    if (s == state_) return;
    const CanBusState previous = state_;
    state_ = s;
    if (s == CanBusState::BusOff) ++stats.bus_off_events;
    events.push(stamp_ns, CanBusEventKind::StateChanged, static_cast<std::int64_t>(s),
                static_cast<std::int64_t>(previous));
  }
  // Interprets a controller error frame (frame.error set, frame.id the class bits).
  void on_error_frame(const CanFrame& frame, CanBusStats& stats, CanBusEventQueue& events) {
    ++stats.error_frames;
    const std::uint8_t ctrl = frame.dlc > 1 ? frame.data[1] : 0;
    events.push(frame.stamp_ns, CanBusEventKind::ErrorFrame, frame.id, ctrl);
    if ((frame.id & can_err::kBusOff) != 0) {
      set_state(CanBusState::BusOff, frame.stamp_ns, stats, events);
      return;
    }
    if ((frame.id & can_err::kRestarted) != 0) {
      events.push(frame.stamp_ns, CanBusEventKind::Restarted);
      set_state(CanBusState::ErrorActive, frame.stamp_ns, stats, events);
    }
    if ((frame.id & can_err::kController) != 0) {
      if ((ctrl & (can_err::kCtrlRxOverflow | can_err::kCtrlTxOverflow)) != 0) {
        ++stats.rx_dropped;
        events.push(frame.stamp_ns, CanBusEventKind::RxOverflow, 1, static_cast<std::int64_t>(stats.rx_dropped));
      }
      if ((ctrl & (can_err::kCtrlRxPassive | can_err::kCtrlTxPassive)) != 0) {
        set_state(CanBusState::ErrorPassive, frame.stamp_ns, stats, events);
      } else if ((ctrl & can_err::kCtrlActive) != 0) {
        set_state(CanBusState::ErrorActive, frame.stamp_ns, stats, events);
      }
    }
  }

 private:
  CanBusState state_ = CanBusState::ErrorActive;
};

}  // namespace slipnav
