// `make demo`'s closed-loop part: the flight software's own planner, path follower and CAN drive
// commands drive the simulated rover (`slipnav sitl`) on a sandy-slope seed the demo never learned
// on, with the models the demo learned itself (models-after-slope): the geometric planner, the
// slip-aware one, and the slip-aware one asking the simulator's own curves instead of the learned
// model (the oracle: the bound, as in docs/planning.md). Unlike plan-eval (true classes and slopes), the planner prices
// what the rover perceived: its own stereo elevation map and terrain classifier, its own slip model.
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "sim_io/replay/Demo.hpp"
#include "sim_io/sitl/Sitl.hpp"

namespace slipnav::app {

bool run_demo_closed_loop(const std::string& out, const std::string& models, double duration_s,
                          const std::function<double()>& elapsed, DemoClosedLoop results[kDemoClosedLoopDrives]) {
  const char* const planners[kDemoClosedLoopDrives] = {"geometric", "slip", "oracle"};
  sitl::SitlOptions opt[kDemoClosedLoopDrives];
  std::string err[kDemoClosedLoopDrives];
  int rc[kDemoClosedLoopDrives] = {1, 1, 1};
  for (int i = 0; i < kDemoClosedLoopDrives; ++i) {
    results[i].planner = planners[i];
    results[i].dir = out + "/closed-loop-" + planners[i];
    std::error_code ec;
    std::filesystem::remove_all(results[i].dir, ec);  // nothing of an earlier run survives
    if (ec) {
      std::fprintf(stderr, "slipnav: demo: cannot clear %s: %s\n", results[i].dir.c_str(), ec.message().c_str());
      return false;
    }
    sitl::SitlOptions& o = opt[i];
    o.scenario = "sandy-slope";
    o.seed = kDemoClosedLoopSeed;
    o.out_dir = results[i].dir;
    o.models_dir = models;
    o.planner = planners[i];
    o.duration_s = duration_s;  // 0: the scenario's default (2x the straight-line time + 60 s)
    // As the experiment of docs/planning.md: stereo at 1 Hz, pairs flown but not stored, the
    // stream's true pose (the planner's map, classes and slip are the rover's own).
    o.camera_hz = 1.0;
    o.write_images = false;
    std::printf("slipnav demo: [%.0f s] closed loop (sitl), %s planner on sandy-slope seed %u, models %s -> %s\n",
                elapsed(), planners[i], kDemoClosedLoopSeed, models.c_str(), o.out_dir.c_str());
  }
  std::fflush(stdout);
  // The drives are independent (each deterministic from its options, heap counted per thread).
  std::thread workers[kDemoClosedLoopDrives];
  for (int i = 0; i < kDemoClosedLoopDrives; ++i) {
    workers[i] = std::thread([&, i] { rc[i] = sitl::run_sitl(opt[i], &results[i].summary, &err[i]); });
  }
  for (std::thread& w : workers) w.join();
  bool ok = true;
  for (int i = 0; i < kDemoClosedLoopDrives; ++i) {
    if (rc[i] != 0) {
      std::fprintf(stderr, "slipnav: demo: closed loop (%s) failed: %s\n", planners[i], err[i].c_str());
      ok = false;
      continue;
    }
    const sitl::SitlSummary& s = results[i].summary;
    std::printf("  %s planner: %s after %.1f s, %.1f m driven, mean slip X %.1f%% (max %.1f%%), %llu replans, %llu "
                "deadline overruns, %llu heap allocations after init -> %s/summary.json, path.png\n",
                planners[i], s.end_reason.c_str(), s.time_s, s.distance_m, s.mean_slip_x_pct, s.max_slip_x_pct,
                static_cast<unsigned long long>(s.replans), static_cast<unsigned long long>(s.deadline_overruns),
                static_cast<unsigned long long>(s.heap_allocations_after_init), results[i].dir.c_str());
    ok = ok && s.heap_allocations_after_init == 0;
  }
  return ok;
}

}  // namespace slipnav::app
