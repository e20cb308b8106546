#include "components/can_monitor/CanBusMonitor.hpp"

namespace slipnav {

Status CanBusMonitor::on_init(const InitContext& ctx) {
  (void)ctx;
  ch_state_ = add_channel("state", "enum");
  ch_rx_ = add_channel("rx_frames", "frames");
  ch_rx_dropped_ = add_channel("rx_dropped", "frames");
  ch_tx_dropped_ = add_channel("tx_dropped", "frames");
  ch_errors_ = add_channel("errors", "count");
  return Status::Ok;
}

void CanBusMonitor::on_step(const CycleContext& ctx) {
  (void)ctx;
  CanBusEvent e;
  for (int i = 0; i < kMaxEventsPerStep && bus_.poll_event(e); ++i) {
    Severity sev = Severity::Warning;
    std::uint16_t code = event_code::kCanStateChanged;
    switch (e.kind) {
      case CanBusEventKind::StateChanged:
        code = event_code::kCanStateChanged;
        sev = e.a0 == static_cast<std::int64_t>(CanBusState::ErrorActive) ? Severity::Info
              : e.a0 == static_cast<std::int64_t>(CanBusState::ErrorPassive) ? Severity::Warning
                                                                            : Severity::Error;
        break;
      case CanBusEventKind::ErrorFrame: code = event_code::kCanErrorFrame; break;
      case CanBusEventKind::RxOverflow: code = event_code::kCanRxOverflow; break;
      case CanBusEventKind::TxDropped: code = event_code::kCanTxDropped; break;
      case CanBusEventKind::InterfaceDown: code = event_code::kCanInterfaceDown; sev = Severity::Error; break;
      case CanBusEventKind::InterfaceUp: code = event_code::kCanInterfaceUp; sev = Severity::Info; break;
      case CanBusEventKind::Restarted: code = event_code::kCanRestarted; sev = Severity::Info; break;
      case CanBusEventKind::LogMalformedLine: code = event_code::kCanLogMalformedLine; break;
      case CanBusEventKind::LogTimeBackwards: code = event_code::kCanLogTimeBackwards; break;
      case CanBusEventKind::LogUnsupported: code = event_code::kCanLogUnsupported; sev = Severity::Info; break;
    }
    emit(sev, code, e.a0, e.a1, bus_index_);
    ++forwarded_;
  }
  const CanBusStats& s = bus_.stats();
  publish(ch_state_, static_cast<double>(bus_.state()));
  publish(ch_rx_, static_cast<double>(s.rx_frames));
  publish(ch_rx_dropped_, static_cast<double>(s.rx_dropped));
  publish(ch_tx_dropped_, static_cast<double>(s.tx_dropped));
  publish(ch_errors_, static_cast<double>(s.rx_errors + s.tx_errors + s.error_frames));
}

}  // namespace slipnav
