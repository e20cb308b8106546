#pragma once
// CanBusMonitor: the component that watches one CanBus (platform/can). Each step it drains up to
// kMaxEventsPerStep of the backend's bus events into framework events (state change, error frame,
// RX overflow, TX drop, interface down/up, restart, malformed log lines; arguments: the bus event's
// a0, a1 and the monitor's bus index), and publishes <name>.state, .rx_frames, .rx_dropped,
// .tx_dropped, .errors and .degraded.
//
// Health input: degraded() is true while the bus is error-passive, bus-off or down, and for
// overflow_hold_ns after an RX overflow (frames were lost); the HealthMonitor raises
// health.degraded / health.recovered on its edges. Run it in the 100 Hz group after the bus's
// readers. No heap.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "platform/can/CanBus.hpp"

namespace slipnav {

namespace can_monitor_event {
constexpr std::uint8_t kStateChanged = 0x01;      // args: new CanBusState, previous, bus
constexpr std::uint8_t kErrorFrame = 0x02;        // args: error class bits, controller byte, bus
constexpr std::uint8_t kRxOverflow = 0x03;        // args: frames lost, total lost, bus
constexpr std::uint8_t kTxDropped = 0x04;         // args: frames refused, total refused, bus
constexpr std::uint8_t kInterfaceDown = 0x05;     // args: errno, 0, bus
constexpr std::uint8_t kInterfaceUp = 0x06;       // args: reopened (1) / resumed (0), 0, bus
constexpr std::uint8_t kRestarted = 0x07;         // args: 0, 0, bus
constexpr std::uint8_t kLogMalformedLine = 0x08;  // args: line, CandumpError, bus
constexpr std::uint8_t kLogTimeBackwards = 0x09;  // args: line, step back ns, bus
constexpr std::uint8_t kLogUnsupported = 0x0A;    // args: line, 0, bus
}  // namespace can_monitor_event

class CanBusMonitor final : public Component {
 public:
  static constexpr int kMaxEventsPerStep = 32;
  static constexpr std::int64_t kDefaultOverflowHoldNs = 1000000000;  // 1 s
  CanBusMonitor(const char* name, CanBus& bus, std::int64_t bus_index = 0,
                std::int64_t overflow_hold_ns = kDefaultOverflowHoldNs)
      : Component(name), bus_(bus), bus_index_(bus_index), overflow_hold_ns_(overflow_hold_ns) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;
  bool degraded() const override { return degraded_; }
  std::uint64_t events_forwarded() const { return forwarded_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  void forward(const CanBusEvent& e);

  CanBus& bus_;
  std::int64_t bus_index_;
  std::int64_t overflow_hold_ns_;
  std::int64_t overflow_until_ns_ = -1;
  bool degraded_ = false;
  std::uint64_t forwarded_ = 0;
  ChannelId ch_state_ = kInvalidChannel;
  ChannelId ch_rx_ = kInvalidChannel;
  ChannelId ch_rx_dropped_ = kInvalidChannel;
  ChannelId ch_tx_dropped_ = kInvalidChannel;
  ChannelId ch_errors_ = kInvalidChannel;
  ChannelId ch_degraded_ = kInvalidChannel;
};

}  // namespace slipnav
