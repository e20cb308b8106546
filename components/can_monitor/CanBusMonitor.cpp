#include "components/can_monitor/CanBusMonitor.hpp"

namespace slipnav {

namespace ev = can_monitor_event;

namespace {
constexpr EventSpec kEvents[] = {
    {ev::kStateChanged, Severity::Error, "can.state_changed", {"state", "previous", "bus"}},
    {ev::kErrorFrame, Severity::Warning, "can.error_frame", {"error_class", "controller", "bus"}},
    {ev::kRxOverflow, Severity::Warning, "can.rx_overflow", {"lost", "total_lost", "bus"}},
    {ev::kTxDropped, Severity::Warning, "can.tx_dropped", {"refused", "total_refused", "bus"}},
    {ev::kInterfaceDown, Severity::Error, "can.interface_down", {"errno", "unused", "bus"}},
    {ev::kInterfaceUp, Severity::Info, "can.interface_up", {"reopened", "unused", "bus"}},
    {ev::kRestarted, Severity::Info, "can.restarted", {"unused", "unused", "bus"}},
    {ev::kLogMalformedLine, Severity::Warning, "can.log_malformed_line", {"line", "error", "bus"}},
    {ev::kLogTimeBackwards, Severity::Warning, "can.log_time_backwards", {"line", "step_back_ns", "bus"}},
    {ev::kLogUnsupported, Severity::Info, "can.log_unsupported_line", {"line", "unused", "bus"}},
};

// The local id of a bus event kind.
std::uint8_t local_id(CanBusEventKind kind) {
  switch (kind) {
    case CanBusEventKind::StateChanged: return ev::kStateChanged;
    case CanBusEventKind::ErrorFrame: return ev::kErrorFrame;
    case CanBusEventKind::RxOverflow: return ev::kRxOverflow;
    case CanBusEventKind::TxDropped: return ev::kTxDropped;
    case CanBusEventKind::InterfaceDown: return ev::kInterfaceDown;
    case CanBusEventKind::InterfaceUp: return ev::kInterfaceUp;
    case CanBusEventKind::Restarted: return ev::kRestarted;
    case CanBusEventKind::LogMalformedLine: return ev::kLogMalformedLine;
    case CanBusEventKind::LogTimeBackwards: return ev::kLogTimeBackwards;
    case CanBusEventKind::LogUnsupported: return ev::kLogUnsupported;
  }
  return ev::kStateChanged;
}
}  // namespace

EventTable CanBusMonitor::event_table() const { return slipnav::event_table(kEvents); }

Status CanBusMonitor::on_init(const InitContext& ctx) {
  (void)ctx;
  if (overflow_hold_ns_ < 0) return Status::InvalidArgument;
  ch_state_ = add_channel("state", "enum");
  ch_rx_ = add_channel("rx_frames", "frames");
  ch_rx_dropped_ = add_channel("rx_dropped", "frames");
  ch_tx_dropped_ = add_channel("tx_dropped", "frames");
  ch_errors_ = add_channel("errors", "count");
  ch_degraded_ = add_channel("degraded", "flag");
  return Status::Ok;
}

void CanBusMonitor::forward(const CanBusEvent& e) {
  const std::uint8_t id = local_id(e.kind);
  if (e.kind == CanBusEventKind::StateChanged) {
    // Back to error-active is good news; error-passive a warning; bus-off and down are errors.
    const Severity sev = e.a0 == static_cast<std::int64_t>(CanBusState::ErrorActive)    ? Severity::Info
                         : e.a0 == static_cast<std::int64_t>(CanBusState::ErrorPassive) ? Severity::Warning
                                                                                       : Severity::Error;
    emit(sev, id, e.a0, e.a1, bus_index_);
  } else {
    emit(id, e.a0, e.a1, bus_index_);
  }
  if (e.kind == CanBusEventKind::RxOverflow) overflow_until_ns_ = e.stamp_ns + overflow_hold_ns_;
  ++forwarded_;
}

void CanBusMonitor::on_step(const CycleContext& ctx) {
  CanBusEvent e;
  for (int i = 0; i < kMaxEventsPerStep && bus_.poll_event(e); ++i) forward(e);
  const CanBusStats& s = bus_.stats();
  degraded_ = bus_.state() != CanBusState::ErrorActive || ctx.now_ns < overflow_until_ns_;
  publish(ch_state_, static_cast<double>(bus_.state()));
  publish(ch_rx_, static_cast<double>(s.rx_frames));
  publish(ch_rx_dropped_, static_cast<double>(s.rx_dropped));
  publish(ch_tx_dropped_, static_cast<double>(s.tx_dropped));
  publish(ch_errors_, static_cast<double>(s.rx_errors + s.tx_errors + s.error_frames));
  publish(ch_degraded_, degraded_ ? 1.0 : 0.0);
}

}  // namespace slipnav
