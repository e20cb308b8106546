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

bool EventLog::name_code(std::uint16_t code, const char* name) {
  for (std::size_t i = 0; i < name_count_; ++i) {
    if (names_[i].code == code) {
      names_[i].name = name;
      return true;
    }
  }
  if (name_count_ == kMaxCodeNames) return false;
  names_[name_count_++] = CodeName{code, name};
  return true;
}

const char* EventLog::code_name(std::uint16_t code) const {
  for (std::size_t i = 0; i < name_count_; ++i) {
    if (names_[i].code == code) return names_[i].name;
  }
  return "unnamed";
}

}  // namespace slipnav
