#pragma once
// Component: the unit of flight software. Life cycle:
//   construct (no work) → init(InitContext) once: the ONLY place memory may be taken (from the
//   InitArena) and telemetry channels registered → step(CycleContext) periodically from a rate
//   group: bounded work, no allocation, no blocking, no exceptions.
// A component that has not been initialised asserts when stepped (a forgotten configuration step
// is a fault, as in F Prime). Each component reports its static memory: its object plus what it
// took from the arena.
#include <cstddef>
#include <cstdint>

#include "components/framework/Events.hpp"
#include "components/framework/Telemetry.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {

// Per-cycle work budget in abstract work units (pixels, cells, examples). Sliceable jobs take
// units until the budget is spent and resume on the next cycle. used() is the work the member
// reports it did this cycle, and that is what the scheduler charges (units x ns per unit on the
// simulated clock), including work past the limit: take() admits work that fits; charge() records
// work that was done whether or not it fitted (an item larger than a whole cycle, a search whose
// cost is known only afterwards); settle() replaces an estimate taken beforehand by what the work
// really cost (more or less). A member can therefore overdraw its budget, never hide work.
class WorkBudget {
 public:
  explicit WorkBudget(std::uint32_t units = 0) : limit_(units) {}
  // Takes n units if available; false (and nothing taken) when they do not fit.
  bool take(std::uint32_t n) {
    if (limit_ != 0 && n > remaining()) return false;  // 0 = unlimited
    add(n);
    return true;
  }
  // Work done, charged whether or not it fits (may overdraw the limit).
  void charge(std::uint32_t n) { add(n); }
  // The work admitted with take(estimate) really cost `actual` units.
  void settle(std::uint32_t estimate, std::uint32_t actual) {
    if (actual >= estimate) {
      add(actual - estimate);
    } else {
      const std::uint32_t refund = estimate - actual;
      used_ = refund < used_ ? used_ - refund : 0u;
    }
  }
  std::uint32_t remaining() const {
    if (limit_ == 0) return 0xFFFFFFFFu;
    return used_ >= limit_ ? 0u : limit_ - used_;
  }
  std::uint32_t used() const { return used_; }
  std::uint32_t limit() const { return limit_; }
  bool exhausted() const { return limit_ != 0 && used_ >= limit_; }
  bool overdrawn() const { return limit_ != 0 && used_ > limit_; }

 private:
  void add(std::uint32_t n) { used_ = n > 0xFFFFFFFFu - used_ ? 0xFFFFFFFFu : used_ + n; }
  std::uint32_t limit_;
  std::uint32_t used_ = 0;
};

struct CycleContext {
  std::uint64_t tick = 0;       // master tick index
  std::int64_t now_ns = 0;      // the tick's scheduled time
  WorkBudget* budget = nullptr;  // this member's budget for this cycle (never null when stepped)
};

struct InitContext {
  InitArena* arena = nullptr;
  EventLog* events = nullptr;
  TelemetryTable* telemetry = nullptr;
  Clock* clock = nullptr;
  std::uint16_t component_id = 0;  // 1..255, given by the topology; event base = id << 8
};

class Component {
 public:
  explicit Component(const char* name) : name_(name) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  Status init(const InitContext& ctx);
  void step(const CycleContext& ctx);

  const char* name() const { return name_; }
  std::uint16_t id() const { return id_; }
  bool initialized() const { return initialized_; }
  std::int64_t last_step_ns() const { return last_step_ns_; }
  std::uint64_t steps() const { return steps_; }
  std::size_t arena_bytes() const { return arena_bytes_; }
  // sizeof the concrete object (its inline fixed-capacity storage).
  virtual std::size_t object_bytes() const = 0;
  std::size_t static_memory_bytes() const { return object_bytes() + arena_bytes_; }
  // The events this component raises (a static table; empty when it raises none). The topology
  // registers it under event_base() = id() << 8.
  virtual EventTable event_table() const { return EventTable{}; }
  std::uint16_t event_base() const { return static_cast<std::uint16_t>(id_ << 8); }
  std::uint16_t event_id(std::uint8_t local_id) const { return slipnav::event_id(event_base(), local_id); }
  // Health input: true while the component works in a degraded mode it detected itself (its
  // device is off the bus, its input overflows). The HealthMonitor watches it.
  virtual bool degraded() const { return false; }

 protected:
  virtual Status on_init(const InitContext& ctx) = 0;
  virtual void on_step(const CycleContext& ctx) = 0;

  // Raises event local_id of event_table() with the table's severity (Warning when the table does
  // not list it: the event-table test catches that), or with an explicit severity.
  void emit(std::uint8_t local_id, std::int64_t a0 = 0, std::int64_t a1 = 0, std::int64_t a2 = 0,
            std::int64_t a3 = 0);
  void emit(Severity severity, std::uint8_t local_id, std::int64_t a0 = 0, std::int64_t a1 = 0,
            std::int64_t a2 = 0, std::int64_t a3 = 0);
  ChannelId add_channel(const char* suffix, const char* units);  // "<component>.<suffix>"
  void publish(ChannelId id, double value);
  Clock* clock() const { return clock_; }
  std::int64_t now_ns() const { return clock_ == nullptr ? 0 : clock_->now_ns(); }

 private:
  const char* name_;
  EventLog* events_ = nullptr;
  TelemetryTable* telemetry_ = nullptr;
  Clock* clock_ = nullptr;
  std::uint16_t id_ = 0;
  bool initialized_ = false;
  std::int64_t last_step_ns_ = -1;
  std::uint64_t steps_ = 0;
  std::size_t arena_bytes_ = 0;
};

}  // namespace slipnav
