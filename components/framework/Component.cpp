#include "components/framework/Component.hpp"

#include <cstdio>

#include "platform/base/Assert.hpp"

namespace slipnav {

Status Component::init(const InitContext& ctx) {
  if (initialized_) return Status::AlreadyInitialized;
  if (ctx.arena == nullptr || ctx.events == nullptr || ctx.telemetry == nullptr || ctx.clock == nullptr) {
    return Status::InvalidArgument;
  }
  events_ = ctx.events;
  telemetry_ = ctx.telemetry;
  clock_ = ctx.clock;
  id_ = ctx.component_id;
  const std::size_t before = ctx.arena->used_bytes();
  const Status s = on_init(ctx);
  arena_bytes_ = ctx.arena->used_bytes() - before;
  if (s == Status::Ok) initialized_ = true;
  return s;
}

void Component::step(const CycleContext& ctx) {
  SLIPNAV_ASSERT(initialized_);  // stepped before init(): the topology was not set up
  SLIPNAV_ASSERT(ctx.budget != nullptr);
  on_step(ctx);
  last_step_ns_ = ctx.now_ns;
  ++steps_;
}

void Component::emit(std::uint8_t local_id, std::int64_t a0, std::int64_t a1, std::int64_t a2, std::int64_t a3) {
  const EventSpec* spec = event_table().find(local_id);
  emit(spec == nullptr ? Severity::Warning : spec->severity, local_id, a0, a1, a2, a3);
}

void Component::emit(Severity severity, std::uint8_t local_id, std::int64_t a0, std::int64_t a1, std::int64_t a2,
                     std::int64_t a3) {
  if (events_ == nullptr) return;
  events_->emit(now_ns(), severity, id_, event_id(local_id), a0, a1, a2, a3);
}

ChannelId Component::add_channel(const char* suffix, const char* units) {
  if (telemetry_ == nullptr) return kInvalidChannel;
  char full[TelemetryTable::kNameLength];
  const int n = std::snprintf(full, sizeof(full), "%s.%s", name_, suffix);
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof(full)) return kInvalidChannel;
  return telemetry_->register_channel(full, units);
}

void Component::publish(ChannelId id, double value) {
  if (telemetry_ != nullptr) telemetry_->set(id, value, now_ns());
}

}  // namespace slipnav
