// Subcommands: `slipnav replay`, `slipnav train-sim-terrain`, `slipnav demo`.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/planning/PlanEval.hpp"
#include "sim_io/replay/Demo.hpp"
#include "sim_io/replay/Replay.hpp"
#include "sim_io/replay/SimTerrainTraining.hpp"
#include "sim_io/sim/Simulator.hpp"

namespace slipnav::app {

namespace {

// Whole-file copy (ground side): false when either side fails.
bool copy_file(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  if (!in) return false;
  std::ofstream o(to, std::ios::binary | std::ios::trunc);
  o << in.rdbuf();
  return static_cast<bool>(o);
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

void print_summary(const replay::ReplaySummary& s, const std::string& out) {
  std::printf("  %llu cycles, %llu overruns, %llu heap allocations after init; %llu images, %llu processed, %llu cells "
              "classified; %llu steps measured, %llu learned",
              static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.deadline_overruns),
              static_cast<unsigned long long>(s.heap_allocations_after_init),
              static_cast<unsigned long long>(s.images_received), static_cast<unsigned long long>(s.images_processed),
              static_cast<unsigned long long>(s.cells_classified), static_cast<unsigned long long>(s.steps_measured),
              static_cast<unsigned long long>(s.examples_learned));
  if (s.terrain_accuracy >= 0) std::printf("; terrain accuracy %.1f%%", 100.0 * s.terrain_accuracy);
  if (s.driven_slip_x_rmse_pct >= 0) {
    std::printf("; slip X RMSE at the heading driven %.1f%% (%llu)", s.driven_slip_x_rmse_pct,
                static_cast<unsigned long long>(s.driven_slip_pairs));
  }
  if (s.slip_x_rmse_pct >= 0) {
    std::printf("; slip X RMSE at the heading seen %.1f%% (%llu)", s.slip_x_rmse_pct,
                static_cast<unsigned long long>(s.slip_pairs));
  }
  if (s.measured_slip_x_rmse_pct >= 0) std::printf("; measured slip X vs truth %.1f%%", s.measured_slip_x_rmse_pct);
  std::printf("\n  -> %s/summary.json\n", out.c_str());
}

}  // namespace

Job declare_replay(CLI::App& cmd) {
  struct Options {
    replay::ReplayOptions replay;
    bool freeze = false, no_figures = false, no_progress = false;
    std::string pose_source = "stream";
  };
  auto o = std::make_shared<Options>();
  replay::ReplayOptions& r = o->replay;
  r.out_dir = "out/replay";
  r.models_dir = "out/models";
  cmd.add_option("stream", r.stream_dir, "recorded stream directory (docs/formats.md)")->required();
  cmd.add_option("--out", r.out_dir, "output directory: summary.json, CSVs, figures");
  cmd.add_option("--models", r.models_dir, "terrain.model (required) and slip.model (optional) are read here");
  cmd.add_option("--save-models", r.save_models_dir, "write the learned slip model here at the end");
  cmd.add_flag("--freeze", o->freeze, "no online learning (held-out evaluation)");
  cmd.add_flag("--no-figures", o->no_figures, "skip the PNG figures");
  cmd.add_flag("--no-progress", o->no_progress, "no progress bar");
  cmd.add_option("--rate", r.rate, "stream time per wall time (0: as fast as possible, 1: real time)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--duration-s", r.max_duration_s, "stop after this much stream time (0: all of it)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--learn-min-class-p", r.learn_min_class_p,
                 "a measured step teaches its cell's class only at this class probability or above")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--pose-source", o->pose_source,
                 "stream: pose.txt; vo: the rover's stereo VO (wheels + IMU when it fails); wheel: wheels + IMU")
      ->check(CLI::IsMember({"vo", "stream", "wheel"}));
  cmd.add_option("--max-step-slip-sigma-pct", r.max_step_slip_sigma_pct,
                 "with vo: do not learn from a step whose VO sigma over the commanded distance exceeds this, % "
                 "(0: learn from every VO-backed step)")
      ->check(CLI::NonNegativeNumber);
  return [o] {
    replay::ReplayOptions opt = o->replay;
    (void)parse_pose_source(o->pose_source.c_str(), &opt.pose_source);
    opt.learn = !o->freeze;
    opt.figures = !o->no_figures;
    opt.progress = !o->no_progress;
    replay::ReplaySummary s;
    std::string err;
    if (replay::run_replay(opt, &s, &err) != 0) {
      std::fprintf(stderr, "slipnav: replay: %s\n", err.c_str());
      return kExitFailed;
    }
    print_summary(s, opt.out_dir);
    return s.heap_allocations_after_init == 0 ? kExitOk : kExitFailed;
  };
}

