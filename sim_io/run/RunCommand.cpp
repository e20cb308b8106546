// `slipnav run --config rover.yaml`: the onboard run mode (see sim_io/run/OnboardRun.hpp).
// Options: `slipnav run --help` (declared in declare_run below).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim_io/app/Commands.hpp"
#include "sim_io/config/RoverConfig.hpp"
#include "sim_io/run/OnboardRun.hpp"

namespace slipnav::app {

namespace {
// The flight programs `slipnav run --program NAME` can fly; the first is the default.
struct Program {
  const char* name;
  run::FlightProgramFactory factory;
};
constexpr Program kPrograms[] = {
    {"flight", run::make_flight_program},
    {"reference", run::make_reference_program},
};

struct RunCliOptions {
  std::string config = "/etc/slipnav/rover.yaml";
  bool check = false, sim_clock = false, stamp = false;
  double duration_s = 0.0;
  bool duration_given = false;
  std::string out, run_name, program = kPrograms[0].name;
};

int run_mode(const CLI::App& cmd, const RunCliOptions& o) {
  run::FlightProgramFactory factory = nullptr;
  for (const Program& p : kPrograms) {
    if (o.program == p.name) factory = p.factory;
  }
  if (factory == nullptr) return refuse_usage(cmd, "unknown --program '" + o.program + "'");

  config::RoverConfig cfg;
  config::ConfigError error;
  if (o.stamp) {
    if (!config::stamp_rover_config(o.config, error)) {
      std::fprintf(stderr, "slipnav run: not stamped: %s\n", error.message().c_str());
      return kExitUsage;
    }
    std::printf("slipnav run: %s: checksum line written\n", o.config.c_str());
  }
  if (!config::load_rover_config(o.config, cfg, error)) {
    std::fprintf(stderr, "slipnav run: refusing to start: %s\n", error.message().c_str());
    return kExitUsage;
  }
  if (o.duration_given) cfg.duration_s = o.duration_s;
  if (!o.out.empty()) cfg.record.out_dir = o.out;
  if (!o.run_name.empty()) cfg.record.run_name = o.run_name;
  if (!o.out.empty() || !o.run_name.empty()) {
    if (!config::validate_rover_config(cfg, error)) {
      std::fprintf(stderr, "slipnav run: refusing to start: %s\n", error.message().c_str());
      return kExitUsage;
    }
  }
  if (o.check || o.stamp) {
    std::printf("slipnav run: %s: configuration ok\n", o.config.c_str());
    const config::NavigationKeys& nav = cfg.navigation;
    if (nav.enabled) {
      char check[32] = "off";
      if (nav.slip_check_pct > 0.0) std::snprintf(check, sizeof check, "%.1f %%", nav.slip_check_pct);
      std::printf("slipnav run: navigation on: goal (%.3f, %.3f) m (world frame), max speed %.3f m/s, slip check %s\n",
                  nav.goal_x_m, nav.goal_y_m, nav.max_speed_mps, check);
    } else {
      std::printf("slipnav run: navigation off (the rover's drive controller commands the wheels)\n");
    }
    return kExitOk;
  }
  run::RunOptions options;
  if (o.sim_clock) {
    if (cfg.duration_s <= 0.0) return refuse_usage(cmd, "--sim-clock needs a duration (--duration-s)");
    options.use_sim_clock = true;
    options.apply_realtime = false;
  }
  return run::run_onboard(cfg, factory, options);
}

}  // namespace

Job declare_run(CLI::App& cmd) {
  auto o = std::make_shared<RunCliOptions>();
  std::vector<std::string> programs;
  for (const Program& p : kPrograms) programs.push_back(p.name);
  cmd.add_option("--config", o->config, "the rover configuration (docs/deploy.md)");
  cmd.add_flag("--check", o->check, "load and validate the configuration, print the verdict, exit (0 good, 2 bad)");
  cmd.add_flag("--stamp", o->stamp,
               "write the checksum line of the configuration (after editing it), then --check it");
  CLI::Option* duration = cmd.add_option("--duration-s", o->duration_s, "override duration_s (0: until SIGINT/SIGTERM)")
                              ->check(CLI::NonNegativeNumber);
  cmd.add_option("--out", o->out, "override record.out_dir");
  cmd.add_option("--run-name", o->run_name, "override record.run_name");
  cmd.add_option("--program", o->program, "the topology to fly")->check(one_of(programs));
  cmd.add_flag("--sim-clock", o->sim_clock,
               "measurement runs (docs/resources.md): simulated clock, ticks do not wait, no real-time setup; "
               "needs a duration");
  return [o, duration, &cmd] {
    RunCliOptions given = *o;
    given.duration_given = duration->count() > 0;
    return run_mode(cmd, given);
  };
}

}  // namespace slipnav::app
