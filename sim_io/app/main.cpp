// slipnav: command-line entry point. The subcommands are listed in kCommands; the parser, --help,
// --version, exit status and bash completion are common to all (sim_io/app/Cli.hpp).
#include "sim_io/app/Cli.hpp"
#include "sim_io/app/Commands.hpp"

namespace {

using namespace slipnav::app;

constexpr CommandSpec kCommands[] = {
    {"demo", declare_demo, "the main job on its built-in default; writes out/demo/"},
    {"replay", declare_replay, "run the flight topology over a recorded stream; summary, CSV, figures"},
    {"plan-eval", declare_plan_eval,
     "slip-aware vs geometric planning on a sandy-slope scenario, scored in the simulator's truth"},
    {"train-sim-terrain", declare_train_sim_terrain,
     "train the terrain classifier from simulated streams (images + truth)"},
    {"learn-auto", declare_learn_auto,
     "learn terrain from the rover's own slip (thesis ch. 3): MODELDIR for replay --models + metrics.json"},
    {"simulate", declare_simulate, "simulate a terrain traverse and write a recorded stream"},
    {"sitl", declare_sitl,
     "closed loop: the flight software (planner, follower, CAN drive commands) drives the simulated rover"},
    {"replay-reference", declare_replay_reference,
     "run the reference topology on the simulated clock (framework check)"},
    {"run", declare_run, "onboard run mode: --config rover.yaml [--check]; runs until SIGINT/SIGTERM (docs/deploy.md)"},
    {"lwpr-eval", declare_lwpr_eval, "train/test our LWPR on CSV data (or --cross); writes DIR/metrics.json"},
    {"slip-curves", declare_slip_curves,
     "learned slip-vs-slope curves per terrain vs truth (LWPR, MLP); PNG + metrics.json"},
    {"stereo-eval", declare_stereo_eval,
     "our stereo matcher vs OpenCV SGBM/BM on a pair with ground truth; writes DIR/metrics.json"},
    {"calibrate-stereo", declare_calibrate_stereo,
     "chessboard stereo calibration (OpenCV) to calibration.yaml, with the reprojection error"},
    {"train-terrain", declare_train_terrain,
     "train the texton terrain classifier (folders|masks layout); writes a model file"},
    {"vo-eval", declare_vo_eval,
     "our stereo visual odometry vs a stock-OpenCV reference (--kitti DIR | --stream DIR); metrics.json"},
    {"eval-terrain", declare_eval_terrain,
     "score a terrain model on a data set; writes DIR/metrics.json and DIR/confusion.png"},
};

}  // namespace

int main(int argc, char** argv) {
  ProgramSpec program;
  program.name = "slipnav";
  program.description = "slipnav: visual prediction of rover slip (flight software and its ground tools)";
  program.commands = kCommands;
  program.command_count = sizeof(kCommands) / sizeof(kCommands[0]);
  return run_program(program, argc, argv);
}
