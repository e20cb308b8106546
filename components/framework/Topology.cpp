#include "components/framework/Topology.hpp"

namespace slipnav {

Status Topology::add(Component& component) {
  if (initialized_) return Status::AlreadyInitialized;
  if (!components_.push_back(&component)) return Status::CapacityExceeded;
  return Status::Ok;
}

Status Topology::init_all(std::size_t arena_bytes) {
  if (initialized_) return Status::AlreadyInitialized;
  if (!arena_.reserve(arena_bytes == 0 ? 64 : arena_bytes)) return Status::CapacityExceeded;
  (void)events_.register_table(0, framework_events());
  for (std::size_t i = 0; i < components_.size(); ++i) {
    InitContext ctx;
    ctx.arena = &arena_;
    ctx.events = &events_;
    ctx.telemetry = &telemetry_;
    ctx.clock = &clock_;
    ctx.component_id = static_cast<std::uint16_t>(i + 1);  // 0 is the scheduler
    Status s = components_[i]->init(ctx);
    // A table with an unnamed or repeated event, or a base already taken, is a wiring fault.
    if (s == Status::Ok && (!components_[i]->event_table().valid() ||
                            !events_.register_table(components_[i]->event_base(), components_[i]->event_table()))) {
      s = Status::InvalidArgument;
    }
    if (s != Status::Ok) {
      failed_ = components_[i];
      events_.emit(clock_.now_ns(), Severity::Fatal, ctx.component_id, event_id(0, event_code::kTopologyInitFailed),
                   static_cast<std::int64_t>(i + 1), static_cast<std::int64_t>(s));
      return s;
    }
  }
  arena_.seal();
  initialized_ = true;
  return Status::Ok;
}

const char* Topology::component_name(std::uint16_t id) const {
  if (id == 0) return "scheduler";
  if (id >= kGroundComponentId) return "ground";
  if (id > components_.size()) return "unknown";
  return components_[id - 1u]->name();
}

std::size_t Topology::static_memory_bytes() const {
  std::size_t total = sizeof(*this) + sizeof(events_) + sizeof(telemetry_);
  for (const Component* c : components_) total += c->static_memory_bytes();
  return total;
}

}  // namespace slipnav
