#include "sim_io/ground/GroundWriters.hpp"

#include <cinttypes>
#include <cmath>
#include <fstream>
#include <sstream>

namespace slipnav::ground {

void add_component_memory(JsonObject& summary, const Topology& topology) {
  std::string components = "[";
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < topology.component_count(); ++i) {
    const Component& c = topology.component(i);
    total += c.static_memory_bytes();
    components += std::string(i == 0 ? "" : ", ") + "{\"name\": " + json_string(c.name()) +
                  ", \"object_bytes\": " + std::to_string(c.object_bytes()) +
                  ", \"arena_bytes\": " + std::to_string(c.arena_bytes()) + ", \"steps\": " +
                  std::to_string(c.steps()) + "}";
  }
  summary.add_raw("components", components + "]");
  summary.add("components_static_bytes", total);
}

void add_schedule_stats(JsonObject& summary, const Scheduler& scheduler) {
  std::string members = "[";
  bool first = true;
  for (std::size_t g = 0; g < scheduler.group_count(); ++g) {
    const RateGroup& group = scheduler.group(g);
    for (std::size_t i = 0; i < group.member_count(); ++i) {
      const MemberStats& st = group.member_stats(i);
      members += std::string(first ? "" : ", ") + "{\"group\": " + json_string(group.name()) +
                 ", \"name\": " + json_string(group.member(i).name()) + ", \"runs\": " + std::to_string(st.runs) +
                 ", \"over_budget\": " + std::to_string(st.over_budget) +
                 ", \"budget_ns\": " + std::to_string(group.member_budget_ns(i)) +
                 ", \"work_units\": " + std::to_string(group.member_work_units(i)) +
                 ", \"ns_per_unit\": " + std::to_string(group.member_ns_per_unit(i)) +
                 ", \"fixed_ns\": " + std::to_string(group.member_fixed_ns(i)) +
                 ", \"max_units\": " + std::to_string(st.max_units) +
                 ", \"total_units\": " + std::to_string(st.total_units) +
                 ", \"overdrawn\": " + std::to_string(st.overdrawn) +
                 ", \"max_ns\": " + std::to_string(st.max_ns) +
                 ", \"total_ns\": " + std::to_string(st.total_ns) + "}";
      first = false;
    }
  }
  summary.add_raw("schedule", members + "]");
}

std::size_t drain_events(EventLog& events, const Topology& topology, std::FILE* out) {
  std::size_t n = 0;
  Event e;
  while (events.pop(e)) {
    if (out != nullptr) {
      std::fprintf(out, "%" PRId64 " %s %s %s (0x%04X) %" PRId64 " %" PRId64 " %" PRId64 " %" PRId64 "\n", e.stamp_ns,
                   to_string(e.severity), topology.component_name(e.component), events.code_name(e.code), e.code,
                   e.args[0], e.args[1], e.args[2], e.args[3]);
    }
    ++n;
  }
  return n;
}

bool TelemetryCsv::open(const std::string& path, const TelemetryTable& table) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) return false;
  columns_ = table.size();
  std::fprintf(file_, "stamp_ns");
  for (std::size_t i = 0; i < columns_; ++i) std::fprintf(file_, ",%s", table.channel(i).name);
  std::fprintf(file_, "\n");
  return true;
}

void TelemetryCsv::snapshot(const TelemetryTable& table, std::int64_t stamp_ns) {
  if (file_ == nullptr) return;
  std::fprintf(file_, "%" PRId64, stamp_ns);
  for (std::size_t i = 0; i < columns_ && i < table.size(); ++i) std::fprintf(file_, ",%.9g", table.channel(i).value);
  std::fprintf(file_, "\n");
}

void TelemetryCsv::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", value);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, double value) { return add_raw(key, json_number(value)); }
JsonObject& JsonObject::add(const std::string& key, std::int64_t value) { return add_raw(key, std::to_string(value)); }
JsonObject& JsonObject::add(const std::string& key, std::uint64_t value) { return add_raw(key, std::to_string(value)); }
JsonObject& JsonObject::add(const std::string& key, const std::string& value) { return add_raw(key, json_string(value)); }
JsonObject& JsonObject::add(const std::string& key, bool value) { return add_raw(key, value ? "true" : "false"); }
JsonObject& JsonObject::add_null(const std::string& key) { return add_raw(key, "null"); }
JsonObject& JsonObject::add_raw(const std::string& key, const std::string& json) {
  for (auto& f : fields_) {
    if (f.first == key) {
      f.second = json;
      return *this;
    }
  }
  fields_.emplace_back(key, json);
  return *this;
}

std::string JsonObject::str(int indent) const {
  std::ostringstream os;
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  os << "{";
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    os << (i ? "," : "") << (indent ? "\n" + pad : "") << json_string(fields_[i].first) << ": " << fields_[i].second;
  }
  os << (indent && !fields_.empty() ? "\n" : "") << "}";
  return os.str();
}

bool JsonObject::write(const std::string& path) const {
  std::ofstream f(path);
  if (!f) return false;
  f << str() << "\n";
  return static_cast<bool>(f);
}

}  // namespace slipnav::ground