Job declare_train_sim_terrain(CLI::App& cmd) {
  struct Options {
    std::string streams, out;
    replay::SimPatchOptions patches;
  };
  auto o = std::make_shared<Options>();
  cmd.add_option("--streams", o->streams, "simulated stream directories, comma-separated")->required();
  cmd.add_option("--out", o->out, "terrain model file to write")->required();
  cmd.add_option("--channels", o->patches.channels, "1 grey, 3 BGR")->check(CLI::IsMember({1, 3}));
  cmd.add_option("--image-stride", o->patches.image_stride, "use every n-th stereo frame")->check(CLI::Range(1, 1000));
  cmd.add_option("--max-per-class", o->patches.max_per_class, "deterministic subsampling above this")
      ->check(CLI::Range(1, 10000000));
  cmd.add_flag("--cascade", o->patches.cascade, "write a cascade: cheap stages before the texton model (thesis ch. 5)");
  return [o] {
    std::string report, err;
    if (!replay::train_sim_terrain(split_list(o->streams), o->out, o->patches, &report, &err)) {
      std::fprintf(stderr, "slipnav: train-sim-terrain: %s\n", err.c_str());
      return kExitFailed;
    }
    std::printf("slipnav: terrain model %s: %s\n", o->out.c_str(), report.c_str());
    return kExitOk;
  };
}

bool run_demo_chain(const DemoChain& ch, const std::vector<std::string>& train, const std::string& held_out_stream,
                    const std::string& out, bool figures, const std::function<double()>& elapsed,
                    replay::ReplaySummary& held_out) {
  std::string err;
  for (std::size_t i = 0; i < train.size(); ++i) {
    replay::ReplayOptions o;
    o.stream_dir = train[i];
    o.out_dir = out + "/train-replay-" + std::to_string(i + 1) + ch.suffix;
    o.models_dir = ch.models;
    o.save_models_dir = ch.models;
    o.learn = true;
    o.figures = false;
    o.pose_source = ch.pose_source;
    std::printf("slipnav demo: [%.0f s] learning slip from experience (pose source %s): replay of %s\n", elapsed(),
                to_string(ch.pose_source), train[i].c_str());
    std::fflush(stdout);
    replay::ReplaySummary s;
    if (replay::run_replay(o, &s, &err) != 0) {
      std::fprintf(stderr, "slipnav: demo: replay failed: %s\n", err.c_str());
      return false;
    }
    print_summary(s, o.out_dir);
  }
  replay::ReplayOptions o;
  o.stream_dir = held_out_stream;
  o.out_dir = ch.held_out_dir;
  o.models_dir = ch.models;
  o.learn = false;
  o.figures = figures;
  o.pose_source = ch.pose_source;
  std::printf("slipnav demo: [%.0f s] held-out traverse %s with the learned models frozen (pose source %s)\n",
              elapsed(), held_out_stream.c_str(), to_string(ch.pose_source));
  std::fflush(stdout);
  if (replay::run_replay(o, &held_out, &err) != 0) {
    std::fprintf(stderr, "slipnav: demo: replay failed: %s\n", err.c_str());
    return false;
  }
  print_summary(held_out, o.out_dir);
  return true;
}

