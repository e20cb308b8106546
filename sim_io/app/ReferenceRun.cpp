// `slipnav replay-reference`: the reference topology (ReferenceWorkload + HealthMonitor) on the
// simulated clock with the counting allocator armed after init. Used by the foundation demo and
// by the no-heap and timing tests of the framework.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "components/framework/Health.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/reference/ReferenceWorkload.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Version.hpp"
#include "sim_io/ground/GroundWriters.hpp"

namespace slipnav::app {

namespace {
constexpr std::int64_t kTickNs = 10000000;  // 100 Hz master tick
}

int run_reference_topology(const std::string& out_dir, double duration_s) {
  if (!make_dirs(out_dir)) {
    std::fprintf(stderr, "slipnav: cannot create %s: %s\n", out_dir.c_str(), std::strerror(errno));
    return 1;
  }
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ReferenceWorkload workload(20000);
  HealthMonitor health;
  if (!ok(topology.add(workload)) || !ok(topology.add(health)) || !ok(health.watch(workload, 500000000))) {
    std::fprintf(stderr, "slipnav: topology wiring failed\n");
    return 1;
  }
  const Status init = topology.init_all(1 << 20);
  if (!ok(init)) {
    std::fprintf(stderr, "slipnav: init failed in %s: %s\n",
                 topology.failed_component() ? topology.failed_component()->name() : "?", to_string(init));
    return 1;
  }
  RateGroup fast("100Hz", 1);
  RateGroup slow("1Hz", 100, 50);
  // 5000 samples per run at 200 ns each = 1 ms per 100 Hz cycle on the simulated clock.
  if (!ok(fast.add(workload, 5000000, 5000, 200)) || !ok(slow.add(health, 1000000))) return 1;
  Scheduler scheduler(clock, kTickNs);
  scheduler.set_event_log(&events);
  if (!ok(scheduler.add_group(fast)) || !ok(scheduler.add_group(slow))) return 1;

  ground::TelemetryCsv csv;
  if (!csv.open(out_dir + "/telemetry.csv", telemetry)) {
    std::fprintf(stderr, "slipnav: cannot write %s/telemetry.csv\n", out_dir.c_str());
    return 1;
  }
  std::FILE* log = std::fopen((out_dir + "/events.log").c_str(), "w");
  if (log == nullptr) return 1;

  const std::int64_t end_ns = static_cast<std::int64_t>(duration_s * 1e9);
  scheduler.start(0);
  // Flight loop: the flight thread is armed between ground-side snapshots; the ground writers run
  // disarmed, as they would on a separate (ground/downlink) thread.
  while (scheduler.next_tick_ns() <= end_ns) {
    heap::arm_this_thread();
    for (int i = 0; i < 100 && scheduler.next_tick_ns() <= end_ns; ++i) scheduler.run_next_tick();
    heap::disarm_this_thread();
    csv.snapshot(telemetry, clock.now_ns());
    ground::drain_events(events, topology, log);
  }
  csv.close();
  std::fclose(log);

  ground::JsonObject summary;
  summary.add("version", build_version())
      .add("cycles", scheduler.ticks())
      .add("deadline_overruns", scheduler.deadline_overruns())
      .add("heap_allocations_after_init", heap::armed_allocations_total())
      .add("heap_counting_active", heap::counting_works())
      .add("static_memory_bytes", static_cast<std::uint64_t>(topology.static_memory_bytes()))
      .add("reference_passes", workload.passes())
      .add("reference_checksum", workload.last_checksum())
      .add("simulated_seconds", static_cast<double>(clock.now_ns()) * 1e-9);
  if (!summary.write(out_dir + "/summary.json")) return 1;
  std::printf("slipnav: %llu cycles, %llu overruns, %llu heap allocations after init -> %s/summary.json\n",
              static_cast<unsigned long long>(scheduler.ticks()),
              static_cast<unsigned long long>(scheduler.deadline_overruns()),
              static_cast<unsigned long long>(heap::armed_allocations_total()), out_dir.c_str());
  return heap::armed_allocations_total() == 0 ? 0 : 1;
}

Job declare_replay_reference(CLI::App& cmd) {
  struct Options {
    std::string out = "out/reference";
    double duration_s = 10.0;
  };
  auto o = std::make_shared<Options>();
  cmd.add_option("--out", o->out, "output directory (summary.json, telemetry.csv, events.log)");
  cmd.add_option("--duration-s", o->duration_s, "simulated seconds to run")->check(CLI::Range(0.0, 86400.0));
  return [o] { return run_reference_topology(o->out, o->duration_s); };
}


}  // namespace slipnav::app
