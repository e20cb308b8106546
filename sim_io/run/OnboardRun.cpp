#include "sim_io/run/OnboardRun.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "components/framework/Health.hpp"
#include "components/reference/ReferenceWorkload.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/os/Realtime.hpp"
#include "platform/os/StopSignal.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Version.hpp"

namespace slipnav::run {

namespace {

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case 0: return "duration";
    default: return "signal";
  }
}

// The framework's reference topology: ReferenceWorkload every tick, HealthMonitor at 1 Hz.
class ReferenceProgram final : public FlightProgram {
 public:
  explicit ReferenceProgram(Clock& clock) : clock_(clock) {}
  const char* name() const override { return "reference"; }
  Topology& topology() override { return topology_; }
  Scheduler& scheduler() override { return *scheduler_; }
  EventLog& events() override { return events_; }
  TelemetryTable& telemetry() override { return telemetry_; }

  bool init(const OnboardContext& ctx, std::string& why) override {
    const auto hz = static_cast<std::uint32_t>(ctx.config.tick_hz);
    const std::int64_t tick_ns = 1000000000LL / ctx.config.tick_hz;
    scheduler_ = std::make_unique<Scheduler>(clock_, tick_ns);
    scheduler_->set_event_log(&events_);
    slow_ = std::make_unique<RateGroup>("1Hz", hz, hz / 2);
    const auto silence_ns = static_cast<std::int64_t>(ctx.config.health_max_silence_s * 1e9);
    if (!ok(topology_.add(workload_)) || !ok(topology_.add(health_)) || !ok(health_.watch(workload_, silence_ns))) {
      why = "reference topology wiring failed";
      return false;
    }
    const Status init = topology_.init_all(static_cast<std::size_t>(ctx.config.arena_bytes));
    if (!ok(init)) {
      const Component* failed = topology_.failed_component();
      why = std::string("init failed in ") + (failed != nullptr ? failed->name() : "?") + ": " + to_string(init) +
            " (key 'arena_bytes' is " + std::to_string(ctx.config.arena_bytes) + ")";
      return false;
    }
    // 5000 samples per run (a 20000-sample buffer: one pass every 4 ticks); budget half a tick.
    if (!ok(fast_.add(workload_, tick_ns / 2, 5000, 200)) || !ok(slow_->add(health_, tick_ns / 2)) ||
        !ok(scheduler_->add_group(fast_)) || !ok(scheduler_->add_group(*slow_))) {
      why = "reference rate group wiring failed";
      return false;
    }
    return true;
  }
  void summarize(ground::JsonObject& summary) const override {
    summary.add("reference_passes", workload_.passes())
        .add("reference_checksum", workload_.last_checksum())
        .add("stale_components", static_cast<std::uint64_t>(health_.stale_count()));
  }

 private:
  Clock& clock_;
  EventLog events_;
  TelemetryTable telemetry_;
  Topology topology_{clock_, events_, telemetry_};
  std::unique_ptr<Scheduler> scheduler_;
  ReferenceWorkload workload_{20000};
  HealthMonitor health_;
  RateGroup fast_{"100Hz", 1};
  std::unique_ptr<RateGroup> slow_;
};

}  // namespace

std::unique_ptr<FlightProgram> make_reference_program(const config::RoverConfig& config, Clock& clock) {
  (void)config;
  return std::make_unique<ReferenceProgram>(clock);
}