// The main job on its built-in default: simulate two training traverses and one held-out traverse
// of the mars-yard scenario, train the terrain classifier from the training streams' images and
// truth, learn slip online by replaying the training streams, then replay the held-out traverse
// with the models frozen and write its figures and summary into out/demo/. The rover's poses come
// from its own stereo VO (pose source vo); the same chain with the stream's true poses runs
// beside it (models-stream/, held-out-stream/) as the bound. Last, the closed loop: the flight
// software drives the simulated rover on a sandy-slope seed with those models (closed-loop-*/).
int run_demo(const std::string& out, double duration, const std::string& scenario, const std::string& terrain_kind,
             double closed_loop_s) {
  // A second run into the same folder must give the same answer as the first: nothing the last run
  // left (above all its learned models, which the learning replays would start from) survives. The
  // demo owns these sub-folders; the held-out replay clears its own files in OUT itself.
  const char* const kOwned[] = {"streams", "models", "models-after-slope", "train-replay-1", "train-replay-2",
                                "slope-replay", "plan", "plan-after-slope", "plan-oracle", "models-stream",
                                "train-replay-1-stream", "train-replay-2-stream", "held-out-stream"};
  for (const char* sub : kOwned) {
    std::error_code ec;
    std::filesystem::remove_all(out + "/" + sub, ec);
    if (ec) {
      std::fprintf(stderr, "slipnav: demo: cannot clear %s/%s from an earlier run: %s\n", out.c_str(), sub,
                   ec.message().c_str());
      return 1;
    }
  }
  if (!make_dirs(out + "/streams") || !make_dirs(out + "/models")) {
    std::fprintf(stderr, "slipnav: demo: cannot create %s\n", out.c_str());
    return 1;
  }
  const auto t_start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  // Three traverses of the scenario (two to learn from, one held out) and a fourth on the planning
  // scenario's sandy slope (the rover's first minute there, learned from before it replans). They
  // are independent (each deterministic from its seed): simulated side by side on the cores.
  constexpr int kStreams = 4;
  const std::uint64_t seeds[kStreams] = {kDemoSeeds[0], kDemoSeeds[1], kDemoSeeds[2], 1};
  const std::string scenarios[kStreams] = {scenario, scenario, scenario, "sandy-slope"};
  std::vector<std::string> streams(kStreams);
  sim::SimResult results[kStreams];
  bool sim_ok[kStreams] = {false, false, false, false};
  std::vector<std::thread> workers;
  for (int i = 0; i < kStreams; ++i) {
    streams[static_cast<std::size_t>(i)] =
        out + "/streams/" + scenarios[i] + "-" + std::to_string(seeds[i]);
    std::printf("slipnav demo: [%.0f s] simulating %s (seed %llu, %.0f s of rover time)\n", elapsed(),
                streams[static_cast<std::size_t>(i)].c_str(), static_cast<unsigned long long>(seeds[i]), duration);
  }
  std::fflush(stdout);
  for (int i = 0; i < kStreams; ++i) {
    workers.emplace_back([&, i] {
      sim::SimConfig cfg;
      cfg.scenario = scenarios[i];
      cfg.seed = seeds[i];
      cfg.duration_s = duration;
      cfg.out_dir = streams[static_cast<std::size_t>(i)];
      sim_ok[i] = sim::simulate(cfg, results[i]);
    });
  }
  for (auto& w : workers) w.join();
  for (int i = 0; i < kStreams; ++i) {
    if (!sim_ok[i]) {
      std::fprintf(stderr, "slipnav: demo: simulate failed: %s\n", results[i].error.c_str());
      return 1;
    }
    std::printf("  %s: %.1f m driven, %zu stereo pairs, mean true slip X %.1f%%\n", streams[static_cast<std::size_t>(i)].c_str(),
                results[i].distance_m, results[i].images, results[i].mean_slip_x_pct);
  }
  const std::vector<std::string> train = {streams[0], streams[1]};
  std::printf("slipnav demo: [%.0f s] training the terrain classifier from %s and %s\n", elapsed(), train[0].c_str(),
              train[1].c_str());
  std::fflush(stdout);
  std::string report, err;
  replay::SimPatchOptions po;
  po.cascade = terrain_kind == "cascade";
  if (!replay::train_sim_terrain(train, out + "/models/terrain.model", po, &report, &err) ||
      !make_dirs(out + "/models-stream") ||
      !copy_file(out + "/models/terrain.model", out + "/models-stream/terrain.model")) {
    std::fprintf(stderr, "slipnav: demo: terrain training failed: %s\n", err.c_str());
    return 1;
  }
  std::printf("  %s\n", report.c_str());
  // Two chains over the same streams: the rover's own poses (stereo VO, wheels + IMU where it
  // fails) for everything it learns and for the held-out figures, and the stream's true poses
  // (pose.txt) beside it as the bound a perfect pose source would reach.
  const DemoChain chains[2] = {{PoseSourceMode::Vo, out + "/models", out, ""},
                           {PoseSourceMode::Stream, out + "/models-stream", out + "/held-out-stream", "-stream"}};
  replay::ReplaySummary held_out[2];
  for (int c = 0; c < 2; ++c) {
    if (!run_demo_chain(chains[c], train, streams[2], out, c == 0, elapsed, held_out[c])) return 1;
  }
  const replay::ReplaySummary& s = held_out[0];
  // Headline: each cell's evidence from afar asked at the heading it was then driven on (the
  // planner's question); beside it the flight's own prediction at the heading it was seen from.
  std::printf("slipnav demo: held-out slip X RMSE at the heading driven %.1f%% (%llu scored) with pose source vo (the "
              "rover's own stereo VO; %llu of %llu steps without a VO-backed pose, not learned from), bound %.1f%% "
              "(%llu) with the stream's true poses; at the heading seen %.1f%% (%llu) vo, %.1f%% (%llu) stream; "
              "measured slip X against the truth: %.1f%% (vo), %.1f%% (stream)\n",
              held_out[0].driven_slip_x_rmse_pct, static_cast<unsigned long long>(held_out[0].driven_slip_pairs),
              static_cast<unsigned long long>(held_out[0].steps_without_vo),
              static_cast<unsigned long long>(held_out[0].steps_measured), held_out[1].driven_slip_x_rmse_pct,
              static_cast<unsigned long long>(held_out[1].driven_slip_pairs), held_out[0].slip_x_rmse_pct,
              static_cast<unsigned long long>(held_out[0].slip_pairs), held_out[1].slip_x_rmse_pct,
              static_cast<unsigned long long>(held_out[1].slip_pairs), held_out[0].measured_slip_x_rmse_pct,
              held_out[1].measured_slip_x_rmse_pct);
  // The rover's first minute on the sandy slope: it drives the direct route, measures its slip and
  // learns it (starting from the models above), then the planner is asked again.
  replay::ReplayOptions slope;
  slope.stream_dir = streams[3];
  slope.out_dir = out + "/slope-replay";
  slope.models_dir = out + "/models";
  slope.save_models_dir = out + "/models-after-slope";
  slope.learn = true;
  slope.figures = false;
  slope.pose_source = PoseSourceMode::Vo;
  std::printf("slipnav demo: [%.0f s] learning on the sandy slope: replay of %s\n", elapsed(), streams[3].c_str());
  std::fflush(stdout);
  replay::ReplaySummary slope_summary;
  if (replay::run_replay(slope, &slope_summary, &err) != 0 ||
      !copy_file(out + "/models/terrain.model", out + "/models-after-slope/terrain.model")) {
    std::fprintf(stderr, "slipnav: demo: slope replay failed: %s\n", err.c_str());
    return 1;
  }
  print_summary(slope_summary, slope.out_dir);
  // Slip-aware planning on the sandy-slope scenario (thesis Fig. 2.25): with the slip model learned
  // on the mars-yard traverses only, with the one that has also driven a minute on the slope, and
  // with the simulator's own curves (the bound a perfect model would reach).
  struct PlanRun {
    const char* label;
    const char* dir;
    std::string models;
  };
  const PlanRun plans[3] = {{"learned on the traverses above", "/plan", out + "/models"},
                            {"learned, plus a minute on the slope", "/plan-after-slope", out + "/models-after-slope"},
                            {"oracle: the simulator's curves", "/plan-oracle", ""}};
  for (const PlanRun& pr : plans) {
    planning::PlanEvalOptions po2;
    po2.out_dir = out + pr.dir;
    po2.models_dir = pr.models;
    std::string prep;
    if (planning::run_plan_eval(po2, &prep, &err) != 0) {
      std::fprintf(stderr, "slipnav: demo: plan-eval failed: %s\n", err.c_str());
      return 1;
    }
    std::printf("slipnav demo: planning over the TRUE terrain (ground tool), slip model %s: %s -> %s/plan.png\n",
                pr.label, prep.c_str(), po2.out_dir.c_str());
  }
  // The closed loop: the flight software's own planner on what the rover perceived, with the
  // models learned above (plan-eval's figures above use the true terrain).
  DemoClosedLoop loops[kDemoClosedLoopDrives];
  if (!run_demo_closed_loop(out, out + "/models-after-slope", closed_loop_s, elapsed, loops)) return 1;
  std::printf("slipnav demo: closed loop on sandy-slope seed %u (the rover's own map, classes and slip model; "
              "docs/planning.md has 10 seeds):",
              kDemoClosedLoopSeed);
  for (const DemoClosedLoop& l : loops) {
    std::printf(" %s %s in %.1f s (%.1f m, mean slip X %.1f%%);", l.planner.c_str(),
                l.summary.reached_goal ? "reached the goal" : (l.summary.stuck ? "stuck" : "did not reach the goal"),
                l.summary.time_s, l.summary.distance_m, l.summary.mean_slip_x_pct);
  }
  std::printf("\n");
  std::printf("slipnav demo: done in %.0f s. Results in %s/: summary.json, slip_predictions.csv, slip_map.png, "
              "terrain_overlay.png, slip_vs_truth.png, error_by_range.png, events.log, telemetry.csv, "
              "closed-loop-*/ (summary.json, path.png)\n",
              elapsed(), out.c_str());
  return s.heap_allocations_after_init == 0 ? 0 : 1;
}

}  // namespace slipnav::app
