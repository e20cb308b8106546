#pragma once
// The onboard run mode (`slipnav run --config rover.yaml`): one flight thread runs the scheduler on
// the MonotonicClock until SIGINT/SIGTERM (or record.duration_s), then drains and flushes.
//
// Sequence of run_onboard():
//   1. (the caller has loaded and validated the RoverConfig: a bad file never gets here)
//   2. install the SIGINT/SIGTERM handlers (platform/os/StopSignal.hpp)
//   3. create the run's record directory <record.out_dir>/<run_name>/ (refused naming the key)
//   4. the FlightProgram (made by the factory on this run's clock) builds and initialises its
//      topology: components, init arena (config.arena_bytes), rate groups, devices (CAN socket,
//      camera thread) — all allocation happens here. A failure message is printed and nothing runs.
//   5. the program's start() hook (e.g. start the camera thread)
//   6. apply_realtime(): SCHED_FIFO at realtime.fifo_priority, mlockall, CPU affinity, each
//      applied when permitted (otherwise a warning and normal scheduling)
//   7. the loop: arm the counting allocator on this thread; program.before_tick(), run_next_tick() (clock_nanosleep to the
//      absolute tick deadline); every record.telemetry_period_s the ground writer (telemetry.csv
//      snapshot, events.log drain, fflush) runs disarmed in the tick's slack, and the program's
//      on_period() hook runs (e.g. to flush a recorder)
//   8. stop: the loop finishes the tick in progress; program.on_stop() drains its queues (frames
//      already received are processed and recorded: nothing received is dropped); final telemetry
//      snapshot, events drained, files flushed and closed, summary.json written.
//
// Programs: a FlightProgram made by a FlightProgramFactory (kPrograms in sim_io/run/RunCommand.cpp):
// "flight" (the default: FlightSystem, components/flight, with SocketCAN and a camera source —
// FlightProgram.cpp) and "reference" (the framework's reference workload + health, for measuring
// the loop itself). The program owns its topology, scheduler, event log and telemetry table and
// exposes them; run_onboard owns the clock and the loop.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "components/framework/Events.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Telemetry.hpp"
#include "components/framework/Topology.hpp"
#include "platform/os/Clock.hpp"
#include "sim_io/config/RoverConfig.hpp"
#include "sim_io/ground/GroundWriters.hpp"

namespace slipnav::run {

struct OnboardContext {
  const config::RoverConfig& config;
  Clock& clock;             // MonotonicClock onboard (a SimClock with --sim-clock and in tests)
  std::string record_dir;   // this run's record directory ("" when record.enabled is false)
};

class FlightProgram {
 public:
  virtual ~FlightProgram() = default;
  virtual const char* name() const = 0;
  // Builds and initialises the topology (Topology::init_all with ctx.config.arena_bytes), fills the
  // scheduler's rate groups, opens devices. Runs before the loop; may allocate. On failure, says
  // why in `why`; a `why` that starts with "key '<dotted key>'" blames the configuration and makes
  // the run exit 2 (refused), anything else exits 1 (failure).
  virtual bool init(const OnboardContext& ctx, std::string& why) = 0;
  virtual Topology& topology() = 0;
  virtual Scheduler& scheduler() = 0;
  virtual EventLog& events() = 0;
  virtual TelemetryTable& telemetry() = 0;
  // After init, before the loop (disarmed): e.g. start the camera / I/O threads.
  virtual bool start(const OnboardContext& ctx, std::string& why) {
    (void)ctx;
    (void)why;
    return true;
  }
  // On the flight thread before every master tick, armed (no heap): hand over what the I/O threads
  // produced since the last tick (e.g. stereo pairs from the camera thread) and collect outputs.
  virtual void before_tick(const OnboardContext& ctx) { (void)ctx; }
  // Every record.telemetry_period_s on the flight thread, disarmed (ground-side work allowed:
  // flushing a stream recorder, a telemetry downlink).
  virtual void on_period(const OnboardContext& ctx) { (void)ctx; }
  // After the loop stopped (disarmed): stop the I/O threads, hand every frame already received to
  // the topology (running more ticks with scheduler().run_next_tick() if needed, so nothing
  // received is dropped), flush and close recorders.
  virtual void on_stop(const OnboardContext& ctx) { (void)ctx; }
  // Extra fields for summary.json.
  virtual void summarize(ground::JsonObject& summary) const { (void)summary; }
};

// Made once per run, on the run's clock (the program's components keep a reference to it).
using FlightProgramFactory = std::unique_ptr<FlightProgram> (*)(const config::RoverConfig& config, Clock& clock);

struct RunOptions {
  bool use_sim_clock = false;   // tests: run on a SimClock (ticks do not wait) instead of monotonic
  bool apply_realtime = true;   // tests may skip SCHED_FIFO / mlockall
  std::FILE* log = stderr;      // progress lines
};

struct RunResult {
  int exit_code = 0;            // 0 clean stop, 1 failure, 2 the program refused the configuration
  std::uint64_t ticks = 0;
  std::uint64_t deadline_overruns = 0;
  std::uint64_t heap_allocations_after_init = 0;
  int stop_signal = 0;          // SIGINT/SIGTERM, or 0 when duration_s ended the run
  std::string record_dir;
};

// Runs the program until stopped. Prints one line per phase to options.log.
RunResult run_onboard_ex(const config::RoverConfig& config, FlightProgramFactory factory, const RunOptions& options);
inline int run_onboard(const config::RoverConfig& config, FlightProgramFactory factory,
                       const RunOptions& options = RunOptions{}) {
  return run_onboard_ex(config, factory, options).exit_code;
}

// The framework's reference topology (ReferenceWorkload at 100 Hz, watched by health).
std::unique_ptr<FlightProgram> make_reference_program(const config::RoverConfig& config, Clock& clock);
// The flight topology (FlightSystem) on SocketCAN with the configured camera source, recording the
// run in the stream format (FlightProgram.cpp).
std::unique_ptr<FlightProgram> make_flight_program(const config::RoverConfig& config, Clock& clock);

}  // namespace slipnav::run
