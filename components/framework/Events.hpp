#pragma once
// EventLog: a fixed ring of structured events (severity, component, code, four integer arguments).
// emit() is O(1) and never allocates; when the ring is full the oldest event is overwritten and
// counted. Ground code drains the ring into events.log.
//
// Event ids (after F Prime's component instances): every component declares its events in one
// static table of EventSpec (local id, name, severity, argument names); the topology gives each
// component a base id (its component id << 8), so an event's 16-bit code is base | local id and no
// two components can collide. The framework's own events (scheduler, topology) use base 0. The
// tables are registered with the log at init; a code without a table entry prints as "unnamed".
#include <cstddef>
#include <cstdint>

#include "platform/base/RingBuffer.hpp"

namespace slipnav {

enum class Severity : std::uint8_t { Debug = 0, Info, Warning, Error, Fatal };
const char* to_string(Severity s);

struct Event {
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence = 0;
  Severity severity = Severity::Info;
  std::uint16_t component = 0;
  std::uint16_t code = 0;
  std::int64_t args[4] = {0, 0, 0, 0};
};

// One event a component can raise. local_id is 1..255 (0 is never an event); severity is the one
// it is raised with (a component that raises it with another severity says so at the call);
// args names the arguments in order (nullptr after the last).
struct EventSpec {
  std::uint8_t local_id;
  Severity severity;
  const char* name;  // "<subsystem>.<event>", as events.log prints it
  const char* args[4];
};

// A component's events: a view of its static EventSpec array.
struct EventTable {
  const EventSpec* specs = nullptr;
  std::size_t count = 0;
  const EventSpec* find(std::uint8_t local_id) const;
  // False (and *bad set to the offending entry's index) on a local id of 0, a local id listed
  // twice, or an entry without a name.
  bool valid(std::size_t* bad = nullptr) const;
};
template <std::size_t N>
constexpr EventTable event_table(const EventSpec (&specs)[N]) {
  return EventTable{specs, N};
}

inline constexpr std::uint16_t event_id(std::uint16_t base, std::uint8_t local_id) {
  return static_cast<std::uint16_t>(base | local_id);
}
inline constexpr std::uint8_t event_local_id(std::uint16_t code) { return static_cast<std::uint8_t>(code & 0xFFu); }
inline constexpr std::uint16_t event_base(std::uint16_t code) { return static_cast<std::uint16_t>(code & 0xFF00u); }

// The framework's own events (base 0: scheduler and topology; component id 0 is the scheduler).
namespace event_code {
constexpr std::uint8_t kSchedulerOverrun = 0x01;           // args: tick, cycle_ns, period_ns
constexpr std::uint8_t kSchedulerMemberOverBudget = 0x02;  // args: tick, member_ns, budget_ns, group
constexpr std::uint8_t kTopologyInitFailed = 0x03;         // args: component, status
}  // namespace event_code
EventTable framework_events();

// Component ids from 0xF0 up belong to ground-side sources that write into a flight event log in
// replay (the stream player); the topology never gives them out.
constexpr std::uint16_t kGroundComponentId = 0xF0;

class EventLog {
 public:
  static constexpr std::size_t kCapacity = 1024;
  static constexpr std::size_t kMaxTables = 256;  // one per component id (8-bit bases)

  void emit(std::int64_t stamp_ns, Severity severity, std::uint16_t component, std::uint16_t code,
            std::int64_t a0 = 0, std::int64_t a1 = 0, std::int64_t a2 = 0, std::int64_t a3 = 0);
  // Oldest first; false when empty. For the ground writer (or a telemetry downlink task).
  bool pop(Event& out) { return ring_.pop(out); }
  std::size_t pending() const { return ring_.size(); }
  std::uint64_t emitted() const { return next_sequence_; }
  std::uint64_t overwritten() const { return ring_.overwritten(); }
  std::uint64_t count_at_least(Severity s) const;

  // Registers the event table of the component with event base `base` (init only). False when the
  // base is not a multiple of 0x100, already has a different table, or the registry is full.
  bool register_table(std::uint16_t base, EventTable table);
  // The entry of a code; nullptr when no table names it.
  const EventSpec* spec(std::uint16_t code) const;
  const char* code_name(std::uint16_t code) const;  // "unnamed" when spec() is nullptr
  std::size_t table_count() const { return table_count_; }

 private:
  struct Registered {
    std::uint16_t base;
    EventTable table;
  };
  RingBuffer<Event, kCapacity> ring_;
  std::uint64_t next_sequence_ = 0;
  std::uint64_t per_severity_[5] = {0, 0, 0, 0, 0};
  Registered tables_[kMaxTables] = {};
  std::size_t table_count_ = 0;
};

}  // namespace slipnav
