#include "components/drivers/CanRouter.hpp"

#include "components/drivers/DriverEvents.hpp"

namespace slipnav {

EventTable CanRouter::event_table() const { return driver_event::events(); }

namespace ev = driver_event;

CanRouter::CanRouter(CanBus& bus, const CanRouterConfig& config, const char* name)
    : Component(name), bus_(bus), config_(config) {}

Status CanRouter::add_route(std::uint32_t id, std::uint32_t mask, CanFrameSink& sink) {
  if (initialized()) return Status::AlreadyInitialized;
  if (route_count_ == kMaxRoutes) return Status::CapacityExceeded;
  if (id > 0x7FF || mask > 0x7FF) return Status::InvalidArgument;
  routes_[route_count_++] = Route{id, mask, &sink};
  return Status::Ok;
}

Status CanRouter::watch_node(std::uint8_t node) {
  if (initialized()) return Status::AlreadyInitialized;
  if (node == 0 || node > 0x7F) return Status::InvalidArgument;
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (nodes_[i].node == node) return Status::InvalidArgument;
  }
  if (node_count_ == kMaxNodes) return Status::CapacityExceeded;
  nodes_[node_count_++].node = node;
  return Status::Ok;
}

bool CanRouter::node_alive(std::uint8_t node) const {
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (nodes_[i].node == node) return nodes_[i].alive;
  }
  return false;
}

rover_can::NodeState CanRouter::node_state(std::uint8_t node) const {
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (nodes_[i].node == node) return nodes_[i].state;
  }
  return rover_can::NodeState::Boot;
}

Status CanRouter::on_init(const InitContext&) {
  if (config_.frames_per_cycle == 0 || config_.heartbeat_timeout_ns <= 0) return Status::InvalidArgument;
  ch_frames_ = add_channel("frames", "count");
  ch_unknown_ = add_channel("unknown_id", "count");
  ch_malformed_ = add_channel("malformed", "count");
  return Status::Ok;
}

bool CanRouter::heartbeat(const CanFrame& frame, int& bad_events) {
  rover_can::HeartbeatMsg hb;
  const Status s = rover_can::decode_heartbeat(frame, hb);
  ++stats_.heartbeats;
  if (s != Status::Ok) {
    ++stats_.malformed;
    if (bad_events++ < kMaxEventsPerCycle) {
      emit(Severity::Warning, ev::kMalformed, frame.id, static_cast<std::int64_t>(s), frame.dlc,
           static_cast<std::int64_t>(stats_.malformed));
    }
    return false;
  }
  for (std::size_t i = 0; i < node_count_; ++i) {
    Node& n = nodes_[i];
    if (n.node != hb.node) continue;
    if (n.seen && n.alive && rover_can::counter_step(n.counter, hb.counter) == 0) {
      ++stats_.rejected;  // a repeated heartbeat frame
      return true;
    }
    if (!n.alive && n.seen) emit(Severity::Info, ev::kHeartbeatBack, hb.node);
    if (!n.seen || n.state != hb.state) {
      emit(hb.state == rover_can::NodeState::Fault ? Severity::Error : Severity::Info, ev::kNodeState, hb.node,
           static_cast<std::int64_t>(hb.state));
    }
    n.seen = true;
    n.alive = true;
    n.counter = hb.counter;
    n.state = hb.state;
    n.last_ns = frame.stamp_ns;
    ++stats_.accepted;
    return true;
  }
  ++stats_.accepted;  // a node nobody watches: valid, ignored
  return true;
}

void CanRouter::check_heartbeats(std::int64_t now_ns) {
  for (std::size_t i = 0; i < node_count_; ++i) {
    Node& n = nodes_[i];
    if (!n.seen || !n.alive) continue;
    if (now_ns - n.last_ns > config_.heartbeat_timeout_ns) {
      n.alive = false;
      ++stats_.heartbeat_losses;
      emit(Severity::Warning, ev::kHeartbeatLost, n.node, now_ns - n.last_ns);
    }
  }
}

void CanRouter::route(const CanFrame& frame, int& unknown_events, int& bad_events,
                      std::uint32_t& unknown_this_cycle, std::uint32_t& first_unknown) {
  (void)unknown_events;
  if (!frame.extended && rover_can::classify(frame.id) == rover_can::MessageKind::Heartbeat) {
    heartbeat(frame, bad_events);
    return;
  }
  CanFrameSink* sink = nullptr;
  if (!frame.extended) {
    for (std::size_t i = 0; i < route_count_; ++i) {
      if ((frame.id & routes_[i].mask) == (routes_[i].id & routes_[i].mask)) {
        sink = routes_[i].sink;
        break;
      }
    }
  }
  if (sink == nullptr) {
    ++stats_.unknown_id;
    if (unknown_this_cycle++ == 0) first_unknown = frame.id;
    return;
  }
  ++stats_.routed;
  const Status s = sink->on_frame(frame);
  if (s == Status::Ok) {
    ++stats_.accepted;
  } else if (s == Status::BadData || s == Status::ChecksumMismatch) {
    ++stats_.malformed;
    if (bad_events++ < kMaxEventsPerCycle) {
      emit(Severity::Warning, ev::kMalformed, frame.id, static_cast<std::int64_t>(s), frame.dlc,
           static_cast<std::int64_t>(stats_.malformed));
    }
  } else {
    ++stats_.rejected;
    if (bad_events++ < kMaxEventsPerCycle) {
      emit(Severity::Info, ev::kRejected, frame.id, static_cast<std::int64_t>(s),
           static_cast<std::int64_t>(stats_.rejected));
    }
  }
}

void CanRouter::on_step(const CycleContext& ctx) {
  int unknown_events = 0;
  int bad_events = 0;
  std::uint32_t unknown_this_cycle = 0;
  std::uint32_t first_unknown = 0;
  std::uint32_t taken = 0;
  bool limited = false;
  CanFrame frame;
  for (;;) {  // bounded by frames_per_cycle
    if (taken >= config_.frames_per_cycle || !ctx.budget->take(1)) {
      limited = true;
      break;
    }
    const Status s = bus_.receive(frame, ctx.now_ns);
    if (s == Status::Empty || s == Status::Timeout) break;
    if (s != Status::Ok) {
      ++stats_.receive_errors;
      emit(Severity::Warning, ev::kBusReceiveError, static_cast<std::int64_t>(s));
      break;
    }
    ++taken;
    ++stats_.frames;
    if (frame.stamp_ns == 0) frame.stamp_ns = ctx.now_ns;
    if (frame.error) {
      ++stats_.error_frames;  // the bus monitor reports controller errors
      continue;
    }
    if (frame.remote) {
      ++stats_.remote_frames;  // nobody on the rover bus uses RTR
      continue;
    }
    route(frame, unknown_events, bad_events, unknown_this_cycle, first_unknown);
  }
  if (limited) {
    ++stats_.budget_limited_cycles;
    emit(Severity::Debug, ev::kFrameBudget, static_cast<std::int64_t>(ctx.tick), taken);
  }
  if (unknown_this_cycle > 0) {
    emit(Severity::Debug, ev::kUnknownId, first_unknown, unknown_this_cycle,
         static_cast<std::int64_t>(stats_.unknown_id));
  }
  check_heartbeats(ctx.now_ns);
  publish(ch_frames_, static_cast<double>(stats_.frames));
  publish(ch_unknown_, static_cast<double>(stats_.unknown_id));
  publish(ch_malformed_, static_cast<double>(stats_.malformed));
}

}  // namespace slipnav
