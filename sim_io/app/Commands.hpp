#pragma once
// The slipnav program's subcommands. Each is `int run_<name>(int argc, char** argv)` with argv[0]
// the subcommand name; it returns the process exit status (0 ok, 1 failure, 2 usage).
namespace slipnav::app {

int run_demo(int argc, char** argv);             // sim_io/replay: simulate, train, replay held-out
int run_replay(int argc, char** argv);
int run_plan_eval(int argc, char** argv);        // sim_io/planning           // sim_io/replay
int run_train_sim_terrain(int argc, char** argv);  // sim_io/replay
int run_replay_reference(int argc, char** argv);
int run_simulate(int argc, char** argv);  // sim_io/sim: terrain simulator writing a recorded stream
int run_lwpr_eval(int argc, char** argv);  // sim_io/slip_tools/LwprEval.cpp
int run_slip_curves(int argc, char** argv);  // sim_io/slip_tools/SlipCurves.cpp
int run_stereo_eval(int argc, char** argv);  // sim_io/stereo_tools
int run_calibrate_stereo(int argc, char** argv);  // sim_io/stereo_tools
int run_train_terrain(int argc, char** argv);  // sim_io/terrain_tools
int run_eval_terrain(int argc, char** argv);   // sim_io/terrain_tools
int run_run(int argc, char** argv);            // sim_io/run: onboard run mode

}  // namespace slipnav::app
