#pragma once
// `slipnav demo`'s parts (sim_io/replay/ReplayCommands.cpp), shared with its --no-labels variant
// (sim_io/auto_learn/DemoCommand.cpp, which declares the command).
#include <functional>
#include <string>
#include <vector>

#include "components/flight/VoStage.hpp"
#include "sim_io/replay/Replay.hpp"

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
int run_demo(const std::string& out, double duration, const std::string& scenario, const std::string& terrain_kind);
// The demo's seeds: traverses 11 and 12 train, 13 is held out.
constexpr unsigned kDemoSeeds[3] = {11, 12, 13};

}  // namespace slipnav::app
