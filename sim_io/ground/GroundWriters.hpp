#pragma once
// Ground-side writers (desktop only, may allocate): events.log lines, telemetry CSV snapshots and a
// small JSON writer for summary/metrics files. Never linked into the flight path's periodic code.
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "components/framework/Events.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Telemetry.hpp"
#include "components/framework/Topology.hpp"

namespace slipnav::ground {

// Appends every pending event to `out` as one line:
//   <stamp_ns> <SEVERITY> <component> <code-name> (0xCODE) a0 a1 a2 a3
// Returns the number written.
std::size_t drain_events(EventLog& events, const Topology& topology, std::FILE* out);
// Adds "components" (name, object_bytes, arena_bytes, steps of every component, in init order) and
// "components_static_bytes" (their sum) to a summary: the static memory figures of docs/resources.md.
class JsonObject;
void add_component_memory(JsonObject& summary, const Topology& topology);
// Adds "schedule": per rate-group member its runs, runs over budget, time budget, work budget,
// simulated ns per unit, and the work units it used (max per run, total) — what the cost model's
// per-unit figures are checked against (toolchain/resource-figures.sh).
void add_schedule_stats(JsonObject& summary, const Scheduler& scheduler);

// Telemetry CSV: one header line "stamp_ns,<channel>,..." then one row per snapshot.
class TelemetryCsv {
 public:
  bool open(const std::string& path, const TelemetryTable& table);
  void snapshot(const TelemetryTable& table, std::int64_t stamp_ns);
  void close();
  ~TelemetryCsv() { close(); }

 private:
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0;
};

// A minimal ordered JSON object writer: numbers written with enough digits to round-trip.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, double value);
  JsonObject& add(const std::string& key, std::int64_t value);
  JsonObject& add(const std::string& key, std::uint64_t value);
  JsonObject& add(const std::string& key, int value) { return add(key, static_cast<std::int64_t>(value)); }
  JsonObject& add(const std::string& key, const std::string& value);
  JsonObject& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  JsonObject& add(const std::string& key, bool value);
  JsonObject& add_null(const std::string& key);
  JsonObject& add_raw(const std::string& key, const std::string& json);  // a nested object or array
  std::string str(int indent = 2) const;
  bool write(const std::string& path) const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

std::string json_number(double value);  // NaN/inf become null
std::string json_string(const std::string& s);

}  // namespace slipnav::ground
