#pragma once
// CanBusMonitor: the component that turns a CanBus's bus events into framework events and its
// statistics into telemetry. Add it to the 100 Hz group after the bus's readers; each step drains
// up to kMaxEventsPerStep bus events (state change -> Warning/Error, error frame, overflow, drop,
// interface down/up, malformed log lines) with the event codes of CanBusEvent.hpp (arguments: the
// bus event's a0, a1 and the monitor's bus index), and publishes <name>.state, .rx_frames,
// .rx_dropped, .tx_dropped, .errors. No heap.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "platform/can/CanBus.hpp"

namespace slipnav {

class CanBusMonitor final : public Component {
 public:
  static constexpr int kMaxEventsPerStep = 32;
  CanBusMonitor(const char* name, CanBus& bus, std::int64_t bus_index = 0)
      : Component(name), bus_(bus), bus_index_(bus_index) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  std::uint64_t events_forwarded() const { return forwarded_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  CanBus& bus_;
  std::int64_t bus_index_;
  std::uint64_t forwarded_ = 0;
  ChannelId ch_state_ = kInvalidChannel;
  ChannelId ch_rx_ = kInvalidChannel;
  ChannelId ch_rx_dropped_ = kInvalidChannel;
  ChannelId ch_tx_dropped_ = kInvalidChannel;
  ChannelId ch_errors_ = kInvalidChannel;
};

}  // namespace slipnav
