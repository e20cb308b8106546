#include "components/framework/Events.hpp"

namespace slipnav {

const char* to_string(Severity s) {
  switch (s) {
    case Severity::Debug: return "DEBUG";
    case Severity::Info: return "INFO";
    case Severity::Warning: return "WARNING";
    case Severity::Error: return "ERROR";
    case Severity::Fatal: return "FATAL";
  }
  return "?";
}

void EventLog::emit(std::int64_t stamp_ns, Severity severity, std::uint16_t component, std::uint16_t code,
                    std::int64_t a0, std::int64_t a1, std::int64_t a2, std::int64_t a3) {
  Event e;
  e.stamp_ns = stamp_ns;
  e.sequence = next_sequence_++;
  e.severity = severity;
  e.component = component;
  e.code = code;
  e.args[0] = a0;
  e.args[1] = a1;
  e.args[2] = a2;
  e.args[3] = a3;
  ring_.push(e);
  const auto idx = static_cast<std::size_t>(severity);
  if (idx < 5) ++per_severity_[idx];
}

std::uint64_t EventLog::count_at_least(Severity s) const {
  std::uint64_t n = 0;
  for (std::size_t i = static_cast<std::size_t>(s); i < 5; ++i) n += per_severity_[i];
  return n;
}

bool EventLog::register_table(std::uint16_t base, EventTable table) {
  if (event_local_id(base) != 0) return false;
  for (std::size_t i = 0; i < table_count_; ++i) {
    if (tables_[i].base == base) {
      return tables_[i].table.specs == table.specs && tables_[i].table.count == table.count;
    }
  }
  if (table_count_ == kMaxTables) return false;
  tables_[table_count_++] = Registered{base, table};
  return true;
}

const EventSpec* EventLog::spec(std::uint16_t code) const {
  const std::uint16_t base = event_base(code);
  for (std::size_t i = 0; i < table_count_; ++i) {
    if (tables_[i].base == base) return tables_[i].table.find(event_local_id(code));
  }
  return nullptr;
}

const char* EventLog::code_name(std::uint16_t code) const {
  const EventSpec* s = spec(code);
  return s == nullptr ? "unnamed" : s->name;
}

const EventSpec* EventTable::find(std::uint8_t local_id) const {
  for (std::size_t i = 0; i < count; ++i) {
    if (specs[i].local_id == local_id) return &specs[i];
  }
  return nullptr;
}

bool EventTable::valid(std::size_t* bad) const {
  for (std::size_t i = 0; i < count; ++i) {
    bool good = specs[i].local_id != 0 && specs[i].name != nullptr && specs[i].name[0] != '\0';
    for (std::size_t j = 0; good && j < i; ++j) good = specs[j].local_id != specs[i].local_id;
    if (!good) {
      if (bad != nullptr) *bad = i;
      return false;
    }
  }
  return true;
}

namespace {
constexpr EventSpec kFrameworkEvents[] = {
    {event_code::kSchedulerOverrun, Severity::Warning, "scheduler.overrun", {"tick", "cycle_ns", "period_ns"}},
    {event_code::kSchedulerMemberOverBudget, Severity::Warning, "scheduler.member_over_budget",
     {"tick", "member_ns", "budget_ns", "group"}},
    {event_code::kTopologyInitFailed, Severity::Fatal, "topology.init_failed", {"component", "status"}},
};
}  // namespace

EventTable framework_events() { return event_table(kFrameworkEvents); }

}  // namespace slipnav
