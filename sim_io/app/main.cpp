// slipnav: command-line entry point. Dispatches to the subcommands listed in kCommands.
#include <cstdio>
#include <cstring>

#include "sim_io/app/Commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* help;
};

constexpr Command kCommands[] = {
    {"demo", slipnav::app::run_demo, "the main job on its built-in default; writes out/demo/"},
    {"replay", slipnav::app::run_replay, "run the flight topology over a recorded stream; summary, CSV, figures"},
    {"plan-eval", slipnav::app::run_plan_eval,
     "slip-aware vs geometric planning on a sandy-slope scenario, scored in the simulator's truth"},
    {"train-sim-terrain", slipnav::app::run_train_sim_terrain,
     "train the terrain classifier from simulated streams (images + truth)"},
    {"simulate", slipnav::app::run_simulate, "simulate a terrain traverse and write a recorded stream"},
    {"replay-reference", slipnav::app::run_replay_reference,
     "run the reference topology on the simulated clock (framework check)"},
    {"run", slipnav::app::run_run,
     "onboard run mode: --config rover.yaml [--check]; runs until SIGINT/SIGTERM (docs/deploy.md)"},
    {"lwpr-eval", slipnav::app::run_lwpr_eval,
     "train/test our LWPR on CSV data (or --cross); writes DIR/metrics.json"},
    {"slip-curves", slipnav::app::run_slip_curves,
     "learned slip-vs-slope curves per terrain vs truth (LWPR, MLP); PNG + metrics.json"},
    {"stereo-eval", slipnav::app::run_stereo_eval,
     "our stereo matcher vs OpenCV SGBM/BM on a pair with ground truth; writes DIR/metrics.json"},
    {"calibrate-stereo", slipnav::app::run_calibrate_stereo,
     "chessboard stereo calibration (OpenCV) to calibration.yaml, with the reprojection error"},
    {"train-terrain", slipnav::app::run_train_terrain,
     "train the texton terrain classifier (folders|masks layout); writes a model file"},
    {"eval-terrain", slipnav::app::run_eval_terrain,
     "score a terrain model on a data set; writes DIR/metrics.json and DIR/confusion.png"},
};

void usage() {
  std::fprintf(stderr, "usage: slipnav <command> [options]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(stderr, "  %-18s %s\n", c.name, c.help);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "slipnav: unknown command '%s'\n", argv[1]);
  usage();
  return 2;
}
