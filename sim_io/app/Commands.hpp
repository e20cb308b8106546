#pragma once
// The slipnav program's subcommands: each declares its options and returns its job (see
// sim_io/app/Cli.hpp for how to add one), and is listed once in kCommands (sim_io/app/main.cpp).
#include "sim_io/app/Cli.hpp"

namespace slipnav::app {

Job declare_demo(CLI::App& cmd);               // sim_io/auto_learn/DemoCommand.cpp (run_demo: sim_io/replay)
Job declare_replay(CLI::App& cmd);             // sim_io/replay
Job declare_plan_eval(CLI::App& cmd);          // sim_io/planning
Job declare_train_sim_terrain(CLI::App& cmd);  // sim_io/replay
Job declare_replay_reference(CLI::App& cmd);   // sim_io/app/ReferenceRun.cpp
Job declare_simulate(CLI::App& cmd);           // sim_io/sim: terrain simulator writing a recorded stream
Job declare_lwpr_eval(CLI::App& cmd);          // sim_io/slip_tools/LwprEval.cpp
Job declare_slip_curves(CLI::App& cmd);        // sim_io/slip_tools/SlipCurves.cpp
Job declare_stereo_eval(CLI::App& cmd);        // sim_io/stereo_tools
Job declare_calibrate_stereo(CLI::App& cmd);   // sim_io/stereo_tools
Job declare_train_terrain(CLI::App& cmd);      // sim_io/terrain_tools
Job declare_eval_terrain(CLI::App& cmd);       // sim_io/terrain_tools
Job declare_run(CLI::App& cmd);                // sim_io/run: onboard run mode
Job declare_vo_eval(CLI::App& cmd);            // sim_io/vo_tools
Job declare_learn_auto(CLI::App& cmd);         // sim_io/auto_learn: terrain from automatic supervision
Job declare_sitl(CLI::App& cmd);               // sim_io/sitl: closed loop, flight software driving the simulator

}  // namespace slipnav::app
