// `slipnav run --config rover.yaml`: the onboard run mode (see sim_io/run/OnboardRun.hpp).
//   --config FILE     the configuration (default /etc/slipnav/rover.yaml)
//   --check           load and validate the configuration, print the verdict, exit (0 good, 2 bad)
//   --duration-s S    override duration_s (0 = until SIGINT/SIGTERM)
//   --out DIR         override record.out_dir
//   --run-name NAME   override record.run_name
//   --program NAME    the topology to fly (default: the first of kPrograms below)
//   --sim-clock       measurement runs (docs/resources.md): a simulated clock, ticks do not wait,
//                     no real-time setup; needs duration_s > 0
#include <cstdio>
#include <string>

#include "sim_io/app/CliArgs.hpp"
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
}  // namespace

int run_run(int argc, char** argv) {
  CliArgs args(argc, argv);
  const std::string path = args.get("--config", "/etc/slipnav/rover.yaml");
  const bool check_only = args.has("--check");
  const std::string duration = args.get("--duration-s", "");
  const std::string out = args.get("--out", "");
  const std::string run_name = args.get("--run-name", "");
  const double duration_s = args.get_double("--duration-s", 0.0);
  const std::string program = args.get("--program", kPrograms[0].name);
  if (!args.ok()) return 2;
  run::FlightProgramFactory factory = nullptr;
  for (const Program& p : kPrograms) {
    if (program == p.name) factory = p.factory;
  }
  if (factory == nullptr) {
    std::fprintf(stderr, "slipnav run: unknown --program '%s'\n", program.c_str());
    return 2;
  }

  config::RoverConfig cfg;
  config::ConfigError error;
  if (!config::load_rover_config(path, cfg, error)) {
    std::fprintf(stderr, "slipnav run: refusing to start: %s\n", error.message().c_str());
    return 2;
  }
  if (!duration.empty()) {
    if (duration_s < 0.0) {
      std::fprintf(stderr, "slipnav run: --duration-s must be >= 0\n");
      return 2;
    }
    cfg.duration_s = duration_s;
  }
  if (!out.empty()) cfg.record.out_dir = out;
  if (!run_name.empty()) cfg.record.run_name = run_name;
  if (!out.empty() || !run_name.empty()) {
    if (!config::validate_rover_config(cfg, error)) {
      std::fprintf(stderr, "slipnav run: refusing to start: %s\n", error.message().c_str());
      return 2;
    }
  }
  if (check_only) {
    std::printf("slipnav run: %s: configuration ok\n", path.c_str());
    return 0;
  }
  run::RunOptions options;
  if (args.has("--sim-clock")) {
    if (cfg.duration_s <= 0.0) {
      std::fprintf(stderr, "slipnav run: --sim-clock needs a duration (--duration-s)\n");
      return 2;
    }
    options.use_sim_clock = true;
    options.apply_realtime = false;
  }
  return run::run_onboard(cfg, factory, options);
}

}  // namespace slipnav::app