RunResult run_onboard_ex(const config::RoverConfig& cfg, FlightProgramFactory factory, const RunOptions& options) {
  RunResult result;
  result.exit_code = 1;
  std::FILE* log = options.log != nullptr ? options.log : stderr;
  auto say = [&](const char* what, const std::string& detail) {
    std::fprintf(log, "slipnav run: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
    std::fflush(log);
  };

  // 2. Signals first, so that a SIGTERM during the (possibly long) init still stops cleanly.
  if (!install_stop_handlers()) {
    say("cannot install SIGINT/SIGTERM handlers", std::strerror(errno));
    return result;
  }

  // 3. The record directory.
  std::string record_dir;
  if (cfg.record.enabled) {
    std::string run_name = cfg.record.run_name;
    if (run_name.empty()) {
      run_name = "run-" + std::to_string(MonotonicClock().now_ns() / 1000000000LL);
    }
    record_dir = cfg.record.out_dir + "/" + run_name;
    if (!app::make_dirs(record_dir)) {
      say("refused: key 'record.out_dir'", "cannot create " + record_dir + " (" + std::strerror(errno) + ")");
      return result;
    }
  }
  result.record_dir = record_dir;

  // 4. The program builds and initialises its topology on this run's clock.
  if (factory == nullptr) {
    say("no flight program", "");
    return result;
  }
  SimClock sim_clock(0);
  MonotonicClock monotonic;
  Clock& clock = options.use_sim_clock ? static_cast<Clock&>(sim_clock) : static_cast<Clock&>(monotonic);
  std::unique_ptr<FlightProgram> program = factory(cfg, clock);
  if (!program) {
    say("the flight program factory returned nothing", "");
    return result;
  }
  const OnboardContext ctx{cfg, clock, record_dir};
  std::string why;
  if (!program->init(ctx, why)) {
    say("the flight program could not be initialised", why);
    // A refusal that names a configuration key is the configuration's fault: exit 2 like a
    // refused file (systemd does not restart it: RestartPreventExitStatus=2).
    if (why.rfind("key '", 0) == 0) result.exit_code = 2;
    return result;
  }
  Topology& topology = program->topology();
  Scheduler& scheduler = program->scheduler();
  EventLog& events = program->events();
  TelemetryTable& telemetry = program->telemetry();

  // Ground writers (opened before the loop; they run disarmed).
  ground::TelemetryCsv csv;
  std::FILE* events_log = nullptr;
  if (!record_dir.empty()) {
    if (!csv.open(record_dir + "/telemetry.csv", telemetry)) {
      say("cannot write", record_dir + "/telemetry.csv");
      return result;
    }
    events_log = std::fopen((record_dir + "/events.log").c_str(), "w");
    if (events_log == nullptr) {
      say("cannot write", record_dir + "/events.log");
      return result;
    }
  }
  // 5. Start the program's I/O.
  if (!program->start(ctx, why)) {
    say("the flight program could not start", why);
    if (events_log != nullptr) std::fclose(events_log);
    return result;
  }

  // 6. Real-time setup (after init: mlockall locks what init allocated, and MCL_FUTURE the rest).
  RealtimeResult rt;
  if (options.apply_realtime) {
    RealtimeRequest request;
    request.fifo_priority = cfg.realtime.fifo_priority;
    request.lock_memory = cfg.realtime.lock_memory;
    request.cpu = cfg.realtime.cpu;
    rt = apply_realtime(request);
  }
  say("running", std::string(program->name()) + " topology, " + std::to_string(topology.component_count()) +
                     " components, " + std::to_string(topology.static_memory_bytes()) + " bytes static, " +
                     std::to_string(1000000000LL / scheduler.tick_period_ns()) + " Hz" +
                     (rt.fifo_applied ? ", SCHED_FIFO" : "") + (rt.memory_locked ? ", memory locked" : "") +
                     (rt.affinity_applied ? ", pinned" : "") + (options.use_sim_clock ? ", simulated clock" : "") +
                     (record_dir.empty() ? "" : ", recording to " + record_dir));

  // 7. The loop.
  const double ticks_per_period = cfg.record.telemetry_period_s * 1e9 / static_cast<double>(scheduler.tick_period_ns());
  const auto period_ticks = static_cast<std::uint64_t>(std::max(1.0, std::round(ticks_per_period)));
  const bool bounded = cfg.duration_s > 0.0;
  scheduler.start(clock.now_ns() + scheduler.tick_period_ns());
  const std::int64_t end_ns = scheduler.next_tick_ns() + static_cast<std::int64_t>(cfg.duration_s * 1e9);
  heap::arm_this_thread();
  while (!stop_requested() && (!bounded || scheduler.next_tick_ns() <= end_ns)) {
    program->before_tick(ctx);
    scheduler.run_next_tick();
    if (scheduler.ticks() % period_ticks == 0) {
      heap::disarm_this_thread();
      program->on_period(ctx);
      if (!record_dir.empty()) {
        csv.snapshot(telemetry, clock.now_ns());
        (void)ground::drain_events(events, topology, events_log);
        std::fflush(events_log);
      }
      heap::arm_this_thread();
    }
  }
  heap::disarm_this_thread();
  result.stop_signal = stop_signal();

  // 8. Drain and flush.
  program->on_stop(ctx);
  if (!record_dir.empty()) {
    csv.snapshot(telemetry, clock.now_ns());
    (void)ground::drain_events(events, topology, events_log);
    csv.close();
    std::fclose(events_log);
  }
  result.ticks = scheduler.ticks();
  result.deadline_overruns = scheduler.deadline_overruns();
  result.heap_allocations_after_init = heap::armed_allocations_total();

  ground::JsonObject summary;
  summary.add("version", app::build_version())
      .add("program", program->name())
      .add("stop_reason", signal_name(result.stop_signal))
      .add("cycles", result.ticks)
      .add("deadline_overruns", result.deadline_overruns)
      .add("max_tick_ns", scheduler.max_tick_ns())
      .add("heap_allocations_after_init", result.heap_allocations_after_init)
      .add("heap_counting_active", heap::counting_works())
      .add("static_memory_bytes", static_cast<std::uint64_t>(topology.static_memory_bytes()))
      .add("events_emitted", events.emitted())
      .add("events_overwritten", events.overwritten())
      .add("sched_fifo", rt.fifo_applied)
      .add("memory_locked", rt.memory_locked)
      .add("cpu_pinned", rt.affinity_applied)
      .add("simulated_clock", options.use_sim_clock)
      .add("config", cfg.source_path);
  ground::add_component_memory(summary, topology);  // static memory, for docs/resources.md
  ground::add_schedule_stats(summary, scheduler);
  program->summarize(summary);
  if (!record_dir.empty() && !summary.write(record_dir + "/summary.json")) {
    say("cannot write", record_dir + "/summary.json");
    return result;
  }
  say("stopped", std::string("by ") + signal_name(result.stop_signal) + " after " + std::to_string(result.ticks) +
                     " cycles, " + std::to_string(result.deadline_overruns) + " overruns, " +
                     std::to_string(result.heap_allocations_after_init) + " heap allocations after init");
  restore_default_handlers();
  result.exit_code = result.heap_allocations_after_init == 0 ? 0 : 1;
  return result;
}

}  // namespace slipnav::run
