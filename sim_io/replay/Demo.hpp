#pragma once
// `slipnav demo`'s parts (sim_io/replay/ReplayCommands.cpp), shared with its --no-labels variant
// (sim_io/auto_learn/DemoCommand.cpp, which declares the command).
#include <functional>
#include <string>
#include <vector>

#include "components/flight/VoStage.hpp"
#include "sim_io/replay/Replay.hpp"
#include "sim_io/sitl/Sitl.hpp"

namespace slipnav::app {

// One learning chain: models learned online by replaying the training streams (terrain.model in
// `models` already), then the held-out stream replayed with them frozen into held_out_dir.
struct DemoChain {
  PoseSourceMode pose_source;
  std::string models, held_out_dir, suffix;
};
bool run_demo_chain(const DemoChain& chain, const std::vector<std::string>& train, const std::string& held_out_stream,
                    const std::string& out, bool figures, const std::function<double()>& elapsed,
                    replay::ReplaySummary& held_out);

// The labelled demo (`make demo`): 0 on success.
// closed_loop_s: the closed-loop drives' rover-time limit (0: the scenario's default).
int run_demo(const std::string& out, double duration, const std::string& scenario, const std::string& terrain_kind,
             double closed_loop_s = 0);
// The demo's seeds: traverses 11 and 12 train, 13 is held out.
constexpr unsigned kDemoSeeds[3] = {11, 12, 13};

// The demo's closed loop (sim_io/replay/DemoClosedLoop.cpp): `slipnav sitl` on sandy-slope seed
// kDemoClosedLoopSeed (the demo learned on seed 1 only) with the geometric planner, the slip-aware
// one and the oracle (slip-aware with the simulator's curves), side by side, into
// OUT/closed-loop-geometric/, OUT/closed-loop-slip/, OUT/closed-loop-oracle/.
constexpr int kDemoClosedLoopDrives = 3;
constexpr unsigned kDemoClosedLoopSeed = 2;
struct DemoClosedLoop {
  std::string planner, dir;
  sitl::SitlSummary summary;
};
// duration_s: each drive's rover-time limit (0: the scenario's default). False on a failed drive or
// heap allocations after init.
bool run_demo_closed_loop(const std::string& out, const std::string& models, double duration_s,
                          const std::function<double()>& elapsed, DemoClosedLoop results[kDemoClosedLoopDrives]);

}  // namespace slipnav::app
