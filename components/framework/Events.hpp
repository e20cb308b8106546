#pragma once
// EventLog: a fixed ring of structured events (severity, component, code, four integer arguments).
// emit() is O(1) and never allocates; when the ring is full the oldest event is overwritten and
// counted. Ground code drains the ring into events.log; codes get their names and argument
// meanings from a fixed table registered at init.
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

// Event codes are 16 bits: the high byte names the subsystem, the low byte the event.
namespace event_code {
constexpr std::uint16_t kSchedulerOverrun = 0x0101;        // args: tick, cycle_ns, period_ns
constexpr std::uint16_t kSchedulerMemberOverBudget = 0x0102;  // args: tick, member_ns, budget_ns, group
constexpr std::uint16_t kHealthStale = 0x0201;             // args: watched component, silence_ns
constexpr std::uint16_t kHealthRecovered = 0x0202;         // args: watched component
constexpr std::uint16_t kTopologyInitFailed = 0x0301;      // args: component, status
}  // namespace event_code

class EventLog {
 public:
  static constexpr std::size_t kCapacity = 1024;
  static constexpr std::size_t kMaxCodeNames = 256;

  void emit(std::int64_t stamp_ns, Severity severity, std::uint16_t component, std::uint16_t code,
            std::int64_t a0 = 0, std::int64_t a1 = 0, std::int64_t a2 = 0, std::int64_t a3 = 0);
  // Oldest first; false when empty. For the ground writer (or a telemetry downlink task).
  bool pop(Event& out) { return ring_.pop(out); }
  std::size_t pending() const { return ring_.size(); }
  std::uint64_t emitted() const { return next_sequence_; }
  std::uint64_t overwritten() const { return ring_.overwritten(); }
  std::uint64_t count_at_least(Severity s) const;

  // Names a code for the log (init only; string literals). Returns false when the table is full.
  bool name_code(std::uint16_t code, const char* name);
  const char* code_name(std::uint16_t code) const;

 private:
  struct CodeName {
    std::uint16_t code;
    const char* name;
  };
  RingBuffer<Event, kCapacity> ring_;
  std::uint64_t next_sequence_ = 0;
  std::uint64_t per_severity_[5] = {0, 0, 0, 0, 0};
  CodeName names_[kMaxCodeNames] = {};
  std::size_t name_count_ = 0;
};

}  // namespace slipnav
