// Instruction-count probe for the deterministic timing tests. Runs the reference topology on the
// simulated clock, warms up, then brackets exactly one scheduler cycle (or one component step)
// with callgrind client requests. Under `valgrind --tool=callgrind --instr-atstart=no` only that
// bracket is counted, so the count is repeatable run to run.
//   timing_probe cycle     one 100 Hz scheduler tick of ReferenceWorkload (1000 samples)
//   timing_probe idle      one tick with no group due (scheduler overhead)
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>

#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/reference/ReferenceWorkload.hpp"

int main(int argc, char** argv) {
  using namespace slipnav;
  const bool idle = argc > 1 && std::strcmp(argv[1], "idle") == 0;
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ReferenceWorkload workload(8192);
  if (!ok(topology.add(workload)) || !ok(topology.init_all(1 << 16))) return 1;
  RateGroup group("probe", idle ? 1000 : 1, idle ? 999 : 0);
  if (!ok(group.add(workload, 5000000, 1000, 100))) return 1;
  Scheduler scheduler(clock, 10000000);
  if (!ok(scheduler.add_group(group))) return 1;
  scheduler.start(0);
  for (int i = 0; i < 20; ++i) scheduler.run_next_tick();  // warm up: caches, lazy binding
  CALLGRIND_ZERO_STATS;
  CALLGRIND_START_INSTRUMENTATION;
  scheduler.run_next_tick();
  CALLGRIND_STOP_INSTRUMENTATION;
  CALLGRIND_DUMP_STATS_AT("one-cycle");
  std::printf("ticks=%llu passes=%llu position=%u\n", static_cast<unsigned long long>(scheduler.ticks()),
              static_cast<unsigned long long>(workload.passes()), workload.position());
  return 0;
}
