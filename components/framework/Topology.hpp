#pragma once
// Topology: owns the wiring of one flight program. Components are added in a fixed order, then
// init_all() reserves the init arena once, initialises every component (each takes its memory
// there), seals the arena and reports the total static memory. After init_all() returns Ok the
// program arms the counting allocator on its flight thread: from then on nothing may allocate.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Events.hpp"
#include "components/framework/StaticVector.hpp"
#include "components/framework/Telemetry.hpp"
#include "platform/base/InitArena.hpp"

namespace slipnav {

class Topology {
 public:
  static constexpr std::size_t kMaxComponents = 64;

  Topology(Clock& clock, EventLog& events, TelemetryTable& telemetry)
      : clock_(clock), events_(events), telemetry_(telemetry) {}

  Status add(Component& component);
  // Reserves arena_bytes and initialises the components in order. The first failure stops init,
  // is reported as an event (component, status) and returned; failed_component() names it.
  Status init_all(std::size_t arena_bytes);

  bool initialized() const { return initialized_; }
  std::size_t component_count() const { return components_.size(); }
  const Component& component(std::size_t i) const { return *components_[i]; }
  const Component* failed_component() const { return failed_; }
  const char* component_name(std::uint16_t id) const;
  // Objects plus arena bytes taken, over all components (and the topology's own tables).
  std::size_t static_memory_bytes() const;
  const InitArena& arena() const { return arena_; }

 private:
  Clock& clock_;
  EventLog& events_;
  TelemetryTable& telemetry_;
  InitArena arena_;
  StaticVector<Component*, kMaxComponents> components_;
  const Component* failed_ = nullptr;
  bool initialized_ = false;
};

}  // namespace slipnav
