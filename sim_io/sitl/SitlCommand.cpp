// `slipnav sitl --scenario NAME --seed N --out DIR --models DIR [--goal X,Y] [--duration-s T]
//  [--planner geometric|slip|oracle] [--pose-source stream|vo] [--learn] [--save-models DIR]`
// (`slipnav sitl --help` lists every option with its default).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "sim_io/app/Commands.hpp"
#include "sim_io/sim/Terrain.hpp"
#include "sim_io/sitl/Sitl.hpp"

namespace slipnav::app {

namespace {
bool parse_xy(const std::string& s, double& x, double& y) {
  const std::size_t comma = s.find(',');
  if (comma == std::string::npos) return false;
  char* end = nullptr;
  const std::string a = s.substr(0, comma), b = s.substr(comma + 1);
  x = std::strtod(a.c_str(), &end);
  if (a.empty() || *end != '\0') return false;
  y = std::strtod(b.c_str(), &end);
  return !b.empty() && *end == '\0';
}
}  // namespace

Job declare_sitl(CLI::App& cmd) {
  struct Options {
    sitl::SitlOptions sitl;
    std::string goal;
    bool no_images = false;
    bool no_answer_flat = false;
  };
  auto o = std::make_shared<Options>();
  sitl::SitlOptions& c = o->sitl;
  cmd.add_option("--scenario", c.scenario, "terrain (with its start and goal)")->check(one_of(sim::scenario_list()));
  cmd.add_option("--seed", c.seed, "scenario seed (terrain, noise)");
  cmd.add_option("--out", c.out_dir, "output: recorded stream + events.log, summary.json, path.png")->required();
  cmd.add_option("--models", c.models_dir, "terrain.model (required) and slip.model (optional)")->required();
  cmd.add_option("--goal", o->goal, "goal X,Y in metres (default: the scenario's goal)");
  cmd.add_option("--duration-s", c.duration_s, "rover time limit (0: 2x the straight-line time + 60 s)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd.add_option("--planner", c.planner, "geometric, slip (learned models) or oracle (the simulator's curves)")
      ->check(one_of({"geometric", "slip", "oracle"}));
  cmd.add_option("--pose-source", c.pose_source, "rover pose: stream (the true pose) or vo (the rover's own stereo VO from its start pose)")->check(one_of({"stream", "vo"}));
  cmd.add_flag("--learn", c.learn, "learn slip online while driving (else the models are frozen)");
  cmd.add_flag("--planner-memory", c.planner_memory,
               "the planner remembers the cost to go found where it has been (LRTA*; docs/planning.md)");
  cmd.add_flag("--no-answer-flat", o->no_answer_flat,
               "price a move the slip model has no answer for by the rule before (2.0 and the uphill bound) "
               "instead of its nearest answer (docs/planning.md)");
  cmd.add_flag("--unlearned-worst-class", c.no_answer_unlearned_worst,
               "price a move over a terrain class the slip model never learned by the worst answer of any "
               "learned class there (capped at the lethal slip's cost) instead of 2.0 (docs/planning.md)");
  cmd.add_option("--unlearned-floor", c.unlearned_floor_cost,
                 "with --unlearned-worst-class: that price is at least this (2: it only raises the flat 2.0)")
      ->check(CLI::Range(0.0, 3.0));
  cmd.add_option("--slip-check-pct", c.slip_check_pct,
                 "slip check limit (slip X % over 0.6 m commanded: stop, mark, back out, replan; 0: off; "
                 "default: the flight's 40 with --planner slip or oracle, off with geometric)")
      ->check(CLI::Range(0.0, 100.0));
  cmd.add_option("--save-models", c.save_models_dir, "write the learned slip.model here at the end (with --learn)");
  cmd.add_option("--camera-hz", c.camera_hz, "stereo pairs per second")->check(CLI::Range(0.2, 10.0));
  cmd.add_flag("--no-images", o->no_images, "fly the stereo pairs but do not store them in the stream");
  return [o, &cmd] {
    sitl::SitlOptions cfg = o->sitl;
    cfg.write_images = !o->no_images;
    cfg.no_answer_nearest = !o->no_answer_flat;
    if (!o->goal.empty()) {
      if (!parse_xy(o->goal, cfg.goal_x_m, cfg.goal_y_m)) return refuse_usage(cmd, "--goal wants X,Y (metres)");
      cfg.has_goal = true;
    }
    sitl::SitlSummary s;
    std::string err;
    const int rc = sitl::run_sitl(cfg, &s, &err);
    if (rc == 2) return refuse_usage(cmd, err);
    if (rc != 0) {
      std::fprintf(stderr, "slipnav: sitl: %s\n", err.c_str());
      return kExitFailed;
    }
    std::printf("slipnav sitl: %s seed %llu, %s planner: %s after %.1f s, %.1f m driven, mean slip X %.1f%% (max %.1f%%), "
                "%llu replans, %llu deadline overruns, %llu heap allocations after init -> %s\n",
                cfg.scenario.c_str(), static_cast<unsigned long long>(cfg.seed), cfg.planner.c_str(),
                s.end_reason.c_str(), s.time_s, s.distance_m, s.mean_slip_x_pct, s.max_slip_x_pct,
                static_cast<unsigned long long>(s.replans), static_cast<unsigned long long>(s.deadline_overruns),
                static_cast<unsigned long long>(s.heap_allocations_after_init), cfg.out_dir.c_str());
    return s.heap_allocations_after_init == 0 ? kExitOk : kExitFailed;
  };
}

}  // namespace slipnav::app
