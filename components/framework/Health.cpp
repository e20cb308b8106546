#include "components/framework/Health.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {health_event::kStale, Severity::Error, "health.stale", {"component", "silence_ns"}},
    {health_event::kRecovered, Severity::Info, "health.recovered", {"component"}},
    {health_event::kDegraded, Severity::Warning, "health.degraded", {"component"}},
    {health_event::kDegradedCleared, Severity::Info, "health.degraded_cleared", {"component"}},
};
}  // namespace

EventTable HealthMonitor::event_table() const { return slipnav::event_table(kEvents); }

Status HealthMonitor::watch(const Component& component, std::int64_t max_silence_ns) {
  if (max_silence_ns <= 0) return Status::InvalidArgument;
  Watched w;
  w.component = &component;
  w.max_silence_ns = max_silence_ns;
  if (!watched_.push_back(w)) return Status::CapacityExceeded;
  return Status::Ok;
}

Status HealthMonitor::on_init(const InitContext&) {
  stale_channel_ = add_channel("stale_components", "count");
  return Status::Ok;
}

std::size_t HealthMonitor::stale_count() const {
  std::size_t n = 0;
  for (const Watched& w : watched_) n += w.stale ? 1 : 0;
  return n;
}

std::size_t HealthMonitor::degraded_count() const {
  std::size_t n = 0;
  for (const Watched& w : watched_) n += w.degraded ? 1 : 0;
  return n;
}

void HealthMonitor::on_step(const CycleContext& ctx) {
  if (first_step_ns_ < 0) first_step_ns_ = ctx.now_ns;
  for (Watched& w : watched_) {
    // A component that never stepped is measured from the monitor's first look.
    const std::int64_t last = w.component->last_step_ns() >= 0 ? w.component->last_step_ns() : first_step_ns_;
    const std::int64_t silence = ctx.now_ns - last;
    const bool stale = silence > w.max_silence_ns;
    if (stale && !w.stale) {
      emit(Severity::Error, health_event::kStale, w.component->id(), silence);
    } else if (!stale && w.stale) {
      emit(Severity::Info, health_event::kRecovered, w.component->id());
    }
    w.stale = stale;
    const bool degraded = w.component->degraded();
    if (degraded != w.degraded) {
      emit(degraded ? health_event::kDegraded : health_event::kDegradedCleared, w.component->id());
    }
    w.degraded = degraded;
  }
  const std::size_t stale = stale_count();
  publish(stale_channel_, static_cast<double>(stale));
  if (stale == 0 && pet_ != nullptr) {
    pet_(pet_user_);
    ++pets_;
  }
}

}  // namespace slipnav
